// The model has one mistake (`mas` for `mass`) and is used as if it had compiled: its methods,
// its constants and a generic function over `Model<2>`. Only the mistake is reported; the uses
// add nothing (the derive emits stub impls next to the error).
use wip_runtime::nalgebra::Vector2;
use wip_runtime::{Mechanism, Model, Parameters};

#[derive(Model)]
#[model(coordinates(x, alpha), gravity = [0, 0, -g])]
#[body(name = cart, frame = [trans_x(x)], mass = m_c)]
#[body(name = pendulum, parent = cart, frame = [rot_y(alpha)], mas = m, com = [0, 0, l])]
pub struct CartPole {
    pub m_c: f64,
    pub m: f64,
    pub l: f64,
    pub g: f64,
}

fn energy<M: Model<2>>(model: &M, q: &Vector2<f64>) -> f64 {
    model.potential_energy(q)
}

fn main() {
    let m = CartPole { m_c: 1.0, m: 0.1, l: 0.5, g: 9.81 };
    let q = Vector2::new(0.0, 0.1);
    let mass = m.mass_matrix(&q);
    let c = m.coriolis_vector(&q, &q);
    let _ = mass * q + c + m.gravity(&q);
    let _ = (CartPole::NAME, CartPole::COORDINATES[1], CartPole::PARAMETERS.len());
    let _ = energy(&m, &q);
    let _ = m.prepare::<f64>().mass_matrix(&q);
}
