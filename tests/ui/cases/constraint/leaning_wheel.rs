// A wheel on a body that can roll about x: its axle leaves the horizontal, and a leaning wheel's
// contact point moves around its rim, which rolling does not support.
use wip_runtime::Model;

#[derive(Model)]
#[model(coordinates(x, phi, theta), gravity = [0, 0, -g], velocities(phi, theta))]
#[body(name = frame, frame = [trans_x(x), rot_x(phi)], mass = m, inertia = diag(i, i, i))]
#[body(name = wheel, parent = frame, frame = [rot_y(theta)], mass = m_w, inertia = diag(i_w, i_w, i_w))]
#[rolling(body = wheel, radius = r)]
struct Leaning {
    m: f64,
    i: f64,
    m_w: f64,
    i_w: f64,
    r: f64,
    g: f64,
}

fn main() {}
