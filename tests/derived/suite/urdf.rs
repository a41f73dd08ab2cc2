//! Models read from URDF files (`#[model(urdf = "...")]`, the files in `tests/data/`) against
//! closed forms and against the runtime's loader and reference algorithms. (The full WIP's URDF
//! against its attribute model is `wip-tests`' `suite/urdf.rs`.)

use wip_runtime::nalgebra::SVector;
use wip_runtime::{ElementaryKind, JointLimit, Mechanism, Model};
use wip_tests::{agrees_with_loader, assert_agrees, rel_err, Rng, SampleVector};

/// `tests/data/<file>`, for the runtime's loader.
fn loader(file: &str, base: &[(ElementaryKind, usize, &str)]) -> wip_runtime::urdf::UrdfRobot {
    wip_tests::loader(&format!("{}/../data/{file}", env!("CARGO_MANIFEST_DIR")), base)
}

/// Real robots from `example-robot-data` (see `tests/data/urdf/README.md`).
#[derive(Model, Clone, Copy, Debug, Default)]
#[model(urdf = "../data/urdf/ur5_robot.urdf")]
struct Ur5 {}

/// Seven revolute joints and two fingers, the second a `mimic` of the first.
#[derive(Model, Clone, Copy, Debug, Default)]
#[model(urdf = "../data/urdf/panda.urdf")]
struct Panda {}

/// Continuous joints, rpy origins with all three angles.
#[derive(Model, Clone, Copy, Debug, Default)]
#[model(urdf = "../data/urdf/kinova.urdf")]
struct Kinova {}

/// A quadruped on a floating base: the base's six coordinates come from `base = [...]`.
#[derive(Model, Clone, Copy, Debug, Default)]
#[model(
    urdf = "../data/urdf/solo.urdf",
    coordinates(base_x, base_y, base_z, base_rz, base_ry, base_rx),
    base = [trans_x(base_x), trans_y(base_y), trans_z(base_z), rot_z(base_rz), rot_y(base_ry), rot_x(base_rx)]
)]
struct Solo {}

#[test]
fn vendored_arms_agree_with_the_runtime_loader() {
    agrees_with_loader(&Ur5 {}, &loader("urdf/ur5_robot.urdf", &[]), 0x05);
    agrees_with_loader(&Panda {}, &loader("urdf/panda.urdf", &[]), 0x0a);
    agrees_with_loader(&Kinova {}, &loader("urdf/kinova.urdf", &[]), 0x0c);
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
    agrees_with_loader(&Solo {}, &loader("urdf/solo.urdf", &base), 0x50);
}

/// A 2 kg arm on a hinge about y, centre of mass 0.5 m below it, I_yy = 0.02 kg·m².
#[derive(Model, Clone, Copy, Debug, Default)]
#[model(urdf = "../data/urdf_own/pendulum.urdf")]
struct UrdfPendulum {}

/// Tilted axes, general rpy, a welded tool and a tilted prismatic joint.
#[derive(Model, Clone, Copy, Debug, Default)]
#[model(urdf = "../data/urdf_own/offaxis.urdf")]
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
    agrees_with_loader(&OffAxis {}, &loader("urdf_own/offaxis.urdf", &[]), 0x0f1);
    assert_eq!(OffAxis::COORDINATES, ["shoulder", "elbow", "slide"]);
    let names: Vec<&str> = OffAxis::LINKS.iter().map(|l| l.name).collect();
    // `tool` is welded into `lower` by its fixed joint.
    assert_eq!(names, ["base", "upper", "lower", "slider"]);
}

/// The UR5 with the forearm's mass a field: the rest of the file's numbers stay folded.
#[derive(Model, Clone, Copy, Debug)]
#[model(urdf = "../data/urdf/ur5_robot.urdf")]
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
        r#"include_bytes!(concat!(env!("CARGO_MANIFEST_DIR"),"/","../data/urdf/ur5_robot.urdf"))"#;
    assert!(compact.contains(tracked), "the URDF is not included for rebuild tracking");
}
