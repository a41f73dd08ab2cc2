//! The models the command knows, one table entry each, and how each is set up for simulation.
//!
//! Adding a model is one line in [`MODELS`]: `fully_actuated!` for an arm (one `#[input]` torque
//! per joint, so B = I, regulated to q = 0 against gravity), `constrained!` for a model with
//! `#[rolling]` or `#[constraint]` rows, or `unconstrained!` with a set-up function of its own (a
//! set point, gains) like `planar_wip`. Every model's B(q) is the one it derives from its
//! `#[input(...)]`s (`Scenario::actuated`); none is typed here.

use std::f64::consts::{FRAC_PI_2, PI};

use wip_runtime::nalgebra::{Matrix1, Matrix1x2, SMatrix, SVector, Vector2};
use wip_runtime::simulate::{
    ConstrainedPlant, DerivedInput, Forces, IntegratorStats, Plant, Termination, UnconstrainedPlant,
};
use wip_runtime::{Actuated, Constrained, Model, Parameters};

use super::agreement::{agreement, constrained_agreement, Agreement};
use super::error::CliError;
use super::output::Trajectory;
use super::params::{apply, check_parameters, check_ranges, suggestion, Assignment};
use super::scenario::{full_lqr, subset_lqr, ControllerKind, Envelope, Scenario, Settings};
use crate::{
    Ascento, AsymmetricWip, CartPole, DoublePendulumWip, FullWip, InclineWip, MobileManipulator,
    MobilePlatform, Pendulum, PlanarWip, Puma560, SpatialChain6, TelescopingWip, ThreeLinkArm,
    TwoLinkArm, Upkie,
};
use wip_runtime::control::lqr;

/// The plant of an unconstrained model driven through its declared inputs.
type Driven<M, const N: usize, const NU: usize> = UnconstrainedPlant<M, DerivedInput<M>, N, NU>;

/// What `wip simulate` asks of a model.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Request {
    /// Parameter values, in the order they apply (files first, then `--param`).
    pub assignments: Vec<Assignment>,
    /// Initial configuration, if not the model's default.
    pub q0: Option<Vec<f64>>,
    /// Initial velocities ν, if not the model's default.
    pub v0: Option<Vec<f64>>,
    /// How to run.
    pub settings: Settings,
}

/// What a simulation produced, whatever the model's dimensions.
#[derive(Clone, Debug, PartialEq)]
pub struct Report {
    /// The recorded samples.
    pub trajectory: Trajectory,
    /// Why the run ended.
    pub termination: Termination,
    /// The integrator's work.
    pub stats: IntegratorStats,
    /// The controller, in words.
    pub controller: String,
    /// The integrator, in words.
    pub integrator: String,
    /// The coordinate whose fall stops the run, if any.
    pub tilt: Option<String>,
    /// Where the run stopped relative to the envelope, for a stop: "`alpha` reached 90.0° from
    /// upright, the edge of its envelope (−90°, 90°)".
    pub fall: Option<String>,
    /// Whether the stop was a numerical divergence rather than a fall.
    pub diverged: bool,
    /// Options that had no effect, or less than asked, one sentence each.
    pub warnings: Vec<String>,
    /// The record interval used, s.
    pub record_every: f64,
    /// The largest max |φ(q)| of the position constraints after a step (m or rad; before drift
    /// control corrected it), 0 for a model without position constraints.
    pub max_position_residual: f64,
    /// How many steps drift control corrected.
    pub drift_corrections: usize,
}

/// One model of the registry.
#[derive(Clone, Copy, Debug)]
pub struct Entry {
    /// The name on the command line (`--model planar-wip`).
    pub name: &'static str,
    /// The Rust type.
    pub type_name: &'static str,
    /// Number of coordinates q.
    pub coordinates: usize,
    /// Number of independent velocities ν (degrees of freedom of the motion).
    pub velocities: usize,
    /// One line: what it is, its inputs (the input matrix B) and the default controller.
    pub description: &'static str,
    /// Its parameters (the struct's fields).
    pub parameters: &'static [&'static str],
    /// Its parameters with default, unit and meaning (`wip params`).
    pub parameter_docs: fn() -> Vec<super::catalogue::ParameterDoc>,
    /// Runs `wip simulate` on it.
    pub simulate: fn(&Request) -> Result<Report, CliError>,
    /// Its derived equations as text (`false`) or LaTeX (`true`), with the constraint
    /// classification for constrained models.
    pub equations: fn(bool) -> String,
    /// Its generated dynamics against the reference algorithms on this many samples.
    pub agreement: fn(usize) -> Agreement,
    /// The body height it balances at without `--height`, m, for the wheel-legged robots;
    /// `None` for the models that take no commanded height.
    pub height: Option<f64>,
}

/// A model with its own unconstrained set-up function.
macro_rules! unconstrained {
    ($name:literal, $ty:ident, $n:literal, $setup:path, $description:literal) => {
        Entry {
            name: $name,
            type_name: stringify!($ty),
            coordinates: $n,
            velocities: $n,
            description: $description,
            parameters: <$ty as Parameters>::PARAMETERS,
            parameter_docs: || super::catalogue::parameters::<$ty>(stringify!($ty)),
            simulate: |request| {
                refuse_height($name, request)?;
                run_entry($name, request, |m| Ok($setup(m)))
            },
            equations: equations::<$ty, $n>,
            agreement: agreement::<$ty, $n>,
            height: None,
        }
    };
}

/// An arm: one torque per coordinate.
macro_rules! fully_actuated {
    ($name:literal, $ty:ident, $n:literal, $nx:literal, $description:literal) => {
        unconstrained!($name, $ty, $n, fully_actuated::<$ty, $n, $nx>, $description)
    };
}

/// A constrained model through its reduced plant.
macro_rules! constrained {
    ($name:literal, $ty:ident, [$n:literal, $nv:literal, $nc:literal, $nu:literal], $setup:path, $description:literal) => {
        Entry {
            name: $name,
            type_name: stringify!($ty),
            coordinates: $n,
            velocities: $nv,
            description: $description,
            parameters: <$ty as Parameters>::PARAMETERS,
            parameter_docs: || super::catalogue::parameters::<$ty>(stringify!($ty)),
            simulate: |request| {
                refuse_height($name, request)?;
                run_entry($name, request, |m| Ok($setup(m)))
            },
            equations: constrained_equations::<$ty, $n, $nv, $nc, $nu>,
            agreement: constrained_agreement::<$ty, $n, $nv, $nc, $nu>,
            height: None,
        }
    };
}

/// A wheel-legged robot: a constrained model whose set-up takes the commanded body height
/// (`--height`, m; `$height` without it).
macro_rules! wheel_legged {
    ($name:literal, $ty:ident, [$n:literal, $nv:literal, $nc:literal, $nu:literal], $setup:path, $height:literal, $description:literal) => {
        Entry {
            name: $name,
            type_name: stringify!($ty),
            coordinates: $n,
            velocities: $nv,
            description: $description,
            parameters: <$ty as Parameters>::PARAMETERS,
            parameter_docs: || super::catalogue::parameters::<$ty>(stringify!($ty)),
            simulate: |request| {
                let height = request.settings.height.unwrap_or($height);
                run_entry($name, request, |m| $setup(m, height))
            },
            equations: constrained_equations::<$ty, $n, $nv, $nc, $nu>,
            agreement: constrained_agreement::<$ty, $n, $nv, $nc, $nu>,
            height: Some($height),
        }
    };
}

/// Every model the command knows.
pub static MODELS: &[Entry] = &[
    unconstrained!("pendulum", Pendulum, 1, pendulum,
        "simple pendulum, θ = 0 hanging; input: pivot torque, B = [1]; LQR/PD hold it inverted (θ = π); default: none"),
    unconstrained!("planar-wip", PlanarWip, 2, planar_wip,
        "sagittal-plane WIP (x, α); input: total wheel torque τ with reaction on the body, B = [1/r, −1]ᵀ; default: LQR, |τ| ≤ 2 N·m"),
    unconstrained!("cart-pole", CartPole, 2, cart_pole,
        "pole on a cart (x, θ); input: horizontal force on the cart, B = [1, 0]ᵀ; default: LQR, |F| ≤ 10 N"),
    fully_actuated!("two-link-arm", TwoLinkArm, 2, 4,
        "planar two-link arm, gravity −y; inputs: one torque per joint, B = I; LQR/PD regulate to q = 0 against gravity; default: none"),
    fully_actuated!("three-link-arm", ThreeLinkArm, 3, 6,
        "planar three-link arm (modified DH), gravity −y; inputs: one torque per joint, B = I; default: none"),
    fully_actuated!("spatial-chain6", SpatialChain6, 6, 12,
        "6-joint spatial chain, every parameter symbolic; inputs: one torque per joint, B = I; default: none"),
    fully_actuated!("puma560", Puma560, 6, 12,
        "PUMA 560 arm (standard DH, Armstrong et al. 1986); inputs: one torque per joint, B = I; default: none"),
    constrained!("mobile-platform", MobilePlatform, [5, 2, 3, 2], mobile_platform,
        "differential-drive base (Sect. 3.2), ν = wheel rates; inputs: wheel torques τ_r, τ_l; LQR/PD brake the wheels; default: none"),
    unconstrained!("incline-wip", InclineWip, 2, incline_wip,
        "planar WIP on a slope β (α from the vertical); input: total wheel torque, B = [1/r, −1]ᵀ; LQR about the leaning equilibrium; default: LQR, |τ| ≤ 5 N·m"),
    unconstrained!("double-pendulum-wip", DoublePendulumWip, 3, double_pendulum_wip,
        "two-link body on wheels (x, α1, α2); inputs: wheel torque τ, B = [1/r, −1, 0]ᵀ, and hip torque τ_2, [0, 0, 1]ᵀ; default: LQR, |τ| ≤ 5 N·m"),
    unconstrained!("telescoping-wip", TelescopingWip, 3, telescoping_wip,
        "planar WIP with a sliding mass (x, α, s); inputs: wheel torque τ, B = [1/r, −1, 0]ᵀ, and slider force, [0, 0, 1]ᵀ; default: LQR, limit 50 (N·m, N)"),
    constrained!("asymmetric-wip", AsymmetricWip, [6, 3, 3, 2], asymmetric_wip,
        "full WIP with an off-centre body mass; inputs: wheel torques τ_r, τ_l; LQR about the leaning equilibrium; default: LQR, |τ| ≤ 1 N·m"),
    constrained!("mobile-manipulator", MobileManipulator, [8, 5, 3, 4], mobile_manipulator,
        "full WIP with a two-link arm on top; inputs: wheel torques τ_r, τ_l, arm torques τ_1, τ_2; default: LQR, |τ| ≤ 5 N·m"),
    constrained!("full-wip", FullWip, [6, 3, 3, 4], full_wip,
        "full spatial WIP (Sect. 3.3.6), ν = (v, ω, α̇); inputs: wheel torques τ_r, τ_l (controlled), forces d_r, d_l (disturbances); default: LQR, |τ| ≤ 1 N·m"),
    wheel_legged!("ascento", Ascento, [11, 3, 8, 4], super::legged::ascento, 0.46,
        "Ascento-like wheel-legged robot, planar: body on two four-bar legs (a loop per leg) with wheels; inputs: hip and wheel torques per leg; LQR on the constraint manifold holds the body at --height (default 0.46 m, 0.43–0.50 m) from a 5.7° tilt; --push: a pitch torque about the contact (N·m); default: LQR, |τ| ≤ 16 N·m"),
    wheel_legged!("upkie", Upkie, [9, 5, 4, 6], super::legged::upkie, 0.3,
        "Upkie-like wheel-legged robot, planar: body on two hip–knee legs with wheels; inputs: hip, knee, wheel torques per leg; LQR on the constraint manifold holds the body at --height (default 0.30 m, 0.196–0.359 m) from a 5.7° tilt; --push: a pitch torque about the contact (N·m); default: LQR, |τ| ≤ 16 N·m"),
];

/// The entry called `name` (case, `-` and `_` ignored, the Rust type name also accepted).
///
/// # Errors
/// The message for an unknown model, with the closest name.
pub fn find(name: &str) -> Result<&'static Entry, String> {
    let key = super::params::normalize(name);
    MODELS
        .iter()
        .find(|e| super::params::normalize(e.name) == key || e.type_name.to_lowercase() == key)
        .ok_or_else(|| {
            format!(
                "unknown model `{name}`{} (see `wip list`)",
                suggestion(name, MODELS.iter().map(|e| e.name))
            )
        })
}

/// The model's equations, text or LaTeX.
fn equations<M: Model<N>, const N: usize>(latex: bool) -> String {
    let text = if latex { M::EQUATIONS_LATEX } else { M::EQUATIONS_TEXT };
    text.to_string()
}

/// The model's equations and its constraint classification (S, Lie brackets, Δ*, holonomic
/// constraints).
fn constrained_equations<M, const N: usize, const NV: usize, const NC: usize, const NU: usize>(
    latex: bool,
) -> String
where
    M: Constrained<N, NV, NC, NU>,
{
    let mut text = equations::<M, N>(latex);
    // The derive may already print the classification with the equations.
    if !text.contains(M::CLASSIFICATION.trim()) {
        if !text.ends_with('\n') {
            text.push('\n');
        }
        text.push_str("\nConstraint classification:\n");
        text.push_str(M::CLASSIFICATION);
    }
    text
}

/// A vector of length `R` from `--q0`/`--v0` values.
fn state<const R: usize>(
    option: &str,
    what: &str,
    model: &str,
    names: &[String],
    values: &[f64],
) -> Result<SVector<f64, R>, CliError> {
    if values.len() != R {
        return Err(CliError::input(format!(
            "{option} has {} value{} but {model} has {R} {what} ({})",
            values.len(),
            if values.len() == 1 { "" } else { "s" },
            names.join(", ")
        )));
    }
    Ok(SVector::from_column_slice(values))
}

/// `--height` commands the body height of a wheel-legged robot; any other model refuses it.
fn refuse_height(name: &str, request: &Request) -> Result<(), CliError> {
    match request.settings.height {
        Some(h) => {
            let legged: Vec<&str> =
                MODELS.iter().filter(|e| e.height.is_some()).map(|e| e.name).collect();
            Err(CliError::input(format!(
                "--height {h}: {name} has no commanded body height (only the wheel-legged \
                 models do: {})",
                legged.join(", ")
            )))
        }
        None => Ok(()),
    }
}

/// Builds the model from its defaults and the request's parameters, checks them, sets it up
/// with `setup` (which refuses a commanded height it cannot stand at), runs it and names the
/// result.
fn run_entry<M, P, const NQ: usize, const NV: usize, const NU: usize, const NX: usize>(
    name: &'static str,
    request: &Request,
    setup: impl FnOnce(M) -> Result<Scenario<P, NQ, NV, NU, NX>, CliError>,
) -> Result<Report, CliError>
where
    M: Model<NQ> + Parameters + Default,
    P: Plant<NQ, NV, NU>,
{
    let mut model = M::default();
    apply(&mut model, name, &request.assignments)?;
    check_parameters::<M, NQ>(&model, name, &["r", "d"], &request.assignments)?;
    let values: Vec<(&str, f64)> =
        M::PARAMETERS.iter().enumerate().map(|(i, p)| (*p, model.parameter(i))).collect();
    // The set-up designs nothing (the controllers are designed when the run starts), so the
    // ranges, which depend on whether the model balances, are checked before any design.
    let scenario = setup(model)?;
    check_ranges(&values, name, scenario.tilt.is_some(), &request.assignments)?;
    let q0 = match &request.q0 {
        Some(values) => state("--q0", "coordinates", name, &scenario.coordinates, values)?,
        None => scenario.q0,
    };
    let v0 = match &request.v0 {
        Some(values) => {
            let what = if NV == NQ { "velocities" } else { "independent velocities ν" };
            state("--v0", what, name, &scenario.velocities, values)?
        }
        None => scenario.v0,
    };
    let outcome = scenario.simulate(q0, v0, &request.settings)?;
    let fall = match (outcome.run.termination, scenario.tilt, outcome.run.samples.last()) {
        (Termination::Stopped { .. }, Some(i), Some(last)) => Some(format!(
            "`{}` reached {:.1}° from upright, the edge of its envelope {}",
            scenario.coordinates[i],
            (last.q[i] - scenario.set_point[i]).to_degrees(),
            scenario.envelope.text()
        )),
        _ => None,
    };
    Ok(Report {
        fall,
        diverged: outcome.diverged,
        warnings: outcome.warnings,
        record_every: request.settings.record_every,
        max_position_residual: outcome.run.max_position_residual,
        drift_corrections: outcome.run.drift_corrections,
        trajectory: scenario.trajectory(name, &outcome.run, request.settings.push),
        termination: outcome.run.termination,
        stats: outcome.run.stats,
        controller: outcome.controller,
        integrator: outcome.integrator,
        tilt: scenario.tilt.map(|i| scenario.coordinates[i].clone()),
    })
}

/// The pendulum: torque at the pivot; the controllers hold it inverted.
fn pendulum(model: Pendulum) -> Scenario<Driven<Pendulum, 1, 1>, 1, 1, 1, 2> {
    let mut s = Scenario::actuated(model);
    s.q0 = SVector::from([1.0]);
    s.set_point = SVector::from([PI]);
    s.lqr = full_lqr([10.0, 1.0], 1.0);
    s.lqr_description = "about θ = π, Q = diag(10, 1), R = 1".into();
    s.kp = Matrix1::new(30.0);
    s.kd = Matrix1::new(5.0);
    s.limit = 20.0;
    s.tilt = Some(0);
    s
}

/// The planar WIP driven by the total wheel torque τ (N·m, its `#[input]`): the motors sit
/// between the wheels and the body, so τ does virtual work on the relative angle x/r − α and the
/// generated B = [1/r, −1]ᵀ. The LQR is the one of `wip-runtime`'s control tests.
// pub for the tests in models/tests/suite/identify.rs
#[doc(hidden)]
pub fn planar_wip(model: PlanarWip) -> Scenario<Driven<PlanarWip, 2, 1>, 2, 2, 1, 4> {
    let mut s = Scenario::actuated(model);
    s.q0 = Vector2::new(0.0, 10f64.to_radians());
    s.lqr = full_lqr([1.0, 100.0, 1.0, 1.0], 1.0);
    s.lqr_description = "on (x, α, ẋ, α̇), Q = diag(1, 100, 1, 1), R = 1".into();
    s.kp = Matrix1x2::new(0.0, -12.0);
    s.kd = Matrix1x2::new(0.0, -1.5);
    s.limit = 2.0;
    s.tilt = Some(1);
    s.envelope = Envelope { ground: true, ..Envelope::UPRIGHT };
    s.default_controller = ControllerKind::Lqr;
    s
}

/// The cart-pole pushed along its rail (N).
fn cart_pole(model: CartPole) -> Scenario<Driven<CartPole, 2, 1>, 2, 2, 1, 4> {
    let mut s = Scenario::actuated(model);
    s.q0 = Vector2::new(0.0, 10f64.to_radians());
    s.lqr = full_lqr([1.0, 100.0, 1.0, 1.0], 1.0);
    s.lqr_description = "on (x, θ, ẋ, θ̇), Q = diag(1, 100, 1, 1), R = 1".into();
    s.kp = Matrix1x2::new(0.0, -40.0);
    s.kd = Matrix1x2::new(0.0, -8.0);
    s.limit = 10.0;
    s.unit = "N";
    s.tilt = Some(1);
    s.default_controller = ControllerKind::Lqr;
    s
}

/// An arm with one `#[input]` torque per joint (N·m, B = I), starting 0.3 rad from q = 0 in
/// every joint.
///
/// Both controllers scale with the inertia each joint sees at the set point, `m_i = M_ii(q*)`, so
/// that every joint gets the same bandwidth ω = 5 rad/s whether it moves the whole arm or a
/// wrist: PD with `K_p = ω² m_i`, `K_d = 2ω m_i` (critically damped for a decoupled joint) and
/// gravity compensation, LQR
/// with `Q = diag(ω⁴ I, ω² I)` and `R = diag(1/m_i²)`, which for a decoupled joint `m_i q̈ = u`
/// gives `s² + √3 ω s + ω²`. Fixed gains would make the light wrist joints stiff (small steps)
/// and the heavy base joints too weak to hold the arm against gravity.
fn fully_actuated<M, const N: usize, const NX: usize>(
    model: M,
) -> Scenario<Driven<M, N, N>, N, N, N, NX>
where
    M: Actuated<N, N> + Clone + 'static,
{
    const OMEGA: f64 = 5.0;
    let inertia = model.mass_matrix(&SVector::<f64, N>::zeros()).diagonal();
    let mut s = Scenario::actuated(model);
    s.q0 = SVector::repeat(0.3);
    s.lqr = Box::new(move |lin| {
        let q = SMatrix::<f64, NX, NX>::from_diagonal(&SVector::from_fn(|i, _| {
            if i < N {
                OMEGA.powi(4)
            } else {
                OMEGA.powi(2)
            }
        }));
        let r = SMatrix::<f64, N, N>::from_diagonal(&inertia.map(|m| 1.0 / (m * m)));
        Ok(lqr(&lin.a, &lin.b, &q, &r)?.gain)
    });
    s.lqr_description = "about q = 0 with gravity held, Q = diag(ω⁴ I, ω² I), \
                         R = diag(1/M_ii²), ω = 5 rad/s"
        .into();
    s.kp = SMatrix::from_diagonal(&(inertia * OMEGA.powi(2)));
    s.kd = SMatrix::from_diagonal(&(inertia * (2.0 * OMEGA)));
    // PD with gravity compensation, u = G(q) − K_p q − K_d q̇, which has no steady-state error
    // (Spong et al. 2006, Sect. 8.4), unlike a feedforward frozen at G(q*).
    let gravity = s.plant.model.clone();
    s.feedforward = Some(std::sync::Arc::new(move |q| gravity.gravity(q)));
    s.limit = 200.0;
    s
}

/// The mobile platform: its wheel torques (N·m); the controllers regulate the wheel rates.
fn mobile_platform(
    model: MobilePlatform,
) -> Scenario<ConstrainedPlant<MobilePlatform, 5, 2, 3, 2>, 5, 2, 2, 7> {
    let mut s = Scenario::constrained(model);
    s.v0 = Vector2::new(5.0, 4.0);
    s.lqr = subset_lqr([5, 6], [1.0, 1.0], 1.0);
    s.lqr_description = "on the wheel rates (the position runs free), Q = I, R = I".into();
    s.kd = SMatrix::identity() * 0.05;
    s.limit = 1.0;
    s
}

/// The full WIP: the two wheel torques (N·m) are controlled, the wheel-centre forces d_r, d_l
/// (N) are disturbance channels, which `--push` drives (half the force on each).
///
/// The LQR regulates the tilt and the velocities (α, v, ω, α̇) and lets position and heading run
/// free (`lqr_subset`: they are cyclic, so A has zero columns for them); the disturbance columns
/// of B are zeroed before the design, so their gain rows are exactly zero.
pub(crate) fn full_wip(
    model: FullWip,
) -> Scenario<ConstrainedPlant<FullWip, 6, 3, 3, 4>, 6, 3, 4, 9> {
    let mut s = Scenario::constrained(model);
    s.q0[3] = 10f64.to_radians();
    s.controlled = [true, true, false, false];
    s.lqr = subset_lqr([3, 6, 7, 8], [100.0, 1.0, 1.0, 1.0], 1.0);
    s.lqr_description = "on (α, v, ω, α̇) (position and heading run free), \
                         Q = diag(100, 1, 1, 1), R = I"
        .into();
    s.kp[(0, 3)] = -6.0;
    s.kp[(1, 3)] = -6.0;
    s.kd[(0, 2)] = -0.75;
    s.kd[(1, 2)] = -0.75;
    s.limit = 1.0;
    s.tilt = Some(3);
    s.envelope = Envelope { ground: true, ..Envelope::UPRIGHT };
    s.default_controller = ControllerKind::Lqr;
    s.push = |value| Forces {
        generalized: SVector::zeros(),
        input: SVector::from([0.0, 0.0, value / 2.0, value / 2.0]),
    };
    s
}

/// The planar WIP on a slope: the same input as [`planar_wip`]'s (the wheel's pitch is
/// `x/r − β` and the body's `α`, so τ works on `x/r − α` again). At rest on the slope the body
/// leans uphill and the wheels push; the controllers find that equilibrium (`equilibrium`).
fn incline_wip(model: InclineWip) -> Scenario<Driven<InclineWip, 2, 1>, 2, 2, 1, 4> {
    let beta = model.beta;
    let mut s = Scenario::actuated(model);
    s.q0 = Vector2::new(0.0, 10f64.to_radians());
    s.lqr = full_lqr([1.0, 100.0, 1.0, 1.0], 1.0);
    s.lqr_description =
        "on (x, α, ẋ, α̇) about the leaning equilibrium, Q = diag(1, 100, 1, 1), R = 1".into();
    s.kp = Matrix1x2::new(0.0, -12.0);
    s.kd = Matrix1x2::new(0.0, -1.5);
    s.limit = 5.0;
    s.tilt = Some(1);
    // Uphill the slope meets the body at 90° − β from the vertical, downhill at 90° + β.
    s.envelope = Envelope { lower: -FRAC_PI_2 - beta, upper: FRAC_PI_2 - beta, ground: true };
    s.default_controller = ControllerKind::Lqr;
    s
}

/// Wheel torque (reaction on the lower link) and hip torque between the links, N·m.
fn double_pendulum_wip(
    model: DoublePendulumWip,
) -> Scenario<Driven<DoublePendulumWip, 3, 2>, 3, 3, 2, 6> {
    let mut s = Scenario::actuated(model);
    s.q0 = SVector::from([0.0, 5f64.to_radians(), 0.0]);
    s.lqr = full_lqr([1.0, 100.0, 100.0, 1.0, 1.0, 1.0], 1.0);
    s.lqr_description = "on the full state, Q = diag(1, 100, 100, 1, 1, 1), R = I".into();
    s.limit = 5.0;
    s.tilt = Some(1);
    s.envelope = Envelope { ground: true, ..Envelope::UPRIGHT };
    s.default_controller = ControllerKind::Lqr;
    s
}

/// Wheel torque (N·m) and the slider's actuator force (N), both from the model's `#[input]`s
/// (the force with its reaction on the body); the slider is held at s = 0.3 m.
fn telescoping_wip(model: TelescopingWip) -> Scenario<Driven<TelescopingWip, 3, 2>, 3, 3, 2, 6> {
    let mut s = Scenario::actuated(model);
    s.q0 = SVector::from([0.0, 10f64.to_radians(), 0.3]);
    s.set_point = SVector::from([0.0, 0.0, 0.3]);
    s.lqr = full_lqr([1.0, 100.0, 10.0, 1.0, 1.0, 1.0], 1.0);
    s.lqr_description =
        "on the full state about s = 0.3 m, Q = diag(1, 100, 10, 1, 1, 1), R = I".into();
    s.limit = 50.0;
    s.unit = "N·m or N";
    s.tilt = Some(1);
    s.envelope = Envelope { ground: true, ..Envelope::UPRIGHT };
    s.default_controller = ControllerKind::Lqr;
    s
}

/// The full WIP's set-up for its off-centre variant (two inputs, no disturbance channels): the
/// LQR regulates (α, v, ω, α̇) about the equilibrium tilt.
fn asymmetric_wip(
    model: AsymmetricWip,
) -> Scenario<ConstrainedPlant<AsymmetricWip, 6, 3, 3, 2>, 6, 3, 2, 9> {
    let mut s = Scenario::constrained(model);
    s.q0[3] = 10f64.to_radians();
    s.lqr = subset_lqr([3, 6, 7, 8], [100.0, 1.0, 1.0, 1.0], 1.0);
    s.lqr_description =
        "on (α, v, ω, α̇) about the leaning equilibrium, Q = diag(100, 1, 1, 1), R = I".into();
    s.kp[(0, 3)] = -6.0;
    s.kp[(1, 3)] = -6.0;
    s.kd[(0, 2)] = -0.75;
    s.kd[(1, 2)] = -0.75;
    s.limit = 1.0;
    s.tilt = Some(3);
    s.envelope = Envelope { ground: true, ..Envelope::UPRIGHT };
    s.default_controller = ControllerKind::Lqr;
    s
}

/// The full WIP with an arm: wheel and arm torques (N·m); the LQR regulates tilt, arm angles and
/// every velocity, holding the arm out along x, and lets position and heading run free.
fn mobile_manipulator(
    model: MobileManipulator,
) -> Scenario<ConstrainedPlant<MobileManipulator, 8, 5, 3, 4>, 8, 5, 4, 13> {
    let mut s = Scenario::constrained(model);
    s.q0[3] = 5f64.to_radians();
    s.lqr =
        subset_lqr([3, 6, 7, 8, 9, 10, 11, 12], [100.0, 10.0, 10.0, 1.0, 1.0, 1.0, 1.0, 1.0], 1.0);
    s.lqr_description = "on (α, q1, q2, ν) (position and heading run free), \
                         Q = diag(100, 10, 10, 1, 1, 1, 1, 1), R = I"
        .into();
    s.limit = 5.0;
    s.tilt = Some(3);
    s.envelope = Envelope { ground: true, ..Envelope::UPRIGHT };
    s.default_controller = ControllerKind::Lqr;
    s
}
