//! The planar WIP under the chapter's own assumption: the wheel torque acts on the wheels alone,
//! with no reaction on the body (eqs. 3.67, 3.78, 3.80).

use wip_runtime::Model;

/// [`crate::PlanarWip`] with the chapter's input: the total wheel torque τ = τ_r + τ_l turns the
/// wheels and nothing else, so the generated input matrix is `B = [1/r, 0]ᵀ` and eq. 3.80 has no
/// input (the chapter's Q_α = 0, eq. 3.67). In the physical robot the motors sit in the body and
/// its reaction −τ pitches it, `B = [1/r, −1]ᵀ` (`wip simulate --model planar-wip`).
///
/// Same coordinates (x, α), links and parameters as [`crate::PlanarWip`]; the verification
/// report's section "assumptions" shows that eqs. 3.78 and 3.80 come out of this model exactly
/// and what dropping the reaction costs under the same LQR.
#[derive(Model, Clone, Debug, PartialEq)]
#[model(coordinates(x, alpha), gravity = [0, 0, -g])]
#[body(name = platform, frame = [trans_x(x)], mass = m_p)]
#[body(name = wheels, frame = [trans_x(x), rot_y(x / r)], mass = 2 * m_w, inertia = diag(0, 2 * i_w, 0))]
#[body(name = pendulum, parent = platform, frame = [rot_y(alpha)], mass = m, com = [0, 0, l], inertia = diag(i_xx, i_m, i_zz))]
#[input(name = tau, torque = [0, 1, 0], body = wheels)]
pub struct PlanarWipChapter {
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

impl Default for PlanarWipChapter {
    /// The parameters of `PlanarWip::default()`.
    fn default() -> Self {
        let p = crate::PlanarWip::default();
        PlanarWipChapter {
            m_p: p.m_p,
            m_w: p.m_w,
            i_w: p.i_w,
            r: p.r,
            m: p.m,
            l: p.l,
            i_xx: p.i_xx,
            i_m: p.i_m,
            i_zz: p.i_zz,
            g: p.g,
        }
    }
}
