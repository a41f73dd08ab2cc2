//! Runtime of **wip**: the traits that `#[derive(Model)]` implements, [`Mechanism`] (the
//! kinematic description: links, frames, inertias, gravity) and [`Model`] (the closed-form
//! dynamics), the static link description the generated code exposes, and numerical reference
//! algorithms that check the dynamics from the description alone.
#![cfg_attr(not(feature = "std"), no_std)]
#![warn(missing_docs)]

// The constrained models' position constraints return dynamically sized matrices.
#[cfg(not(feature = "std"))]
extern crate alloc;

mod constrained;
pub mod control;
mod error;
#[cfg(feature = "std")]
pub mod linearize;
mod model;
mod pairs;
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

    pub use crate::pairs::{
        constant_families, coriolis_nodes, coriolis_pairs, mass_nodes, mass_pairs, split_families,
    };
    pub use crate::trig::{sin_cos, sin_cos_all};

    /// `a · b + c`, fused into one instruction with one rounding for `f64` where the target has
    /// FMA (`-C target-cpu=native` on any x86-64 since Haswell, or `x86-64-v3`) and `std`;
    /// elsewhere, and for every other scalar, `a * b + c`, bit for bit what the generated code
    /// computed before it called this. The type test is resolved at compile time. (A plain
    /// `f64::mul_add` would be a call into libm's software `fma` on a target without the
    /// instruction.)
    #[inline(always)]
    pub fn mul_add<T: crate::Scalar>(a: T, b: T, c: T) -> T {
        // `f64::mul_add` is `std`'s; without `std` the generated code stays unfused.
        #[cfg(all(target_feature = "fma", feature = "std"))]
        {
            use crate::trig::{as_f64, from_f64, madd};
            if let (Some(x), Some(y), Some(z)) = (as_f64(&a), as_f64(&b), as_f64(&c)) {
                if let Some(r) = from_f64::<T>(madd(x, y, z)) {
                    return r;
                }
            }
        }
        a * b + c
    }

    /// A literal converted to the scalar type; the compiler folds it for `f64` and `f32`.
    #[inline(always)]
    pub fn lit<T: crate::Scalar>(x: f64) -> T {
        nalgebra::convert::<f64, T>(x)
    }
}

#[cfg(test)]
mod tests {
    use super::__private::mul_add;

    /// (1 + 2⁻³⁰)(1 − 2⁻³⁰) − 1 = −2⁻⁶⁰ exactly; rounding the product first gives 1 − 1 = 0. So the
    /// fused path, and only it, returns −2⁻⁶⁰.
    #[test]
    fn mul_add_fuses_exactly_where_the_target_has_fma() {
        let e = 2f64.powi(-30);
        let fused = mul_add(1.0 + e, 1.0 - e, -1.0);
        if cfg!(all(target_feature = "fma", feature = "std")) {
            assert_eq!(fused, -2f64.powi(-60));
        } else {
            assert_eq!(fused, 0.0);
        }
        // Other scalars always take `a * b + c`: (1 + 2⁻¹³)(1 − 2⁻¹³) = 1 − 2⁻²⁶ rounds to 1 in
        // f32, so unfused it is 0 (fused it would be −2⁻²⁶).
        let e32 = 2f32.powi(-13);
        assert_eq!(mul_add(1.0 + e32, 1.0 - e32, -1.0f32), 0.0);
        assert_eq!(mul_add(3.0, -2.0, 0.5), -5.5);
    }
}
