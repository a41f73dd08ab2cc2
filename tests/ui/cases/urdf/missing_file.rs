// The URDF file does not exist.

#[derive(wip_runtime::Model)]
#[model(urdf = "nowhere.urdf")]
pub struct Robot {}

fn main() {}
