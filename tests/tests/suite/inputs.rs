//! Every shipped unconstrained model states its inputs with `#[input(...)]`, and the generated
//! `Actuated::input_matrix` is the B that `wip`'s registry used to type by hand (copied here as
//! the reference: an independent statement of where each motor or force acts), at seeded random
//! configurations and parameters.

use wip_models::{
    CartPole, DoublePendulumWip, InclineWip, Pendulum, PlanarWip, Puma560, SpatialChain6,
    ThreeLinkArm, TwoLinkArm,
};
use wip_runtime::nalgebra::{SMatrix, SVector};
use wip_runtime::{Actuated, Parameters};
use wip_tests::{max_abs, Rng, SampleVector};

/// Rounding only: every entry is 0, ±1 or 1/r.
const TOL: f64 = 1e-12;

/// The model with every parameter scaled by a random factor in [0.5, 2] (so that a B which
/// ignores `r` or uses another parameter shows), then `max |B(q) − B_hand|` over random q.
fn worst<M, const N: usize, const NU: usize>(
    model: &M,
    seed: u64,
    hand: impl Fn(&M) -> SMatrix<f64, N, NU>,
) -> f64
where
    M: Actuated<N, NU> + Parameters + Clone,
{
    let mut rng = Rng::new(seed);
    let mut worst = 0.0f64;
    for _ in 0..20 {
        let mut m = model.clone();
        for i in 0..M::PARAMETERS.len() {
            m.set_parameter(i, m.parameter(i) * rng.uniform(0.5, 2.0));
        }
        let q: SVector<f64, N> = rng.vector(3.0);
        worst = worst.max(max_abs(&(m.input_matrix(&q) - hand(&m))));
    }
    worst
}

fn check<M, const N: usize, const NU: usize>(
    model: &M,
    seed: u64,
    names: [&str; NU],
    hand: impl Fn(&M) -> SMatrix<f64, N, NU>,
) where
    M: Actuated<N, NU> + Parameters + Clone,
{
    assert_eq!(M::INPUTS, names, "{}: the inputs' names (the CSV's columns)", M::NAME);
    let e = worst(model, seed, hand);
    assert!(e <= TOL, "{}: generated B differs from the hand-typed one by {e:e}", M::NAME);
}

/// The registry's `B = I` with `tau_<coordinate>` names, for the arms.
fn identity<M, const N: usize>(model: &M, seed: u64, names: [&str; N])
where
    M: Actuated<N, N> + Parameters + Clone,
{
    check(model, seed, names, |_| SMatrix::identity());
}

#[test]
fn pendulum_pivot_torque() {
    check(&Pendulum::default(), 1, ["tau"], |_| SMatrix::<f64, 1, 1>::new(1.0));
}

#[test]
fn planar_wip_wheel_torque_with_reaction() {
    check(&PlanarWip::default(), 2, ["tau"], |m| SMatrix::<f64, 2, 1>::new(1.0 / m.r, -1.0));
}

#[test]
fn incline_wip_wheel_torque_with_reaction() {
    check(&InclineWip::default(), 3, ["tau"], |m| SMatrix::<f64, 2, 1>::new(1.0 / m.r, -1.0));
}

#[test]
fn cart_pole_cart_force() {
    check(&CartPole::default(), 4, ["force"], |_| SMatrix::<f64, 2, 1>::new(1.0, 0.0));
}

#[test]
fn double_pendulum_wip_wheel_and_hip_torques() {
    #[rustfmt::skip]
    let hand = |m: &DoublePendulumWip| SMatrix::<f64, 3, 2>::new(
        1.0 / m.r, 0.0,
        -1.0, 0.0,
        0.0, 1.0,
    );
    check(&DoublePendulumWip::default(), 5, ["tau", "tau_2"], hand);
}

#[test]
fn arms_one_torque_per_joint() {
    identity(&TwoLinkArm::default(), 6, ["tau_q1", "tau_q2"]);
    identity(&ThreeLinkArm::default(), 7, ["tau_q1", "tau_q2", "tau_q3"]);
    identity(
        &SpatialChain6::default(),
        8,
        ["tau_q0", "tau_q1", "tau_q2", "tau_q3", "tau_q4", "tau_q5"],
    );
    identity(&Puma560::default(), 9, ["tau_q1", "tau_q2", "tau_q3", "tau_q4", "tau_q5", "tau_q6"]);
}
