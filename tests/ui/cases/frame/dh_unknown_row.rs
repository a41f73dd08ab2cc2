// The user wrote the Denavit–Hartenberg row in capitals, `DH(...)`, instead of `dh(...)`.

#[derive(wip_runtime::Model)]
#[model(coordinates(q1), gravity = [0, 0, -g])]
#[body(name = upper, frame = [DH(a, 0, 0, q1)], mass = m, com = [0, 0, l])]
pub struct Arm {
    pub m: f64,
    pub a: f64,
    pub l: f64,
    pub g: f64,
}

fn main() {}
