// A variant changes an included body but misspells a key; and uses a parameter it lacks.

#[derive(wip_runtime::Model)]
#[model(include = "../../../../models/descriptions/full_wip.rs")]
#[body(name = pendulum, mas = m2)]
pub struct Variant {
    pub m_p: f64, pub i_pz: f64, pub m_w: f64, pub i_w: f64, pub i_wd: f64, pub r: f64,
    pub d: f64, pub m: f64, pub l: f64, pub i_xx: f64, pub i_m: f64, pub i_zz: f64, pub g: f64,
}

fn main() {}
