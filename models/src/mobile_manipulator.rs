//! A mobile manipulator: the full wheeled inverted pendulum carrying a two-link arm.

use wip_runtime::Model;

/// [`crate::FullWip`] with a two-link arm mounted on top of the pendulum body: a shoulder yawing
/// about the body's z axis (`q1`) at height `h` above the axle, and an elbow pitching about the
/// shoulder's y axis (`q2`), each link a rod along its x axis. Coordinates
/// (x, y, θ, α, θ_r, θ_l, q1, q2); independent velocities (v, ω, α̇, q̇1, q̇2).
#[derive(Model, Clone, Debug, PartialEq)]
#[model(include = "descriptions/full_wip.rs", coordinates(q1, q2), velocities(q1, q2))]
#[body(name = pendulum, inertia = diag(i_xx, i_m, i_zz))]
#[body(name = upper_arm, parent = pendulum, frame = [trans_z(h), rot_z(q1)], mass = m_a1, com = [a1 / 2, 0, 0], inertia = diag(0, i_a1, i_a1))]
#[body(name = forearm, parent = upper_arm, frame = [trans_x(a1), rot_y(q2)], mass = m_a2, com = [a2 / 2, 0, 0], inertia = diag(0, i_a2, i_a2))]
#[input(name = tau_1, torque = [0, 0, 1], body = upper_arm, reaction = pendulum)]
#[input(name = tau_2, torque = [0, 1, 0], body = forearm, reaction = upper_arm)]
pub struct MobileManipulator {
    /// Chassis mass (kg).
    pub m_p: f64,
    /// Chassis inertia (kg·m²).
    pub i_pz: f64,
    /// Mass of one wheel (kg).
    pub m_w: f64,
    /// Spin inertia of one wheel (kg·m²).
    pub i_w: f64,
    /// Inertia of one wheel about a diameter (kg·m²).
    pub i_wd: f64,
    /// Wheel radius (m).
    pub r: f64,
    /// Full track (m).
    pub d: f64,
    /// Pendulum body mass (kg).
    pub m: f64,
    /// Axle to the body's centre of mass (m).
    pub l: f64,
    /// Body inertia about its centre of mass, roll (kg·m²).
    pub i_xx: f64,
    /// Body inertia about its centre of mass, pitch (kg·m²).
    pub i_m: f64,
    /// Body inertia about its centre of mass, yaw (kg·m²).
    pub i_zz: f64,
    /// Shoulder height above the axle (m).
    pub h: f64,
    /// Upper arm length (m).
    pub a1: f64,
    /// Upper arm mass (kg).
    pub m_a1: f64,
    /// Upper arm inertia about its centre, across the rod (kg·m²).
    pub i_a1: f64,
    /// Forearm length (m).
    pub a2: f64,
    /// Forearm mass (kg).
    pub m_a2: f64,
    /// Forearm inertia about its centre, across the rod (kg·m²).
    pub i_a2: f64,
    /// Gravitational acceleration (m/s²).
    pub g: f64,
}

impl Default for MobileManipulator {
    /// The full WIP with a 0.5 kg, 25 cm + 20 cm arm on a shoulder 45 cm above the axle.
    fn default() -> Self {
        MobileManipulator {
            m_p: 1.0,
            i_pz: 0.01,
            m_w: 0.3,
            i_w: 0.00096,
            i_wd: 0.0005,
            r: 0.08,
            d: 0.3,
            m: 5.0,
            l: 0.3,
            i_xx: 0.2,
            i_m: 0.15,
            i_zz: 0.06,
            h: 0.45,
            a1: 0.25,
            m_a1: 0.3,
            i_a1: 0.3 * 0.25 * 0.25 / 12.0,
            a2: 0.2,
            m_a2: 0.2,
            i_a2: 0.2 * 0.2 * 0.2 / 12.0,
            g: 9.81,
        }
    }
}
