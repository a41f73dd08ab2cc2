//! A model past the size of the Lagrangian closed forms (`LAGRANGIAN_MAX_JOINTS`): the 7-DoF arm
//! on the full WIP base (13 coordinates, 10 velocities). Its M, C q̇ + G and C come from the
//! symbolic recursions alone, so it is checked against what is independent of them: the
//! runtime's numerical CRBA and RNEA (relative 1e-10), finite differences of M for Ṁ − 2C
//! skew-symmetric, the Lagrange equations and G = ∇P; its reduced dynamics against the KKT system
//! with multipliers. The 10-link spatial chain gets the same checks in `tests/derived`
//! (`suite/chain.rs`), the 20- and 30-link chains from `cargo run --release -p wip-tests
//! --features large-models --example scale_check`.
//!
//! Tolerances: 1e-10 relative against the reference; the identities exact to 1e-10 relative;
//! finite differences 1e-6.

use wip_tests::{assert_agrees, check_against_multipliers, check_reduced, structure};

const REFERENCE: f64 = 1e-10;
const EXACT: f64 = 1e-10;
const FD: f64 = 1e-6;

#[test]
fn wip_arm_agrees_with_the_reference_and_its_reduced_dynamics_compose() {
    let model = wip_models::WipArm::default();
    assert_agrees(&model, 20, 901, REFERENCE);
    structure(&model, 20, 2.0, 902).assert_ok("WipArm", EXACT, FD);
    check_reduced(&model, 903);
    assert!(check_against_multipliers(&model, 904) > 1e-3);
}
