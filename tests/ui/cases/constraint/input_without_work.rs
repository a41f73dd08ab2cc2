// The wheel only spins about its y axis, but the user's motor torque points along z: the input
// does no work on any coordinate (its column of B(q) is zero) and could never move the robot.
use wip_runtime::Model;

#[derive(Model)]
#[model(coordinates(x, phi), gravity = [0, 0, -g])]
#[body(name = cart, frame = [trans_x(x)], mass = m)]
#[body(name = wheel, parent = cart, frame = [rot_y(phi)], mass = m, inertia = diag(i, i, i))]
#[input(name = tau, torque = [0, 0, 1], body = wheel, reaction = cart)]
struct Roller {
    m: f64,
    i: f64,
    g: f64,
}

fn main() {}
