// A holonomic constraint that holds by itself: nothing moves the point along y.

#[derive(wip_runtime::Model)]
#[model(coordinates(q1), gravity = [0, 0, -g], velocities(q1))]
#[body(name = arm, frame = [rot_y(q1)], mass = m, com = [l, 0, 0])]
#[holonomic(body = arm, point = [l, 0, 0], axes = [y])]
pub struct Arm {
    pub m: f64,
    pub l: f64,
    pub g: f64,
}

fn main() {}
