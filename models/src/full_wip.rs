//! The full wheeled inverted pendulum, built from first principles as links (chapter Sect. 3.3.6).

use wip_runtime::Model;

/// The full (spatial) wheeled inverted pendulum: a chassis at the axle centre that moves on the
/// ground and yaws, a pendulum body pitching about the axle with its full inertia tensor, and two
/// wheels rolling without slipping.
///
/// Coordinates q = (x, y, θ, α, θ_r, θ_l): axle-centre position (m), heading θ from the x axis,
/// counter-clockwise seen from above, tilt α from upright, positive leaning forward, and the
/// wheel angles relative to the chassis, positive rolling forward (rad). Independent velocities
/// ν = (v, ω, α̇) with v = r/2 (θ̇_r + θ̇_l), ω = r/d (θ̇_r − θ̇_l), the chapter's (eq. 3.20 and
/// Sect. 3.3.6).
///
/// Conventions: x forward, y to the left, z up, gravity [0, 0, −g]. `d` is the **full** track
/// (wheels at ±d/2, right wheel at −d/2) as in eqs. 3.3–3.5; the chapter's eq. 3.79 reads as if d
/// were half the track (see the verification report). The motors sit in the pendulum body: each
/// wheel torque τ acts on its wheel and its reaction −τ on the pendulum. The external forces
/// d_r, d_l push the wheel centres forward (along the heading).
///
/// Parameters in the chapter's symbols (Table 3.1): `m_p` = M (chassis), `m_w` = M_w (one wheel),
/// `i_w` = I_w (wheel spin inertia), `m`, `l`, `i_m` = I_M (pendulum inertia about its centre of
/// mass, pitch axis); `i_xx`, `i_zz`, `i_xz` complete the pendulum's tensor about its centre of
/// mass; `i_wd` is a wheel's inertia about a diameter, `i_pz` the chassis yaw inertia.
#[derive(Model, Clone, Debug, PartialEq)]
#[model(include = "descriptions/full_wip.rs")]
#[input(name = d_r, force = [1, 0, 0], body = chassis, point = [0, -d / 2, 0])]
#[input(name = d_l, force = [1, 0, 0], body = chassis, point = [0, d / 2, 0])]
pub struct FullWip {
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

impl Default for FullWip {
    /// A Segway-like robot scaled down: 1 kg chassis, 0.3 kg wheels of 8 cm radius 30 cm apart,
    /// a 5 kg body whose centre of mass is 30 cm above the axle.
    fn default() -> Self {
        FullWip {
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
            i_xz: 0.01,
            g: 9.81,
        }
    }
}
