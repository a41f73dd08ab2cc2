// The user wrote a product of inertia with a different sign above and below the diagonal.

#[derive(wip_runtime::Model)]
#[model(coordinates(x, alpha), gravity = [0, 0, -g])]
#[body(name = cart, frame = [trans_x(x)], mass = m_c)]
#[body(name = pendulum, parent = cart, frame = [rot_y(alpha)], mass = m, inertia = [[i_xx, 0, -i_xz], [0, i_yy, 0], [i_xz, 0, i_zz]])]
pub struct Pendulum {
    pub m_c: f64,
    pub m: f64,
    pub i_xx: f64,
    pub i_yy: f64,
    pub i_zz: f64,
    pub i_xz: f64,
    pub g: f64,
}

fn main() {}
