// The user wrote `sin(alpha)` to offset a link instead of composing rotations in the frame.

#[derive(wip_runtime::Model)]
#[model(coordinates(x, alpha), gravity = [0, 0, -g])]
#[body(name = cart, frame = [trans_x(x)], mass = m_c)]
#[body(name = pendulum, parent = cart, frame = [rot_y(alpha), trans_x(l * sin(alpha))], mass = m)]
pub struct Pendulum {
    pub m_c: f64,
    pub m: f64,
    pub l: f64,
    pub g: f64,
}

fn main() {}
