//! A full wheeled inverted pendulum whose body's centre of mass is off the symmetry plane.

use wip_runtime::Model;

/// [`crate::FullWip`] with the pendulum's centre of mass at `(c_x, c_y, l)` in its frame (off the
/// axle's symmetry plane when `c_y ≠ 0`, e.g. a battery on one side) and a full inertia tensor
/// with all products of inertia. Same coordinates, velocities, inputs and conventions.
#[derive(Model, Clone, Debug, PartialEq)]
#[model(include = "descriptions/full_wip.rs")]
#[body(name = pendulum, com = [c_x, c_y, l], inertia = [[i_xx, i_xy, i_xz], [i_xy, i_yy, i_yz], [i_xz, i_yz, i_zz]])]
pub struct AsymmetricWip {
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
    /// Pendulum mass (kg).
    pub m: f64,
    /// Centre of mass, forward offset (m).
    pub c_x: f64,
    /// Centre of mass, lateral offset (m).
    pub c_y: f64,
    /// Centre of mass height above the axle (m).
    pub l: f64,
    /// Inertia tensor about the centre of mass, xx (kg·m²).
    pub i_xx: f64,
    /// yy (kg·m²).
    pub i_yy: f64,
    /// zz (kg·m²).
    pub i_zz: f64,
    /// xy (kg·m²).
    pub i_xy: f64,
    /// xz (kg·m²).
    pub i_xz: f64,
    /// yz (kg·m²).
    pub i_yz: f64,
    /// Gravitational acceleration (m/s²).
    pub g: f64,
}

impl Default for AsymmetricWip {
    /// The full WIP with its body's centre of mass 3 cm to the left and 1 cm forward.
    fn default() -> Self {
        AsymmetricWip {
            m_p: 1.0,
            i_pz: 0.01,
            m_w: 0.3,
            i_w: 0.00096,
            i_wd: 0.0005,
            r: 0.08,
            d: 0.3,
            m: 5.0,
            c_x: 0.01,
            c_y: 0.03,
            l: 0.3,
            i_xx: 0.2,
            i_yy: 0.15,
            i_zz: 0.06,
            i_xy: 0.004,
            i_xz: 0.01,
            i_yz: -0.003,
            g: 9.81,
        }
    }
}
