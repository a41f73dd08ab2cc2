//! One model set up for simulation (its plant, default state, set point, controllers, push and
//! constraint residual) and the generic run that every model of the registry goes through.

use std::cell::Cell;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

use wip_runtime::control::{lqr, lqr_subset, Controller, Lqr, Pd, Saturated, Setpoint, ZeroInput};
use wip_runtime::linearize::{linearize, Linearization};
use wip_runtime::nalgebra::{DMatrix, SMatrix, SVector};
use wip_runtime::simulate::{
    stack_state, ConstrainedPlant, DerivedInput, Dopri5, Forces, ImplicitMidpoint, Plant, Pulse,
    Rk4, Run, Simulation, Termination, UnconstrainedPlant,
};
use wip_runtime::{Actuated, Constrained, ElementaryKind, Error, FrameArgument, Model};

use super::error::CliError;
use super::output::Trajectory;
use super::progress::Progress;

/// Which feedback closes the loop.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ControllerKind {
    /// LQR on the exact linearization about the model's set point, saturated.
    Lqr,
    /// PD about the set point with the model's gains, saturated.
    Pd,
    /// `u = 0`.
    None,
}

impl ControllerKind {
    /// The names accepted by `--controller`.
    pub const NAMES: [&'static str; 3] = ["lqr", "pd", "none"];
}

/// Which integrator advances the state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IntegratorKind {
    /// Adaptive Dormand–Prince 5(4), `--rtol`, `--atol`.
    Dopri,
    /// Classical Runge–Kutta 4, fixed `--step`.
    Rk4,
    /// Symplectic implicit midpoint in canonical coordinates, fixed `--step` (unconstrained
    /// models only).
    Midpoint,
}

impl IntegratorKind {
    /// The names accepted by `--integrator`.
    pub const NAMES: [&'static str; 3] = ["dopri", "rk4", "midpoint"];
}

/// A scripted push: `value` (N, or N·m for models without a translation; see `wip list`) on
/// `[start, start + duration)` s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Push {
    /// Onset, s.
    pub start: f64,
    /// Length, s (> 0).
    pub duration: f64,
    /// Magnitude.
    pub value: f64,
}

/// Where a balancing model's tilt may go: the tilt's distance from its set point, taken modulo
/// 2π into (−π, π], must stay strictly between `lower` and `upper` (rad). Beyond them a body on
/// wheels lies on the ground (±90° from upright on flat ground; on a slope the ground is nearer
/// on the uphill side) and a pendulum hangs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Envelope {
    /// Least tilt from the set point, rad (negative).
    pub(crate) lower: f64,
    /// Greatest tilt from the set point, rad (positive).
    pub(crate) upper: f64,
    /// Whether a start outside the envelope is refused: a body on wheels that starts on the
    /// ground has fallen before the run, while a pendulum (or cart-pole) released hanging has
    /// nothing to fall from, and its run is not checked.
    pub(crate) ground: bool,
}

impl Envelope {
    /// ±90° from upright, a start outside it not checked.
    pub(crate) const UPRIGHT: Self = Self { lower: -FRAC_PI_2, upper: FRAC_PI_2, ground: false };

    /// Whether the tilt distance `d` (rad, modulo 2π) is inside.
    fn contains(&self, d: f64) -> bool {
        let d = wrap(d);
        self.lower < d && d < self.upper
    }

    /// `(−90°, 90°)`.
    pub(crate) fn text(&self) -> String {
        format!("({:.0}°, {:.0}°)", self.lower.to_degrees(), self.upper.to_degrees())
    }
}

/// `x` modulo 2π, in (−π, π].
fn wrap(x: f64) -> f64 {
    let y = (x + PI).rem_euclid(TAU) - PI;
    if y == -PI {
        PI
    } else {
        y
    }
}

/// A velocity (rad/s or m/s) that no fall reaches: a balancing model stopped at a state faster
/// than this, or whose tilt jumped more than half a turn in one step, diverged numerically.
const UNPHYSICAL_SPEED: f64 = 1e3;

/// Most samples a run may record (`--duration` / `--record-every`): a sample of the largest
/// model is about 200 bytes in memory and 300 in the CSV, so 10⁶ samples stay below 1 GB.
pub const MAX_SAMPLES: f64 = 1e6;

/// Most steps a fixed-step run may take (`--duration` / `--step`), the simulation's own step
/// limit: beyond it the run would end at the step limit anyway.
pub const MAX_STEPS: f64 = 1e7;

/// Default relative and absolute tolerance of `dopri`.
pub const DEFAULT_TOLERANCE: f64 = 1e-9;
/// Default step of `rk4` and `midpoint`, s.
pub const DEFAULT_STEP: f64 = 1e-3;

/// How to run: controller, integrator, time span, limits, push, progress bar.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// The controller; `None` takes the model's default (LQR for the balancing models).
    pub controller: Option<ControllerKind>,
    /// The integrator.
    pub integrator: IntegratorKind,
    /// Final time, s.
    pub duration: f64,
    /// Output interval, s.
    pub record_every: f64,
    /// Fixed step of `rk4` and `midpoint`, s.
    pub step: Option<f64>,
    /// Relative tolerance of `dopri`.
    pub rtol: Option<f64>,
    /// Absolute tolerance of `dopri`.
    pub atol: Option<f64>,
    /// Symmetric limit on each controlled input; `None` takes the model's default.
    pub torque_limit: Option<f64>,
    /// A push, if any.
    pub push: Option<Push>,
    /// The commanded body height of a wheel-legged robot, m; `None` takes the model's default.
    pub height: Option<f64>,
    /// Draw a progress bar on stderr (only when it is a terminal).
    pub progress: bool,
}

impl Default for Settings {
    /// The model's default controller, Dopri5 at 1e-9, 5 s recorded every 10 ms, no push.
    fn default() -> Self {
        Self {
            controller: None,
            integrator: IntegratorKind::Dopri,
            duration: 5.0,
            record_every: 0.01,
            step: None,
            rtol: None,
            atol: None,
            torque_limit: None,
            push: None,
            height: None,
            progress: false,
        }
    }
}

/// An LQR design on a linearization (whose uncontrolled input columns are zero): the gain K.
pub(crate) type Design<const NX: usize, const NU: usize> =
    Box<dyn Fn(&Linearization<NX, NU>) -> Result<SMatrix<f64, NU, NX>, Error>>;

/// Runs a simulation with the implicit midpoint rule, which needs a canonical (unconstrained)
/// plant: only the unconstrained constructor can provide it.
pub(crate) type MidpointRunner<P, const NQ: usize, const NV: usize, const NU: usize> =
    for<'a, 'b> fn(&'b Simulation<'a, P, NQ, NV, NU, 1>, f64) -> Result<Run<NQ, NV, NU, 1>, Error>;

/// A state-space function of the model, boxed so scenarios of different models share one type
/// shape.
type StateFn<const NQ: usize, const NV: usize, R> =
    Box<dyn Fn(&SVector<f64, NQ>, &SVector<f64, NV>) -> R>;

/// A function of the configuration, e.g. a gravity-compensating feedforward.
pub(crate) type ConfigurationFn<const NQ: usize, const NU: usize> =
    std::sync::Arc<dyn Fn(&SVector<f64, NQ>) -> SVector<f64, NU>>;

/// One model ready to simulate: `x = (q, ν)`, `NX = NQ + NV`.
// pub for the tests in models/tests/suite/identify.rs
#[doc(hidden)]
pub struct Scenario<P, const NQ: usize, const NV: usize, const NU: usize, const NX: usize> {
    pub plant: P,
    pub(crate) coordinates: Vec<String>,
    pub(crate) angles: Vec<bool>,
    pub(crate) velocities: Vec<String>,
    pub(crate) inputs: Vec<String>,
    /// Default initial state.
    pub(crate) q0: SVector<f64, NQ>,
    pub(crate) v0: SVector<f64, NV>,
    /// The configuration the controllers regulate to, at rest.
    pub(crate) set_point: SVector<f64, NQ>,
    /// Which inputs the controllers command; the others (disturbance channels) stay zero.
    pub(crate) controlled: [bool; NU],
    pub(crate) lqr: Design<NX, NU>,
    pub(crate) lqr_description: String,
    pub(crate) kp: SMatrix<f64, NU, NQ>,
    pub(crate) kd: SMatrix<f64, NU, NV>,
    /// The PD's feedforward `u_ff(q)`; `None` holds the set point's `u*` (see `holding_input`).
    pub(crate) feedforward: Option<ConfigurationFn<NQ, NU>>,
    pub(crate) default_controller: ControllerKind,
    /// Default symmetric limit of each controlled input, and its unit.
    pub(crate) limit: f64,
    pub(crate) unit: &'static str,
    /// The coordinate whose distance from the set point beyond the envelope means "fallen".
    pub(crate) tilt: Option<usize>,
    /// Where the tilt may go.
    pub(crate) envelope: Envelope,
    /// Whether the controllers' equilibrium solves for the tilt (see `equilibrium`); `false`
    /// when the set point is an equilibrium already, found on the constraint manifold (the
    /// wheel-legged robots, whose tilt cannot move alone without leaving it).
    pub(crate) solve_tilt: bool,
    /// The forces of a push of magnitude `value`.
    pub(crate) push: fn(f64) -> Forces<NV, NU>,
    pub(crate) residual: Option<StateFn<NQ, NV, f64>>,
    pub(crate) midpoint: Option<MidpointRunner<P, NQ, NV, NU>>,
}

/// Which coordinates are angles: those that enter only rotations of the link frames (a wheel
/// angle, a tilt), not translations (a position, and the planar WIP's `x`, which also turns the
/// wheels).
pub(crate) fn angle_coordinates<M: Model<N>, const N: usize>(model: &M) -> Vec<bool> {
    let mut arguments = vec![FrameArgument::<f64, N>::default(); M::FRAME_ARGUMENTS];
    let q = SVector::<f64, N>::from_fn(|i, _| 0.3 + 0.1 * i as f64);
    model.frame_arguments(&q, &SVector::zeros(), &mut arguments);
    let (mut rotates, mut translates) = (vec![false; N], vec![false; N]);
    for link in M::LINKS {
        for e in link.frame {
            for j in 0..N {
                if arguments[e.argument].gradient[j] != 0.0 {
                    match e.kind {
                        ElementaryKind::Rotation => rotates[j] = true,
                        ElementaryKind::Translation => translates[j] = true,
                    }
                }
            }
        }
    }
    (0..N).map(|j| rotates[j] && !translates[j]).collect()
}

/// `Q = diag(weights)`, `R = r I`, all states.
pub(crate) fn full_lqr<const NX: usize, const NU: usize>(
    weights: [f64; NX],
    r: f64,
) -> Design<NX, NU> {
    Box::new(move |lin| {
        let q = SMatrix::<f64, NX, NX>::from_diagonal(&SVector::from(weights));
        Ok(lqr(&lin.a, &lin.b, &q, &(SMatrix::<f64, NU, NU>::identity() * r))?.gain)
    })
}

/// `Q = diag(weights)` on `states` only (`lqr_subset`: the others run free), `R = r I`.
pub(crate) fn subset_lqr<const NX: usize, const NU: usize, const NR: usize>(
    states: [usize; NR],
    weights: [f64; NR],
    r: f64,
) -> Design<NX, NU> {
    Box::new(move |lin| {
        let q = SMatrix::<f64, NR, NR>::from_diagonal(&SVector::from(weights));
        let r = SMatrix::<f64, NU, NU>::identity() * r;
        Ok(lqr_subset(&lin.a, &lin.b, states, &q, &r)?.gain)
    })
}

/// A push as a generalized force on the first velocity coordinate.
pub(crate) fn push_first<const NV: usize, const NU: usize>(value: f64) -> Forces<NV, NU> {
    let mut generalized = SVector::zeros();
    generalized[0] = value;
    Forces { generalized, input: SVector::zeros() }
}

impl<M, B, const N: usize, const NU: usize, const NX: usize>
    Scenario<UnconstrainedPlant<M, B, N, NU>, N, N, NU, NX>
where
    M: Model<N> + 'static,
    B: wip_runtime::simulate::InputMap<N, NU> + 'static,
{
    /// An unconstrained model driven through `b` (N × NU) with inputs named `inputs`; at rest at
    /// q = 0, no controller, LQR with Q = I, R = I, PD with K_p = 0, K_d = 0, limit 100.
    pub(crate) fn unconstrained(model: M, b: B, inputs: [&str; NU]) -> Self {
        let angles = angle_coordinates(&model);
        let coordinates: Vec<String> = M::COORDINATES.iter().map(|c| c.to_string()).collect();
        let velocities = coordinates.iter().map(|c| format!("{c}_dot")).collect();
        Self {
            plant: UnconstrainedPlant::new(model, b),
            coordinates,
            angles,
            velocities,
            inputs: inputs.iter().map(|c| c.to_string()).collect(),
            q0: SVector::zeros(),
            v0: SVector::zeros(),
            set_point: SVector::zeros(),
            controlled: [true; NU],
            lqr: full_lqr([1.0; NX], 1.0),
            lqr_description: "on the full state, Q = I, R = I".into(),
            kp: SMatrix::zeros(),
            kd: SMatrix::zeros(),
            feedforward: None,
            default_controller: ControllerKind::None,
            limit: 100.0,
            unit: "N·m",
            tilt: None,
            envelope: Envelope::UPRIGHT,
            solve_tilt: true,
            push: push_first,
            residual: None,
            midpoint: Some(|simulation, step| simulation.run(&mut ImplicitMidpoint::new(step))),
        }
    }
}

impl<M, const N: usize, const NU: usize, const NX: usize>
    Scenario<UnconstrainedPlant<M, DerivedInput<M>, N, NU>, N, N, NU, NX>
where
    M: Actuated<N, NU> + Clone + 'static,
{
    /// An unconstrained model driven through the inputs it declares (`#[input(...)]`): B(q) is
    /// the generated [`Actuated::input_matrix`], the inputs' names [`Actuated::INPUTS`].
    /// Defaults as [`Scenario::unconstrained`].
    pub(crate) fn actuated(model: M) -> Self {
        let input = DerivedInput(model.clone());
        Self::unconstrained(model, input, M::INPUTS)
    }
}

impl<M, const N: usize, const NV: usize, const NC: usize, const NU: usize, const NX: usize>
    Scenario<ConstrainedPlant<M, N, NV, NC, NU>, N, NV, NU, NX>
where
    M: Constrained<N, NV, NC, NU> + Clone + 'static,
{
    /// A constrained model through its reduced plant, with its own inputs and velocities; the
    /// constraint residual `‖A(q) S(q) ν‖` is recorded. Defaults as
    /// [`Scenario::unconstrained`].
    pub(crate) fn constrained(model: M) -> Self {
        let angles = angle_coordinates(&model);
        let constraints = model.clone();
        Self {
            plant: ConstrainedPlant::new(model),
            coordinates: M::COORDINATES.iter().map(|c| c.to_string()).collect(),
            angles,
            // A velocity named after a coordinate (the platform's wheel rates θ̇_r, θ̇_l) gets
            // `_dot`, so the CSV's column names stay unique.
            velocities: M::VELOCITIES
                .iter()
                .map(
                    |v| {
                        if M::COORDINATES.contains(v) {
                            format!("{v}_dot")
                        } else {
                            v.to_string()
                        }
                    },
                )
                .collect(),
            inputs: M::INPUTS.iter().map(|c| c.to_string()).collect(),
            q0: SVector::zeros(),
            v0: SVector::zeros(),
            set_point: SVector::zeros(),
            controlled: [true; NU],
            lqr: full_lqr([1.0; NX], 1.0),
            lqr_description: "on the full state, Q = I, R = I".into(),
            kp: SMatrix::zeros(),
            kd: SMatrix::zeros(),
            feedforward: None,
            default_controller: ControllerKind::None,
            limit: 100.0,
            unit: "N·m",
            tilt: None,
            envelope: Envelope::UPRIGHT,
            solve_tilt: true,
            push: push_first,
            residual: Some(Box::new(move |q, v| {
                (constraints.constraint_matrix(q) * (constraints.null_space_basis(q) * v)).norm()
            })),
            midpoint: None,
        }
    }
}

impl<P, const NQ: usize, const NV: usize, const NU: usize, const NX: usize>
    Scenario<P, NQ, NV, NU, NX>
where
    P: Plant<NQ, NV, NU>,
{
    /// The inputs that hold the plant at rest at `q`, `B̄ u = Ḡ(q)` in the least-squares sense over
    /// the controlled inputs. The acceleration at rest is affine in u, so its columns are read off
    /// the plant itself: `ν̇(u) = ν̇(0) + Σ_j u_j (ν̇(e_j) − ν̇(0))`.
    fn holding_input(&self, q: &SVector<f64, NQ>) -> Result<SVector<f64, NU>, Error> {
        let cache = self.plant.prepare::<f64>();
        let rest = SVector::<f64, NV>::zeros();
        let at = |u: &SVector<f64, NU>| self.plant.acceleration(&cache, 0.0, q, &rest, u, &rest);
        let free = at(&SVector::zeros())?;
        let mut columns = SMatrix::<f64, NV, NU>::zeros();
        for j in (0..NU).filter(|&j| self.controlled[j]) {
            let mut e = SVector::<f64, NU>::zeros();
            e[j] = 1.0;
            columns.set_column(j, &(at(&e)? - free));
        }
        let u = least_squares(
            DMatrix::from_column_slice(NV, NU, columns.as_slice()),
            DMatrix::from_column_slice(NV, 1, (-free).as_slice()),
        )?;
        Ok(SVector::from_column_slice(u.as_slice()))
    }

    /// The equilibrium the controllers regulate to: the set point at rest with the inputs that
    /// hold it, and, for a balancing model, the tilt that makes it an equilibrium at all (the
    /// body leans into a slope, over an off-centre mass, under an arm held out). Gauss–Newton on
    /// the tilt and the controlled inputs, with the exact Jacobian of the linearization, from
    /// the set point's tilt; at most 50 iterations, to `max |ν̇| ≤ 1e-13`.
    fn equilibrium(&self) -> Result<(SVector<f64, NQ>, SVector<f64, NU>), Error> {
        let mut q = self.set_point;
        let mut u = self.holding_input(&q)?;
        let Some(tilt) = self.tilt.filter(|_| self.solve_tilt) else { return Ok((q, u)) };
        let controlled: Vec<usize> = (0..NU).filter(|&j| self.controlled[j]).collect();
        for _ in 0..50 {
            let lin = linearize::<P, NQ, NV, NU, NX>(&self.plant, &q, &SVector::zeros(), &u)?;
            let residual = lin.xdot.fixed_rows::<NV>(NQ).into_owned();
            if residual.amax() <= 1e-13 {
                break;
            }
            let jacobian = DMatrix::from_fn(NV, 1 + controlled.len(), |i, k| match k {
                0 => lin.a[(NQ + i, tilt)],
                k => lin.b[(NQ + i, controlled[k - 1])],
            });
            let step =
                least_squares(jacobian, DMatrix::from_column_slice(NV, 1, (-residual).as_slice()))?;
            q[tilt] += step[0];
            for (k, &j) in controlled.iter().enumerate() {
                u[j] += step[k + 1];
            }
        }
        Ok((q, u))
    }

    /// The names of the controlled inputs, for messages.
    fn controlled_inputs(&self) -> String {
        let names: Vec<&str> =
            (0..NU).filter(|&j| self.controlled[j]).map(|j| self.inputs[j].as_str()).collect();
        names.join(", ")
    }

    /// The closed-loop controller and its description.
    fn controller(
        &self,
        kind: ControllerKind,
        limit: f64,
    ) -> Result<(Box<dyn Controller<NQ, NV, NU>>, String), CliError> {
        if kind == ControllerKind::None {
            return Ok((Box::new(ZeroInput), "no controller (u = 0)".into()));
        }
        let (set_point, hold) = self.equilibrium().map_err(|e| {
            CliError::input(format!("cannot find the inputs that hold the set point: {e}"))
        })?;
        let limits =
            SVector::<f64, NU>::from_fn(|j, _| if self.controlled[j] { limit } else { 0.0 });
        let x_star = stack_state::<NQ, NV, NX>(&set_point, &SVector::zeros());
        let bound = format!("|{}| ≤ {limit} {}", self.controlled_inputs(), self.unit);
        match kind {
            ControllerKind::Lqr => {
                let mut lin = linearize::<P, NQ, NV, NU, NX>(
                    &self.plant,
                    &set_point,
                    &SVector::zeros(),
                    &hold,
                )
                .map_err(|e| CliError::input(format!("cannot linearize at the set point: {e}")))?;
                if !lin.is_equilibrium(1e-8) {
                    return Err(CliError::input(format!(
                        "the set point q* = {} is not an equilibrium the controlled inputs can \
                         hold (max |ẋ| = {:.3e}); use --controller pd or none",
                        vector_text(&set_point),
                        lin.xdot.amax()
                    )));
                }
                for j in (0..NU).filter(|&j| !self.controlled[j]) {
                    lin.b.column_mut(j).fill(0.0);
                }
                let gain = (self.lqr)(&lin)
                    .map_err(|e| CliError::failed(format!("the LQR design failed: {e}")))?;
                let controller = Saturated::symmetric(
                    Lqr::<_, NQ, NV, NU, NX>::new(gain, Setpoint { x: x_star, u: hold }),
                    limits,
                );
                Ok((Box::new(controller), format!("LQR {}, {bound}", self.lqr_description)))
            }
            _ => {
                if self.kp.amax() == 0.0 && self.kd.amax() == 0.0 {
                    return Err(CliError::input(
                        "this model has no PD gains (its balancing needs the full-state design); \
                         use --controller lqr or none",
                    ));
                }
                let pd = Pd {
                    kp: self.kp,
                    kd: self.kd,
                    q_ref: set_point,
                    v_ref: SVector::zeros(),
                    u_ref: hold,
                };
                let Some(feedforward) = self.feedforward.clone() else {
                    return Ok((
                        Box::new(Saturated::symmetric(pd, limits)),
                        format!("PD, {bound}"),
                    ));
                };
                let pd = Pd { u_ref: SVector::zeros(), ..pd };
                let controller =
                    move |t: f64, q: &SVector<f64, NQ>, v: &SVector<f64, NV>| -> SVector<f64, NU> {
                        feedforward(q) + pd.control(t, q, v)
                    };
                let text = format!("PD with gravity compensation G(q), {bound}");
                Ok((Box::new(Saturated::symmetric(controller, limits)), text))
            }
        }
    }

    /// Runs the scenario from `(q0, ν0)`.
    ///
    /// # Errors
    /// [`CliError::Input`] for settings that do not fit (tolerances with a fixed-step method, the
    /// midpoint rule on a constrained model, a state where the mass matrix is singular);
    /// [`CliError::Failed`] if the LQR design fails. A run that ends early is not an error here:
    /// see [`Run::termination`].
    pub(crate) fn simulate(
        &self,
        q0: SVector<f64, NQ>,
        v0: SVector<f64, NV>,
        settings: &Settings,
    ) -> Result<Outcome<NQ, NV, NU>, CliError> {
        let limit = settings.torque_limit.unwrap_or(self.limit);
        let kind = settings.controller.unwrap_or(self.default_controller);
        let mut warnings = Vec::new();
        if kind == ControllerKind::None && settings.torque_limit.is_some() {
            warnings.push("--torque-limit has no effect without a controller".to_string());
        }
        if settings.push.is_some_and(|p| p.start >= settings.duration) {
            warnings.push("--push starts after the run ends and has no effect".to_string());
        }
        if settings.record_every >= settings.duration {
            warnings.push(format!(
                "--record-every {} is not shorter than --duration {}: only the start and the end \
                 are recorded",
                settings.record_every, settings.duration
            ));
        }
        // A start outside the envelope: a body on wheels is refused, it lies on the ground
        // already; a pendulum released hanging is run without the check.
        let checked = match self.tilt {
            Some(i) if self.envelope.contains(q0[i] - self.set_point[i]) => Some(i),
            Some(i) if self.envelope.ground => {
                return Err(CliError::input(format!(
                    "--q0: `{}` starts {:.1}° from upright, outside the envelope {} beyond which \
                     the body lies on the ground; start inside it",
                    self.coordinates[i],
                    wrap(q0[i] - self.set_point[i]).to_degrees(),
                    self.envelope.text()
                )))
            }
            _ => None,
        };
        let (controller, description) = self.controller(kind, limit)?;
        let (integrator, step_warning) = integrator_text(settings, self.midpoint.is_some())?;
        warnings.extend(step_warning);
        let pushes: Vec<Pulse<NV, NU>> = settings
            .push
            .iter()
            .map(|p| Pulse { start: p.start, duration: p.duration, forces: (self.push)(p.value) })
            .collect();
        let (set_point, envelope) = (self.set_point, self.envelope);
        let unphysical = Cell::new(false);
        let fallen = |_t: f64, q: &SVector<f64, NQ>, v: &SVector<f64, NV>| {
            let Some(i) = checked else { return false };
            let out = !envelope.contains(q[i] - set_point[i]);
            if out && ((q[i] - set_point[i]).abs() > PI || v.amax() > UNPHYSICAL_SPEED) {
                unphysical.set(true);
            }
            out
        };
        let progress =
            if settings.progress { Progress::new(settings.duration) } else { Progress::hidden() };
        let channels =
            |t: f64, q: &SVector<f64, NQ>, v: &SVector<f64, NV>, _u: &SVector<f64, NU>| {
                progress.update(t);
                [self.residual.as_ref().map_or(0.0, |r| r(q, v))]
            };
        let simulation = Simulation::new(&self.plant, q0, v0)
            .until(settings.duration)
            .record_every(settings.record_every)
            .controller(&*controller)
            .disturbance(&pushes)
            .stop_when("fell over", &fallen)
            .channels(&channels);
        let result = match settings.integrator {
            IntegratorKind::Dopri => simulation.run(&mut Dopri5::new(
                settings.rtol.unwrap_or(DEFAULT_TOLERANCE),
                settings.atol.unwrap_or(DEFAULT_TOLERANCE),
            )),
            IntegratorKind::Rk4 => {
                simulation.run(&mut Rk4::new(settings.step.unwrap_or(DEFAULT_STEP)))
            }
            // `integrator_text` has refused the midpoint rule for a plant that lacks it.
            IntegratorKind::Midpoint => self.midpoint.map_or(
                Err(Error::InvalidArgument { what: "integrator", reason: "not canonical" }),
                |run| run(&simulation, settings.step.unwrap_or(DEFAULT_STEP)),
            ),
        };
        progress.finish();
        let run =
            result.map_err(|e| CliError::input(format!("cannot start the simulation: {e}")))?;
        let diverged = unphysical.get() && matches!(run.termination, Termination::Stopped { .. });
        Ok(Outcome { run, controller: description, integrator, diverged, warnings })
    }

    /// The recorded run with this scenario's names; the inputs are what the plant receives, the
    /// controller's command plus `push`'s input-space part.
    pub(crate) fn trajectory(
        &self,
        model: &'static str,
        run: &Run<NQ, NV, NU, 1>,
        push: Option<Push>,
    ) -> Trajectory {
        let pulse = push.map(|p| Pulse::<NV, NU> {
            start: p.start,
            duration: p.duration,
            forces: (self.push)(p.value),
        });
        let rows = run
            .samples
            .iter()
            .map(|s| {
                let mut row = vec![s.t];
                row.extend(s.q.iter());
                row.extend(s.v.iter());
                let pushed = pulse.filter(|p| p.is_active(s.t)).map(|p| p.forces.input);
                row.extend((s.u + pushed.unwrap_or_else(SVector::zeros)).iter());
                row.push(s.energy());
                if self.residual.is_some() {
                    row.push(s.channels[0]);
                }
                row
            })
            .collect();
        Trajectory {
            model,
            coordinates: self.coordinates.clone(),
            angles: self.angles.clone(),
            tilt: self.tilt,
            velocities: self.velocities.clone(),
            inputs: self.inputs.clone(),
            controlled: self.controlled.to_vec(),
            push,
            constrained: self.residual.is_some(),
            rows,
        }
    }
}

/// What [`Scenario::simulate`] produced.
pub(crate) struct Outcome<const NQ: usize, const NV: usize, const NU: usize> {
    pub(crate) run: Run<NQ, NV, NU, 1>,
    pub(crate) controller: String,
    pub(crate) integrator: String,
    /// The stop was no fall: the state left the envelope at a speed, or by a jump, that only a
    /// numerical divergence produces.
    pub(crate) diverged: bool,
    /// Options that had no effect, or less than asked.
    pub(crate) warnings: Vec<String>,
}

/// The least-squares solution of `a x = b` (minimum norm where `a` is rank-deficient).
fn least_squares(a: DMatrix<f64>, b: DMatrix<f64>) -> Result<DMatrix<f64>, Error> {
    let tolerance = 1e-12 * a.amax().max(f64::MIN_POSITIVE);
    a.svd(true, true).solve(&b, tolerance).map_err(|_| Error::SingularMassMatrix)
}

/// Validates the integrator's options and describes what will be used, with a warning when a
/// fixed step is longer than the record interval: every step ends on a recorded sample (and at a
/// push's start and end), so the steps taken are the record interval.
fn integrator_text(
    settings: &Settings,
    canonical: bool,
) -> Result<(String, Option<String>), CliError> {
    let fixed = |name: &str| -> Result<(String, Option<String>), CliError> {
        if settings.rtol.is_some() || settings.atol.is_some() {
            return Err(CliError::input(format!(
                "--rtol and --atol set the tolerances of dopri; {name} takes a fixed --step"
            )));
        }
        let step = settings.step.unwrap_or(DEFAULT_STEP);
        if step <= 0.0 || step > settings.duration {
            return Err(CliError::input(format!(
                "--step {step}: the step must be positive and at most the duration"
            )));
        }
        if settings.duration / step > MAX_STEPS {
            return Err(CliError::input(format!(
                "--step {step}: --duration {} would take more than {MAX_STEPS:e} steps; raise \
                 --step or shorten --duration",
                settings.duration
            )));
        }
        let taken = step.min(settings.record_every);
        let warning = (taken < step).then(|| {
            format!(
                "--step {step} is longer than --record-every {}: every step ends on a recorded \
                 sample, so the steps taken are {taken} s (raise --record-every for longer steps)",
                settings.record_every
            )
        });
        Ok((format!("{name}, step {taken} s"), warning))
    };
    match settings.integrator {
        IntegratorKind::Dopri => {
            if settings.step.is_some() {
                return Err(CliError::input(
                    "--step is the fixed step of rk4 and midpoint; dopri chooses its own steps \
                     (set --rtol and --atol)",
                ));
            }
            let (rtol, atol) = (
                settings.rtol.unwrap_or(DEFAULT_TOLERANCE),
                settings.atol.unwrap_or(DEFAULT_TOLERANCE),
            );
            if rtol < 0.0 || atol < 0.0 || rtol + atol <= 0.0 {
                return Err(CliError::input(format!(
                    "--rtol {rtol} --atol {atol}: tolerances must be non-negative and not both zero"
                )));
            }
            Ok((format!("Dopri5 (adaptive step), rtol {rtol:e}, atol {atol:e}"), None))
        }
        IntegratorKind::Rk4 => fixed("RK4"),
        IntegratorKind::Midpoint if canonical => fixed("implicit midpoint"),
        IntegratorKind::Midpoint => Err(CliError::input(
            "the implicit midpoint rule integrates canonical coordinates (q, M q̇), which a \
             constrained model's reduced form does not have; use --integrator dopri or rk4",
        )),
    }
}

/// `(a, b, c)` with four significant digits.
pub(crate) fn vector_text<const R: usize>(v: &SVector<f64, R>) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x:.4}")).collect();
    format!("({})", items.join(", "))
}
