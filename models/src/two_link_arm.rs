//! A two-link planar arm (Spong, Hutchinson & Vidyasagar, *Robot Modeling and Control*, 2006,
//! Sect. 7.4.1).

use wip_runtime::Model;

/// A two-link planar revolute arm in the x–y plane, gravity `[0, −g, 0]` (along −y).
///
/// `q1` is the first link's angle from +x, `q2` the second link's angle relative to the first,
/// both positive counter-clockwise about +z (rad). Link i has length `l_i`, mass `m_i`, centre of
/// mass at `lc_i` along the link and inertia `i_i` about its centre of mass, about z. These are
/// the textbook's symbols, so the textbook's closed form applies directly:
/// `m11 = m1 lc1² + m2 (l1² + lc2² + 2 l1 lc2 cos q2) + I1 + I2`,
/// `m12 = m2 (lc2² + l1 lc2 cos q2) + I2`, `m22 = m2 lc2² + I2`.
///
/// Inputs (`#[input]`, N·m, about +z): `tau_q1` on link 1 from the ground, `tau_q2` on link 2
/// with its reaction on link 1, so `B = I`.
#[derive(Model, Clone, Debug, PartialEq)]
#[model(coordinates(q1, q2), gravity = [0, -g, 0])]
#[body(name = upper, frame = [rot_z(q1)], mass = m1, com = [lc1, 0, 0], inertia = diag(0, 0, i1))]
#[body(name = fore, parent = upper, frame = [trans_x(l1), rot_z(q2)], mass = m2, com = [lc2, 0, 0], inertia = diag(0, 0, i2))]
#[input(name = tau_q1, torque = [0, 0, 1], body = upper)]
#[input(name = tau_q2, torque = [0, 0, 1], body = fore, reaction = upper)]
pub struct TwoLinkArm {
    /// Mass of link 1 (kg).
    pub m1: f64,
    /// Mass of link 2 (kg).
    pub m2: f64,
    /// Length of link 1 (m).
    pub l1: f64,
    /// Joint 1 to the centre of mass of link 1 (m).
    pub lc1: f64,
    /// Joint 2 to the centre of mass of link 2 (m).
    pub lc2: f64,
    /// Inertia of link 1 about its centre of mass, z axis (kg·m²).
    pub i1: f64,
    /// Inertia of link 2 about its centre of mass, z axis (kg·m²).
    pub i2: f64,
    /// Gravitational acceleration (m/s²).
    pub g: f64,
}

impl Default for TwoLinkArm {
    /// Two uniform 1 m rods of 1 kg (I = m l² / 12).
    fn default() -> Self {
        TwoLinkArm {
            m1: 1.0,
            m2: 1.0,
            l1: 1.0,
            lc1: 0.5,
            lc2: 0.5,
            i1: 1.0 / 12.0,
            i2: 1.0 / 12.0,
            g: 9.81,
        }
    }
}
