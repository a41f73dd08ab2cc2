// The URDF path is not a string literal.

#[derive(wip_runtime::Model)]
#[model(urdf = ok_base.urdf)]
pub struct Robot {}

fn main() {}
