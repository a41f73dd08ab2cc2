// The user declared a parameter field of type `i32`; parameters are `f64` or `f32`.

#[derive(wip_runtime::Model)]
#[model(coordinates(x, alpha), gravity = [0, 0, -g])]
#[body(name = cart, frame = [trans_x(x)], mass = m_c)]
#[body(name = pendulum, parent = cart, frame = [rot_y(alpha)], mass = m, com = [0, 0, l])]
pub struct Pendulum {
    pub m_c: f64,
    pub m: f64,
    pub l: i32,
    pub g: f64,
}

fn main() {}
