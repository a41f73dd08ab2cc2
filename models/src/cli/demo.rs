//! The default demo (`wip` without arguments): the full WIP balancing from a 10° tilt under LQR,
//! an unforced energy and constraint check, and the verification status. Each part is a function
//! that returns numbers, so the tests check the demo's conclusions, not its text.

use std::fmt::Write as _;

use wip_runtime::nalgebra::{SVector, Vector3, Vector6};
use wip_runtime::simulate::{ConstrainedPlant, Dopri5, Simulation, Termination};
use wip_runtime::Constrained;

use super::agreement::Agreement;
use super::error::CliError;
use super::registry::{self, MODELS};
use super::scenario::{ControllerKind, Settings};
use crate::verify::{chapter_report, render, Verdict};
use crate::FullWip;

/// Tilt below which the robot counts as balanced, degrees.
pub const SETTLED_TILT_DEGREES: f64 = 0.5;

/// The balancing run of the demo.
#[derive(Clone, Debug, PartialEq)]
pub struct Balance {
    /// The controller, in words.
    pub controller: String,
    /// Tilt at t = 0, degrees.
    pub initial_tilt: f64,
    /// Tilt at the end, degrees.
    pub final_tilt: f64,
    /// The first time (s) after which |α| < [`SETTLED_TILT_DEGREES`] holds at every recorded
    /// sample (every 10 ms) to the end; `None` if it never settles.
    pub settling_time: Option<f64>,
    /// `max |τ_r|, |τ_l|` over the run, N·m.
    pub peak_torque: f64,
    /// The torque limit of each wheel, N·m.
    pub torque_limit: f64,
    /// Why the run ended.
    pub termination: Termination,
    /// Final time, s.
    pub duration: f64,
}

/// The full WIP (`FullWip::default()`, reduced plant `ConstrainedPlant<FullWip, 6, 3, 3, 4>`)
/// from rest at a tilt of `tilt_degrees`, balanced by the registry's LQR for `full-wip`
/// (linearized upright at rest, regulating α, v, ω, α̇; wheel torques saturated at 1 N·m; d_r,
/// d_l zero) for `duration` s with Dopri5 at rtol = atol = 1e-9.
///
/// # Errors
/// [`CliError`] if the design or the start of the run fails.
pub fn balance(tilt_degrees: f64, duration: f64) -> Result<Balance, CliError> {
    let scenario = registry::full_wip(FullWip::default());
    let mut q0 = Vector6::zeros();
    q0[3] = tilt_degrees.to_radians();
    let settings =
        Settings { controller: Some(ControllerKind::Lqr), duration, ..Settings::default() };
    let outcome = scenario.simulate(q0, Vector3::zeros(), &settings)?;
    let samples = &outcome.run.samples;
    let tilt = |i: usize| samples[i].q[3].to_degrees();
    let unsettled = (0..samples.len()).rev().find(|&i| tilt(i).abs() >= SETTLED_TILT_DEGREES);
    let settling_time = match unsettled {
        None => Some(0.0),
        Some(i) if i + 1 < samples.len() => Some(samples[i + 1].t),
        Some(_) => None,
    };
    let peak_torque = samples.iter().fold(0.0f64, |m, s| m.max(s.u[0].abs()).max(s.u[1].abs()));
    Ok(Balance {
        controller: outcome.controller,
        initial_tilt: tilt(0),
        final_tilt: tilt(samples.len() - 1),
        settling_time,
        peak_torque,
        torque_limit: scenario.limit,
        termination: outcome.run.termination,
        duration,
    })
}

/// The unforced check of the demo.
#[derive(Clone, Debug, PartialEq)]
pub struct EnergyCheck {
    /// Length of the run, s.
    pub duration: f64,
    /// Initial tilt, rad.
    pub tilt: f64,
    /// Initial ν = (v, ω, α̇) (m/s, rad/s, rad/s).
    pub velocities: Vector3<f64>,
    /// `max |E(t) − E(0)| / max(|E(0)|, max K)` with `E = K + P` ([`wip_runtime::simulate::Run::relative_energy_drift`]).
    pub relative_drift: f64,
    /// `max ‖A(q) q̇‖` with `q̇ = S(q) ν` along the run (m/s).
    pub constraint_residual: f64,
    /// `max |h(t) − h(0)|` of the holonomic constraint `h = θ − r/d (θ_r − θ_l)` (rad), which
    /// the rolling constraints make constant.
    pub holonomic_drift: f64,
    /// Why the run ended.
    pub termination: Termination,
    /// Accepted integrator steps.
    pub steps: usize,
}

/// Ten seconds of the full WIP without inputs from α = 3°, v = 0.5 m/s, ω = 0.4 rad/s, with
/// Dopri5 at rtol = atol = 1e-12. Nothing holds it up: it falls and swings through (the model
/// has no ground under the body), a hard test of energy conservation.
///
/// # Errors
/// [`CliError::Failed`] if the run cannot start.
pub fn energy_check() -> Result<EnergyCheck, CliError> {
    let model = FullWip::default();
    let (r, d) = (model.r, model.d);
    let plant = ConstrainedPlant::<FullWip, 6, 3, 3, 4>::new(model.clone());
    let mut q0 = Vector6::zeros();
    q0[3] = 3f64.to_radians();
    let v0 = Vector3::new(0.5, 0.4, 0.0);
    let holonomic = |q: &SVector<f64, 6>| q[2] - r / d * (q[4] - q[5]);
    let h0 = holonomic(&q0);
    let channels = |_t: f64, q: &Vector6<f64>, v: &Vector3<f64>, _u: &SVector<f64, 4>| {
        let qd = model.null_space_basis(q) * v;
        [(model.constraint_matrix(q) * qd).norm(), holonomic(q) - h0]
    };
    let duration = 10.0;
    let run = Simulation::new(&plant, q0, v0)
        .until(duration)
        .channels(&channels)
        .run(&mut Dopri5::new(1e-12, 1e-12))
        .map_err(|e| CliError::failed(format!("the energy check cannot start: {e}")))?;
    Ok(EnergyCheck {
        duration,
        tilt: q0[3],
        velocities: v0,
        relative_drift: run.relative_energy_drift(),
        constraint_residual: run.max_abs_channel(0),
        holonomic_drift: run.max_abs_channel(1),
        termination: run.termination,
        steps: run.stats.steps,
    })
}

/// The verification status.
#[derive(Clone, Debug, PartialEq)]
pub struct Verification {
    /// The chapter report's summary line.
    pub chapter_summary: String,
    /// How many of the chapter comparisons differ without explanation.
    pub unexplained: usize,
    /// Every registered model's generated dynamics against the reference.
    pub agreements: Vec<(&'static str, Agreement)>,
}

impl Verification {
    /// The model whose generated dynamics are furthest from the reference, and the distance.
    pub fn worst(&self) -> Option<(&'static str, f64)> {
        self.agreements
            .iter()
            .map(|(name, a)| (*name, a.worst()))
            .max_by(|a, b| a.1.total_cmp(&b.1))
    }
}

/// The chapter report on `chapter_samples` samples and the reference comparison of every model
/// on `reference_samples` states.
pub fn verification(chapter_samples: usize, reference_samples: usize) -> Verification {
    let lines = chapter_report(chapter_samples);
    let text = render(&lines);
    let chapter_summary = text.lines().rev().find(|l| !l.trim().is_empty()).unwrap_or("").into();
    Verification {
        chapter_summary,
        unexplained: lines.iter().filter(|l| l.verdict == Verdict::Unexplained).count(),
        agreements: MODELS.iter().map(|e| (e.name, (e.agreement)(reference_samples))).collect(),
    }
}

/// Runs the demo and returns its text.
///
/// # Errors
/// [`CliError`] if a run cannot start; the caller prints the text so far either way.
pub fn demo() -> Result<String, CliError> {
    let mut out = String::new();
    let b = balance(10.0, 5.0)?;
    let _ = writeln!(
        out,
        "wip: the full wheeled inverted pendulum (FullWip, q = (x, y, θ, α, θ_r, θ_l), ν = (v, ω, α̇))\n\n\
         Balancing from a {:.0}° tilt, {} s, Dopri5 (rtol = atol = 1e-9)\n  \
         controller: {}",
        b.initial_tilt, b.duration, b.controller
    );
    let _ = writeln!(
        out,
        "  tilt α: {:.2}° at t = 0 → {:.5}° at t = {} s",
        b.initial_tilt, b.final_tilt, b.duration
    );
    match b.settling_time {
        Some(t) => {
            let _ = writeln!(
                out,
                "  settling time (|α| < {SETTLED_TILT_DEGREES}° from then on): {t:.2} s"
            );
        }
        None => {
            let _ = writeln!(
                out,
                "  did not settle to |α| < {SETTLED_TILT_DEGREES}° ({:?})",
                b.termination
            );
        }
    }
    let _ = writeln!(
        out,
        "  peak wheel torque: {:.3} N·m (limit {} N·m)\n",
        b.peak_torque, b.torque_limit
    );
    let e = energy_check()?;
    let _ = writeln!(
        out,
        "Unforced check, {} s, Dopri5 (rtol = atol = 1e-12), from α = {:.0}°, v = {} m/s, ω = {} rad/s \
         ({} steps; it falls and swings through)\n  \
         relative energy drift of K + P: {:.2e}\n  \
         constraint residual max ‖A(q) q̇‖: {:.2e} m/s\n  \
         holonomic constraint θ − r/d (θ_r − θ_l): drift {:.2e} rad\n",
        e.duration,
        e.tilt.to_degrees(),
        e.velocities[0],
        e.velocities[1],
        e.steps,
        e.relative_drift,
        e.constraint_residual,
        e.holonomic_drift
    );
    let v = verification(200, 10);
    let _ = writeln!(out, "Verification\n  chapter report (`wip verify`): {}", v.chapter_summary);
    if let Some((name, worst)) = v.worst() {
        let mass = v.agreements.iter().fold(0.0f64, |m, (_, a)| m.max(a.mass_matrix));
        let bias = v.agreements.iter().fold(0.0f64, |m, (_, a)| m.max(a.bias));
        let _ = writeln!(
            out,
            "  generated vs reference (CRBA, RNEA), {} models × 10 states: worst relative error \
             M {mass:.1e}, C q̇ + G {bias:.1e} (worst model {name}, {worst:.1e})",
            v.agreements.len()
        );
    }
    let _ =
        writeln!(out, "\nMore: `wip list`, `wip simulate --help`, `wip equations`, `wip verify`");
    Ok(out)
}
