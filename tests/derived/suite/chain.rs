//! A model past the size of the Lagrangian closed forms (`LAGRANGIAN_MAX_JOINTS`): a 12-link
//! spatial chain with every parameter a field (`tests/chain_source.rs`; the 7-DoF arm on the full
//! WIP base gets the same checks in `wip-tests`' `suite/scale.rs`). The 20- and 30-link chains
//! get the same checks from `cargo run --release -p wip-tests --features large-models --example
//! scale_check` (their code takes minutes to compile at the test profile's opt-level). Their M, C q̇ + G and C come from the symbolic recursions
//! alone, so each is checked against what is independent of them: the runtime's numerical CRBA
//! and RNEA (relative 1e-10), and finite differences of M for Ṁ − 2C skew-symmetric, the
//! Lagrange equations and G = ∇P; the Christoffel symbols, composed from C, against C itself;
//! the regressors Y, Y_b and Φ against M, C and G. Its C and regressor are long enough to be
//! emitted in segments (`wip-derive/core/src/emit/segments.rs`), and this is their test.
//!
//! Tolerances: 1e-10 relative against the reference (two summation orders over up to 30 links);
//! the identities exact to 1e-10 relative; finite differences 1e-6.

use wip_runtime::Model;
use wip_tests::{assert_agrees, structure};

include!(concat!(env!("OUT_DIR"), "/chains.rs"));

const REFERENCE: f64 = 1e-10;
const EXACT: f64 = 1e-10;
const FD: f64 = 1e-6;

macro_rules! chain {
    ($test:ident, $ty:ident, $n:literal, $samples:literal) => {
        #[test]
        fn $test() {
            let model = $ty::default();
            assert_agrees(&model, $samples, 700 + $n, REFERENCE);
            structure(&model, $samples, 3.0, 800 + $n).assert_ok(stringify!($ty), EXACT, FD);
            crate::random_trees::check_regressor(&model, stringify!($ty), 900 + $n);
            // Past the closed forms, C is the recursion's, and at 12 links of this chain its
            // inertias and pairs go through the loops of `wip_runtime::__private::coriolis_nodes`.
            assert!(
                <$ty as Model<$n>>::EQUATIONS_TEXT.contains(
                    "coriolis_matrix (Christoffel-consistent recursion, node and pair loops)"
                ),
                "{}",
                <$ty as Model<$n>>::EQUATIONS_TEXT.lines().last().unwrap_or_default()
            );
        }
    };
}

chain!(chain_12, Chain12, 12, 10);
