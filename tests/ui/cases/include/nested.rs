// An included description includes another.

#[derive(wip_runtime::Model)]
#[model(include = "nested.txt")]
pub struct Robot {}

fn main() {}
