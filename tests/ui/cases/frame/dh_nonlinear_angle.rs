// The user put a product of coordinates in the joint angle `theta` of a modified DH row; joint
// angles, like every rotation angle, must be affine in the coordinates.

#[derive(wip_runtime::Model)]
#[model(coordinates(q1, q2), gravity = [0, 0, -g])]
#[body(name = upper, frame = [mdh(0, 0, 0, q1)], mass = m1, com = [l, 0, 0])]
#[body(name = fore, parent = upper, frame = [mdh(a, 0, 0, q1 * q2)], mass = m2, com = [l, 0, 0])]
pub struct Arm {
    pub m1: f64,
    pub m2: f64,
    pub a: f64,
    pub l: f64,
    pub g: f64,
}

fn main() {}
