//! The sagittal-plane wheeled inverted pendulum of the chapter's Sect. 3.3.6 (eqs. 3.78, 3.80).

use wip_runtime::Model;

/// Sagittal-plane wheeled inverted pendulum: a platform (chassis) moving along x, two wheels
/// rolling without slipping (wheel angle `x / r`), and a pendulum body pitching about the axle.
///
/// Conventions: x forward, y to the left, z up; gravity `[0, 0, −g]`. `x` is the axle's forward
/// position (m), `alpha` the pendulum's tilt from upright (rad), positive when the top leans
/// forward (+x), so the pendulum's centre of mass is at `(x + l sin α, 0, l cos α)` above the
/// axle. A wheel turns by `+x / r` about +y when rolling forward.
///
/// Parameters, in the chapter's symbols (Table 3.1): `m_p` = M (platform mass, kg), `m_w` = M_w
/// (mass of one wheel), `i_w` = I_w (spin inertia of one wheel about its axle, kg·m²), `r` (wheel
/// radius, m), `m` (pendulum mass), `l` (axle to pendulum centre of mass, m), `i_m` = I_M (the
/// pendulum's inertia about its centre of mass, about the y axis), `i_xx`, `i_zz` (its other
/// principal inertias, which the planar motion never excites), `g` (m/s²).
///
/// The derived mass matrix is the chapter's, `[[M + 2M_w + m + 2I_w/r², m l cos α],
/// [m l cos α, m l² + I_M]]`; see the verification tests for the term-by-term comparison.
///
/// Input (`#[input]`): `tau`, the total wheel torque τ = τ_r + τ_l (N·m) about +y, on the wheels
/// with its reaction on the pendulum body (the motors sit in the body), so it does work on the
/// relative angle `x/r − α` and `B = [1/r, −1]ᵀ`. [`crate::PlanarWipChapter`] drops the reaction.
#[derive(Model, Clone, Debug, PartialEq)]
#[model(coordinates(x, alpha), gravity = [0, 0, -g])]
#[body(name = platform, frame = [trans_x(x)], mass = m_p)]
#[body(name = wheels, frame = [trans_x(x), rot_y(x / r)], mass = 2 * m_w, inertia = diag(0, 2 * i_w, 0))]
#[body(name = pendulum, parent = platform, frame = [rot_y(alpha)], mass = m, com = [0, 0, l], inertia = diag(i_xx, i_m, i_zz))]
#[input(name = tau, torque = [0, 1, 0], body = wheels, reaction = pendulum)]
pub struct PlanarWip {
    /// Platform mass M (kg).
    pub m_p: f64,
    /// Mass of one wheel M_w (kg).
    pub m_w: f64,
    /// Spin inertia of one wheel about its axle I_w (kg·m²).
    pub i_w: f64,
    /// Wheel radius r (m).
    pub r: f64,
    /// Pendulum mass m (kg).
    pub m: f64,
    /// Distance from the axle to the pendulum's centre of mass l (m).
    pub l: f64,
    /// Pendulum inertia about its centre of mass, x axis (kg·m²).
    pub i_xx: f64,
    /// Pendulum inertia about its centre of mass, y axis, I_M (kg·m²).
    pub i_m: f64,
    /// Pendulum inertia about its centre of mass, z axis (kg·m²).
    pub i_zz: f64,
    /// Gravitational acceleration g (m/s²).
    pub g: f64,
}

impl Default for PlanarWip {
    /// A small self-balancing robot: 1 kg chassis, 0.3 kg wheels of 8 cm radius, a 5 kg body
    /// whose centre of mass is 30 cm above the axle.
    fn default() -> Self {
        PlanarWip {
            m_p: 1.0,
            m_w: 0.3,
            i_w: 0.00096,
            r: 0.08,
            m: 5.0,
            l: 0.3,
            i_xx: 0.2,
            i_m: 0.15,
            i_zz: 0.06,
            g: 9.81,
        }
    }
}
