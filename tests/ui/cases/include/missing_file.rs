// The included description does not exist.

#[derive(wip_runtime::Model)]
#[model(include = "descriptions/none.rs")]
pub struct Robot {}

fn main() {}
