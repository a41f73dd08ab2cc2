//! The models derived in the tests themselves, one module per subject, as one test binary: the
//! random kinematic trees and the 12-link spatial chain of `build.rs`, the URDF robots of
//! `tests/data`, a four-bar linkage, a wheel on a telescopic leg, and the derive's hygiene. They
//! need only the runtime and the checks of `wip-tests`' library, not `wip-models`, so this binary
//! compiles while `wip-models` does.

mod chain;
mod four_bar;
mod hygiene;
mod legged_wheel;
mod random_trees;
mod urdf;
