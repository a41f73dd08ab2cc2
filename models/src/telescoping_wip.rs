//! A wheeled inverted pendulum whose body telescopes (a prismatic joint).

use wip_runtime::Model;

/// The planar WIP of [`crate::PlanarWip`] with a sliding mass along the pendulum: `s` (m) is the
/// slider's distance from the axle along the body's axis, so the system's centre of mass height
/// changes with `s`. Coordinates (x, alpha, s); the slider is driven by a linear actuator.
///
/// Inputs: the wheel torque τ, its reaction on the body, and the slider's actuator force, which
/// pushes the slider out along the body's axis and, reversed at the same point, the body back:
/// B = `[[1/r, 0], [−1, 0], [0, 1]]`.
#[derive(Model, Clone, Debug, PartialEq)]
#[model(coordinates(x, alpha, s), gravity = [0, 0, -g])]
#[body(name = platform, frame = [trans_x(x)], mass = m_p)]
#[body(name = wheels, frame = [trans_x(x), rot_y(x / r)], mass = 2 * m_w, inertia = diag(0, 2 * i_w, 0))]
#[body(name = pendulum, parent = platform, frame = [rot_y(alpha)], mass = m, com = [0, 0, l], inertia = diag(i_m, i_m, 0))]
#[body(name = slider, parent = pendulum, frame = [trans_z(s)], mass = m_s, inertia = diag(i_s, i_s, i_s))]
#[input(name = tau, torque = [0, 1, 0], body = wheels, reaction = pendulum)]
#[input(name = force, force = [0, 0, 1], body = slider, reaction = pendulum)]
pub struct TelescopingWip {
    /// Platform mass (kg).
    pub m_p: f64,
    /// Mass of one wheel (kg).
    pub m_w: f64,
    /// Spin inertia of one wheel (kg·m²).
    pub i_w: f64,
    /// Wheel radius (m).
    pub r: f64,
    /// Pendulum (fixed part) mass (kg).
    pub m: f64,
    /// Axle to the fixed part's centre of mass (m).
    pub l: f64,
    /// Fixed part's inertia about its centre of mass (kg·m²).
    pub i_m: f64,
    /// Slider mass (kg).
    pub m_s: f64,
    /// Slider inertia about its centre (kg·m²).
    pub i_s: f64,
    /// Gravitational acceleration (m/s²).
    pub g: f64,
}

impl Default for TelescopingWip {
    /// A 4 kg body with a 1.5 kg slider.
    fn default() -> Self {
        TelescopingWip {
            m_p: 1.0,
            m_w: 0.3,
            i_w: 0.00096,
            r: 0.08,
            m: 4.0,
            l: 0.25,
            i_m: 0.1,
            m_s: 1.5,
            i_s: 0.002,
            g: 9.81,
        }
    }
}
