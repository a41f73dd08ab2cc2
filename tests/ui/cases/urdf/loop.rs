// Joints that form a loop.

#[derive(wip_runtime::Model)]
#[model(urdf = "loop.urdf")]
pub struct Robot {}

fn main() {}
