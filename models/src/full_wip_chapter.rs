//! The full WIP under the chapter's assumption that the wheel torques do not react on the body
//! (eqs. 3.67, 3.80).

use wip_runtime::Model;

/// [`crate::FullWip`] with the chapter's inputs: each wheel torque acts on its wheel alone, with
/// no reaction on the pendulum body, so the generated reduced input matrix B̄ has a zero α̇ row, as
/// eq. 3.80 has no input. Everything else (links, rolling constraints, ν = (v, ω, α̇), parameters)
/// is [`crate::FullWip`]'s; at ω = 0 its reduced dynamics are the chapter's eqs. 3.78 and 3.80
/// exactly (the verification report's section "assumptions").
#[derive(Model, Clone, Debug, PartialEq)]
#[model(include = "descriptions/full_wip.rs")]
#[input(name = tau_r, torque = [0, 1, 0], body = wheel_r)]
#[input(name = tau_l, torque = [0, 1, 0], body = wheel_l)]
#[input(name = d_r, force = [1, 0, 0], body = chassis, point = [0, -d / 2, 0])]
#[input(name = d_l, force = [1, 0, 0], body = chassis, point = [0, d / 2, 0])]
pub struct FullWipChapter {
    /// Chassis mass M (kg).
    pub m_p: f64,
    /// Chassis inertia (kg·m²), same about every axis.
    pub i_pz: f64,
    /// Mass of one wheel M_w (kg).
    pub m_w: f64,
    /// Spin inertia of one wheel I_w (kg·m²).
    pub i_w: f64,
    /// Inertia of one wheel about a diameter (kg·m²).
    pub i_wd: f64,
    /// Wheel radius r (m).
    pub r: f64,
    /// Full track d (m).
    pub d: f64,
    /// Pendulum mass m (kg).
    pub m: f64,
    /// Axle to the pendulum's centre of mass l (m).
    pub l: f64,
    /// Pendulum inertia about its centre of mass, roll axis x (kg·m²).
    pub i_xx: f64,
    /// Pendulum inertia about its centre of mass, pitch axis y, I_M (kg·m²).
    pub i_m: f64,
    /// Pendulum inertia about its centre of mass, yaw axis z (kg·m²).
    pub i_zz: f64,
    /// Pendulum product of inertia xz, tensor entry (kg·m²).
    pub i_xz: f64,
    /// Gravitational acceleration g (m/s²).
    pub g: f64,
}

impl From<&crate::FullWip> for FullWipChapter {
    /// The same robot with the chapter's assumption: every parameter as in `p`.
    fn from(p: &crate::FullWip) -> Self {
        FullWipChapter {
            m_p: p.m_p,
            i_pz: p.i_pz,
            m_w: p.m_w,
            i_w: p.i_w,
            i_wd: p.i_wd,
            r: p.r,
            d: p.d,
            m: p.m,
            l: p.l,
            i_xx: p.i_xx,
            i_m: p.i_m,
            i_zz: p.i_zz,
            i_xz: p.i_xz,
            g: p.g,
        }
    }
}

impl Default for FullWipChapter {
    /// The parameters of `FullWip::default()`.
    fn default() -> Self {
        FullWipChapter::from(&crate::FullWip::default())
    }
}
