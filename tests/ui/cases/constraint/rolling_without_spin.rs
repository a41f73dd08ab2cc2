// A wheel-legged robot: the user put `#[rolling]` on the chassis, which has no spin coordinate,
// instead of on the wheel. Rolling would then forbid all travel (A(q) fixes x and y), and the
// robot could not drive.
use wip_runtime::Model;

#[derive(Model)]
#[model(coordinates(x, y, theta, phi), gravity = [0, 0, -g], velocities(theta, phi))]
#[body(name = chassis, frame = [trans_x(x), trans_y(y), rot_z(theta), trans_z(r)], mass = m, inertia = diag(i, i, i))]
#[body(name = wheel, parent = chassis, frame = [rot_y(phi)], mass = m_w, inertia = diag(i_w, 2 * i_w, i_w))]
#[rolling(body = chassis, radius = r)]
struct WheelLeg {
    m: f64,
    i: f64,
    m_w: f64,
    i_w: f64,
    r: f64,
    g: f64,
}

fn main() {}
