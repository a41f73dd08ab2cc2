//! The identification experiment of `wip identify` (issue 7, part 3): the planar WIP balanced by
//! LQR under a multisine torque, its base parameters estimated by least squares from noisy
//! samples, checked against the model's own values; and the unit tests of the helpers of
//! `wip_models::identify` (models/src/identify.rs): its input matrix, excitation, noise and units.

use wip_models::identify::{
    estimate, excitation, identify, input_matrix, unit, Experiment, Gaussian, IdentifyError,
    Measurement, Noise, BASE_PARAMETERS, MAX_SAMPLES, STANDARD_PARAMETERS,
};
use wip_models::PlanarWip;
use wip_runtime::nalgebra::{SVector, Vector1, Vector2};
use wip_runtime::simulate::InputMap;
use wip_runtime::{Error, Model, Regressor};

type Parameters = SVector<f64, BASE_PARAMETERS>;

/// The truth the tests compare with is the chapter's inertia (eq. 3.78): the translating mass
/// m_11 = M + 2M_w + m + 2I_w/r², the m l of m_12 = m l cos α and m_22 = m l² + I_M, and zero for
/// the first moments of the symmetric wheels and of a body centred over the axle.
#[test]
fn the_truth_is_the_chapter_inertia() {
    let p = PlanarWip::default();
    let truth = p.base_parameters::<f64>();
    let expected = [p.m_p + 2.0 * p.m_w + 2.0 * p.i_w / (p.r * p.r) + p.m, p.m * p.l];
    assert!((truth[0] - expected[0]).abs() < 1e-14 && (truth[4] - expected[1]).abs() < 1e-14);
    assert!((truth[5] - (p.m * p.l * p.l + p.i_m)).abs() < 1e-14);
    assert_eq!([truth[1], truth[2], truth[3]], [0.0; 3]);
    let m = p.mass_matrix(&Vector2::new(0.0, 0.0));
    assert!((m[(0, 0)] - truth[0]).abs() < 1e-14 && (m[(1, 1)] - truth[5]).abs() < 1e-14);
}

/// Without noise the samples satisfy `Y_b P_b = B u` to rounding (q̈ comes from the forward
/// dynamics at each sample), so least squares returns the truth: tolerance 1e-8 relative for the
/// three non-zero base parameters and 1e-10 kg·m absolute for the three zero first moments. The
/// experiment excites every parameter: condition number finite and below 1e3.
#[test]
fn noise_free_samples_give_the_base_parameters_to_rounding() {
    let id = identify(&Experiment { noise: Noise::NONE, ..Experiment::default() }).unwrap();
    for p in &id.parameters {
        match p.relative_error() {
            Some(relative) => assert!(relative < 1e-8, "{}: relative error {relative:e}", p.name),
            None => assert!(p.error().abs() < 1e-10, "{}: error {:e}", p.name, p.error()),
        }
    }
    let cond = id.estimate.condition_number;
    assert!(cond.is_finite() && (1.0..1e3).contains(&cond), "condition number {cond:e}");
    assert!(id.estimate.residual_rms.amax() < 1e-10, "{:?}", id.estimate.residual_rms);
    assert_eq!(id.estimate.samples, 1000);
    // The robot balanced throughout, within the planar WIP's 2 N·m torque limit.
    assert!(id.max_tilt < 10f64.to_radians() && id.peak_torque < 2.0, "{id:?}");
}

/// With the default noise (σ_u = 0.02 N·m on the torque, σ_a = 0.01 on each acceleration), every
/// estimate is within 4 of its standard errors of the truth, and the experiment is informative:
/// each standard error is below 1 % of the parameter (non-zero ones) or 1e-3 kg·m (zero ones).
#[test]
fn noisy_estimates_lie_within_four_standard_errors() {
    let id = identify(&Experiment::default()).unwrap();
    for p in &id.parameters {
        assert!(p.standardized_error() < 4.0, "{}: {p:?}", p.name);
        let scale = if p.truth == 0.0 { 0.1 } else { p.truth.abs() };
        assert!(p.standard_error < 0.01 * scale, "{}: {p:?}", p.name);
    }
    // The residual is the noise: σ_u / r on the x equation, σ_u on the α equation, plus the
    // acceleration noise through M (at most ‖M‖ σ_a ≈ 0.07 N), so within these bounds.
    let rms = id.estimate.residual_rms;
    assert!((0.24..0.28).contains(&rms[0]), "x equation residual {} N", rms[0]);
    assert!((0.02..0.03).contains(&rms[1]), "α equation residual {} N·m", rms[1]);
}

/// The reported standard errors describe the spread of the estimates: over 40 seeds on one run,
/// each parameter's sample standard deviation is within [0.7, 1.4] of the mean reported standard
/// error (the standard deviation of a 40-sample standard deviation is 11 %), and the mean estimate
/// is within one standard error of the truth (the errors-in-variables bias is below the noise).
#[test]
fn standard_errors_match_the_spread_over_seeds() {
    let experiment = Experiment::default();
    let recording = experiment.record().unwrap();
    let truth = experiment.model.base_parameters::<f64>();
    let seeds = 40;
    let estimates: Vec<_> = (0..seeds)
        .map(|seed| {
            let measured = recording.measure(&experiment.noise, seed);
            estimate::<_, 2, STANDARD_PARAMETERS, BASE_PARAMETERS, 1>(
                &experiment.model,
                &recording.input,
                &measured,
            )
            .unwrap()
        })
        .collect();
    let n = seeds as f64;
    let mean: Parameters = estimates.iter().map(|e| e.parameters).sum::<Parameters>() / n;
    let reported: Parameters = estimates.iter().map(|e| e.standard_errors).sum::<Parameters>() / n;
    let spread =
        (estimates.iter().map(|e| (e.parameters - mean).map(|x| x * x)).sum::<Parameters>()
            / (n - 1.0))
            .map(f64::sqrt);
    for i in 0..BASE_PARAMETERS {
        let ratio = spread[i] / reported[i];
        assert!((0.7..1.4).contains(&ratio), "parameter {i}: spread / standard error {ratio}");
        let bias = (mean[i] - truth[i]) / reported[i];
        assert!(bias.abs() < 1.0, "parameter {i}: mean error {bias} standard errors");
    }
}

/// Sixteen times the samples over the same 10 s: the standard errors shrink by √16 = 4 (within
/// 20 %), and so does the error, measured in the sparse run's standard errors, by more than 2
/// (its expected ratio is 4; the errors-in-variables bias, 0.6 standard errors at 4000 samples,
/// keeps it from shrinking further).
#[test]
fn errors_shrink_as_samples_grow() {
    let run = |samples| identify(&Experiment { samples, ..Experiment::default() }).unwrap();
    let (sparse, dense) = (run(250), run(4000));
    let mut norms = [0.0f64; 2];
    for (p, q) in sparse.parameters.iter().zip(&dense.parameters) {
        let ratio = p.standard_error / q.standard_error;
        assert!((3.2..4.8).contains(&ratio), "{}: standard errors shrink by {ratio}", p.name);
        norms[0] += (p.error() / p.standard_error).powi(2);
        norms[1] += (q.error() / p.standard_error).powi(2);
    }
    let shrink = (norms[0] / norms[1]).sqrt();
    assert!(shrink > 2.0, "the error shrinks by {shrink} only");
}

/// Settings outside their domain are `Err(InvalidArgument)` naming the setting, never a panic;
/// so are non-finite samples; no excitation is `NotExciting`, too much makes the robot fall.
#[test]
fn bad_settings_are_errors() {
    let base = Experiment { samples: 100, duration: 1.0, ..Experiment::default() };
    let invalid = |experiment: Experiment, field: &str| match identify(&experiment) {
        Err(IdentifyError::Runtime(Error::InvalidArgument { what, .. })) => {
            assert_eq!(what, field, "{experiment:?}")
        }
        other => panic!("{experiment:?}: expected an invalid `{field}`, got {other:?}"),
    };
    for duration in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        invalid(Experiment { duration, ..base.clone() }, "duration");
    }
    for samples in [0, 5, MAX_SAMPLES + 1] {
        invalid(Experiment { samples, ..base.clone() }, "samples");
    }
    for excitation in [-0.1, f64::NAN] {
        invalid(Experiment { excitation, ..base.clone() }, "excitation");
    }
    for torque in [-0.01, f64::NAN, f64::INFINITY] {
        invalid(
            Experiment { noise: Noise { torque, ..base.noise }, ..base.clone() },
            "torque noise",
        );
    }
    let noise = Noise { acceleration: -1.0, ..base.noise };
    invalid(Experiment { noise, ..base.clone() }, "acceleration noise");

    match identify(&Experiment { excitation: 0.0, ..base.clone() }) {
        Err(e @ IdentifyError::NotExciting { condition_number }) => {
            assert!(condition_number > 1e12, "{condition_number}");
            assert!(e.is_invalid_input());
            assert!(e.to_string().contains("raise the excitation"), "{e}");
        }
        other => panic!("at rest nothing is excited: {other:?}"),
    }
    match identify(&Experiment { excitation: 20.0, ..base.clone() }) {
        Err(e @ IdentifyError::Fell { t }) => {
            assert!(t > 0.0 && t < 1.0, "fell at {t}");
            assert!(!e.is_invalid_input());
        }
        other => panic!("20 N·m RMS topples the robot: {other:?}"),
    }

    let model = PlanarWip::default();
    let b = wip_models::identify::input_matrix(&model);
    let sample = Measurement {
        t: 0.1,
        q: Vector2::new(0.0, 0.1),
        qd: Vector2::zeros(),
        qdd: Vector2::new(1.0, f64::NAN),
        u: Vector1::new(0.5),
    };
    let estimate = |samples: &[Measurement<2, 1>]| {
        estimate::<_, 2, STANDARD_PARAMETERS, BASE_PARAMETERS, 1>(&model, &b, samples)
    };
    assert_eq!(
        estimate(&[sample; 10]),
        Err(IdentifyError::Runtime(Error::NonFinite { input: "qdd", index: 1 }))
    );
    let three = [Measurement { qdd: Vector2::zeros(), ..sample }; 3];
    assert!(matches!(
        estimate(&three),
        Err(IdentifyError::Runtime(Error::InvalidArgument { what: "samples", .. }))
    ));
}

/// The excitation is a zero-mean multisine: its mean over a long window is near zero and it is
/// bounded by the sum of its amplitudes, √(2n) RMS for n = 6 components.
#[test]
fn excitation_is_a_bounded_zero_mean_multisine() {
    let (dt, n) = (1e-3, 200_000);
    let values: Vec<f64> = (0..n).map(|i| excitation(1.0, i as f64 * dt)).collect();
    let mean = values.iter().sum::<f64>() / n as f64;
    assert!(mean.abs() < 0.02, "mean {mean}");
    let peak = values.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(peak < 12f64.sqrt() && peak > 1.0, "peak {peak}");
    assert_eq!(excitation(0.0, 1.3), 0.0);
}

// The unit tests of `wip_models::identify`'s helpers (formerly in models/src/identify.rs).

/// The experiment's B is the registry's, so `wip identify` drives the robot that
/// `wip simulate -m planar-wip` does.
#[test]
fn input_matrix_is_the_registry_one() {
    let model = PlanarWip { r: 0.1, ..PlanarWip::default() };
    let scenario = wip_models::cli::registry::planar_wip(model.clone());
    for q in [Vector2::zeros(), Vector2::new(0.7, -1.3), Vector2::new(-2.0, 2.9)] {
        assert_eq!(input_matrix(&model), scenario.plant.input.input_matrix(&q));
    }
}

/// The multisine's RMS over many periods of its slowest component is the one asked for.
#[test]
fn excitation_has_the_requested_rms() {
    let (dt, n) = (1e-3, 400_000);
    let mean_square =
        (0..n).map(|i| excitation(0.5, i as f64 * dt).powi(2)).sum::<f64>() / n as f64;
    assert!((mean_square.sqrt() - 0.5).abs() < 5e-3, "RMS {}", mean_square.sqrt());
}

/// Box–Muller over SplitMix64: mean 0 and variance 1 to within 4 standard errors of each
/// over 10⁵ draws, and the same seed gives the same draws.
#[test]
fn gaussian_is_standard_normal_and_seeded() {
    let n = 100_000;
    let mut g = Gaussian::new(7);
    let draws: Vec<f64> = (0..n).map(|_| g.sample()).collect();
    let mean = draws.iter().sum::<f64>() / n as f64;
    let variance = draws.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    assert!(mean.abs() < 4.0 / (n as f64).sqrt(), "mean {mean}");
    assert!((variance - 1.0).abs() < 4.0 * (2.0 / n as f64).sqrt(), "variance {variance}");
    let mut again = Gaussian::new(7);
    assert!(draws[..10].iter().all(|&x| x == again.sample()));
}

#[test]
fn units_follow_the_leading_standard_parameter() {
    assert_eq!(unit("platform.m + wheels.m + (1/r^2)*wheels.I_yy + pendulum.m"), "kg");
    assert_eq!(unit("wheels.mc_x"), "kg·m");
    assert_eq!(unit("pendulum.I_yy"), "kg·m²");
    assert_eq!(unit("upper.mc_x + (l1)*fore.m"), "kg·m");
}
