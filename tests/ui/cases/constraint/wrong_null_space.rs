// The given S(q) is not in the null space of A(q): its first column slips sideways.
use wip_runtime::Model;

#[derive(Model)]
#[model(coordinates(x, y, theta), gravity = [0, 0, -g], velocities(v, w), null_space = [[cos(theta), 0], [cos(theta), 0], [0, 1]])]
#[body(name = cart, frame = [trans_x(x), trans_y(y), rot_z(theta)], mass = m, inertia = diag(i, i, i))]
#[constraint(row = [-sin(theta), cos(theta), 0])]
struct Skate {
    m: f64,
    i: f64,
    g: f64,
}

fn main() {}
