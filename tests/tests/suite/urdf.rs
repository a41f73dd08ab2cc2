//! The full WIP read from its URDF (`UrdfWip`, `models/urdf/full_wip.urdf`) against the same
//! robot written in the attribute language (`FullWip`), and the attribute model against the
//! runtime's loader on that file. The other URDF models (vendored robots, the pendulum, the
//! off-axis arm) are derived in `tests/derived` (`suite/urdf.rs`).

use wip_models::{FullWip, UrdfWip};
use wip_runtime::nalgebra::{SMatrix, SVector};
use wip_runtime::{Constrained, ElementaryKind, Mechanism, Model};
use wip_tests::{agrees_with_loader, loader, rel_err, Rng, SampleVector};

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
    agrees_with_loader(
        &full_wip(),
        &loader(concat!(env!("CARGO_MANIFEST_DIR"), "/../models/urdf/full_wip.urdf"), &base),
        0x0f0,
    );
}
