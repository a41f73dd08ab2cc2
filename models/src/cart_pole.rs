//! The cart-pole: an inverted pendulum on a cart.

use wip_runtime::Model;

/// A cart on a horizontal rail (prismatic coordinate `x`, m, along +x) carrying a pole hinged at
/// its top (`theta`, rad, about +y, zero upright, positive leaning towards +x). Gravity
/// `[0, 0, −g]`. The pole's centre of mass is `l` above the hinge, inertia `i_p` about it.
///
/// Closed form: `M = [[m_c + m_p, m_p l cos θ], [m_p l cos θ, m_p l² + i_p]]`,
/// `C q̇ = [−m_p l sin θ θ̇², 0]`, `G = [0, −m_p g l sin θ]`.
///
/// Input (`#[input]`): `force`, a horizontal force (N) on the cart along +x from the ground
/// (the rail), so `B = [1, 0]ᵀ`.
#[derive(Model, Clone, Debug, PartialEq)]
#[model(coordinates(x, theta), gravity = [0, 0, -g])]
#[body(name = cart, frame = [trans_x(x)], mass = m_c)]
#[body(name = pole, parent = cart, frame = [rot_y(theta)], mass = m_p, com = [0, 0, l], inertia = diag(i_p, i_p, 0))]
#[input(name = force, force = [1, 0, 0], body = cart)]
pub struct CartPole {
    /// Cart mass (kg).
    pub m_c: f64,
    /// Pole mass (kg).
    pub m_p: f64,
    /// Hinge to the pole's centre of mass (m).
    pub l: f64,
    /// Pole inertia about its centre of mass, about the hinge axis (kg·m²).
    pub i_p: f64,
    /// Gravitational acceleration (m/s²).
    pub g: f64,
}

impl Default for CartPole {
    /// The classic benchmark values: 1 kg cart, 0.1 kg pole of half-length 0.5 m.
    fn default() -> Self {
        CartPole { m_c: 1.0, m_p: 0.1, l: 0.5, i_p: 0.1 * 1.0 / 12.0, g: 9.81 }
    }
}
