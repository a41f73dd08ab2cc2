// `coordinates(...)` itself is misspelt, so the number of coordinates is unknown; the model is
// used as if it had compiled. Only the mistake is reported: the stub impls leave the number of
// coordinates to each use, and `CartPole::NAME` finds an inherent stub constant.
use wip_runtime::nalgebra::Vector2;
use wip_runtime::Model;

#[derive(Model)]
#[model(coordinats(x, alpha), gravity = [0, 0, -g])]
#[body(name = cart, frame = [trans_x(x)], mass = m_c)]
#[body(name = pendulum, parent = cart, frame = [rot_y(alpha)], mass = m, com = [0, 0, l])]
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
    let _ = m.mass_matrix(&q) * q + m.gravity(&q);
    let _ = energy(&m, &q);
    let _ = CartPole::NAME;
}
