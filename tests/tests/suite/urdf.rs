//! Models read from URDF files (`#[model(urdf = "...")]`) against closed forms, against the
//! same robot written in the attribute language, and against the runtime's reference algorithms.

use wip_models::{FullWip, UrdfWip};
use wip_runtime::nalgebra::{DMatrix, DVector, SMatrix, SVector};
use wip_runtime::urdf::UrdfRobot;
use wip_runtime::{Constrained, ElementaryKind, JointLimit, Mechanism, Model};
use wip_tests::{assert_agrees, rel_err, Rng, SampleVector};

/// Real robots from `example-robot-data` (see `data/urdf/README.md`).
#[derive(Model, Clone, Copy, Debug, Default)]
#[model(urdf = "data/urdf/ur5_robot.urdf")]
struct Ur5 {}

/// Seven revolute joints and two fingers, the second a `mimic` of the first.
#[derive(Model, Clone, Copy, Debug, Default)]
#[model(urdf = "data/urdf/panda.urdf")]
struct Panda {}

/// Continuous joints, rpy origins with all three angles.
#[derive(Model, Clone, Copy, Debug, Default)]
#[model(urdf = "data/urdf/kinova.urdf")]
struct Kinova {}

/// A quadruped on a floating base: the base's six coordinates come from `base = [...]`.
#[derive(Model, Clone, Copy, Debug, Default)]
#[model(
    urdf = "data/urdf/solo.urdf",
    coordinates(base_x, base_y, base_z, base_rz, base_ry, base_rx),
    base = [trans_x(base_x), trans_y(base_y), trans_z(base_z), rot_z(base_rz), rot_y(base_ry), rot_x(base_rx)]
)]
struct Solo {}

/// The runtime's loader on the same file (general rotation matrices and axes, no elementary
/// decomposition), with `base` elementary joints in front.
fn loader(file: &str, base: &[(ElementaryKind, usize, &str)]) -> UrdfRobot {
    let path = format!("{}/{file}", env!("CARGO_MANIFEST_DIR"));
    let robot = UrdfRobot::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
    if base.is_empty() {
        robot
    } else {
        robot.with_base(base).unwrap_or_else(|e| panic!("{e}"))
    }
}

/// `‖a − b‖_max / ‖b‖_max`.
fn relative(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).amax() / b.amax().max(f64::MIN_POSITIVE)
}

/// The generated M, C q̇ + G, G and C q̇ against the loader's CRBA/RNEA at seeded states, to
/// 1e-12 relative; the coordinates must be the loader's, in its order.
fn agrees_with_loader<M: Model<N>, const N: usize>(model: &M, robot: &UrdfRobot, seed: u64) {
    assert_eq!(M::COORDINATES.as_slice(), robot.coordinates(), "{}: coordinates", M::NAME);
    let mut rng = Rng::new(seed);
    let col = |v: SVector<f64, N>| DMatrix::from_column_slice(N, 1, v.as_slice());
    let dcol = |v: DVector<f64>| DMatrix::from_column_slice(N, 1, v.as_slice());
    for _ in 0..10 {
        let (q, qd): (SVector<f64, N>, SVector<f64, N>) = (rng.vector(2.0), rng.vector(2.0));
        let (dq, dqd) =
            (DVector::from_column_slice(q.as_slice()), DVector::from_column_slice(qd.as_slice()));
        let m = model.mass_matrix(&q);
        let m = DMatrix::from_column_slice(N, N, m.as_slice());
        let pairs = [
            ("M", m, robot.mass_matrix(&dq).unwrap()),
            (
                "C q̇ + G",
                col(model.nonlinear_effects(&q, &qd)),
                dcol(robot.nonlinear_effects(&dq, &dqd).unwrap()),
            ),
            ("G", col(model.gravity(&q)), dcol(robot.gravity(&dq).unwrap())),
            (
                "C q̇",
                col(model.coriolis_vector(&q, &qd)),
                dcol(robot.coriolis_vector(&dq, &dqd).unwrap()),
            ),
        ];
        for (what, generated, reference) in pairs {
            let e = relative(&generated, &reference);
            assert!(e < 1e-12, "{}: {what} differs from the loader's by {e:e}", M::NAME);
        }
    }
}

#[test]
fn vendored_arms_agree_with_the_runtime_loader() {
    agrees_with_loader(&Ur5 {}, &loader("data/urdf/ur5_robot.urdf", &[]), 0x05);
    agrees_with_loader(&Panda {}, &loader("data/urdf/panda.urdf", &[]), 0x0a);
    agrees_with_loader(&Kinova {}, &loader("data/urdf/kinova.urdf", &[]), 0x0c);
    // The limits are the file's: Panda's joint 4 upper limit, the finger's travel and effort.
    let panda = Panda::JOINT_LIMITS;
    assert_eq!(panda.len(), 8);
    assert_eq!((panda[3].lower, panda[3].upper), (-3.0718, -0.0698));
    assert_eq!((panda[7].upper, panda[7].effort), (0.04, 100.0));
}

#[test]
fn floating_base_quadruped_agrees_with_the_runtime_loader() {
    use ElementaryKind::{Rotation, Translation};
    let base = [
        (Translation, 0, "base_x"),
        (Translation, 1, "base_y"),
        (Translation, 2, "base_z"),
        (Rotation, 2, "base_rz"),
        (Rotation, 1, "base_ry"),
        (Rotation, 0, "base_rx"),
    ];
    agrees_with_loader(&Solo {}, &loader("data/urdf/solo.urdf", &base), 0x50);
}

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
    agrees_with_loader(&OffAxis {}, &loader("data/urdf_own/offaxis.urdf", &[]), 0x0f1);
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

/// The attribute model `FullWip` (from `models/descriptions/full_wip.rs`) against the runtime's
/// loader reading `models/urdf/full_wip.urdf`: a path that shares nothing with the generated
/// code (its own parser, rotation matrices, CRBA/RNEA), so a fault in lowering the attributes'
/// frames or assembling their pseudo-inertias, which the reference algorithms would inherit
/// through `frame_arguments`/`pseudo_inertias`, shows here. The base's constant height is left
/// out: it shifts P by a constant and nothing else.
#[test]
fn the_attribute_full_wip_agrees_with_the_loader_on_its_urdf() {
    use ElementaryKind::{Rotation, Translation};
    let base = [(Translation, 0, "x"), (Translation, 1, "y"), (Rotation, 2, "theta")];
    agrees_with_loader(&full_wip(), &loader("../models/urdf/full_wip.urdf", &base), 0x0f0);
}

/// The UR5 with the forearm's mass a field: the rest of the file's numbers stay folded.
#[derive(Model, Clone, Copy, Debug)]
#[model(urdf = "data/urdf/ur5_robot.urdf")]
#[body(name = forearm_link, mass = m_f)]
struct Ur5Forearm {
    m_f: f64,
}

#[test]
fn a_body_naming_a_urdf_link_turns_its_number_into_a_field() {
    use wip_runtime::Parameters;
    assert_eq!(Ur5Forearm::PARAMETERS, ["m_f"]);
    let (file, symbolic) = (Ur5 {}, Ur5Forearm { m_f: 2.275 });
    let mut rng = Rng::new(0x5f);
    for _ in 0..5 {
        let q: SVector<f64, 6> = rng.vector(2.0);
        let qd: SVector<f64, 6> = rng.vector(2.0);
        assert!(rel_err(&symbolic.mass_matrix(&q), &file.mass_matrix(&q)) < 1e-13);
        let (hs, hf) = (symbolic.nonlinear_effects(&q, &qd), file.nonlinear_effects(&q, &qd));
        assert!(rel_err(&hs, &hf) < 1e-13);
        // M is affine in one link's mass (the centre of mass and tensor stay the file's): the
        // difference quotient in m_f is the same over any step.
        let m = |m_f: f64| Ur5Forearm { m_f }.mass_matrix(&q);
        let (slope_1, slope_2) = (m(3.275) - m(2.275), (m(7.275) - m(2.275)) / 5.0);
        assert!(rel_err(&slope_1, &slope_2) < 1e-12);
        assert!(slope_1.amax() > 1e-3, "the forearm's mass enters M");
    }
}

#[test]
fn the_generated_code_is_the_same_for_the_same_file_and_tracks_it() {
    let source = include_str!("urdf.rs");
    let dir = env!("CARGO_MANIFEST_DIR");
    let expand = || wip_snapshot::Snapshot::code().in_crate(dir).of_source(source, Some("Ur5"));
    let (first, second) = (expand().expect("expands"), expand().expect("expands"));
    assert_eq!(first, second);
    // Editing the file rebuilds the crate: the compiler tracks what `include_bytes!` reads.
    let compact: String = first.split_whitespace().collect();
    let tracked =
        r#"include_bytes!(concat!(env!("CARGO_MANIFEST_DIR"),"/","data/urdf/ur5_robot.urdf"))"#;
    assert!(compact.contains(tracked), "the URDF is not included for rebuild tracking");
}
