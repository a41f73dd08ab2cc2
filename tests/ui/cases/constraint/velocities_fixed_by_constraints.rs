// `x` and `phi` are tied by the rolling row, so their rates cannot both be independent.
use wip_runtime::Model;

#[derive(Model)]
#[model(coordinates(x, y, theta, phi), gravity = [0, 0, -g], velocities(y, phi))]
#[body(name = cart, frame = [trans_x(x), trans_y(y), rot_z(theta)], mass = m, inertia = diag(i, i, i))]
#[body(name = wheel, parent = cart, frame = [rot_y(phi)], mass = m, inertia = diag(i, i, i))]
#[constraint(row = [0, 1, 0, 0])]
#[constraint(row = [1, 0, 0, -r])]
struct Skate {
    m: f64,
    i: f64,
    r: f64,
    g: f64,
}

fn main() {}
