//! A double inverted pendulum on wheels (sagittal plane).

use wip_runtime::Model;

/// Two pitching links stacked on a wheeled base, in the sagittal plane: `x` (m) the axle's
/// forward position, `alpha1` the lower link's tilt from upright and `alpha2` the upper link's
/// tilt relative to the lower one (rad, positive leaning forward). Wheels roll without slipping
/// (wheel angle x / r); conventions as [`crate::PlanarWip`].
///
/// Inputs (`#[input]`, N·m, about +y): `tau`, the total wheel torque, on the wheels with its
/// reaction on the lower link (column `[1/r, −1, 0]ᵀ` of B), and `tau_2`, the hip torque on the
/// upper link with its reaction on the lower one (column `[0, 0, 1]ᵀ`).
#[derive(Model, Clone, Debug, PartialEq)]
#[model(coordinates(x, alpha1, alpha2), gravity = [0, 0, -g])]
#[body(name = base, frame = [trans_x(x)], mass = m_b)]
#[body(name = wheels, frame = [trans_x(x), rot_y(x / r)], mass = 2 * m_w, inertia = diag(0, 2 * i_w, 0))]
#[body(name = lower, parent = base, frame = [rot_y(alpha1)], mass = m1, com = [0, 0, c1], inertia = diag(i1, i1, 0))]
#[body(name = upper, parent = lower, frame = [trans_z(l1), rot_y(alpha2)], mass = m2, com = [0, 0, c2], inertia = diag(i2, i2, 0))]
#[input(name = tau, torque = [0, 1, 0], body = wheels, reaction = lower)]
#[input(name = tau_2, torque = [0, 1, 0], body = upper, reaction = lower)]
pub struct DoublePendulumWip {
    /// Base (chassis) mass (kg).
    pub m_b: f64,
    /// Mass of one wheel (kg).
    pub m_w: f64,
    /// Spin inertia of one wheel (kg·m²).
    pub i_w: f64,
    /// Wheel radius (m).
    pub r: f64,
    /// Lower link mass (kg).
    pub m1: f64,
    /// Lower link length, axle to the upper joint (m).
    pub l1: f64,
    /// Axle to the lower link's centre of mass (m).
    pub c1: f64,
    /// Lower link inertia about its centre of mass, pitch axis (kg·m²).
    pub i1: f64,
    /// Upper link mass (kg).
    pub m2: f64,
    /// Upper joint to the upper link's centre of mass (m).
    pub c2: f64,
    /// Upper link inertia about its centre of mass, pitch axis (kg·m²).
    pub i2: f64,
    /// Gravitational acceleration (m/s²).
    pub g: f64,
}

impl Default for DoublePendulumWip {
    /// A 60 cm two-segment body on 8 cm wheels.
    fn default() -> Self {
        DoublePendulumWip {
            m_b: 1.0,
            m_w: 0.3,
            i_w: 0.00096,
            r: 0.08,
            m1: 3.0,
            l1: 0.3,
            c1: 0.15,
            i1: 0.0225,
            m2: 2.0,
            c2: 0.15,
            i2: 0.015,
            g: 9.81,
        }
    }
}
