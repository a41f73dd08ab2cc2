//! The wheeled-pendulum variants: each derives from links alone and is checked against the
//! runtime's numerical reference algorithms, the structural properties, closed-form gravity
//! terms written by hand, its reduced dynamics where constrained, and an unforced simulation
//! that must conserve energy.

use wip_models::{AsymmetricWip, DoublePendulumWip, InclineWip, MobileManipulator, TelescopingWip};
use wip_runtime::nalgebra::{SVector, Vector2, Vector3};
use wip_runtime::simulate::{
    ConstrainedPlant, Dopri5, Simulation, Termination, UnconstrainedPlant,
};
use wip_runtime::{Constrained, Model};
use wip_tests::{assert_agrees, check_against_multipliers, check_reduced, structure};

const EXACT: f64 = 1e-12;
const FD: f64 = 1e-6;

#[test]
fn double_pendulum_wip() {
    let p = DoublePendulumWip::default();
    assert_agrees(&p, 100, 41, 1e-12);
    structure(&p, 60, 3.0, 42).assert_ok("double pendulum WIP", EXACT, FD);
    // Hand check: upright at rest there is no gravity torque; tilting the upper link alone by a
    // gives G = −m2 g c2 sin a on both pendulum coordinates and nothing on x.
    let a = 0.3f64;
    let g = p.gravity(&Vector3::new(0.0, 0.0, a));
    assert!(g[0].abs() < 1e-12);
    assert!((g[2] + p.m2 * p.g * p.c2 * a.sin()).abs() < 1e-12);
    assert!((g[1] + p.m2 * p.g * p.c2 * a.sin()).abs() < 1e-12);
}

#[test]
fn telescoping_wip() {
    let p = TelescopingWip::default();
    assert_agrees(&p, 100, 43, 1e-12);
    structure(&p, 60, 1.0, 44).assert_ok("telescoping WIP", EXACT, FD);
    // The slider's weight along the body's axis: G_s = m_s g cos α; its tilt moment grows with s:
    // G_α = −(m l + m_s s) g sin α.
    let (alpha, s) = (0.4f64, 0.35);
    let g = p.gravity(&Vector3::new(0.1, alpha, s));
    assert!((g[2] - p.m_s * p.g * alpha.cos()).abs() < 1e-12);
    assert!((g[1] + (p.m * p.l + p.m_s * s) * p.g * alpha.sin()).abs() < 1e-12);
    // And its inertia about the axle: m_αα = m l² + i_m + m_s s² + i_s.
    let m = p.mass_matrix(&Vector3::new(0.0, alpha, s));
    assert!((m[(1, 1)] - (p.m * p.l * p.l + p.i_m + p.m_s * s * s + p.i_s)).abs() < 1e-12);
}

#[test]
fn incline_wip() {
    let p = InclineWip::default();
    assert_agrees(&p, 100, 45, 1e-12);
    structure(&p, 60, 3.0, 46).assert_ok("incline WIP", EXACT, FD);
    // With the pendulum vertical (α = 0), gravity pulls the whole vehicle down the slope:
    // G_x = (m_p + 2 m_w + m) g sin β, and exerts no tilt moment.
    let g = p.gravity(&Vector2::new(0.7, 0.0));
    let total = p.m_p + 2.0 * p.m_w + p.m;
    assert!((g[0] - total * p.g * p.beta.sin()).abs() < 1e-12, "{g}");
    assert!(g[1].abs() < 1e-12);
    // On level ground it is the planar WIP.
    let level = InclineWip { beta: 0.0, ..p.clone() };
    let planar = wip_models::PlanarWip {
        m_p: p.m_p,
        m_w: p.m_w,
        i_w: p.i_w,
        r: p.r,
        m: p.m,
        l: p.l,
        i_xx: 0.0,
        i_m: p.i_m,
        i_zz: 0.0,
        g: p.g,
    };
    let q = Vector2::new(0.3, -0.2);
    assert!((level.mass_matrix(&q) - planar.mass_matrix(&q)).norm() < 1e-12);
    assert!((level.gravity(&q) - planar.gravity(&q)).norm() < 1e-12);
}

#[test]
fn asymmetric_wip() {
    let p = AsymmetricWip::default();
    assert_agrees(&p, 100, 47, 1e-12);
    structure(&p, 60, 3.0, 48).assert_ok("asymmetric WIP", EXACT, FD);
    check_reduced(&p, 49);
    assert!(check_against_multipliers(&p, 147) > 1e-3);
    // A lateral centre-of-mass offset couples yaw and pitch (M̄_ωα ≠ 0 upright), which the
    // symmetric model does not have.
    let mb = p.reduced_mass_matrix(&SVector::<f64, 6>::zeros());
    assert!(mb[(1, 2)].abs() > 1e-4, "{mb}");
    let sym = wip_models::FullWip::default();
    let mbs = sym.reduced_mass_matrix(&SVector::<f64, 6>::zeros());
    assert!(mbs[(1, 2)].abs() < 1e-15);
}

#[test]
fn mobile_manipulator() {
    let p = MobileManipulator::default();
    assert_agrees(&p, 60, 50, 1e-12);
    structure(&p, 30, 2.0, 51).assert_ok("mobile manipulator", 1e-11, FD);
    check_reduced(&p, 52);
    assert!(check_against_multipliers(&p, 152) > 1e-3);
    assert_eq!(<MobileManipulator as Constrained<8, 5, 3, 4>>::HOLONOMIC, 1);
    assert_eq!(<MobileManipulator as Constrained<8, 5, 3, 4>>::NONHOLONOMIC, 2);
}

/// Unforced runs with the adaptive integrator at tight tolerance conserve K + P.
#[test]
fn variants_conserve_energy_in_simulation() {
    let mut dopri = Dopri5::new(1e-11, 1e-11);
    let plant = UnconstrainedPlant::new(DoublePendulumWip::default(), SVector::<f64, 3>::zeros());
    let run = Simulation::new(&plant, Vector3::new(0.0, 0.2, -0.3), Vector3::new(0.1, 0.0, 0.0))
        .until(2.0)
        .record_every(0.1)
        .run(&mut dopri)
        .expect("runs");
    assert!(matches!(run.termination, Termination::Completed), "{:?}", run.termination);
    assert!(run.relative_energy_drift() < 1e-9, "double pendulum: {}", run.relative_energy_drift());

    let mut dopri = Dopri5::new(1e-11, 1e-11);
    let plant = UnconstrainedPlant::new(TelescopingWip::default(), SVector::<f64, 3>::zeros());
    let run = Simulation::new(&plant, Vector3::new(0.0, 0.1, 0.3), Vector3::new(0.0, 0.0, 0.2))
        .until(1.0)
        .record_every(0.1)
        .run(&mut dopri)
        .expect("runs");
    assert!(run.relative_energy_drift() < 1e-9, "telescoping: {}", run.relative_energy_drift());

    let mut dopri = Dopri5::new(1e-11, 1e-11);
    let plant = ConstrainedPlant::<_, 6, 3, 3, 2>::new(AsymmetricWip::default());
    let run = Simulation::new(
        &plant,
        SVector::<f64, 6>::from_column_slice(&[0.0, 0.0, 0.0, 0.05, 0.0, 0.0]),
        Vector3::new(0.3, 0.4, 0.0),
    )
    .until(1.0)
    .record_every(0.1)
    .run(&mut dopri)
    .expect("runs");
    assert!(run.relative_energy_drift() < 1e-9, "asymmetric: {}", run.relative_energy_drift());
}
