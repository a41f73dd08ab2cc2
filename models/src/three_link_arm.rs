//! A three-link planar arm, the two-link arm of Spong, Hutchinson & Vidyasagar (*Robot Modeling and
//! Control*, 2006, Sect. 7.4) with one more link, described by modified (Craig) DH rows.

use wip_runtime::Model;

/// A three-link planar revolute arm in the x–y plane, gravity `[0, −g, 0]` (along −y).
///
/// `q1` is link 1's angle from +x, `q2` and `q3` each link's angle relative to the previous one,
/// all positive counter-clockwise about +z (rad). Link i has length `l_i` (`l3` does not enter
/// the dynamics and is not a parameter), mass `m_i`, centre of mass at `lc_i` along the link and
/// inertia `i_i` about its centre of mass, about z. Each link frame is one modified DH row
/// `mdh(l_{i−1}, 0, 0, q_i) = trans_x(l_{i−1}) · rot_z(q_i)`: the frame sits at joint i with x
/// along link i.
///
/// Inputs (`#[input]`, N·m, about joint i's z axis): `tau_q1` on link 1 from the ground,
/// `tau_q2` and `tau_q3` on links 2 and 3 with their reactions on the link before, so `B = I`.
#[derive(Model, Clone, Debug, PartialEq)]
#[model(coordinates(q1, q2, q3), gravity = [0, -g, 0])]
#[body(name = link1, frame = [mdh(0, 0, 0, q1)], mass = m1, com = [lc1, 0, 0], inertia = diag(0, 0, i1))]
#[body(name = link2, parent = link1, frame = [mdh(l1, 0, 0, q2)], mass = m2, com = [lc2, 0, 0], inertia = diag(0, 0, i2))]
#[body(name = link3, parent = link2, frame = [mdh(l2, 0, 0, q3)], mass = m3, com = [lc3, 0, 0], inertia = diag(0, 0, i3))]
#[input(name = tau_q1, torque = [0, 0, 1], body = link1)]
#[input(name = tau_q2, torque = [0, 0, 1], body = link2, reaction = link1)]
#[input(name = tau_q3, torque = [0, 0, 1], body = link3, reaction = link2)]
pub struct ThreeLinkArm {
    /// Mass of link 1 (kg).
    pub m1: f64,
    /// Mass of link 2 (kg).
    pub m2: f64,
    /// Mass of link 3 (kg).
    pub m3: f64,
    /// Length of link 1 (m).
    pub l1: f64,
    /// Length of link 2 (m).
    pub l2: f64,
    /// Joint 1 to the centre of mass of link 1 (m).
    pub lc1: f64,
    /// Joint 2 to the centre of mass of link 2 (m).
    pub lc2: f64,
    /// Joint 3 to the centre of mass of link 3 (m).
    pub lc3: f64,
    /// Inertia of link 1 about its centre of mass, z axis (kg·m²).
    pub i1: f64,
    /// Inertia of link 2 about its centre of mass, z axis (kg·m²).
    pub i2: f64,
    /// Inertia of link 3 about its centre of mass, z axis (kg·m²).
    pub i3: f64,
    /// Gravitational acceleration (m/s²).
    pub g: f64,
}

impl Default for ThreeLinkArm {
    /// Uniform rods of 1 m / 2 kg, 0.8 m / 1.5 kg and 0.6 m / 1 kg (I = m l² / 12 about the
    /// centre).
    fn default() -> Self {
        ThreeLinkArm {
            m1: 2.0,
            m2: 1.5,
            m3: 1.0,
            l1: 1.0,
            l2: 0.8,
            lc1: 0.5,
            lc2: 0.4,
            lc3: 0.3,
            i1: 2.0 / 12.0,
            i2: 1.5 * 0.64 / 12.0,
            i3: 0.36 / 12.0,
            g: 9.81,
        }
    }
}
