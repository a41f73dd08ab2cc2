//! Runtime of **wip**: the traits that `#[derive(Model)]` implements, [`Mechanism`] (the
//! kinematic description: links, frames, inertias, gravity) and [`Model`] (the closed-form
//! dynamics), the static link description the generated code exposes, and numerical reference
//! algorithms that check the dynamics from the description alone.
#![cfg_attr(not(feature = "std"), no_std)]
#![warn(missing_docs)]

mod constrained;
pub mod control;
mod error;
#[cfg(feature = "std")]
pub mod linearize;
mod model;
mod physical;
#[cfg(feature = "std")]
pub mod reference;
mod regressor;
pub mod simulate;
pub mod spatial;
mod trig;
#[cfg(feature = "std")]
pub mod urdf;

pub use constrained::{close_positions, project_positions, Actuated, Constrained};
pub use error::{Error, InertiaDefect};
pub use model::{
    Elementary, ElementaryKind, FrameArgument, JointLimit, LinkSpec, Mechanism, Model, Parameters,
    Prepared, Scalar,
};
#[cfg(feature = "std")]
pub use physical::check_physical;
pub use physical::{check_pseudo_inertia, PHYSICAL_TOLERANCE};
pub use regressor::{ReducedRegressor, Regressor};
/// Also here, where it lived before the plants were gathered in [`simulate`], so that
/// `use wip_runtime::ConstrainedPlant` keeps compiling.
#[cfg(feature = "std")]
pub use simulate::ConstrainedPlant;
pub use wip_derive::Model;

/// The workspace's README, so that its example (section "Example") is compiled and run by
/// `cargo test --doc -p wip-runtime` and cannot drift from the API. Its illustrative fragments
/// are `rust,ignore`; its shell, TOML and output blocks are marked as such, so rustdoc skips them.
#[cfg(doctest)]
#[doc = include_str!("../../README.md")]
pub struct ReadmeDoctests;

/// Re-exported so users can name the matrix types of the API without matching our nalgebra.
pub use nalgebra;

/// Paths used by generated code. Not public API: anything here may change without notice.
#[doc(hidden)]
pub mod __private {
    pub use core;
    pub use nalgebra;

    pub use crate::trig::sin_cos;

    /// A literal converted to the scalar type; the compiler folds it for `f64` and `f32`.
    #[inline(always)]
    pub fn lit<T: crate::Scalar>(x: f64) -> T {
        nalgebra::convert::<f64, T>(x)
    }
}
