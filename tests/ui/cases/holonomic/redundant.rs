// The same closure twice: the second adds nothing.

#[derive(wip_runtime::Model)]
#[model(coordinates(x, z), gravity = [0, 0, -g], velocities(x))]
#[body(name = slider, frame = [trans_x(x), trans_z(z)], mass = m)]
#[holonomic(body = slider, axes = [z])]
#[holonomic(body = slider, axes = [z])]
pub struct Slider {
    pub m: f64,
    pub g: f64,
}

fn main() {}
