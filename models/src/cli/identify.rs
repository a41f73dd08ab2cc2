//! `wip identify`: the planar WIP's base parameters identified from a simulated, noisy
//! experiment ([`crate::identify`]), as a table against the truth.

use std::fmt::Write as _;

use super::error::CliError;
use super::IdentifyArgs;
use crate::identify::{
    identify, Experiment, Identification, IdentifyError, Noise, EXCITATION_FREQUENCIES,
    LQR_WEIGHTS, TOLERANCE,
};

/// Runs the experiment the arguments describe and returns the report.
///
/// # Errors
/// [`CliError::Input`] for settings the experiment cannot use (including an excitation too weak
/// to excite every parameter); [`CliError::Failed`] if the robot falls or the run fails.
pub fn run(args: &IdentifyArgs) -> Result<String, CliError> {
    let experiment = Experiment {
        duration: args.duration,
        samples: args.samples,
        excitation: args.excitation,
        noise: Noise { torque: args.noise, acceleration: args.acceleration_noise },
        seed: args.seed,
        ..Experiment::default()
    };
    match identify(&experiment) {
        Ok(identification) => Ok(report(&identification)),
        Err(e @ IdentifyError::Fell { .. }) => {
            Err(CliError::failed(format!("{e} (`--excitation {}`)", args.excitation)))
        }
        Err(e) if e.is_invalid_input() => Err(CliError::input(e.to_string())),
        Err(e) => Err(CliError::failed(e.to_string())),
    }
}

/// `x` with about five significant digits: fixed-point in [1e-3, 1e5), scientific otherwise.
// pub for the tests in models/tests/suite/cli_identify.rs
#[doc(hidden)]
pub fn significant(x: f64) -> String {
    let magnitude = x.abs();
    if magnitude == 0.0 {
        "0".into()
    } else if (1e-3..1e5).contains(&magnitude) {
        let decimals = (4 - magnitude.log10().floor() as i32).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.4e}")
    }
}

/// `x` as [`significant`] writes it, without trailing zeros: `10`, `0.02`, `1.5`.
// pub for the tests in models/tests/suite/cli_identify.rs
#[doc(hidden)]
pub fn short(x: f64) -> String {
    let text = significant(x);
    if text.contains('.') && !text.contains('e') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    }
}

/// The report: the experiment, the fit's figures and one line per base parameter.
pub fn report(id: &Identification) -> String {
    let e = &id.experiment;
    let fit = &id.estimate;
    let mut out = String::from(
        "wip identify: the planar WIP's base parameters (PlanarWip, q = (x, α)) by least squares \
         on a simulated experiment\n\n",
    );
    let (weights, r) = LQR_WEIGHTS;
    let weights: Vec<String> = weights.iter().map(|w| w.to_string()).collect();
    let frequencies: Vec<String> = EXCITATION_FREQUENCIES.iter().map(|f| f.to_string()).collect();
    let (x_min, x_max) = id.position_range;
    let _ = writeln!(
        out,
        "Experiment: {} s from upright at rest, Dopri5 (rtol = atol = {TOLERANCE:e})\n  \
         wheel torque u = LQR on (x, α, ẋ, α̇) (Q = diag({}), R = {r}) + a multisine of {} N·m \
         RMS\n  at {} Hz (Schroeder phases), acting through B = [1/r, −1]ᵀ\n  \
         motion: |α| ≤ {:.2}°, x from {:.3} to {:.3} m, peak |u| {:.3} N·m",
        short(e.duration),
        weights.join(", "),
        short(e.excitation),
        frequencies.join(", "),
        id.max_tilt.to_degrees(),
        x_min,
        x_max,
        id.peak_torque,
    );
    let _ = writeln!(
        out,
        "Measurements: {} samples, every {} ms; q and q̇ exact, q̈ from the forward dynamics at \
         each sample\n  noise (seed {}): σ = {} N·m on u, σ = {} m/s² and rad/s² on ẍ and α̈",
        fit.samples,
        short(e.duration / e.samples as f64 * 1e3),
        e.seed,
        short(e.noise.torque),
        short(e.noise.acceleration),
    );
    let _ = writeln!(
        out,
        "Least squares Y_b(q, q̇, q̈) P_b = B u: {} equations in {} base parameters, by SVD\n  \
         condition number of the stacked regressor: {:.3e}\n  \
         RMS residual: {} N (x equation), {} N·m (α equation)\n  \
         standard errors from the residual, one cluster per sample (sandwich estimator)\n",
        2 * fit.samples,
        id.parameters.len(),
        fit.condition_number,
        significant(fit.residual_rms[0]),
        significant(fit.residual_rms[1]),
    );
    let width = id.parameters.iter().map(|p| p.name.len()).max().unwrap_or(0);
    let _ = writeln!(
        out,
        "{:<width$}  {:<6} {:>10} {:>12} {:>11} {:>10} {:>11} {:>9}",
        "base parameter",
        "unit",
        "true",
        "estimate",
        "error",
        "rel. error",
        "std. error",
        "|err|/se"
    );
    for p in &id.parameters {
        let relative = p.relative_error().map_or("–".into(), |x| format!("{x:.2e}"));
        let _ = writeln!(
            out,
            "{:<width$}  {:<6} {:>10} {:>12} {:>11.2e} {:>10} {:>11.2e} {:>9.2}",
            p.name,
            p.unit,
            significant(p.truth),
            significant(p.estimate),
            p.error(),
            relative,
            p.standard_error,
            p.standardized_error(),
        );
    }
    let worst_z = id.parameters.iter().map(|p| p.standardized_error()).fold(0.0, f64::max);
    let worst_relative =
        id.parameters.iter().filter_map(|p| p.relative_error()).fold(0.0, f64::max);
    // Without noise the residual is rounding error, which is not random: standard errors from
    // it mean nothing.
    let summary = if e.noise == Noise::NONE {
        "\nwithout noise the estimate is exact to rounding".to_string()
    } else {
        format!("\nevery estimate within {worst_z:.2} standard errors of the truth")
    };
    let _ = writeln!(
        out,
        "{summary}; largest relative error {worst_relative:.2e} (of the parameters that are not \
         zero)"
    );
    out
}
