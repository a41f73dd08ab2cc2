// The included file holds an item, not only attributes.

#[derive(wip_runtime::Model)]
#[model(include = "not_attributes.txt")]
pub struct Robot {}

fn main() {}
