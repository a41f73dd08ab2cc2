// `#[rolling]` names a link that does not exist (a typo of `wheel`).
use wip_runtime::Model;

#[derive(Model)]
#[model(coordinates(x, phi), gravity = [0, 0, -g], velocities(phi))]
#[body(name = cart, frame = [trans_x(x), trans_z(r)], mass = m)]
#[body(name = wheel, parent = cart, frame = [rot_y(phi)], mass = m, inertia = diag(i, i, i))]
#[rolling(body = wheeel, radius = r)]
struct Roller {
    m: f64,
    i: f64,
    r: f64,
    g: f64,
}

fn main() {}
