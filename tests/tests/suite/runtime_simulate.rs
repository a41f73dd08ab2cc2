//! The simulation API against independent references: integrator orders against a tight
//! reference run, DOPRI against a closed-form solution, energy conservation of unforced runs,
//! exact impulses from scripted pulses, error reporting, allocation-free inner loops and
//! deterministic batches.
//!
//! A test of the runtime that lives in `wip-tests` because it drives the shipped models: as a
//! dev-dependency of `wip-runtime`, `wip-models` made every runtime test wait for it.
//!
//! Every tolerance is stated where it is checked, with the reason for its size.

use std::cell::Cell;
use std::f64::consts::{FRAC_PI_2, PI};

use wip_models::{Pendulum, PlanarWip, TwoLinkArm};
use wip_runtime::control::{Pd, Saturated, ZeroInput};
use wip_runtime::nalgebra::{Matrix1, Matrix2x1, SVector, Vector1, Vector2};
use wip_runtime::simulate::{
    ClosedLoop, Dopri5, ImplicitMidpoint, Integrator, MappedPulse, OdeSystem, Plant, Pulse, Rk4,
    Run, Simulation, Termination, UnconstrainedPlant,
};
use wip_runtime::{Error, Scalar};

// ---------------------------------------------------------------------------------------------
// Allocation counting (as in `wip-runtime/tests/reference.rs`): the driver's inner loop must not allocate.

struct CountingAllocator;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: forwards to the system allocator; the counter is a const-initialized thread local of a
// `Copy` type, whose access never allocates.
unsafe impl std::alloc::GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: std::alloc::Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        // SAFETY: same contract as ours.
        unsafe { std::alloc::System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: std::alloc::Layout) {
        // SAFETY: same contract as ours.
        unsafe { std::alloc::System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

// ---------------------------------------------------------------------------------------------
// Plants.

/// The pendulum driven by a torque about its pivot: B = [1].
fn pendulum() -> UnconstrainedPlant<Pendulum, Matrix1<f64>, 1, 1> {
    UnconstrainedPlant::new(Pendulum::default(), Matrix1::new(1.0))
}

/// The planar WIP driven by the total wheel torque τ (N·m): the motors sit between the wheels
/// and the body, so by virtual work on the relative angle x/r − α, B = [1/r, −1]ᵀ.
fn planar_wip() -> UnconstrainedPlant<PlanarWip, Matrix2x1<f64>, 2, 1> {
    let wip = PlanarWip::default();
    let r = wip.r;
    UnconstrainedPlant::new(wip, Matrix2x1::new(1.0 / r, -1.0))
}

/// A unit-mass harmonic oscillator `q̈ = −ω² q + u + d`, written against the `Plant` trait
/// directly (as a constrained adapter would be), with the closed form `q = cos ωt` from
/// `(q, q̇) = (1, 0)`.
struct Oscillator {
    omega: f64,
}

impl Plant<1, 1, 1> for Oscillator {
    /// ω² in the scalar type.
    type Cache<T: Scalar> = T;

    fn prepare<T: Scalar>(&self) -> T {
        wip_runtime::nalgebra::convert(self.omega * self.omega)
    }

    fn kinematics<T: Scalar>(&self, _: &T, _q: &SVector<T, 1>, v: &SVector<T, 1>) -> SVector<T, 1> {
        *v
    }

    fn acceleration<T: Scalar>(
        &self,
        w2: &T,
        _t: f64,
        q: &SVector<T, 1>,
        _v: &SVector<T, 1>,
        u: &SVector<T, 1>,
        d: &SVector<T, 1>,
    ) -> Result<SVector<T, 1>, Error> {
        Ok(u + d - q * *w2)
    }

    fn kinetic_energy<T: Scalar>(&self, _: &T, _q: &SVector<T, 1>, v: &SVector<T, 1>) -> T {
        v[0] * v[0] * wip_runtime::nalgebra::convert::<f64, T>(0.5)
    }

    fn potential_energy<T: Scalar>(&self, w2: &T, q: &SVector<T, 1>) -> T {
        *w2 * q[0] * q[0] * wip_runtime::nalgebra::convert::<f64, T>(0.5)
    }
}

/// `ẋ = x²` from `x(0) = 1`, which blows up at `t = 1` (split form with a dummy velocity).
struct BlowUp;

impl OdeSystem<1, 1> for BlowUp {
    fn derivatives(
        &self,
        _t: f64,
        q: &SVector<f64, 1>,
        _v: &SVector<f64, 1>,
    ) -> Result<(SVector<f64, 1>, SVector<f64, 1>), Error> {
        Ok((Vector1::new(q[0] * q[0]), Vector1::zeros()))
    }
}

fn last_state<const NQ: usize, const NV: usize, const NU: usize, const NE: usize>(
    run: &Run<NQ, NV, NU, NE>,
) -> (SVector<f64, NQ>, SVector<f64, NV>) {
    let s = run.last().expect("a run records its initial sample");
    (s.q, s.v)
}

// ---------------------------------------------------------------------------------------------
// Integrator accuracy.

/// RK4's global error at T = 2 s on the pendulum released from 1 rad falls by 2⁴ = 16 per halving
/// of h. Reference: DOPRI at rtol = atol = 1e-13 (error ~1e-12, far below RK4's ~1e-7..1e-9).
/// The ratio must lie in [12, 20] (asymptotic 16; higher-order terms move it by a few percent).
#[test]
fn rk4_global_error_is_fourth_order() {
    let plant = pendulum();
    let sim =
        Simulation::new(&plant, Vector1::new(1.0), Vector1::zeros()).until(2.0).record_every(2.0);
    let reference = sim.run(&mut Dopri5::new(1e-13, 1e-13)).unwrap();
    assert_eq!(reference.termination, Termination::Completed);
    let (q_ref, v_ref) = last_state(&reference);
    let error = |h: f64| {
        let run = sim.run(&mut Rk4::new(h)).unwrap();
        assert_eq!(run.stats.steps, (2.0 / h).round() as usize, "RK4 keeps its step");
        let (q, v) = last_state(&run);
        (q - q_ref).norm().max((v - v_ref).norm())
    };
    let errors = [0.04, 0.02, 0.01].map(error);
    for pair in errors.windows(2) {
        let ratio = pair[0] / pair[1];
        println!("RK4 errors {:.3e} -> {:.3e}, ratio {ratio:.2}", pair[0], pair[1]);
        assert!((12.0..=20.0).contains(&ratio), "ratio {ratio}");
    }
}

/// DOPRI meets its tolerance on the harmonic oscillator (ω = 2π, ten periods) against the closed
/// form `q = cos ωt`, `q̇ = −ω sin ωt`. DOPRI controls the local error per step to ≈ tol (relative
/// to the state's size, here ~1 and ~ω); the global error after 10 periods is bounded by the sum
/// of local errors; we require max error ≤ 20 · tol at every sample (measured: 4–11 · tol), for
/// tol from 1e-6 to 1e-10, and that the error falls with tol.
#[test]
fn dopri_meets_tolerance_against_closed_form() {
    let omega = 2.0 * PI;
    let plant = Oscillator { omega };
    let mut previous = f64::INFINITY;
    for tol in [1e-6, 1e-8, 1e-10] {
        let run = Simulation::new(&plant, Vector1::new(1.0), Vector1::zeros())
            .until(10.0)
            .record_every(0.05)
            .run(&mut Dopri5::new(tol, tol))
            .unwrap();
        assert_eq!(run.termination, Termination::Completed);
        assert_eq!(run.samples.len(), 201);
        let worst = run.samples.iter().fold(0.0f64, |m, s| {
            let eq = (s.q[0] - (omega * s.t).cos()).abs();
            let ev = (s.v[0] + omega * (omega * s.t).sin()).abs() / omega;
            m.max(eq).max(ev)
        });
        println!("DOPRI tol {tol:e}: max error {worst:.3e}, {} steps", run.stats.steps);
        assert!(worst <= 20.0 * tol, "tol {tol}: error {worst}");
        assert!(worst < previous);
        previous = worst;
    }
}

/// The PI and the standard step control both work; PI is the default.
#[test]
fn dopri_standard_step_control_also_meets_tolerance() {
    let omega = 2.0 * PI;
    let plant = Oscillator { omega };
    let mut dopri =
        Dopri5::new(1e-9, 1e-9).with_control(wip_runtime::simulate::StepControl::Standard);
    let run = Simulation::new(&plant, Vector1::new(1.0), Vector1::zeros())
        .until(5.0)
        .record_every(0.5)
        .run(&mut dopri)
        .unwrap();
    let (q, _) = last_state(&run);
    assert!((q[0] - (omega * 5.0).cos()).abs() < 1e-6);
}

// ---------------------------------------------------------------------------------------------
// Energy.

/// Unforced 10 s runs conserve K + P: DOPRI at rtol = atol = 1e-12 keeps the relative drift
/// (`Run::relative_energy_drift`, scale max(|E₀|, max K)) below 1e-9 on the two-link arm and on
/// the planar WIP falling from a 10° tilt (it swings through, there is no floor). The energy
/// error is also recorded as an extra channel, to exercise the residual hook.
#[test]
fn unforced_runs_conserve_energy() {
    let arm =
        UnconstrainedPlant::new(TwoLinkArm::default(), wip_runtime::nalgebra::Matrix2::identity());
    let cache = arm.prepare::<f64>();
    let q0 = Vector2::new(0.3, 0.8);
    let e0 = arm.kinetic_energy(&cache, &q0, &Vector2::zeros()) + arm.potential_energy(&cache, &q0);
    let energy_error =
        |_t: f64, q: &Vector2<f64>, v: &Vector2<f64>, _u: &Vector2<f64>| -> [f64; 1] {
            [arm.kinetic_energy(&cache, q, v) + arm.potential_energy(&cache, q) - e0]
        };
    let run = Simulation::new(&arm, q0, Vector2::zeros())
        .until(10.0)
        .record_every(0.01)
        .channels(&energy_error)
        .run(&mut Dopri5::new(1e-12, 1e-12))
        .unwrap();
    assert_eq!(run.termination, Termination::Completed);
    let drift = run.relative_energy_drift();
    let scale = run.samples.iter().fold(e0.abs(), |m, s| m.max(s.kinetic));
    println!("two-link arm: drift {drift:.3e}, {} steps", run.stats.steps);
    assert!(drift < 1e-9, "drift {drift}");
    assert!((run.max_abs_channel(0) / scale - drift).abs() < 1e-15);
    assert!(run.samples.iter().any(|s| s.kinetic > 1.0), "the arm really moves");

    let wip = planar_wip();
    let run = Simulation::new(&wip, Vector2::new(0.0, 10f64.to_radians()), Vector2::zeros())
        .until(10.0)
        .record_every(0.01)
        .run(&mut Dopri5::new(1e-12, 1e-12))
        .unwrap();
    assert_eq!(run.termination, Termination::Completed);
    let drift = run.relative_energy_drift();
    println!("planar WIP: drift {drift:.3e}, {} steps", run.stats.steps);
    assert!(drift < 1e-9, "drift {drift}");
    assert!(run.samples.iter().any(|s| s.q[1].abs() > FRAC_PI_2), "it falls through");
}

/// The implicit midpoint rule in (q, p) keeps the energy error of an unforced two-link arm
/// bounded over 200 s (20 000 steps of 10 ms): the error is the O(h²) oscillation of the modified
/// energy, so it stays below 2e-2 relative at h = 10 ms and falls by 4 (between 3 and 5) when h
/// is halved; and it has no secular drift — the worst error over the last fifth of the run is no
/// more than 1.5 times that over the first fifth (a drifting method, error ∝ t, would give
/// ≈ 5–9×).
#[test]
fn implicit_midpoint_energy_error_stays_bounded() {
    let arm =
        UnconstrainedPlant::new(TwoLinkArm::default(), wip_runtime::nalgebra::Matrix2::identity());
    let run_with = |h: f64| {
        let run = Simulation::new(&arm, Vector2::new(0.3, 0.8), Vector2::zeros())
            .until(200.0)
            .record_every(0.05)
            .run(&mut ImplicitMidpoint::new(h))
            .unwrap();
        assert_eq!(run.termination, Termination::Completed);
        run
    };
    let run = run_with(0.01);
    let e0 = run.samples[0].energy();
    let scale = run.samples.iter().fold(e0.abs(), |m, s| m.max(s.kinetic));
    let window = |from: f64, to: f64| {
        run.samples
            .iter()
            .filter(|s| s.t >= from && s.t <= to)
            .fold(0.0f64, |m, s| m.max((s.energy() - e0).abs() / scale))
    };
    let (first, last) = (window(0.0, 40.0), window(160.0, 200.0));
    let drift = run.relative_energy_drift();
    let halved = run_with(0.005).relative_energy_drift();
    println!(
        "implicit midpoint: drift {drift:.3e} (h/2: {halved:.3e}, ratio {:.2}), first fifth \
         {first:.3e}, last fifth {last:.3e}, {} evaluations for {} steps",
        drift / halved,
        run.stats.evaluations,
        run.stats.steps
    );
    assert!(drift < 2e-2, "drift {drift}");
    assert!((3.0..=5.0).contains(&(drift / halved)), "not O(h²): {drift} then {halved}");
    assert!(last <= 1.5 * first, "secular drift: {first} then {last}");
}

// ---------------------------------------------------------------------------------------------
// Inputs and disturbances.

/// A scripted torque pulse on a free rotor (the pendulum with g = 0) is applied exactly on
/// [0.3, 0.5) s: the driver ends segments at both edges, so DOPRI integrates the piecewise
/// quadratic θ(t) to rounding (1e-12). The same pulse in input space gives the same motion.
#[test]
fn pulses_apply_exact_impulses() {
    let rotor = Pendulum { g: 0.0, ..Pendulum::default() };
    let inertia = rotor.m * rotor.l * rotor.l + rotor.i_c;
    let plant = UnconstrainedPlant::new(rotor, Matrix1::new(1.0));
    let tau = 2.0;
    let (start, duration) = (0.3, 0.2);
    let exact = |t: f64| {
        let accel = tau / inertia;
        if t < start {
            0.0
        } else if t < start + duration {
            0.5 * accel * (t - start).powi(2)
        } else {
            0.5 * accel * duration.powi(2) + accel * duration * (t - start - duration)
        }
    };
    let generalized = [Pulse::generalized(start, duration, Vector1::new(tau))];
    let input = [Pulse::input(start, duration, Vector1::new(tau))];
    let mut finals = Vec::new();
    for disturbance in [&generalized, &input] {
        let run = Simulation::new(&plant, Vector1::zeros(), Vector1::zeros())
            .until(1.0)
            .record_every(0.05)
            .disturbance(disturbance)
            .run(&mut Dopri5::new(1e-12, 1e-12))
            .unwrap();
        let worst = run.samples.iter().fold(0.0f64, |m, s| m.max((s.q[0] - exact(s.t)).abs()));
        println!("pulse: max error {worst:.3e}, {} rejected steps", run.stats.rejected);
        assert!(worst < 1e-12, "error {worst}");
        assert_eq!(run.stats.rejected, 0, "no step straddles a pulse edge");
        finals.push(last_state(&run));
    }
    assert_eq!(finals[0], finals[1]);
}

/// A horizontal push F on the WIP's body at height L above the axle, point `(x + L sin α, L cos α)`,
/// maps to `d = Jᵀ F = [F, F L cos α]ᵀ`: the closed loop's right-hand side inside the window is
/// the plant's acceleration with that `d` (to rounding), and outside it the unpushed one.
#[test]
fn mapped_push_acts_through_the_jacobian_transpose() {
    let plant = planar_wip();
    let (force, height) = (15.0, 0.5);
    let push = MappedPulse {
        start: 1.0,
        duration: 0.1,
        force: Vector1::new(force),
        map: |q: &Vector2<f64>| Matrix2x1::new(1.0, height * q[1].cos()),
    };
    let system = ClosedLoop::new(&plant, &ZeroInput, &push);
    let cache = plant.prepare::<f64>();
    let (q, v) = (Vector2::new(0.2, 0.3), Vector2::new(0.1, -0.4));
    let d = Vector2::new(force, force * height * 0.3f64.cos());
    let pushed = plant.acceleration(&cache, 1.05, &q, &v, &Vector1::zeros(), &d).unwrap();
    let free =
        plant.acceleration(&cache, 0.5, &q, &v, &Vector1::zeros(), &Vector2::zeros()).unwrap();
    assert!((system.derivatives(1.05, &q, &v).unwrap().1 - pushed).amax() < 1e-14);
    assert!((system.derivatives(0.5, &q, &v).unwrap().1 - free).amax() < 1e-14);
    assert!((system.derivatives(1.1, &q, &v).unwrap().1 - free).amax() < 1e-14);
    assert_eq!(system.next_breakpoint(0.0), Some(1.0));
    assert_eq!(system.next_breakpoint(1.0), Some(1.1));
    assert_eq!(system.next_breakpoint(1.1), None);
}

/// A sampled controller (zero-order hold, period 0.1 s) holds its output between samples: a
/// controller that outputs the time is recorded as the staircase ⌊t / 0.1⌋ · 0.1.
#[test]
fn sampled_controller_holds_its_output() {
    let plant = pendulum();
    let clock = |t: f64, _q: &Vector1<f64>, _v: &Vector1<f64>| Vector1::new(t);
    let run = Simulation::new(&plant, Vector1::zeros(), Vector1::zeros())
        .until(1.0)
        .record_every(0.025)
        .controller(&clock)
        .sample_period(Some(0.1))
        .run(&mut Rk4::new(0.005))
        .unwrap();
    for s in &run.samples {
        let held = ((s.t + 1e-9) / 0.1).floor() * 0.1;
        assert!((s.u[0] - held).abs() < 1e-12, "t {}: u {} held {held}", s.t, s.u[0]);
    }
}

// ---------------------------------------------------------------------------------------------
// Errors and stop conditions.

#[test]
fn non_finite_initial_state_is_an_error() {
    let plant = pendulum();
    let sim = Simulation::new(&plant, Vector1::new(f64::NAN), Vector1::zeros());
    assert_eq!(
        sim.run(&mut Rk4::new(0.01)).unwrap_err(),
        Error::NonFinite { input: "q0", index: 0 }
    );
    let sim = Simulation::new(&plant, Vector1::zeros(), Vector1::new(f64::INFINITY));
    assert_eq!(
        sim.run(&mut Dopri5::new(1e-6, 1e-6)).unwrap_err(),
        Error::NonFinite { input: "v0", index: 0 }
    );
    let cache = plant.prepare::<f64>();
    let nan = Vector1::new(f64::NAN);
    let zero = Vector1::zeros();
    assert_eq!(
        plant.acceleration(&cache, 0.0, &zero, &zero, &nan, &zero),
        Err(Error::NonFinite { input: "u", index: 0 })
    );
    // A controller that returns NaN at the start is an error too.
    let broken = |_: f64, _: &Vector1<f64>, _: &Vector1<f64>| Vector1::new(f64::NAN);
    let sim = Simulation::new(&plant, zero, zero).controller(&broken);
    assert_eq!(
        sim.run(&mut Rk4::new(0.01)).unwrap_err(),
        Error::NonFinite { input: "u", index: 0 }
    );
    // One that breaks during the run ends it with `Failed` at the last good state, kept as the
    // last sample.
    let breaks = |t: f64, _: &Vector1<f64>, _: &Vector1<f64>| {
        Vector1::new(if t > 0.5 { f64::NAN } else { 0.0 })
    };
    let run = Simulation::new(&plant, Vector1::new(0.1), zero)
        .controller(&breaks)
        .record_every(0.1)
        .run(&mut Rk4::new(0.01))
        .unwrap();
    let Termination::Failed { t, error } = run.termination else { panic!("{:?}", run.termination) };
    assert_eq!(error, Error::NonFinite { input: "u", index: 0 });
    assert!((t - 0.5).abs() < 1e-9, "failed at {t}");
    assert_eq!(run.last().unwrap().t, t);
    assert!(run.last().unwrap().q[0].is_finite());
}

/// A massless pendulum has M = 0: the Cholesky factorization fails and the plant says so instead
/// of returning NaN, both directly and as the simulation's initial error.
#[test]
fn massless_model_has_a_singular_mass_matrix() {
    let plant = UnconstrainedPlant::new(
        Pendulum { m: 0.0, i_c: 0.0, ..Pendulum::default() },
        Matrix1::new(1.0),
    );
    let cache = plant.prepare::<f64>();
    let zero = Vector1::zeros();
    assert_eq!(
        plant.acceleration(&cache, 0.0, &zero, &zero, &zero, &zero),
        Err(Error::SingularMassMatrix)
    );
    let sim = Simulation::new(&plant, Vector1::new(0.1), zero);
    assert_eq!(sim.run(&mut Dopri5::new(1e-8, 1e-8)).unwrap_err(), Error::SingularMassMatrix);
}

/// An uncontrolled pendulum balanced upright (θ = π) with a nudge θ̇₀ = 0.1 rad/s falls; the run
/// stops with reason "fallen" when |θ − π| first exceeds 90°, at the time given by energy
/// conservation, `t = ∫₀^{π/2} dφ / √(θ̇₀² + 4 (m g l / J) sin²(φ/2))` (Simpson, 20 000
/// intervals, error < 1e-12). The event is located on the Hermite interpolant of a DOPRI step at
/// rtol 1e-11 with steps ≤ 20 ms: interpolation error ~h⁴ ≈ 1e-7 rad over φ̇ ≈ 4.4 rad/s, so the
/// time must agree to 1e-7 s.
#[test]
fn falling_pendulum_stops_with_the_time_it_fell() {
    let p = Pendulum::default();
    let plant = UnconstrainedPlant::new(p.clone(), Matrix1::new(1.0));
    let nudge = 0.1;
    let w2 = p.m * p.g * p.l / (p.m * p.l * p.l + p.i_c);
    let integrand = |phi: f64| 1.0 / (nudge * nudge + 4.0 * w2 * (0.5 * phi).sin().powi(2)).sqrt();
    let n = 20_000;
    let h = FRAC_PI_2 / n as f64;
    let simpson: f64 = (0..=n)
        .map(|i| {
            let weight = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            weight * integrand(i as f64 * h)
        })
        .sum::<f64>()
        * h
        / 3.0;
    let fallen = |_t: f64, q: &Vector1<f64>, _v: &Vector1<f64>| (q[0] - PI).abs() > FRAC_PI_2;
    let run = Simulation::new(&plant, Vector1::new(PI), Vector1::new(nudge))
        .until(10.0)
        .stop_when("fallen", &fallen)
        .run(&mut Dopri5::new(1e-11, 1e-11).with_step_bounds(0.0, 0.02))
        .unwrap();
    let Termination::Stopped { t, reason } = run.termination else {
        panic!("expected a stop, got {:?}", run.termination)
    };
    println!("fell at {t:.9} s, energy quadrature {simpson:.9} s");
    assert_eq!(reason, "fallen");
    assert!((t - simpson).abs() < 1e-7, "fell at {t}, expected {simpson}");
    let last = run.last().unwrap();
    assert_eq!(last.t, t);
    assert!(((last.q[0] - PI).abs() - FRAC_PI_2).abs() < 1e-6);
    assert_eq!(run.termination.time(), Some(t));
}

/// DOPRI refuses to go below its minimum step: at rtol = 1e-14 with h_min = 10 ms the pendulum's
/// local error cannot be met, and the run ends with `StepSizeUnderflow` at t = 0. Without a
/// minimum, the blow-up of ẋ = x² at t = 1 shrinks the step to the resolution of t.
#[test]
fn dopri_step_size_underflow_is_an_error() {
    let plant = pendulum();
    let run = Simulation::new(&plant, Vector1::new(1.0), Vector1::zeros())
        .run(&mut Dopri5::new(1e-14, 1e-14).with_step_bounds(1e-2, 1.0))
        .unwrap();
    match run.termination {
        Termination::Failed { t, error: Error::StepSizeUnderflow { step, .. } } => {
            assert_eq!(t, 0.0);
            assert!(step < 1e-2);
        }
        other => panic!("expected step-size underflow, got {other:?}"),
    }
    assert_eq!(run.samples.len(), 1, "the initial sample is kept");
    assert!(run.clone().into_result().is_err());

    let mut dopri = Dopri5::new(1e-8, 1e-8);
    let (mut t, mut q, mut v) = (0.0, Vector1::new(1.0), Vector1::zeros());
    let error = loop {
        match dopri.step(&BlowUp, t, &mut q, &mut v, 2.0) {
            Ok(t_new) => t = t_new,
            Err(e) => break e,
        }
    };
    let Error::StepSizeUnderflow { t: t_fail, step } = error else { panic!("{error:?}") };
    println!("blow-up: underflow at t = {t_fail}, step {step:e}, x = {:e}", q[0]);
    assert!((t_fail - 1.0).abs() < 1e-6 && step < 1e-12);
}

/// A diverging state ends the run with `Diverged` (here: an unstable controller on the
/// pendulum, bound 1e3).
#[test]
fn divergence_ends_the_run() {
    let plant = pendulum();
    let push = |_t: f64, _q: &Vector1<f64>, v: &Vector1<f64>| v * 50.0;
    let run = Simulation::new(&plant, Vector1::new(0.1), Vector1::zeros())
        .until(10.0)
        .controller(&push)
        .divergence_bound(1e3)
        .run(&mut Dopri5::new(1e-8, 1e-8))
        .unwrap();
    let Termination::Diverged { t } = run.termination else { panic!("{:?}", run.termination) };
    assert!(t > 0.0 && t < 10.0);
    assert!(run.last().unwrap().v[0].abs() > 1e3);
}

// ---------------------------------------------------------------------------------------------
// Allocation and batches.

/// The whole closed loop (controller with saturation, a pulse, a stop condition, an extra
/// channel, DOPRI) allocates nothing once the run's buffer has room: the second `run_into` into
/// the same `Run` performs zero allocations, and repeats the first run exactly.
#[test]
fn inner_loop_does_not_allocate() {
    let plant = planar_wip();
    let pd = Saturated::symmetric(
        Pd::new(
            wip_runtime::nalgebra::Matrix1x2::new(0.0, -12.0),
            wip_runtime::nalgebra::Matrix1x2::new(0.0, -1.5),
        ),
        Vector1::new(4.0),
    );
    let push = [Pulse::generalized(0.5, 0.1, Vector2::new(0.0, 1.0))];
    let fallen = |_t: f64, q: &Vector2<f64>, _v: &Vector2<f64>| q[1].abs() > FRAC_PI_2;
    let channel = |_t: f64, q: &Vector2<f64>, _v: &Vector2<f64>, u: &Vector1<f64>| [q[1] * u[0]];
    let sim = Simulation::new(&plant, Vector2::new(0.0, 0.1), Vector2::zeros())
        .until(2.0)
        .controller(&pd)
        .disturbance(&push)
        .stop_when("fallen", &fallen)
        .channels(&channel);
    let mut dopri = Dopri5::new(1e-9, 1e-9);
    let mut run = Run::new();
    sim.run_into(&mut dopri, &mut run).unwrap();
    let first = run.clone();
    let before = allocations();
    sim.run_into(&mut dopri, &mut run).unwrap();
    let during = allocations() - before;
    assert_eq!(run, first, "a reused integrator restarts: runs are reproducible");
    assert_eq!(run.termination, Termination::Completed);
    assert_eq!(run.samples.len(), 201);
    assert!(run.stats.steps > 20);
    assert_eq!(during, 0, "{during} allocations in a {}-step run", run.stats.steps);

    // The integrators' steps on their own do not allocate either.
    let system = ClosedLoop::new(&plant, &pd, &push);
    let (mut q, mut v) = (Vector2::new(0.0, 0.1), Vector2::zeros());
    let before = allocations();
    let mut t = 0.0;
    let mut rk4 = Rk4::new(0.01);
    let mut midpoint = ImplicitMidpoint::new(0.01);
    while t < 1.0 {
        t = rk4.step(&system, t, &mut q, &mut v, 1.0).unwrap();
        t = midpoint.step(&system, t, &mut q, &mut v, 1.0).unwrap();
        t = dopri.step(&system, t, &mut q, &mut v, 1.0).unwrap();
    }
    assert_eq!(allocations() - before, 0);
}

/// A Monte Carlo over initial tilts of the PD-balanced WIP: the batch's results equal the
/// sequential runs exactly (bit for bit, including the stats) and come back in input order,
/// whatever the thread count.
#[test]
fn batch_equals_sequential_in_input_order() {
    let plant = planar_wip();
    let pd = Saturated::symmetric(
        Pd::new(
            wip_runtime::nalgebra::Matrix1x2::new(0.0, -12.0),
            wip_runtime::nalgebra::Matrix1x2::new(0.0, -1.5),
        ),
        Vector1::new(4.0),
    );
    let fallen = |_t: f64, q: &Vector2<f64>, _v: &Vector2<f64>| q[1].abs() > FRAC_PI_2;
    let tilts: Vec<f64> = (0..24).map(|i| (-60.0 + 5.0 * i as f64).to_radians()).collect();
    let simulate_one = |_: usize, tilt: &f64| {
        Simulation::new(&plant, Vector2::new(0.0, *tilt), Vector2::zeros())
            .until(2.0)
            .record_every(0.05)
            .controller(&pd)
            .stop_when("fallen", &fallen)
            .run(&mut Dopri5::new(1e-8, 1e-8))
    };
    let sequential: Vec<_> = tilts.iter().enumerate().map(|(i, t)| simulate_one(i, t)).collect();
    assert!(
        sequential
            .iter()
            .any(|r| matches!(r, Ok(Run { termination: Termination::Stopped { .. }, .. }))),
        "some large tilts fall"
    );
    assert!(sequential
        .iter()
        .any(|r| r.as_ref().is_ok_and(|r| r.termination == Termination::Completed)));
    for threads in [1, 2, 3, 8] {
        let parallel = wip_runtime::simulate::run_batch_with_threads(threads, &tilts, simulate_one);
        assert_eq!(parallel, sequential, "{threads} threads");
    }
    let parallel = wip_runtime::simulate::run_batch(&tilts, simulate_one);
    for (run, tilt) in parallel.iter().zip(&tilts) {
        assert_eq!(run.as_ref().unwrap().samples[0].q[1], *tilt);
    }
}
