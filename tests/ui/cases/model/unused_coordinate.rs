// The user declared a coordinate `y` that no link's frame uses.

#[derive(wip_runtime::Model)]
#[model(coordinates(x, y, alpha), gravity = [0, 0, -g])]
#[body(name = cart, frame = [trans_x(x)], mass = m_c)]
#[body(name = pendulum, parent = cart, frame = [rot_y(alpha)], mass = m, com = [0, 0, l])]
pub struct Pendulum {
    pub m_c: f64,
    pub m: f64,
    pub l: f64,
    pub g: f64,
}

fn main() {}
