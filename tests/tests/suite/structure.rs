//! Structural properties of every model's generated dynamics (chapter Sect. 3.3.5), each checked
//! against finite differences of the generated M and P on seeded random states.

use wip_models::{
    CartPole, FullWip, MobilePlatform, Pendulum, PlanarWip, SpatialChain6, TwoLinkArm,
};
use wip_tests::structure;

/// Identities that hold to rounding.
const EXACT: f64 = 1e-12;
/// Checks through central differences with h = 1e-6 (truncation ~1e-12, rounding ~1e-10).
const FD: f64 = 1e-6;

#[test]
fn planar_wip_structure() {
    structure(&PlanarWip::default(), 100, 3.0, 1).assert_ok("planar WIP", EXACT, FD);
}

#[test]
fn pendulum_structure() {
    structure(&Pendulum::default(), 50, 3.0, 2).assert_ok("pendulum", EXACT, FD);
}

#[test]
fn two_link_arm_structure() {
    structure(&TwoLinkArm::default(), 100, 3.0, 3).assert_ok("two-link arm", EXACT, FD);
}

#[test]
fn cart_pole_structure() {
    structure(&CartPole::default(), 100, 3.0, 4).assert_ok("cart-pole", EXACT, FD);
}

#[test]
fn spatial_chain_structure() {
    structure(&SpatialChain6::default(), 30, 3.0, 5).assert_ok("6-link chain", 1e-10, FD);
}

#[test]
fn full_wip_structure() {
    structure(&FullWip::default(), 60, 3.0, 6).assert_ok("full WIP", EXACT, FD);
}

#[test]
fn mobile_platform_structure() {
    structure(&MobilePlatform::default(), 60, 3.0, 7).assert_ok("mobile platform", EXACT, FD);
}
