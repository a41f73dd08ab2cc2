// A link that is the child of two joints.

#[derive(wip_runtime::Model)]
#[model(urdf = "two_parents.urdf")]
pub struct Robot {}

fn main() {}
