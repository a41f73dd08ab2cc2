// An inertia tensor that violates the triangle inequality.

#[derive(wip_runtime::Model)]
#[model(urdf = "inertia.urdf")]
pub struct Robot {}

fn main() {}
