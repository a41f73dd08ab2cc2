// A wheeled model with one mistake (an unknown link in `#[input]`, `chasis`) is used through its
// constrained and actuated interface. Only the mistake is reported: the derive emits stub impls
// of `Constrained` and `Actuated` with the sizes written (4 coordinates, 2 velocities, 1 input).
use wip_runtime::nalgebra::{Vector1, Vector2, Vector4};
use wip_runtime::{Actuated, Constrained, Mechanism, Model};

#[derive(Model)]
#[model(coordinates(x, y, theta, phi), gravity = [0, 0, -g], velocities(theta, phi))]
#[body(name = chassis, frame = [trans_x(x), trans_y(y), rot_z(theta), trans_z(r)], mass = m, inertia = diag(i, i, i))]
#[body(name = wheel, parent = chassis, frame = [rot_y(phi)], mass = m_w, inertia = diag(i_w, 2 * i_w, i_w))]
#[rolling(body = wheel, radius = r)]
#[input(name = tau, torque = [0, 1, 0], body = wheel, reaction = chasis)]
struct Unicycle {
    m: f64,
    i: f64,
    m_w: f64,
    i_w: f64,
    r: f64,
    g: f64,
}

fn main() {
    let w = Unicycle { m: 1.0, i: 0.01, m_w: 0.2, i_w: 0.001, r: 0.1, g: 9.81 };
    let q = Vector4::new(0.0, 0.0, 0.0, 0.0);
    let nu = Vector2::new(1.0, 0.5);
    let s = w.null_space_basis(&q);
    let _ = s * nu + w.input_matrix(&q) * Vector1::new(0.5);
    let _ = w.reduced_mass_matrix(&q) * nu + w.reduced_gravity(&q);
    let _ = w.constraint_matrix(&q) * q;
    let _ = (Unicycle::VELOCITIES, Unicycle::INPUTS, Unicycle::NAME);
}
