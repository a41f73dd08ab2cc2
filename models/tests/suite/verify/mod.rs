//! The unit tests of `wip_models::verify` (models/src/verify/), one module per source module:
//! `cargo test -p wip-models --test suite verify::` runs them all.

mod assumptions;
mod chapter;
mod kinematics;
mod newton_euler;
mod planar;
mod properties;
