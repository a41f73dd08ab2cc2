// The user quoted the mass (`"m"`) and a length (`"0.5"`), as in a configuration file.

#[derive(wip_runtime::Model)]
#[model(coordinates(alpha), gravity = [0, 0, -g])]
#[body(name = pendulum, frame = [rot_y(alpha)], mass = "m", com = [0, 0, "0.5"])]
pub struct Pendulum {
    pub m: f64,
    pub g: f64,
}

fn main() {}
