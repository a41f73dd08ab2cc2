// The user wrote a pseudo-inertia whose centre-of-mass column is too large for its mass.

#[derive(wip_runtime::Model)]
#[model(coordinates(x, alpha), gravity = [0, 0, -g])]
#[body(name = cart, frame = [trans_x(x)], mass = m_c)]
#[body(name = pendulum, parent = cart, frame = [rot_y(alpha)], pseudo_inertia = [[0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 1, 2], [0, 0, 2, 1]])]
pub struct Pendulum {
    pub m_c: f64,
    pub g: f64,
}

fn main() {}
