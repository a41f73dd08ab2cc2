//! A wheeled inverted pendulum on an inclined plane.

use wip_runtime::Model;

/// The planar WIP on a slope rising at angle `beta` (rad, a parameter) in the direction of
/// travel: `x` (m) is the distance travelled along the slope, `alpha` the pendulum's tilt from the
/// **vertical** (not from the slope's normal), positive leaning forward (uphill). The ground frame
/// is the world frame rotated by −β about y, so gravity keeps pointing down, `[0, 0, −g]`.
///
/// Input (`#[input]`): `tau`, the total wheel torque (N·m) about the axle, on the wheels with its
/// reaction on the pendulum, as [`crate::PlanarWip`]'s: `B = [1/r, −1]ᵀ`.
#[derive(Model, Clone, Debug, PartialEq)]
#[model(coordinates(x, alpha), gravity = [0, 0, -g])]
#[body(name = platform, frame = [rot_y(-beta), trans_x(x)], mass = m_p)]
#[body(name = wheels, frame = [rot_y(-beta), trans_x(x), rot_y(x / r)], mass = 2 * m_w, inertia = diag(0, 2 * i_w, 0))]
#[body(name = pendulum, parent = platform, frame = [rot_y(beta + alpha)], mass = m, com = [0, 0, l], inertia = diag(i_m, i_m, 0))]
#[input(name = tau, torque = [0, 1, 0], body = wheels, reaction = pendulum)]
pub struct InclineWip {
    /// Slope angle (rad), positive uphill in +x.
    pub beta: f64,
    /// Platform mass (kg).
    pub m_p: f64,
    /// Mass of one wheel (kg).
    pub m_w: f64,
    /// Spin inertia of one wheel (kg·m²).
    pub i_w: f64,
    /// Wheel radius (m).
    pub r: f64,
    /// Pendulum mass (kg).
    pub m: f64,
    /// Axle to the pendulum's centre of mass (m).
    pub l: f64,
    /// Pendulum inertia about its centre of mass (kg·m²).
    pub i_m: f64,
    /// Gravitational acceleration (m/s²).
    pub g: f64,
}

impl Default for InclineWip {
    /// The planar WIP's values on a 10° slope.
    fn default() -> Self {
        InclineWip {
            beta: 10f64.to_radians(),
            m_p: 1.0,
            m_w: 0.3,
            i_w: 0.00096,
            r: 0.08,
            m: 5.0,
            l: 0.3,
            i_m: 0.15,
            g: 9.81,
        }
    }
}
