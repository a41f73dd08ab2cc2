// The motor's reaction is put on the wheel it drives instead of on the cart it is mounted on:
// the torque would cancel itself.
use wip_runtime::Model;

#[derive(Model)]
#[model(coordinates(x, phi), gravity = [0, 0, -g])]
#[body(name = cart, frame = [trans_x(x)], mass = m)]
#[body(name = wheel, parent = cart, frame = [rot_y(phi)], mass = m, inertia = diag(i, i, i))]
#[input(name = tau, torque = [0, 1, 0], body = wheel, reaction = wheel)]
struct Roller {
    m: f64,
    i: f64,
    g: f64,
}

fn main() {}
