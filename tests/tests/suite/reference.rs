//! Generated M, C q̇ and G of every model against the runtime's independent numerical algorithms
//! (composite-rigid-body for M, recursive Newton–Euler for C q̇ + G), which read only the links'
//! elementary transforms and pseudo-inertias, not anything the symbolic derivation produced.

use wip_models::{
    CartPole, FullWip, MobilePlatform, Pendulum, PlanarWip, SpatialChain6, TwoLinkArm,
};
use wip_tests::{assert_agrees, Rng};

#[test]
fn planar_wip_agrees_with_reference() {
    assert_agrees(&PlanarWip::default(), 200, 21, 1e-12);
}

#[test]
fn pendulum_agrees_with_reference() {
    assert_agrees(&Pendulum::default(), 100, 22, 1e-12);
}

#[test]
fn two_link_arm_agrees_with_reference() {
    assert_agrees(&TwoLinkArm::default(), 200, 23, 1e-12);
}

#[test]
fn cart_pole_agrees_with_reference() {
    assert_agrees(&CartPole::default(), 200, 24, 1e-12);
}

#[test]
fn full_wip_agrees_with_reference() {
    assert_agrees(&FullWip::default(), 200, 27, 1e-12);
}

#[test]
fn mobile_platform_agrees_with_reference() {
    assert_agrees(&MobilePlatform::default(), 100, 28, 1e-12);
}

#[test]
fn spatial_chain_agrees_with_reference() {
    assert_agrees(&SpatialChain6::default(), 100, 25, 1e-11);
}

#[test]
fn spatial_chain_with_random_parameters_agrees_with_reference() {
    // Every parameter drawn at random (inertias kept physical: principal moments satisfying the
    // triangle inequality, small products), so no coincidence of the defaults hides a term.
    let mut rng = Rng::new(26);
    for _ in 0..5 {
        let mut c = SpatialChain6::default();
        macro_rules! link {
            ($a:ident, $d:ident, $m:ident, $cx:ident, $cy:ident, $cz:ident, $ixx:ident, $iyy:ident, $izz:ident, $ixy:ident, $ixz:ident, $iyz:ident) => {
                c.$a = rng.uniform(-0.3, 0.3);
                c.$d = rng.uniform(-0.3, 0.3);
                c.$m = rng.uniform(0.2, 3.0);
                c.$cx = rng.uniform(-0.2, 0.2);
                c.$cy = rng.uniform(-0.2, 0.2);
                c.$cz = rng.uniform(-0.2, 0.2);
                c.$ixx = rng.uniform(0.02, 0.04);
                c.$iyy = rng.uniform(0.02, 0.04);
                c.$izz = rng.uniform(0.02, 0.04);
                c.$ixy = rng.uniform(-0.002, 0.002);
                c.$ixz = rng.uniform(-0.002, 0.002);
                c.$iyz = rng.uniform(-0.002, 0.002);
            };
        }
        link!(a0, d0, m0, cx0, cy0, cz0, ixx0, iyy0, izz0, ixy0, ixz0, iyz0);
        link!(a1, d1, m1, cx1, cy1, cz1, ixx1, iyy1, izz1, ixy1, ixz1, iyz1);
        link!(a2, d2, m2, cx2, cy2, cz2, ixx2, iyy2, izz2, ixy2, ixz2, iyz2);
        link!(a3, d3, m3, cx3, cy3, cz3, ixx3, iyy3, izz3, ixy3, ixz3, iyz3);
        link!(a4, d4, m4, cx4, cy4, cz4, ixx4, iyy4, izz4, ixy4, ixz4, iyz4);
        link!(a5, d5, m5, cx5, cy5, cz5, ixx5, iyy5, izz5, ixy5, ixz5, iyz5);
        c.g = rng.uniform(1.0, 20.0);
        wip_runtime::check_physical(&c).expect("random parameters are physical");
        assert_agrees(&c, 20, rng.unit().to_bits(), 1e-11);
    }
}
