//! The checks of `tests/derived/suite/chain.rs` on the 20- and 30-link spatial chains (every parameter a
//! field, `tests/chain_source.rs`) and on random kinematic trees of 12, 20 and 30 coordinates
//! (`tests/random_tree_source.rs`: chains and trees with random parents, revolute and prismatic
//! joints about arbitrary axes, DH and modified DH rows, random physical inertias), whose generated
//! code takes minutes to compile at the test profile's opt-level and so stays out of `cargo test`:
//!
//! ```text
//! cargo run --release -p wip-tests --features large-models --example scale_check
//! ```
//!
//! Against the runtime's numerical CRBA/RNEA and a dense RNEA + Cholesky forward dynamics (1e-10
//! relative), and the structural identities (Ṁ − 2C skew, the Lagrange equations and G = ∇P by
//! finite differences, 1e-6; C from the composed Christoffel symbols, 1e-10). Prints the worst
//! errors and exits 1 if any is out of tolerance.

use std::process::ExitCode;

use wip_runtime::Model;
use wip_tests::{compare_with_reference, structure};

include!(concat!(env!("OUT_DIR"), "/large_chains.rs"));
include!(concat!(env!("OUT_DIR"), "/large_trees.rs"));

const REFERENCE: f64 = 1e-10;
const EXACT: f64 = 1e-10;
const FD: f64 = 1e-6;

fn check<M: Model<N> + Default, const N: usize>(samples: usize, seed: u64) -> bool {
    let model = M::default();
    let worst = compare_with_reference(&model, samples, seed);
    let labels = ["M", "C q̇ + G", "G", "M q̈ + C q̇ + G", "K + P", "nonlinear_effects", "q̈"];
    let mut ok = true;
    print!("{} ({samples} states):", M::NAME);
    for (label, e) in labels.iter().zip(worst) {
        print!(" {label} {e:.1e}");
        ok &= e <= REFERENCE;
    }
    let s = structure(&model, samples, 3.0, seed + 1);
    println!(
        "; skew {:.1e}, Lagrange {:.1e}, ∇P {:.1e}, Christoffel {:.1e}",
        s.skew, s.lagrange, s.gravity_gradient, s.christoffel_consistency
    );
    ok &= s.skew <= FD
        && s.lagrange <= FD
        && s.gravity_gradient <= FD
        && s.christoffel_consistency <= EXACT
        && s.coriolis_consistency <= EXACT
        && s.min_eigenvalue > 0.0;
    ok
}

fn main() -> ExitCode {
    let mut ok = check::<Chain20, 20>(20, 720) & check::<Chain30, 30>(20, 730);
    macro_rules! check_tree {
        ($module:ident, $ty:ident, $dof:literal, $summary:literal) => {
            println!("{}: {}", stringify!($ty), $summary);
            ok &= check::<$ty, $dof>(20, 740 + $dof);
        };
    }
    for_each_random_tree!(check_tree);
    if ok {
        println!("every error within tolerance (reference {REFERENCE:e}, identities {EXACT:e}, finite differences {FD:e})");
        ExitCode::SUCCESS
    } else {
        println!("out of tolerance");
        ExitCode::FAILURE
    }
}
