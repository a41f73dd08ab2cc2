// The inertia names `i_zz`, which the user forgot to add as a field. An inertia is a constant,
// so the message asks for a field, never for a coordinate.

#[derive(wip_runtime::Model)]
#[model(coordinates(alpha), gravity = [0, 0, -g])]
#[body(name = pendulum, frame = [rot_y(alpha)], mass = m, com = [0, 0, l], inertia = diag(i_xx, i_yy, i_zz))]
pub struct Pendulum {
    pub m: f64,
    pub l: f64,
    pub i_xx: f64,
    pub i_yy: f64,
    pub g: f64,
}

fn main() {}
