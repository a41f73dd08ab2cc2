//! Models read from URDF files (`#[model(urdf = "...")]`) against closed forms, against the
//! same robot written in the attribute language, and against the runtime's reference algorithms.

use wip_models::{FullWip, UrdfWip};
use wip_runtime::nalgebra::{SMatrix, SVector};
use wip_runtime::{Constrained, JointLimit, Model};
use wip_tests::{assert_agrees, rel_err, Rng};

/// A 2 kg arm on a hinge about y, centre of mass 0.5 m below it, I_yy = 0.02 kg·m².
#[derive(Model, Clone, Copy, Debug, Default)]
#[model(urdf = "data/urdf_own/pendulum.urdf")]
struct UrdfPendulum {}

/// Tilted axes, general rpy, a welded tool and a tilted prismatic joint.
#[derive(Model, Clone, Copy, Debug, Default)]
#[model(urdf = "data/urdf_own/offaxis.urdf")]
struct OffAxis {}

#[test]
fn pendulum_matches_its_closed_form() {
    // M = m l² + I_yy, G = m g l sin q (the arm hangs down at q = 0), P = −m g l cos q + const.
    let (m, l, iyy, g) = (2.0, 0.5, 0.02, 9.81);
    let model = UrdfPendulum {};
    for q in [-1.2, 0.0, 0.4, 2.5] {
        let q = SVector::<f64, 1>::new(q);
        assert!((model.mass_matrix(&q)[(0, 0)] - (m * l * l + iyy)).abs() < 1e-15);
        assert!((model.gravity(&q)[0] - m * g * l * q[0].sin()).abs() < 1e-14);
    }
    assert_eq!(UrdfPendulum::COORDINATES, ["hinge"]);
    assert_eq!(
        UrdfPendulum::JOINT_LIMITS,
        [JointLimit { coordinate: 0, lower: -1.5, upper: 1.5, effort: 10.0, velocity: 3.0 }]
    );
    assert_eq!(UrdfPendulum::JOINT_LIMITS[0].saturate(12.0), 10.0);
    assert!(!UrdfPendulum::JOINT_LIMITS[0].admits(1.6));
}

#[test]
fn off_axis_arm_agrees_with_the_reference_algorithms() {
    // The derivation against CRBA/RNEA on the same elementary description (the URDF reading
    // itself is checked against the runtime's own loader and Pinocchio elsewhere).
    assert_agrees(&OffAxis {}, 20, 0x0ff, 1e-12);
    assert_eq!(OffAxis::COORDINATES, ["shoulder", "elbow", "slide"]);
    let names: Vec<&str> = OffAxis::LINKS.iter().map(|l| l.name).collect();
    // `tool` is welded into `lower` by its fixed joint.
    assert_eq!(names, ["base", "upper", "lower", "slider"]);
}

/// `FullWip` with the parameters `models/urdf/full_wip.urdf` was written from.
fn full_wip() -> FullWip {
    FullWip::default()
}

#[test]
fn urdf_wip_derives_what_the_attribute_model_derives() {
    let (urdf, attrs) = (UrdfWip {}, full_wip());
    assert_eq!(UrdfWip::COORDINATES, FullWip::COORDINATES);
    let mut rng = Rng::new(0x0d1f);
    for _ in 0..20 {
        let q: SVector<f64, 6> = rng.vector(2.0);
        let qd: SVector<f64, 6> = rng.vector(2.0);
        let nu: SVector<f64, 3> = rng.vector(1.5);
        let tol = 1e-13;
        assert!(rel_err(&urdf.mass_matrix(&q), &attrs.mass_matrix(&q)) < tol, "M");
        let (cu, ca) = (urdf.coriolis_matrix(&q, &qd), attrs.coriolis_matrix(&q, &qd));
        assert!(rel_err(&cu, &ca) < tol, "C");
        assert!(rel_err(&urdf.gravity(&q), &attrs.gravity(&q)) < tol, "G");
        let (au, aa): (SMatrix<f64, 3, 6>, SMatrix<f64, 3, 6>) =
            (urdf.constraint_matrix(&q), attrs.constraint_matrix(&q));
        assert!(rel_err(&au, &aa) < tol, "A(q)");
        let (su, sa): (SMatrix<f64, 6, 3>, SMatrix<f64, 6, 3>) =
            (urdf.null_space_basis(&q), attrs.null_space_basis(&q));
        assert!(rel_err(&su, &sa) < tol, "S(q)");
        let (mu, ma) = (urdf.reduced_mass_matrix(&q), attrs.reduced_mass_matrix(&q));
        assert!(rel_err(&mu, &ma) < tol, "M̄");
        let (hu, ha) =
            (urdf.reduced_nonlinear_effects(&q, &nu), attrs.reduced_nonlinear_effects(&q, &nu));
        assert!(rel_err(&hu, &ha) < tol, "C̄ν + Ḡ");
        let bu: SMatrix<f64, 3, 2> = urdf.reduced_input_matrix(&q);
        let ba: SMatrix<f64, 3, 4> = attrs.reduced_input_matrix(&q);
        assert!(rel_err(&bu, &ba.fixed_columns::<2>(0).into_owned()) < tol, "B̄ (wheel torques)");
    }
    // The wheels' effort limits came through; the pendulum joint has none.
    let limited: Vec<usize> = UrdfWip::JOINT_LIMITS.iter().map(|l| l.coordinate).collect();
    assert_eq!(limited, [4, 5]);
    assert!(UrdfWip::JOINT_LIMITS.iter().all(|l| l.effort == 2.5 && l.lower == f64::NEG_INFINITY));
}
