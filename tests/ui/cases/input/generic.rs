// The user made the model generic (`<const N: usize>`); a model's parameters are plain `f64` or
// `f32` fields, and the generated functions are already generic over the scalar type.

#[derive(wip_runtime::Model)]
#[model(coordinates(x), gravity = [0, 0, 0])]
#[body(name = cart, frame = [trans_x(x)], mass = m)]
pub struct Cart<const N: usize> {
    pub m: f64,
}

fn main() {}
