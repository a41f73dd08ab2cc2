// A joint axis of zero length.

#[derive(wip_runtime::Model)]
#[model(urdf = "zero_axis.urdf")]
pub struct Robot {}

fn main() {}
