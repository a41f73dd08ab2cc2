// The user gave principal moments that no rigid body can have: 3 > 1 + 1.

#[derive(wip_runtime::Model)]
#[model(coordinates(x, alpha), gravity = [0, 0, -g])]
#[body(name = cart, frame = [trans_x(x)], mass = m_c)]
#[body(name = pendulum, parent = cart, frame = [rot_y(alpha)], mass = 1, inertia = diag(1, 1, 3))]
pub struct Pendulum {
    pub m_c: f64,
    pub g: f64,
}

fn main() {}
