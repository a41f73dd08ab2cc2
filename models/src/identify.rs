//! Identification of the planar WIP's base parameters from a simulated experiment (issue 7, part
//! 3): the linear-in-parameters form `Y_b(q, q̇, q̈) P_b = B u` (chapter Property 3.13, with the
//! macro's base parameters) solved by least squares on noisy measurements.
//!
//! The experiment ([`Experiment`], run by [`identify`]):
//!
//! 1. **Input.** [`PlanarWip`] from upright at rest, driven by the total wheel torque u (N·m)
//!    through `B = [1/r, −1]ᵀ` (the motors sit between wheels and body: [`input_matrix`]). The
//!    torque is the LQR about upright (the `wip simulate -m planar-wip` design) plus a multisine
//!    e(t) ([`excitation`]): the feedback keeps the robot balancing, the multisine keeps every
//!    base parameter's column of the regressor moving — the tilt and its acceleration for the
//!    body, the translation for the total mass and, because x/r turns the wheels, the wheel
//!    angle for the wheels' first moments.
//! 2. **Samples.** K instants `t_k = k T / K`, k = 1…K, of a Dopri5 run at rtol = atol = 1e-10.
//!    At each, q and q̇ from the integrator, u the command the plant received, and q̈ from the
//!    plant's forward dynamics `M(q)⁻¹ (B u − C q̇ − G)` at that state ([`Recording`]). Not by
//!    differentiating q̇: a finite difference or a filter would add a deterministic error (lag,
//!    truncation of order Δt²) that is not the measurement noise under study, and the noise-free
//!    experiment could then not check the regressor to rounding.
//! 3. **Noise** ([`Noise`], [`Recording::measure`]): seeded Gaussian noise of standard deviation
//!    σ_u on u (a motor-current torque estimate) and σ_a on each component of q̈ (an
//!    accelerometer, or a differentiated encoder signal); q and q̇ are left exact (encoder-grade).
//! 4. **Least squares** ([`estimate`]): the K samples give 2K equations `Y_b(q, q̇, q̈̃) P_b = B ũ`
//!    in the 6 base parameters, solved by SVD (no normal equations), with standard errors from
//!    the residual that allow for the two equations of a sample sharing its noise.
//!
//! Noise on q̈ enters the regressor itself (errors in variables), which biases least squares
//! towards smaller inertial parameters. The bias grows as σ_a², falls as the excitation's power
//! grows and, unlike the standard errors, does not shrink with more samples. Measured over 40
//! seeds: at the defaults (σ_a = 0.01, a 1 N·m RMS multisine) it is a quarter of a standard
//! error at K = 1000 and 0.6 of one at K = 4000; at σ_a = 0.05 it is 3.7 standard errors at
//! K = 1000. Instrumental variables remove it (Janot, Vandanjon & Gautier, IEEE TCST 22, 2014);
//! here the experiment is designed so that it stays below the noise.

use std::f64::consts::{FRAC_PI_2, PI};
use std::fmt;

use wip_rng::Rng;
use wip_runtime::control::lqr;
use wip_runtime::linearize::linearize;
use wip_runtime::nalgebra::{
    DMatrix, DVector, Matrix1, Matrix2x1, Matrix4, SMatrix, SVector, Vector1, Vector2, Vector4,
};
use wip_runtime::simulate::{
    stack_state, Dopri5, Plant, Simulation, Termination, UnconstrainedPlant,
};
use wip_runtime::{Actuated, Error, Regressor};

use crate::PlanarWip;

/// Number of base parameters of [`PlanarWip`]: the total translating mass (with the wheels'
/// spin inertia reflected through r), the wheels' two first moments, the body's two first
/// moments and its pitch inertia about the axle.
pub const BASE_PARAMETERS: usize = 6;

/// Number of standard parameters of [`PlanarWip`] (ten per link, three links).
pub const STANDARD_PARAMETERS: usize = 30;

/// Most samples an experiment may ask for: the stacked regressor is 2K × 6 `f64`s, 96 MB at
/// this limit.
pub const MAX_SAMPLES: usize = 1_000_000;

/// Frequencies of the multisine, Hz: from a slow drift that rolls the wheels through several
/// radians to a fast component that the closed loop cannot follow, which excites the tilt
/// acceleration (the pitch inertia). In hundredths of a hertz they are distinct primes, so the
/// sum repeats only every 100 s.
pub const EXCITATION_FREQUENCIES: [f64; 6] = [0.13, 0.31, 0.67, 1.37, 2.83, 5.71];

/// The LQR weights on `(x, α, ẋ, α̇)` and the input, as `wip simulate -m planar-wip` uses.
pub const LQR_WEIGHTS: ([f64; 4], f64) = ([1.0, 100.0, 1.0, 1.0], 1.0);

/// Tolerance (rtol = atol) of the Dopri5 run.
pub const TOLERANCE: f64 = 1e-10;

/// Measurement noise: standard deviations of zero-mean Gaussian noise, independent across
/// samples and channels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Noise {
    /// On the measured wheel torque u, N·m.
    pub torque: f64,
    /// On each measured acceleration: ẍ in m/s², α̈ in rad/s².
    pub acceleration: f64,
}

impl Noise {
    /// No noise: the estimate is exact to rounding.
    pub const NONE: Noise = Noise { torque: 0.0, acceleration: 0.0 };
}

/// One identification experiment on the planar WIP (see the module's docs).
#[derive(Clone, Debug, PartialEq)]
pub struct Experiment {
    /// The robot, whose base parameters are the truth.
    pub model: PlanarWip,
    /// Length of the run T, s (> 0).
    pub duration: f64,
    /// Number of samples K, at `t_k = k T / K`, k = 1…K (6 ≤ K ≤ [`MAX_SAMPLES`]).
    pub samples: usize,
    /// RMS of the multisine added to the feedback torque, N·m (≥ 0; 0 leaves the robot at rest,
    /// which excites nothing).
    pub excitation: f64,
    /// The measurement noise.
    pub noise: Noise,
    /// Seed of the noise.
    pub seed: u64,
}

impl Default for Experiment {
    /// `PlanarWip::default()`, 10 s, 1000 samples (every 10 ms), a 1 N·m RMS multisine (peak
    /// torque 1.6 N·m, within the 2 N·m of `wip simulate -m planar-wip`; tilt within 8.5°),
    /// σ_u = 0.02 N·m, σ_a = 0.01 m/s² or rad/s², seed 1.
    fn default() -> Self {
        Experiment {
            model: PlanarWip::default(),
            duration: 10.0,
            samples: 1000,
            excitation: 1.0,
            noise: Noise { torque: 0.02, acceleration: 0.01 },
            seed: 1,
        }
    }
}

impl Experiment {
    /// Checks the settings.
    ///
    /// # Errors
    /// [`Error::InvalidArgument`] naming the field: a duration that is not positive and finite,
    /// fewer than [`BASE_PARAMETERS`] or more than [`MAX_SAMPLES`] samples, an excitation or a
    /// noise level that is negative or not finite.
    pub fn validate(&self) -> Result<(), Error> {
        let invalid = |what, reason| Err(Error::InvalidArgument { what, reason });
        if !(self.duration > 0.0 && self.duration.is_finite()) {
            return invalid("duration", "must be positive and finite");
        }
        if self.samples < BASE_PARAMETERS {
            return invalid("samples", "need at least 6, one per base parameter");
        }
        if self.samples > MAX_SAMPLES {
            return invalid("samples", "at most 1000000");
        }
        let non_negative = |x: f64| x >= 0.0 && x.is_finite();
        if !non_negative(self.excitation) {
            return invalid("excitation", "must be finite and at least 0");
        }
        if !non_negative(self.noise.torque) {
            return invalid("torque noise", "must be finite and at least 0");
        }
        if !non_negative(self.noise.acceleration) {
            return invalid("acceleration noise", "must be finite and at least 0");
        }
        Ok(())
    }

    /// Simulates the experiment and samples it, without noise.
    ///
    /// # Errors
    /// [`IdentifyError::Runtime`] for invalid settings ([`Experiment::validate`]) or a failure to
    /// design the LQR or start the run; [`IdentifyError::Fell`] if the tilt passes 90° (the
    /// excitation is too strong for the feedback); [`IdentifyError::Incomplete`] if the run ends
    /// early otherwise.
    pub fn record(&self) -> Result<Recording, IdentifyError> {
        self.validate()?;
        let b = input_matrix(&self.model);
        let plant = UnconstrainedPlant::new(self.model.clone(), b);
        let (zero, rest) = (Vector2::zeros(), Vector1::zeros());
        let upright = linearize::<_, 2, 2, 1, 4>(&plant, &zero, &zero, &rest)?;
        let (weights, r) = LQR_WEIGHTS;
        let gain = lqr(
            &upright.a,
            &upright.b,
            &Matrix4::from_diagonal(&Vector4::from(weights)),
            &Matrix1::new(r),
        )?
        .gain;
        let amplitude = self.excitation;
        let controller = move |t: f64, q: &Vector2<f64>, v: &Vector2<f64>| {
            gain * -stack_state::<2, 2, 4>(q, v) + Vector1::new(excitation(amplitude, t))
        };
        let fallen = |_t: f64, q: &Vector2<f64>, _v: &Vector2<f64>| q[1].abs() > FRAC_PI_2;
        let interval = self.duration / self.samples as f64;
        let run = Simulation::new(&plant, zero, zero)
            .until(self.duration)
            .record_every(interval)
            .controller(&controller)
            .stop_when("fell over", &fallen)
            .run(&mut Dopri5::new(TOLERANCE, TOLERANCE))?;
        match run.termination {
            Termination::Completed => {}
            Termination::Stopped { t, .. } => return Err(IdentifyError::Fell { t }),
            other => return Err(IdentifyError::Incomplete(other)),
        }
        let cache = plant.prepare::<f64>();
        // The driver records t = 0 and, when k T / K rounds below T, one more sample at T:
        // keep the K on the grid after the start.
        let measurements = run
            .samples
            .iter()
            .filter(|s| s.t > 0.0)
            .take(self.samples)
            .map(|s| {
                let qdd = plant.acceleration(&cache, s.t, &s.q, &s.v, &s.u, &Vector2::zeros())?;
                Ok(Measurement { t: s.t, q: s.q, qd: s.v, qdd, u: s.u })
            })
            .collect::<Result<Vec<_>, Error>>()?;
        if measurements.len() != self.samples {
            return Err(Error::DimensionMismatch {
                what: "samples recorded on the grid",
                expected: self.samples,
                found: measurements.len(),
            }
            .into());
        }
        Ok(Recording { input: b, measurements })
    }
}

/// The planar WIP's input matrix for the total wheel torque u (N·m), the one it derives from
/// its `#[input]`: the motors act between the wheels and the body, so u does virtual work on the
/// relative angle `x/r − α` and `τ = B u` with `B = [1/r, −1]ᵀ`, the same at every q (the
/// `wip list` entry for `planar-wip`).
pub fn input_matrix(model: &PlanarWip) -> Matrix2x1<f64> {
    model.input_matrix(&Vector2::zeros())
}

/// The multisine `e(t) = a Σ_k sin(2π f_k t + φ_k)` (N·m) over [`EXCITATION_FREQUENCIES`],
/// `a = rms √(2/n)` so that its RMS is `rms`, with Schroeder's phases `φ_k = −π k (k − 1) / n`
/// (k = 1…n; Schroeder, IEEE Trans. Inf. Theory 16, 1970), which spread the components' peaks:
/// the largest |e| in the first 10 s is 2.9 RMS, against 3.3 with equal phases (and at most
/// n a = √(2n) RMS = 3.46 RMS for any phases).
pub fn excitation(rms: f64, t: f64) -> f64 {
    let n = EXCITATION_FREQUENCIES.len() as f64;
    let a = rms * (2.0 / n).sqrt();
    EXCITATION_FREQUENCIES
        .iter()
        .enumerate()
        .map(|(i, f)| {
            let k = (i + 1) as f64;
            a * (2.0 * PI * f * t - PI * k * (k - 1.0) / n).sin()
        })
        .sum()
}

/// One sample of an experiment: `M(q) q̈ + C(q, q̇) q̇ + G(q) = B u` holds for the true values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measurement<const N: usize, const NU: usize> {
    /// Time, s.
    pub t: f64,
    /// Configuration q (m or rad per coordinate).
    pub q: SVector<f64, N>,
    /// Velocities q̇.
    pub qd: SVector<f64, N>,
    /// Accelerations q̈.
    pub qdd: SVector<f64, N>,
    /// Inputs u (N·m or N).
    pub u: SVector<f64, NU>,
}

/// The noise-free samples of a run of the planar WIP, and its input matrix.
#[derive(Clone, Debug, PartialEq)]
pub struct Recording {
    /// B, 2 × 1 ([`input_matrix`]).
    pub input: Matrix2x1<f64>,
    /// The K samples, in time order.
    pub measurements: Vec<Measurement<2, 1>>,
}

impl Recording {
    /// The samples as measured: each q̈ component plus `noise.acceleration` times a standard
    /// normal draw, u plus `noise.torque` times one, in that order per sample, from
    /// [`Gaussian::new`]`(seed)`; t, q and q̇ unchanged.
    pub fn measure(&self, noise: &Noise, seed: u64) -> Vec<Measurement<2, 1>> {
        let mut normal = Gaussian::new(seed);
        self.measurements
            .iter()
            .map(|m| {
                let qdd = m.qdd + Vector2::from_fn(|_, _| noise.acceleration * normal.sample());
                let u = m.u + Vector1::new(noise.torque * normal.sample());
                Measurement { qdd, u, ..*m }
            })
            .collect()
    }

    /// The largest tilt `|α|` over the samples, rad.
    pub fn max_tilt(&self) -> f64 {
        self.measurements.iter().fold(0.0, |m, s| m.max(s.q[1].abs()))
    }

    /// The range of the forward position x over the samples, m.
    pub fn position_range(&self) -> (f64, f64) {
        self.measurements.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), s| {
            (lo.min(s.q[0]), hi.max(s.q[0]))
        })
    }

    /// The largest `|u|` over the samples, N·m.
    pub fn peak_torque(&self) -> f64 {
        self.measurements.iter().fold(0.0, |m, s| m.max(s.u[0].abs()))
    }
}

/// Seeded standard normal draws: the Box–Muller transform (Box & Muller, Ann. Math. Stat. 29,
/// 1958) over the workspace's seeded generator (`wip_rng::Rng`, SplitMix64), so an experiment is
/// reproducible without a `rand` crate.
#[derive(Clone, Debug)]
pub struct Gaussian {
    uniform: Rng,
    spare: Option<f64>,
}

impl Gaussian {
    /// A source seeded with `seed`.
    pub fn new(seed: u64) -> Gaussian {
        Gaussian { uniform: Rng::new(seed), spare: None }
    }

    /// Uniform in (0, 1], so that its logarithm is finite.
    fn unit(&mut self) -> f64 {
        ((self.uniform.next_u64() >> 11) + 1) as f64 / (1u64 << 53) as f64
    }

    /// The next draw from N(0, 1).
    pub fn sample(&mut self) -> f64 {
        if let Some(x) = self.spare.take() {
            return x;
        }
        let radius = (-2.0 * self.unit().ln()).sqrt();
        let (sin, cos) = (2.0 * PI * self.unit()).sin_cos();
        self.spare = Some(radius * sin);
        radius * cos
    }
}

/// A least-squares estimate of `NB` base parameters from the `N` equations of each sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate<const N: usize, const NB: usize> {
    /// The estimated base parameters P̂_b (units of each base parameter).
    pub parameters: SVector<f64, NB>,
    /// Their standard errors from the residual, robust to the correlation between a sample's
    /// equations ([`estimate`]).
    pub standard_errors: SVector<f64, NB>,
    /// `σ_max / σ_min` of the stacked regressor W (NK × NB).
    pub condition_number: f64,
    /// Number of samples K.
    pub samples: usize,
    /// RMS over the samples of each equation's residual `(B u − Y_b P̂_b)_i`, in the units of the
    /// generalized force of coordinate i (N for x, N·m for α).
    pub residual_rms: SVector<f64, N>,
}

/// Least squares for the base parameters of `model` from `measurements`: the equations
/// `Y_b(q, q̇, q̈) P_b = B u` of every sample (N each), with B the `N × NU` input matrix,
/// stacked into `W P_b = y` and solved by the SVD `W = U S Vᵀ`, `P̂_b = V S⁻¹ Uᵀ y`.
///
/// Standard errors: the equations of one sample share its torque noise (through B) and mix its
/// acceleration noise through M(q), so they are correlated and of different sizes, and the
/// textbook `σ̂² (WᵀW)⁻¹` does not describe the estimates' spread: over 40 seeds of the default
/// experiment the spread is 0.15 to 1.5 times what it predicts, parameter by parameter. The
/// sandwich estimator with one cluster per sample (White, Econometrica 48, 1980; Liang & Zeger,
/// Biometrika 73, 1986), 0.85 to 1.1 times there, does not assume either:
/// `cov P̂_b = c V S⁻¹ (Σ_k g_k g_kᵀ) S⁻¹ Vᵀ`, `g_k = U_kᵀ r_k` with `U_k` the sample's N rows
/// of U and `r_k` its residuals, `c = K/(K − 1) · (NK − 1)/(NK − NB)` the small-sample factor.
/// Weighting the equations by an estimated residual covariance instead (generalized least
/// squares) would lean on the unactuated equation, which holds no torque noise but all of the
/// acceleration noise in its regressor, and so amplify the errors-in-variables bias (fivefold
/// at the defaults).
///
/// # Errors
/// [`Error::InvalidArgument`] with fewer equations than base parameters plus one (the residual
/// must leave a degree of freedom for the standard errors); [`Error::NonFinite`] if a sample
/// holds NaN or an infinity; [`IdentifyError::NotExciting`] if the stacked regressor is
/// rank-deficient to working precision (`σ_min ≤ 1e-12 σ_max`: the motion does not excite
/// every base parameter).
pub fn estimate<M, const N: usize, const NP: usize, const NB: usize, const NU: usize>(
    model: &M,
    input: &SMatrix<f64, N, NU>,
    measurements: &[Measurement<N, NU>],
) -> Result<Estimate<N, NB>, IdentifyError>
where
    M: Regressor<N, NP, NB>,
{
    let samples = measurements.len();
    let rows = samples * N;
    if rows <= NB {
        return Err(Error::InvalidArgument {
            what: "samples",
            reason: "need more equations than base parameters",
        }
        .into());
    }
    let non_finite = |input: &'static str, x: &[f64]| {
        x.iter().position(|e| !e.is_finite()).map(|index| Error::NonFinite { input, index })
    };
    for m in measurements {
        let defect = non_finite("t", &[m.t])
            .or_else(|| non_finite("q", m.q.as_slice()))
            .or_else(|| non_finite("qd", m.qd.as_slice()))
            .or_else(|| non_finite("qdd", m.qdd.as_slice()))
            .or_else(|| non_finite("u", m.u.as_slice()));
        if let Some(error) = defect {
            return Err(error.into());
        }
    }
    let constants = model.constants::<f64>();
    let mut w = DMatrix::<f64>::zeros(rows, NB);
    let mut y = DVector::<f64>::zeros(rows);
    for (k, m) in measurements.iter().enumerate() {
        let yb = M::base_regressor_with(&constants, &m.q, &m.qd, &m.qdd);
        w.view_mut((k * N, 0), (N, NB)).copy_from(&yb);
        y.rows_mut(k * N, N).copy_from(&(input * m.u));
    }

    let svd = w.clone().svd(true, true);
    let s = &svd.singular_values;
    let condition_number = s.max() / s.min();
    let not_exciting = IdentifyError::NotExciting { condition_number };
    // Written so that NaN singular values (an overflowing regressor) also fail.
    let excited = s.min() > 1e-12 * s.max();
    if !excited {
        return Err(not_exciting);
    }
    let (Some(u), Some(v_t)) = (&svd.u, &svd.v_t) else {
        return Err(not_exciting);
    };
    let coefficients = DVector::from_fn(NB, |j, _| u.column(j).dot(&y) / s[j]);
    let parameters = v_t.transpose() * coefficients;
    let residual = &y - &w * &parameters;

    // V S⁻¹, so that cov = (V S⁻¹) meat (V S⁻¹)ᵀ.
    let vs = DMatrix::from_fn(NB, NB, |i, j| v_t[(j, i)] / s[j]);
    let mut meat = DMatrix::<f64>::zeros(NB, NB);
    for k in 0..samples {
        let g = u.rows(k * N, N).transpose() * residual.rows(k * N, N);
        meat += &g * g.transpose();
    }
    let (nk, nb) = (rows as f64, NB as f64);
    let correction = samples as f64 / (samples as f64 - 1.0).max(1.0) * (nk - 1.0) / (nk - nb);
    let covariance = &vs * meat * vs.transpose() * correction;

    Ok(Estimate {
        parameters: SVector::from_iterator(parameters.iter().copied()),
        standard_errors: SVector::from_fn(|i, _| covariance[(i, i)].max(0.0).sqrt()),
        condition_number,
        samples,
        residual_rms: SVector::from_fn(|i, _| {
            let sum: f64 = (0..samples).map(|k| residual[k * N + i].powi(2)).sum();
            (sum / samples as f64).sqrt()
        }),
    })
}

/// One base parameter: its name (a combination of standard parameters, as the macro reports
/// it), unit, true value, estimate and standard error.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParameterEstimate {
    /// The base parameter as the macro names it, e.g. `pendulum.I_yy`.
    pub name: &'static str,
    /// Its unit: kg, kg·m or kg·m².
    pub unit: &'static str,
    /// The value from the model's fields.
    pub truth: f64,
    /// The least-squares estimate.
    pub estimate: f64,
    /// The estimate's standard error.
    pub standard_error: f64,
}

impl ParameterEstimate {
    /// `estimate − truth`.
    pub fn error(&self) -> f64 {
        self.estimate - self.truth
    }

    /// `|estimate − truth| / |truth|`; `None` for a parameter whose true value is zero (a
    /// symmetric wheel's first moments, a body centred over the axle).
    pub fn relative_error(&self) -> Option<f64> {
        (self.truth != 0.0).then(|| self.error().abs() / self.truth.abs())
    }

    /// `|estimate − truth| / standard error`: of order 1 when the standard error is right.
    pub fn standardized_error(&self) -> f64 {
        self.error().abs() / self.standard_error
    }
}

/// The outcome of [`identify`].
#[derive(Clone, Debug, PartialEq)]
pub struct Identification {
    /// The experiment that was run.
    pub experiment: Experiment,
    /// Each base parameter's truth, estimate and standard error, in the macro's order.
    pub parameters: [ParameterEstimate; BASE_PARAMETERS],
    /// The least-squares fit.
    pub estimate: Estimate<2, BASE_PARAMETERS>,
    /// The largest tilt |α| of the run, rad.
    pub max_tilt: f64,
    /// The range of x over the run, m.
    pub position_range: (f64, f64),
    /// The largest true |u| over the samples, N·m.
    pub peak_torque: f64,
}

/// Runs `experiment`: simulate, sample, add the noise, estimate, compare with the truth.
///
/// # Errors
/// As [`Experiment::record`] and [`estimate`].
pub fn identify(experiment: &Experiment) -> Result<Identification, IdentifyError> {
    let recording = experiment.record()?;
    let measured = recording.measure(&experiment.noise, experiment.seed);
    let model = &experiment.model;
    let fit = estimate::<_, 2, STANDARD_PARAMETERS, BASE_PARAMETERS, 1>(
        model,
        &recording.input,
        &measured,
    )?;
    let truth = model.base_parameters::<f64>();
    let names = <PlanarWip as Regressor<2, STANDARD_PARAMETERS, BASE_PARAMETERS>>::BASE_PARAMETERS;
    let parameters = std::array::from_fn(|i| ParameterEstimate {
        name: names[i],
        unit: unit(names[i]),
        truth: truth[i],
        estimate: fit.parameters[i],
        standard_error: fit.standard_errors[i],
    });
    Ok(Identification {
        experiment: experiment.clone(),
        parameters,
        estimate: fit,
        max_tilt: recording.max_tilt(),
        position_range: recording.position_range(),
        peak_torque: recording.peak_torque(),
    })
}

/// The unit of a base parameter from its leading standard parameter (`link.m`, `link.mc_x`,
/// `link.I_yy`; the regrouped terms share its unit).
// pub for the tests in models/tests/suite/identify.rs
#[doc(hidden)]
pub fn unit(name: &str) -> &'static str {
    let leading = name.split(" + ").next().unwrap_or(name);
    match leading.rsplit('.').next() {
        Some(p) if p.starts_with("mc_") => "kg·m",
        Some(p) if p.starts_with("I_") => "kg·m²",
        _ => "kg",
    }
}

/// Why an identification could not be done.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum IdentifyError {
    /// A setting out of its domain ([`Error::InvalidArgument`]), non-finite data
    /// ([`Error::NonFinite`]), or the LQR design or the start of the run failed.
    Runtime(Error),
    /// The tilt passed 90° at `t` (s): the excitation is too strong for the feedback.
    Fell {
        /// When, s.
        t: f64,
    },
    /// The run ended before its final time (divergence, step limit, integrator failure).
    Incomplete(Termination),
    /// The stacked regressor is rank-deficient to working precision: the motion does not excite
    /// every base parameter (no excitation, or too short a run).
    NotExciting {
        /// `σ_max / σ_min` of the stacked regressor (infinite when a column is zero).
        condition_number: f64,
    },
}

impl IdentifyError {
    /// Whether the error is in the settings or the data rather than in the run.
    pub fn is_invalid_input(&self) -> bool {
        matches!(
            self,
            Self::Runtime(Error::InvalidArgument { .. } | Error::NonFinite { .. })
                | Self::NotExciting { .. }
        )
    }
}

impl From<Error> for IdentifyError {
    fn from(error: Error) -> Self {
        Self::Runtime(error)
    }
}

impl fmt::Display for IdentifyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::Runtime(error) => error.fmt(f),
            Self::Fell { t } => write!(
                f,
                "the robot fell over at t = {t:.3} s: the excitation is too strong for the \
                 balancing controller, lower it"
            ),
            Self::Incomplete(termination) => match termination {
                Termination::Diverged { t } => write!(f, "the state diverged at t = {t:.3} s"),
                Termination::StepLimit { t } => {
                    write!(f, "the integrator reached its step limit at t = {t:.3} s")
                }
                Termination::Failed { t, error } => {
                    write!(f, "the integrator failed at t = {t:.3} s: {error}")
                }
                other => write!(f, "the run ended early ({other:?})"),
            },
            Self::NotExciting { condition_number } => write!(
                f,
                "the motion does not excite every base parameter (regressor condition number \
                 {condition_number:.1e}): raise the excitation or lengthen the run"
            ),
        }
    }
}

impl std::error::Error for IdentifyError {}
