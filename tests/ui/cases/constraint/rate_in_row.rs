// A constraint row holds the coefficients of q̇; writing `dot(x)` inside it is a mistake.
use wip_runtime::Model;

#[derive(Model)]
#[model(coordinates(x, phi), gravity = [0, 0, -g], velocities(phi))]
#[body(name = cart, frame = [trans_x(x)], mass = m)]
#[body(name = wheel, parent = cart, frame = [rot_y(phi)], mass = m, inertia = diag(i, i, i))]
#[constraint(row = [dot(x), -r])]
struct Roller {
    m: f64,
    i: f64,
    r: f64,
    g: f64,
}

fn main() {}
