//! A simple pendulum.

use wip_runtime::Model;

/// A rigid pendulum hanging from a pivot: angle `theta` (rad) about +y, zero when hanging
/// straight down, positive swinging the bob towards +x. Gravity `[0, 0, −g]`; the centre of mass
/// is at distance `l` below the pivot in the link frame, with inertia `i_c` about it (y axis).
///
/// Closed form: `M = m l² + i_c`, `C = 0`, `G = m g l sin θ`.
///
/// Input (`#[input]`): `tau`, a torque (N·m) on the bob about the pivot's +y axis from the
/// ground, so `B = [1]`.
#[derive(Model, Clone, Debug, PartialEq)]
#[model(coordinates(theta), gravity = [0, 0, -g])]
#[body(name = bob, frame = [rot_y(theta)], mass = m, com = [0, 0, -l], inertia = diag(i_c, i_c, 0))]
#[input(name = tau, torque = [0, 1, 0], body = bob)]
pub struct Pendulum {
    /// Mass (kg).
    pub m: f64,
    /// Pivot to centre of mass (m).
    pub l: f64,
    /// Inertia about the centre of mass, about the swing axis (kg·m²).
    pub i_c: f64,
    /// Gravitational acceleration (m/s²).
    pub g: f64,
}

impl Default for Pendulum {
    /// A 1 kg, 1 m pendulum with a small inertia about its centre of mass.
    fn default() -> Self {
        Pendulum { m: 1.0, l: 1.0, i_c: 0.01, g: 9.81 }
    }
}
