//! Small numerical tools shared by the chapter report: a seeded generator, relative differences
//! and central finite differences.

use wip_runtime::nalgebra::{SMatrix, SVector};

/// Tolerance for comparisons of closed forms evaluated in floating point.
pub const EXACT: f64 = 1e-9;
/// Tolerance for comparisons that go through a central finite difference (step [`STEP`]).
pub const FD: f64 = 1e-6;
/// Step of the central finite differences (error ~ h² ≈ 1e-10 relative, rounding ~ 1e-11).
pub const STEP: f64 = 1e-5;

/// The workspace's seeded generator (SplitMix64, `wip-rng`), so the report is the same on every
/// run.
pub use wip_rng::Rng;

/// [`Rng`] samples as nalgebra vectors.
pub trait SampleVector {
    /// A vector with entries uniform in `[lo, hi)`, drawn in index order.
    fn vector<const N: usize>(&mut self, lo: f64, hi: f64) -> SVector<f64, N>;
}

impl SampleVector for Rng {
    fn vector<const N: usize>(&mut self, lo: f64, hi: f64) -> SVector<f64, N> {
        SVector::from_fn(|_, _| self.uniform(lo, hi))
    }
}

/// `|a − b| / max(|a|, |b|, 1e-3)`: the floor keeps rounding in a quantity that should be zero
/// (≈ 1e-10 after a central difference) from counting as a difference.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(1e-3)
}

/// `max|a − b| / max(max|a|, max|b|, 1e-3)` over the entries.
pub fn rel_all<const R: usize, const C: usize>(
    a: &SMatrix<f64, R, C>,
    b: &SMatrix<f64, R, C>,
) -> f64 {
    let scale = a.amax().max(b.amax()).max(1e-3);
    (a - b).amax() / scale
}

/// Central difference of a scalar function along `dir` at `x`: `(f(x + h dir) − f(x − h dir)) / 2h`.
pub fn directional<const N: usize>(
    f: impl Fn(&SVector<f64, N>) -> f64,
    x: &SVector<f64, N>,
    dir: &SVector<f64, N>,
) -> f64 {
    (f(&(x + dir * STEP)) - f(&(x - dir * STEP))) / (2.0 * STEP)
}

/// Central difference of a matrix function along `dir` at `x`.
pub fn directional_matrix<const N: usize, const R: usize, const C: usize>(
    f: impl Fn(&SVector<f64, N>) -> SMatrix<f64, R, C>,
    x: &SVector<f64, N>,
    dir: &SVector<f64, N>,
) -> SMatrix<f64, R, C> {
    (f(&(x + dir * STEP)) - f(&(x - dir * STEP))) / (2.0 * STEP)
}

/// `∂f/∂x_k` by a central difference.
pub fn partial<const N: usize>(
    f: impl Fn(&SVector<f64, N>) -> f64,
    x: &SVector<f64, N>,
    k: usize,
) -> f64 {
    let mut e = SVector::<f64, N>::zeros();
    e[k] = 1.0;
    directional(f, x, &e)
}

/// `∂f/∂x_k` by a central difference with step `h`: exact up to rounding for any `h` when `f` is
/// quadratic in `x_k` (the energies in the velocities), so a large `h` keeps nested differences
/// accurate.
pub fn partial_step<const N: usize>(
    f: impl Fn(&SVector<f64, N>) -> f64,
    x: &SVector<f64, N>,
    k: usize,
    h: f64,
) -> f64 {
    let mut e = SVector::<f64, N>::zeros();
    e[k] = h;
    (f(&(x + e)) - f(&(x - e))) / (2.0 * h)
}
