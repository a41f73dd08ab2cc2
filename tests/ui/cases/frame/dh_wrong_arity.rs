// The user left out one of the four parameters of a standard DH row (here `d`).

#[derive(wip_runtime::Model)]
#[model(coordinates(q1, q2), gravity = [0, 0, -g])]
#[body(name = upper, frame = [dh(0, pi / 2, 0, q1)], mass = m1, com = [0, 0, l])]
#[body(name = fore, parent = upper, frame = [dh(a, 0, q2)], mass = m2, com = [l, 0, 0])]
pub struct Arm {
    pub m1: f64,
    pub m2: f64,
    pub a: f64,
    pub l: f64,
    pub g: f64,
}

fn main() {}
