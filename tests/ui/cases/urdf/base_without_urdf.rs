// `base = [...]` places a URDF's root link; this model has no URDF.

#[derive(wip_runtime::Model)]
#[model(coordinates(x), gravity = [0, 0, -9.81], base = [trans_x(x)])]
#[body(name = cart, frame = [trans_x(x)], mass = 1)]
pub struct Cart {}

fn main() {}
