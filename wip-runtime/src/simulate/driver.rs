//! The simulation driver: runs a closed loop with an integrator, records a trajectory at a fixed
//! output interval, and stops on divergence, on a user's stop condition or on an error.

use std::vec::Vec;

use nalgebra::SVector;

use super::disturbance::{Disturbance, NoDisturbance};
use super::plant::Plant;
use super::system::{ClosedLoop, OdeSystem};
use super::{check_finite, earliest, Integrator, IntegratorStats};
use crate::control::{Controller, ZeroInput};
use crate::error::Error;

/// A stop condition `(t, q, ν) ↦ bool`, e.g. "fallen": `|α| > 90°`.
pub type StopCondition<'a, const NQ: usize, const NV: usize> =
    &'a dyn Fn(f64, &SVector<f64, NQ>, &SVector<f64, NV>) -> bool;

/// Extra recorded channels `(t, q, ν, u) ↦ [f64; NE]`, e.g. constraint residuals.
pub type Channels<'a, const NQ: usize, const NV: usize, const NU: usize, const NE: usize> =
    &'a dyn Fn(f64, &SVector<f64, NQ>, &SVector<f64, NV>, &SVector<f64, NU>) -> [f64; NE];

/// One recorded instant of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample<const NQ: usize, const NV: usize, const NU: usize, const NE: usize> {
    /// Time, s.
    pub t: f64,
    /// Configuration q, dimension NQ.
    pub q: SVector<f64, NQ>,
    /// Velocities ν, dimension NV.
    pub v: SVector<f64, NV>,
    /// The command the plant receives from the controller (saturated, held), without the
    /// disturbance's input-space part; dimension NU.
    pub u: SVector<f64, NU>,
    /// Kinetic energy K, J.
    pub kinetic: f64,
    /// Potential energy P, J.
    pub potential: f64,
    /// The user's extra channels ([`Simulation::channels`]).
    pub channels: [f64; NE],
}

impl<const NQ: usize, const NV: usize, const NU: usize, const NE: usize> Sample<NQ, NV, NU, NE> {
    /// Total mechanical energy `K + P`, J.
    pub fn energy(&self) -> f64 {
        self.kinetic + self.potential
    }
}

/// Why a run ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Termination {
    /// The final time was reached.
    Completed,
    /// The stop condition named `reason` ([`Simulation::stop_when`]) became true at `t` (s),
    /// located to within the event tolerance; the last sample is at `t`.
    Stopped {
        /// When, s.
        t: f64,
        /// The condition's name, e.g. `"fallen"`.
        reason: &'static str,
    },
    /// `max_i |(q, ν)_i|` exceeded the divergence bound at `t` (s).
    Diverged {
        /// When, s.
        t: f64,
    },
    /// The step limit was reached at `t` (s).
    StepLimit {
        /// When, s.
        t: f64,
    },
    /// A step failed at `t` (s), the time of the last good state, which is the last sample.
    Failed {
        /// When, s.
        t: f64,
        /// What went wrong ([`Error::NonFinite`], [`Error::SingularMassMatrix`],
        /// [`Error::StepSizeUnderflow`], ...).
        error: Error,
    },
}

impl Termination {
    /// The time at which the run ended early, `None` for [`Termination::Completed`].
    pub fn time(&self) -> Option<f64> {
        match *self {
            Self::Completed => None,
            Self::Stopped { t, .. }
            | Self::Diverged { t }
            | Self::StepLimit { t }
            | Self::Failed { t, .. } => Some(t),
        }
    }

    /// The error of a [`Termination::Failed`] run.
    pub fn error(&self) -> Option<Error> {
        match *self {
            Self::Failed { error, .. } => Some(error),
            _ => None,
        }
    }
}

/// A recorded run: samples at `t0, t0 + Δ, t0 + 2Δ, …` (and at the final time, and at the
/// instant a run ends early), why it ended, and the integrator's work.
#[derive(Clone, Debug, PartialEq)]
pub struct Run<const NQ: usize, const NV: usize, const NU: usize, const NE: usize> {
    /// The samples, in time order.
    pub samples: Vec<Sample<NQ, NV, NU, NE>>,
    /// Why the run ended.
    pub termination: Termination,
    /// The integrator's work during this run.
    pub stats: IntegratorStats,
    /// The largest position-constraint residual max |φ(q)| met after a step, before drift
    /// control corrected it (0 for a plant without position constraints).
    pub max_position_residual: f64,
    /// How many steps drift control corrected.
    pub drift_corrections: usize,
}

impl<const NQ: usize, const NV: usize, const NU: usize, const NE: usize> Default
    for Run<NQ, NV, NU, NE>
{
    fn default() -> Self {
        Self::new()
    }
}

impl<const NQ: usize, const NV: usize, const NU: usize, const NE: usize> Run<NQ, NV, NU, NE> {
    /// An empty run, to be filled by [`Simulation::run_into`].
    pub fn new() -> Self {
        Self {
            samples: Vec::new(),
            termination: Termination::Completed,
            stats: IntegratorStats::default(),
            max_position_residual: 0.0,
            drift_corrections: 0,
        }
    }

    /// The last sample.
    pub fn last(&self) -> Option<&Sample<NQ, NV, NU, NE>> {
        self.samples.last()
    }

    /// `Ok(self)` unless the run [`Termination::Failed`], then its error.
    ///
    /// # Errors
    /// The error that ended the run.
    pub fn into_result(self) -> Result<Self, Error> {
        match self.termination.error() {
            Some(error) => Err(error),
            None => Ok(self),
        }
    }

    /// Total energy `(t, K + P)` along the run, J.
    pub fn energy(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.samples.iter().map(|s| (s.t, s.energy()))
    }

    /// Relative energy drift of an unforced run, `max_k |E_k − E_0| / E_scale` with
    /// `E_k = K_k + P_k` and `E_scale = max(|E_0|, max_k K_k)`: the larger of the total energy and
    /// the largest kinetic energy reached, so the measure stays meaningful when the potential's
    /// arbitrary zero makes `E_0 ≈ 0`. Zero for an empty run or `E_scale = 0`.
    pub fn relative_energy_drift(&self) -> f64 {
        let Some(first) = self.samples.first() else { return 0.0 };
        let e0 = first.energy();
        let scale = self.samples.iter().fold(e0.abs(), |m, s| m.max(s.kinetic));
        let worst = self.samples.iter().fold(0.0f64, |m, s| m.max((s.energy() - e0).abs()));
        if scale > 0.0 {
            worst / scale
        } else {
            worst
        }
    }

    /// `max_k |channels_k[i]|`, e.g. the worst constraint residual of the run.
    ///
    /// # Panics
    /// If `i >= NE`.
    pub fn max_abs_channel(&self, i: usize) -> f64 {
        self.samples.iter().fold(0.0f64, |m, s| m.max(s.channels[i].abs()))
    }
}

/// A simulation set-up: plant, initial state, time span, output interval, controller,
/// disturbance, stop condition and extra channels. Build it with [`Simulation::new`] and the
/// builder methods, then [`Simulation::run`] it with an integrator.
///
/// The driver integrates segment by segment: a segment ends at the next output time, at the
/// disturbance's and controller's breakpoints, at the next hold instant of a sampled controller
/// and at the final time, so no step straddles a discontinuity and samples fall on the output
/// grid exactly (no interpolation). The integrator is [`Integrator::reset`] after every
/// discontinuity. After every step the state is checked against the divergence bound and the
/// stop condition; a stop is located by bisection on the cubic Hermite interpolant of the last
/// step (error O(h⁴)) to within the event tolerance.
///
/// Errors at the initial state (non-finite `q0`, `ν0`, a singular mass matrix there, invalid
/// options) are returned as `Err`; trouble that develops during the run ends it with a
/// [`Termination`] that carries the time, keeping the samples recorded so far.
///
/// Allocation: [`Simulation::run`] allocates the sample vector once, with room for the whole
/// output grid; [`Simulation::run_into`] with a [`Run`] whose capacity suffices allocates
/// nothing.
pub struct Simulation<'a, P, const NQ: usize, const NV: usize, const NU: usize, const NE: usize = 0>
{
    plant: &'a P,
    q0: SVector<f64, NQ>,
    v0: SVector<f64, NV>,
    t0: f64,
    t_end: f64,
    output_interval: f64,
    controller: &'a dyn Controller<NQ, NV, NU>,
    disturbance: &'a dyn Disturbance<NQ, NV, NU>,
    stop: Option<(&'static str, StopCondition<'a, NQ, NV>)>,
    channels: Option<Channels<'a, NQ, NV, NU, NE>>,
    sample_period: Option<f64>,
    divergence_bound: f64,
    max_steps: usize,
    event_tolerance: f64,
}

impl<P, const NQ: usize, const NV: usize, const NU: usize, const NE: usize> Clone
    for Simulation<'_, P, NQ, NV, NU, NE>
{
    fn clone(&self) -> Self {
        *self
    }
}

impl<P, const NQ: usize, const NV: usize, const NU: usize, const NE: usize> Copy
    for Simulation<'_, P, NQ, NV, NU, NE>
{
}

impl<'a, P, const NQ: usize, const NV: usize, const NU: usize> Simulation<'a, P, NQ, NV, NU, 0>
where
    P: Plant<NQ, NV, NU>,
{
    /// A simulation of `plant` from `(q0, ν0)` at `t = 0` to `t = 1 s`, recorded every 10 ms,
    /// unforced (`u = 0`, no disturbance), no stop condition, no extra channels, divergence bound
    /// `1e8`, at most 10⁷ steps, event tolerance 1e-10 s.
    pub fn new(plant: &'a P, q0: SVector<f64, NQ>, v0: SVector<f64, NV>) -> Self {
        Self {
            plant,
            q0,
            v0,
            t0: 0.0,
            t_end: 1.0,
            output_interval: 0.01,
            controller: &ZeroInput,
            disturbance: &NoDisturbance,
            stop: None,
            channels: None,
            sample_period: None,
            divergence_bound: 1e8,
            max_steps: 10_000_000,
            event_tolerance: 1e-10,
        }
    }
}

impl<'a, P, const NQ: usize, const NV: usize, const NU: usize, const NE: usize>
    Simulation<'a, P, NQ, NV, NU, NE>
where
    P: Plant<NQ, NV, NU>,
{
    /// Sets the initial state `(q0, ν0)`.
    pub fn initial_state(mut self, q0: SVector<f64, NQ>, v0: SVector<f64, NV>) -> Self {
        self.q0 = q0;
        self.v0 = v0;
        self
    }

    /// Sets the initial time `t0` (s).
    pub fn starting_at(mut self, t0: f64) -> Self {
        self.t0 = t0;
        self
    }

    /// Sets the final time (s).
    pub fn until(mut self, t_end: f64) -> Self {
        self.t_end = t_end;
        self
    }

    /// Records a sample every `interval` seconds (and at the final time).
    pub fn record_every(mut self, interval: f64) -> Self {
        self.output_interval = interval;
        self
    }

    /// Closes the loop with `controller` (wrap it in [`crate::control::Saturated`] for limits).
    pub fn controller(mut self, controller: &'a dyn Controller<NQ, NV, NU>) -> Self {
        self.controller = controller;
        self
    }

    /// Adds `disturbance` (e.g. an array of [`super::Pulse`]s).
    pub fn disturbance(mut self, disturbance: &'a dyn Disturbance<NQ, NV, NU>) -> Self {
        self.disturbance = disturbance;
        self
    }

    /// Samples the controller every `period` seconds from `t0` and holds its output in between
    /// (zero-order hold, a digital controller); `None` (the default) evaluates it continuously.
    pub fn sample_period(mut self, period: Option<f64>) -> Self {
        self.sample_period = period;
        self
    }

    /// Stops the run with [`Termination::Stopped`]` { reason, t }` as soon as `condition(t, q, ν)`
    /// holds, e.g. `("fallen", &|_, q, _| q[1].abs() > FRAC_PI_2)`.
    pub fn stop_when(mut self, reason: &'static str, condition: StopCondition<'a, NQ, NV>) -> Self {
        self.stop = Some((reason, condition));
        self
    }

    /// Records `NE2` extra channels per sample, computed by `hook(t, q, ν, u)` (e.g. constraint
    /// residuals `A(q) q̇`).
    pub fn channels<const NE2: usize>(
        self,
        hook: Channels<'a, NQ, NV, NU, NE2>,
    ) -> Simulation<'a, P, NQ, NV, NU, NE2> {
        Simulation {
            plant: self.plant,
            q0: self.q0,
            v0: self.v0,
            t0: self.t0,
            t_end: self.t_end,
            output_interval: self.output_interval,
            controller: self.controller,
            disturbance: self.disturbance,
            stop: self.stop,
            channels: Some(hook),
            sample_period: self.sample_period,
            divergence_bound: self.divergence_bound,
            max_steps: self.max_steps,
            event_tolerance: self.event_tolerance,
        }
    }

    /// Ends the run with [`Termination::Diverged`] when `max_i |(q, ν)_i| > bound`.
    pub fn divergence_bound(mut self, bound: f64) -> Self {
        self.divergence_bound = bound;
        self
    }

    /// Ends the run with [`Termination::StepLimit`] after `steps` integrator steps.
    pub fn max_steps(mut self, steps: usize) -> Self {
        self.max_steps = steps;
        self
    }

    /// The time resolution (s) to which a stop condition's onset is located.
    pub fn event_tolerance(mut self, tolerance: f64) -> Self {
        self.event_tolerance = tolerance;
        self
    }

    /// Runs the simulation with `integrator` and returns the recorded run.
    ///
    /// # Errors
    /// At the initial state: [`Error::NonFinite`] (input `"q0"`, `"v0"`, `"u"`, ...),
    /// [`Error::SingularMassMatrix`]; [`Error::InvalidArgument`] for invalid options. Failures
    /// during the run are reported in [`Run::termination`].
    pub fn run<I>(&self, integrator: &mut I) -> Result<Run<NQ, NV, NU, NE>, Error>
    where
        I: Integrator<ClosedLoop<'a, P, NQ, NV, NU>, NQ, NV>,
    {
        let mut run = Run::new();
        self.run_into(integrator, &mut run)?;
        Ok(run)
    }

    fn validate(&self) -> Result<usize, Error> {
        check_finite("q0", &self.q0)?;
        check_finite("v0", &self.v0)?;
        let invalid = |what, reason| Err(Error::InvalidArgument { what, reason });
        if !(self.t0.is_finite() && self.t_end.is_finite() && self.t_end > self.t0) {
            return invalid("t_end", "need finite t0 < t_end");
        }
        if !(self.output_interval > 0.0 && self.output_interval.is_finite()) {
            return invalid("output_interval", "must be positive");
        }
        if self.sample_period.is_some_and(|p| !(p > 0.0 && p.is_finite())) {
            return invalid("sample_period", "must be positive");
        }
        if self.divergence_bound.is_nan() || self.divergence_bound <= 0.0 {
            return invalid("divergence_bound", "must be positive");
        }
        if self.event_tolerance.is_nan() || self.event_tolerance <= 0.0 {
            return invalid("event_tolerance", "must be positive");
        }
        let samples = ((self.t_end - self.t0) / self.output_interval).ceil() + 2.0;
        if samples > 1e8 {
            return invalid("output_interval", "more than 1e8 samples");
        }
        Ok(samples as usize)
    }

    /// Runs the simulation into `run`, reusing its sample buffer: when its capacity covers the
    /// output grid (`⌈(t_end − t0)/Δ⌉ + 2` samples), the whole run allocates nothing.
    ///
    /// # Errors
    /// As [`Simulation::run`]; on `Err`, `run` is left empty.
    pub fn run_into<I>(
        &self,
        integrator: &mut I,
        run: &mut Run<NQ, NV, NU, NE>,
    ) -> Result<(), Error>
    where
        I: Integrator<ClosedLoop<'a, P, NQ, NV, NU>, NQ, NV>,
    {
        run.samples.clear();
        run.termination = Termination::Completed;
        run.stats = IntegratorStats::default();
        run.max_position_residual = 0.0;
        run.drift_corrections = 0;
        let capacity = self.validate()?;
        run.samples.reserve(capacity);

        let mut system = ClosedLoop::new(self.plant, self.controller, self.disturbance);
        let (t0, dt) = (self.t0, self.output_interval);
        let (mut t, mut q, mut v) = (t0, self.q0, self.v0);
        let mut next_hold = None;
        if let Some(period) = self.sample_period {
            let u = system.controller_output(t, &q, &v);
            check_finite("u", &u)?;
            system.hold(Some(u));
            next_hold = Some((1usize, period));
        }
        system.derivatives(t, &q, &v)?;
        integrator.restart();
        let stats_start = integrator.stats();
        run.samples.push(self.sample(&system, t, &q, &v));
        if let Some((reason, condition)) = self.stop {
            if condition(t, &q, &v) {
                run.termination = Termination::Stopped { t, reason };
                return Ok(());
            }
        }

        let mut next_output = 1usize;
        let mut steps = 0usize;
        let termination = loop {
            if t >= self.t_end {
                break Termination::Completed;
            }
            let t_output = (t0 + next_output as f64 * dt).min(self.t_end);
            let t_hold = next_hold.map(|(k, period)| t0 + k as f64 * period);
            let t_jump = system.next_breakpoint(t).filter(|&b| b > t);
            let t_break = earliest([Some(t_output), t_hold, t_jump].into_iter())
                .unwrap_or(t_output)
                .min(self.t_end);
            system.set_segment_end(t_break);
            let (t_prev, q_prev, v_prev) = (t, q, v);
            match integrator.step(&system, t, &mut q, &mut v, t_break) {
                Ok(t_new) => t = t_new,
                Err(error) => {
                    self.record_last_good(run, &system, t, &q, &v);
                    break Termination::Failed { t, error };
                }
            }
            steps += 1;
            if let Err(error) = check_finite("q", &q).and_then(|()| check_finite("qd", &v)) {
                self.record_last_good(run, &system, t_prev, &q_prev, &v_prev);
                break Termination::Failed { t: t_prev, error };
            }
            match self.plant.correct_drift(&mut q) {
                Ok(correction) => {
                    run.max_position_residual = run.max_position_residual.max(correction.residual);
                    if correction.corrected {
                        run.drift_corrections += 1;
                        // The integrator's stored derivative belongs to the uncorrected state.
                        integrator.reset();
                    }
                }
                Err(error) => {
                    self.record_last_good(run, &system, t_prev, &q_prev, &v_prev);
                    break Termination::Failed { t: t_prev, error };
                }
            }
            if q.amax().max(v.amax()) > self.divergence_bound {
                run.samples.push(self.sample(&system, t, &q, &v));
                break Termination::Diverged { t };
            }
            if let Some((reason, condition)) = self.stop {
                if condition(t, &q, &v) {
                    let (te, qe, ve) =
                        self.locate(&system, condition, (t_prev, q_prev, v_prev), (t, q, v));
                    system.set_segment_end(f64::INFINITY);
                    run.samples.push(self.sample(&system, te, &qe, &ve));
                    break Termination::Stopped { t: te, reason };
                }
            }
            if t < t_break {
                if steps >= self.max_steps {
                    run.samples.push(self.sample(&system, t, &q, &v));
                    break Termination::StepLimit { t };
                }
                continue;
            }
            // A segment boundary: update a held command, restart the integrator after a jump,
            // record on the output grid.
            let mut jumped = t_jump == Some(t_break);
            if let (Some((k, period)), Some(th)) = (next_hold, t_hold) {
                if th <= t_break {
                    let u = system.controller_output(t, &q, &v);
                    if let Err(error) = check_finite("u", &u) {
                        self.record_last_good(run, &system, t, &q, &v);
                        break Termination::Failed { t, error };
                    }
                    system.hold(Some(u));
                    next_hold = Some((k + 1, period));
                    jumped = true;
                }
            }
            if jumped {
                integrator.reset();
            }
            system.set_segment_end(f64::INFINITY);
            if t >= t_output {
                run.samples.push(self.sample(&system, t, &q, &v));
                next_output += 1;
            }
            if steps >= self.max_steps && t < self.t_end {
                break Termination::StepLimit { t };
            }
        };
        run.termination = termination;
        run.stats = integrator.stats() - stats_start;
        Ok(())
    }

    /// Records the last good state of a failed run, unless it is already the last sample.
    fn record_last_good(
        &self,
        run: &mut Run<NQ, NV, NU, NE>,
        system: &ClosedLoop<'a, P, NQ, NV, NU>,
        t: f64,
        q: &SVector<f64, NQ>,
        v: &SVector<f64, NV>,
    ) {
        if run.samples.last().is_none_or(|s| s.t < t) {
            run.samples.push(self.sample(system, t, q, v));
        }
    }

    /// The sample at `(t, q, ν)`; `u` is NaN if the controller cannot be evaluated there.
    fn sample(
        &self,
        system: &ClosedLoop<'a, P, NQ, NV, NU>,
        t: f64,
        q: &SVector<f64, NQ>,
        v: &SVector<f64, NV>,
    ) -> Sample<NQ, NV, NU, NE> {
        let u = system.command(t, q, v).unwrap_or_else(|_| SVector::repeat(f64::NAN));
        let cache = system.cache();
        Sample {
            t,
            q: *q,
            v: *v,
            u,
            kinetic: self.plant.kinetic_energy(cache, q, v),
            potential: self.plant.potential_energy(cache, q),
            channels: self.channels.map_or([0.0; NE], |hook| hook(t, q, v, &u)),
        }
    }

    /// The first time in `(t_a, t_b]` at which `condition` holds (it is false at `t_a` and true
    /// at `t_b`), by bisection on the cubic Hermite interpolant of the step, and the interpolated
    /// state there. Falls back to `t_b` if the end derivatives cannot be evaluated.
    #[allow(clippy::type_complexity)] // two (t, q, ν) triples
    fn locate(
        &self,
        system: &ClosedLoop<'a, P, NQ, NV, NU>,
        condition: StopCondition<'a, NQ, NV>,
        (ta, qa, va): (f64, SVector<f64, NQ>, SVector<f64, NV>),
        (tb, qb, vb): (f64, SVector<f64, NQ>, SVector<f64, NV>),
    ) -> (f64, SVector<f64, NQ>, SVector<f64, NV>) {
        let (Ok((dqa, dva)), Ok((dqb, dvb))) =
            (system.derivatives(ta, &qa, &va), system.derivatives(tb, &qb, &vb))
        else {
            return (tb, qb, vb);
        };
        let h = tb - ta;
        let at = |t: f64| {
            let s = (t - ta) / h;
            let (s2, s3) = (s * s, s * s * s);
            let (h00, h10, h01, h11) =
                (2.0 * s3 - 3.0 * s2 + 1.0, s3 - 2.0 * s2 + s, 3.0 * s2 - 2.0 * s3, s3 - s2);
            (
                qa * h00 + dqa * (h10 * h) + qb * h01 + dqb * (h11 * h),
                va * h00 + dva * (h10 * h) + vb * h01 + dvb * (h11 * h),
            )
        };
        let (mut lo, mut hi) = (ta, tb);
        while hi - lo > self.event_tolerance {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            let (qm, vm) = at(mid);
            if condition(mid, &qm, &vm) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        if hi == tb {
            (tb, qb, vb)
        } else {
            let (qe, ve) = at(hi);
            (hi, qe, ve)
        }
    }
}
