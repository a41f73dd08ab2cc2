//! Simulation: the [`Plant`] abstraction and its two plants, [`UnconstrainedPlant`] (a
//! [`Model`](crate::Model) with an input map, state (q, q̇)) and, with `std`, [`ConstrainedPlant`]
//! (the reduced dynamics of a [`Constrained`](crate::Constrained) model, state (q, ν)),
//! closed-loop systems with controllers and disturbances, fixed-step [`Rk4`], adaptive [`Dopri5`]
//! and symplectic [`ImplicitMidpoint`] integrators, and (with `std`)
//! the recording [`Simulation`] driver, energy checks and the parallel [`run_batch`].
//!
//! All state is fixed-size nalgebra vectors: `q` (dimension `NQ`), `ν` (`NV`), `u` (`NU`). The
//! integrators, plants, controllers and disturbances allocate nothing and need no `std`; the
//! driver allocates its trajectory once, up front ([`Simulation::run_into`] reuses one and then
//! allocates nothing at all).
//!
//! ```
//! use wip_runtime::nalgebra::{Matrix1, Vector1};
//! use wip_runtime::simulate::{Dopri5, Simulation, Termination, UnconstrainedPlant};
//! # use wip_runtime::Model;
//! # #[derive(Model)]
//! # #[model(coordinates(theta), gravity = [0, 0, -g])]
//! # #[body(name = bob, frame = [rot_y(theta)], mass = m, com = [0, 0, -l])]
//! # struct Pendulum { m: f64, l: f64, g: f64 }
//! // A 1 m pendulum released from 1 rad, unforced, recorded every 10 ms.
//! let plant = UnconstrainedPlant::new(Pendulum { m: 1.0, l: 1.0, g: 9.81 }, Matrix1::new(1.0));
//! let run = Simulation::new(&plant, Vector1::new(1.0), Vector1::zeros())
//!     .until(2.0)
//!     .record_every(0.01)
//!     .run(&mut Dopri5::new(1e-10, 1e-10))
//!     .unwrap();
//! assert_eq!(run.termination, Termination::Completed);
//! assert_eq!(run.samples.len(), 201);
//! assert!(run.relative_energy_drift() < 1e-8);
//! ```

mod disturbance;
mod dopri;
mod midpoint;
mod plant;
mod rk4;
mod system;

#[cfg(feature = "std")]
mod batch;
#[cfg(feature = "std")]
mod constrained_plant;
#[cfg(feature = "std")]
mod driver;

use nalgebra::SVector;

pub use disturbance::{Disturbance, Forces, MappedPulse, NoDisturbance, Pulse};
pub use dopri::{Dopri5, StepControl};
pub use midpoint::ImplicitMidpoint;
pub use plant::{
    CanonicalPlant, DerivedInput, DriftCorrection, InputFn, InputMap, Plant, UnconstrainedPlant,
};
pub use rk4::Rk4;
pub use system::{CanonicalSystem, ClosedLoop, OdeSystem};

#[cfg(feature = "std")]
pub use batch::{run_batch, run_batch_with_threads};
#[cfg(feature = "std")]
pub use constrained_plant::ConstrainedPlant;
#[cfg(feature = "std")]
pub use driver::{Channels, Run, Sample, Simulation, StopCondition, Termination};

pub(crate) use disturbance::earliest;
#[cfg(feature = "std")]
pub(crate) use plant::check_finite;

use crate::error::Error;

/// One step of an integrator for systems `S` with state `(q, ν)` of dimensions `NQ`, `NV`.
pub trait Integrator<S: ?Sized, const NQ: usize, const NV: usize> {
    /// Advances `(q, ν)` in place from `t` by one step that ends at most at `t_end` (exactly at
    /// `t_end` when it is reached), and returns the new time. On error, `q` and `ν` are left
    /// unchanged.
    ///
    /// # Errors
    /// Whatever the system's right-hand side returns ([`Error::NonFinite`],
    /// [`Error::SingularMassMatrix`]), [`Error::StepSizeUnderflow`] for adaptive methods and
    /// [`Error::NoConvergence`] for implicit ones.
    fn step(
        &mut self,
        system: &S,
        t: f64,
        q: &mut SVector<f64, NQ>,
        v: &mut SVector<f64, NV>,
        t_end: f64,
    ) -> Result<f64, Error>;

    /// Forgets the step history (a cached first-same-as-last stage, the step-size controller's
    /// memory) because the system has changed discontinuously (a pulse switched, a held input
    /// was updated). The step-size proposal is kept.
    fn reset(&mut self);

    /// Forgets everything learnt from earlier steps, including the step-size proposal, so that a
    /// new run does not depend on what the integrator did before (the driver calls this at the
    /// start of every run). Settings and work counters are kept.
    fn restart(&mut self) {
        self.reset();
    }

    /// Work counters since the integrator was built.
    fn stats(&self) -> IntegratorStats;
}

/// Work done by an integrator.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct IntegratorStats {
    /// Accepted steps.
    pub steps: usize,
    /// Rejected step attempts (adaptive methods).
    pub rejected: usize,
    /// Right-hand-side evaluations (`derivatives`, or momentum-rate evaluations).
    pub evaluations: usize,
}

impl core::ops::Sub for IntegratorStats {
    type Output = Self;

    fn sub(self, earlier: Self) -> Self {
        Self {
            steps: self.steps - earlier.steps,
            rejected: self.rejected - earlier.rejected,
            evaluations: self.evaluations - earlier.evaluations,
        }
    }
}

/// Compile-time check that a stacked state `x = (q, ν)` has dimension `NX = NQ + NV` (const
/// generic arithmetic is not stable, so `NX` is a separate parameter).
pub(crate) struct StateDims<const NQ: usize, const NV: usize, const NX: usize>;

impl<const NQ: usize, const NV: usize, const NX: usize> StateDims<NQ, NV, NX> {
    /// Evaluating this fails to compile unless `NX == NQ + NV`.
    pub(crate) const CHECK: () = assert!(NX == NQ + NV, "state dimension NX must equal NQ + NV");
}

/// `x = (q, ν)`, dimension `NX = NQ + NV` (the state of [`crate::linearize::linearize`] and of
/// [`crate::control::Lqr`]).
pub fn stack_state<const NQ: usize, const NV: usize, const NX: usize>(
    q: &SVector<f64, NQ>,
    v: &SVector<f64, NV>,
) -> SVector<f64, NX> {
    let () = StateDims::<NQ, NV, NX>::CHECK;
    let mut x = SVector::<f64, NX>::zeros();
    x.fixed_rows_mut::<NQ>(0).copy_from(q);
    x.fixed_rows_mut::<NV>(NQ).copy_from(v);
    x
}

/// `(q, ν)` from `x`, the inverse of [`stack_state`].
pub fn split_state<const NQ: usize, const NV: usize, const NX: usize>(
    x: &SVector<f64, NX>,
) -> (SVector<f64, NQ>, SVector<f64, NV>) {
    let () = StateDims::<NQ, NV, NX>::CHECK;
    (x.fixed_rows::<NQ>(0).into_owned(), x.fixed_rows::<NV>(NQ).into_owned())
}

/// `f64` functions that `core` lacks, through nalgebra's `libm`-backed `ComplexField`, so the
/// integrators build without `std`.
pub(crate) mod math {
    use nalgebra::ComplexField;

    pub(crate) fn sqrt(x: f64) -> f64 {
        ComplexField::sqrt(x)
    }

    pub(crate) fn powf(x: f64, e: f64) -> f64 {
        ComplexField::powf(x, e)
    }

    pub(crate) fn abs(x: f64) -> f64 {
        ComplexField::abs(x)
    }
}
