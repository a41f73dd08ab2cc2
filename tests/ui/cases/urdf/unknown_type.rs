// A joint type URDF does not have.

#[derive(wip_runtime::Model)]
#[model(urdf = "unknown_type.urdf")]
pub struct Robot {}

fn main() {}
