// Two independent constraints on four coordinates leave two velocities; the user named one.
use wip_runtime::Model;

#[derive(Model)]
#[model(coordinates(x, y, theta, phi), gravity = [0, 0, -g], velocities(phi))]
#[body(name = cart, frame = [trans_x(x), trans_y(y), rot_z(theta)], mass = m, inertia = diag(i, i, i))]
#[body(name = wheel, parent = cart, frame = [rot_y(phi)], mass = m, inertia = diag(i, i, i))]
#[constraint(row = [-sin(theta), cos(theta), 0, 0])]
#[constraint(row = [cos(theta), sin(theta), 0, -r])]
struct Skate {
    m: f64,
    i: f64,
    r: f64,
    g: f64,
}

fn main() {}
