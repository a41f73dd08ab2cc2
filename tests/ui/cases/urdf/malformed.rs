// The URDF is not well-formed XML (an unclosed <link>).

#[derive(wip_runtime::Model)]
#[model(urdf = "malformed.urdf")]
pub struct Robot {}

fn main() {}
