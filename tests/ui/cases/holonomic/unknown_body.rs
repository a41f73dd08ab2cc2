// The constraint names a body the model does not have, and holds a body to itself.

#[derive(wip_runtime::Model)]
#[model(coordinates(q1), gravity = [0, 0, -g], velocities(q1))]
#[body(name = arm, frame = [rot_y(q1)], mass = m, com = [l, 0, 0])]
#[holonomic(body = amr, point = [l, 0, 0], axes = [z])]
#[holonomic(body = arm, to = arm, axes = [x, x])]
#[holonomic(body = arm, to = arm, axes = [x])]
pub struct Arm {
    pub m: f64,
    pub l: f64,
    pub g: f64,
}

fn main() {}
