// The user derived `Model` on an enum; a model is a struct whose fields are its parameters.

#[derive(wip_runtime::Model)]
#[model(coordinates(x), gravity = [0, 0, 0])]
#[body(name = cart, frame = [trans_x(x)], mass = 1)]
pub enum Cart {
    Light,
    Heavy,
}

fn main() {}
