//! Snapshots of the code the macro generates for every model in `models/`, pretty-printed.
//!
//! A snapshot shows *change*, not correctness: each model's numbers are checked in
//! `closed_forms.rs`, `structure.rs` and `reference.rs`. Review changes with `cargo insta review`.

//! The expansion and the plan form come from `wip-snapshot`, the crate users call to snapshot
//! their own models: these tests are also its regression tests.

use wip_snapshot::Snapshot;

/// The models' crate: their `include = ".."` and `urdf = ".."` paths are relative to it.
const MODELS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../models");

macro_rules! snapshot {
    ($name:ident, $file:literal) => {
        #[test]
        fn $name() {
            let source = include_str!(concat!("../../models/src/", $file));
            let code =
                Snapshot::code().in_crate(MODELS).of_source(source, None).expect("model expands");
            insta::assert_snapshot!(stringify!($name), code);
        }
    };
}

/// Models whose generated code is too long to review (tens of kilobytes and more) are
/// snapshotted as their plan (each function's form, program length and operation counts) and
/// their equations text where it is short enough to read (a digest otherwise): any
/// change to the chosen forms or to the derived equations still shows.
macro_rules! plan_snapshot {
    ($name:ident, $file:literal) => {
        #[test]
        fn $name() {
            let source = include_str!(concat!("../../models/src/", $file));
            let plan =
                Snapshot::plan().in_crate(MODELS).of_source(source, None).expect("model expands");
            insta::assert_snapshot!(stringify!($name), plan);
        }
    };
}

/// The equations a plan snapshot shows are the compiled model's `EQUATIONS_TEXT`.
#[test]
fn plan_snapshot_shows_the_compiled_equations() {
    let source = include_str!("../../models/src/full_wip.rs");
    let plan = Snapshot::plan().in_crate(MODELS).max_equation_bytes(usize::MAX);
    let plan = plan.of_source(source, Some("FullWip")).expect("model expands");
    let equations = <wip_models::FullWip as wip_runtime::Model<6>>::EQUATIONS_TEXT;
    assert!(plan.ends_with(&format!("--- equations ---\n{equations}\n")), "{plan}");
}

snapshot!(planar_wip, "planar_wip.rs");
snapshot!(pendulum, "pendulum.rs");
snapshot!(two_link_arm, "two_link_arm.rs");
snapshot!(cart_pole, "cart_pole.rs");
snapshot!(incline_wip, "incline_wip.rs");
plan_snapshot!(mobile_platform, "mobile_platform.rs");
plan_snapshot!(full_wip, "full_wip.rs");
plan_snapshot!(spatial_chain, "spatial_chain.rs");
plan_snapshot!(puma560, "puma560.rs");
plan_snapshot!(mobile_manipulator, "mobile_manipulator.rs");
plan_snapshot!(three_link_arm, "three_link_arm.rs");
plan_snapshot!(double_pendulum_wip, "double_pendulum_wip.rs");
plan_snapshot!(asymmetric_wip, "asymmetric_wip.rs");
plan_snapshot!(telescoping_wip, "telescoping_wip.rs");
