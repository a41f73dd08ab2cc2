//! Linearization, Riccati and LQR design, and closed-loop behaviour, each against something
//! independent: hand-derived linearizations, central differences, closed-form Riccati solutions,
//! the Riccati residual, and simulations of the nonlinear plant.
//!
//! A test of the runtime that lives in `wip-tests` because it drives the shipped models: as a
//! dev-dependency of `wip-runtime`, `wip-models` made every runtime test wait for it.

use std::f64::consts::FRAC_PI_2;

use wip_models::{CartPole, PlanarWip};
use wip_rng::Rng;
use wip_runtime::control::{
    care_residual, lqr, lqr_subset, solve_care, Controller, Lqr, Pd, Saturated, Setpoint,
};
use wip_runtime::linearize::{linearize, Linearization};
use wip_runtime::nalgebra::{
    Matrix1, Matrix1x2, Matrix2, Matrix2x1, Matrix4, Matrix4x1, SMatrix, SVector, Vector1, Vector2,
    Vector4,
};
use wip_runtime::simulate::{Dopri5, InputFn, Plant, Simulation, Termination, UnconstrainedPlant};
use wip_runtime::Error;

/// [`Rng`] (the workspace's seeded generator) samples as nalgebra matrices.
trait SampleMatrix {
    /// Entries uniform in `[−1, 1)`, column by column.
    fn matrix<const R: usize, const C: usize>(&mut self) -> SMatrix<f64, R, C>;
}

impl SampleMatrix for Rng {
    fn matrix<const R: usize, const C: usize>(&mut self) -> SMatrix<f64, R, C> {
        SMatrix::from_fn(|_, _| self.uniform(-1.0, 1.0))
    }
}

#[track_caller]
fn assert_close<const R: usize, const C: usize>(
    what: &str,
    got: &SMatrix<f64, R, C>,
    want: &SMatrix<f64, R, C>,
    tolerance: f64,
) {
    let scale = want.amax().max(1.0);
    let worst = (got - want).amax();
    assert!(worst <= tolerance * scale, "{what}: max difference {worst:e}\ngot {got}\nwant {want}");
}

/// The cart-pole with a horizontal force (N) on the cart: B = [1, 0]ᵀ.
fn cart_pole() -> UnconstrainedPlant<CartPole, Matrix2x1<f64>, 2, 1> {
    UnconstrainedPlant::new(CartPole::default(), Matrix2x1::new(1.0, 0.0))
}

/// The planar WIP driven by the total wheel torque τ (N·m). The motors sit between the wheels and
/// the pendulum body: τ turns the wheels forward and, by reaction, the body backward, so τ does
/// virtual work on the relative angle (wheel angle − body tilt) = x/r − α, and B = [1/r, −1]ᵀ.
fn planar_wip() -> UnconstrainedPlant<PlanarWip, Matrix2x1<f64>, 2, 1> {
    let wip = PlanarWip::default();
    let r = wip.r;
    UnconstrainedPlant::new(wip, Matrix2x1::new(1.0 / r, -1.0))
}

/// `[A B]` by central differences of `f(x, u) = (q̇, ν̇)` with step `h`.
fn central_differences<P: Plant<2, 2, 1>>(
    plant: &P,
    x: &Vector4<f64>,
    u: f64,
    h: f64,
) -> (Matrix4<f64>, Matrix4x1<f64>) {
    let cache = plant.prepare::<f64>();
    let f = |x: &Vector4<f64>, u: f64| -> Vector4<f64> {
        let (q, v) = (Vector2::new(x[0], x[1]), Vector2::new(x[2], x[3]));
        let qd = plant.kinematics(&cache, &q, &v);
        let vd =
            plant.acceleration(&cache, 0.0, &q, &v, &Vector1::new(u), &Vector2::zeros()).unwrap();
        Vector4::new(qd[0], qd[1], vd[0], vd[1])
    };
    let mut a = Matrix4::zeros();
    for j in 0..4 {
        let mut e = Vector4::zeros();
        e[j] = h;
        a.set_column(j, &((f(&(x + e), u) - f(&(x - e), u)) / (2.0 * h)));
    }
    let b = (f(x, u + h) - f(x, u - h)) / (2.0 * h);
    (a, b)
}

// ---------------------------------------------------------------------------------------------
// Linearization.

/// The cart-pole upright, by hand: with `D = (m_c + m_p)(m_p l² + i_p) − (m_p l)²`, the
/// linearized `M₀ q̈ = B u + [0, m_p g l θ]ᵀ` (C q̇ is quadratic in q̇, G₂ = −m_p g l sin θ) gives
/// `ẍ = (−(m_p l)² g θ + (m_p l² + i_p) u) / D`, `θ̈ = ((m_c + m_p) m_p g l θ − m_p l u) / D`.
/// The dual-number linearization must agree to 1e-12 (rounding only); central differences
/// (h = 1e-6, truncation ~h² ≈ 1e-12, rounding ~ε/h ≈ 1e-10) to 1e-7.
#[test]
fn cart_pole_linearization_matches_hand_derivation() {
    let plant = cart_pole();
    let CartPole { m_c, m_p, l, i_p, g } = plant.model.clone();
    let d = (m_c + m_p) * (m_p * l * l + i_p) - (m_p * l).powi(2);
    #[rustfmt::skip]
    let a_hand = Matrix4::new(
        0.0, 0.0, 1.0, 0.0,
        0.0, 0.0, 0.0, 1.0,
        0.0, -(m_p * l).powi(2) * g / d, 0.0, 0.0,
        0.0, (m_c + m_p) * m_p * g * l / d, 0.0, 0.0,
    );
    let b_hand = Matrix4x1::new(0.0, 0.0, (m_p * l * l + i_p) / d, -m_p * l / d);
    let lin = linearize(&plant, &Vector2::zeros(), &Vector2::zeros(), &Vector1::zeros()).unwrap();
    assert!(lin.is_equilibrium(1e-15));
    assert_close("A vs hand", &lin.a, &a_hand, 1e-12);
    assert_close("B vs hand", &lin.b, &b_hand, 1e-12);
    let (a_fd, b_fd) = central_differences(&plant, &Vector4::zeros(), 0.0, 1e-6);
    assert_close("A vs central differences", &lin.a, &a_fd, 1e-7);
    assert_close("B vs central differences", &lin.b, &b_fd, 1e-7);
}

/// Away from equilibrium (θ = 0.7, moving, pushed), where the Coriolis terms and the
/// configuration dependence of M⁻¹ all contribute, the dual numbers still agree with central
/// differences to 1e-7, and `xdot` is f(x₀, u₀).
#[test]
fn linearization_off_equilibrium_matches_central_differences() {
    fn check<P: Plant<2, 2, 1>>(plant: &P) {
        let (q, v, u) = (Vector2::new(0.4, 0.7), Vector2::new(-0.3, 1.2), Vector1::new(0.8));
        let lin: Linearization<4, 1> = linearize(plant, &q, &v, &u).unwrap();
        let x = Vector4::new(q[0], q[1], v[0], v[1]);
        let (a_fd, b_fd) = central_differences(plant, &x, u[0], 1e-6);
        assert_close("A", &lin.a, &a_fd, 1e-7);
        assert_close("B", &lin.b, &b_fd, 1e-7);
        let cache = plant.prepare::<f64>();
        let vd = plant.acceleration(&cache, 0.0, &q, &v, &u, &Vector2::zeros()).unwrap();
        assert_close("f", &lin.xdot, &Vector4::new(v[0], v[1], vd[0], vd[1]), 1e-14);
        assert!(!lin.is_equilibrium(1e-3));
    }
    check(&cart_pole());
    check(&planar_wip());
}

/// An `f64` closure for B(q) is invisible to dual numbers: fine at u* = 0 (the missing
/// (∂B/∂q) u* vanishes, and the result equals the constant-B one), refused at u* ≠ 0.
#[test]
fn closure_input_matrix_linearizes_only_at_zero_input() {
    let closure = UnconstrainedPlant::new(
        CartPole::default(),
        InputFn(|_q: &Vector2<f64>| Matrix2x1::new(1.0, 0.0)),
    );
    let (z2, z1) = (Vector2::zeros(), Vector1::zeros());
    let lin: Linearization<4, 1> = linearize(&closure, &z2, &z2, &z1).unwrap();
    assert_eq!(lin, linearize(&cart_pole(), &z2, &z2, &z1).unwrap());
    assert_eq!(
        linearize::<_, 2, 2, 1, 4>(&closure, &z2, &z2, &Vector1::new(1.0)).unwrap_err(),
        Error::NotDifferentiable { what: "the input matrix B(q)" }
    );
}

// ---------------------------------------------------------------------------------------------
// Riccati equation and LQR.

/// The double integrator `ẍ = u` with Q = diag(q₁, q₂), R = r has the closed form
/// `p₁₂ = √(q₁ r)`, `p₂₂ = √(r (q₂ + 2 p₁₂))`, `p₁₁ = p₁₂ p₂₂ / r` (from the three scalar
/// equations of the CARE); the solver must match to 1e-12, and K = [1, √3] for unit weights.
#[test]
fn double_integrator_matches_closed_form() {
    let a = Matrix2::new(0.0, 1.0, 0.0, 0.0);
    let b = Matrix2x1::new(0.0, 1.0);
    for (q1, q2, r) in [(1.0, 1.0, 1.0), (10.0, 0.5, 0.1), (0.01, 3.0, 7.0)] {
        let q = Matrix2::new(q1, 0.0, 0.0, q2);
        let p = solve_care(&a, &b, &q, &Matrix1::new(r)).unwrap();
        let p12 = (q1 * r).sqrt();
        let p22 = (r * (q2 + 2.0 * p12)).sqrt();
        let want = Matrix2::new(p12 * p22 / r, p12, p12, p22);
        assert_close("P", &p, &want, 1e-12);
    }
    let design = lqr(&a, &b, &Matrix2::identity(), &Matrix1::new(1.0)).unwrap();
    assert_close("K", &design.gain, &Matrix1x2::new(1.0, 3f64.sqrt()), 1e-12);
    // Closed-loop poles of s² + √3 s + 1: real part −√3/2.
    assert!((design.spectral_abscissa + 3f64.sqrt() / 2.0).abs() < 1e-12);
}

/// Random systems (6 states, 2 inputs, entries uniform in [−1, 1], checked controllable by the
/// rank of [B AB … A⁵B]) with random Q = LLᵀ + 0.1 I and R = NNᵀ + 0.5 I: the relative CARE
/// residual is below 1e-9, P is symmetric positive definite and A − BK is Hurwitz.
#[test]
fn care_residual_is_small_on_random_controllable_systems() {
    let mut rng = Rng::new(0x5eed_1234);
    let mut worst = 0.0f64;
    for _ in 0..25 {
        let a: SMatrix<f64, 6, 6> = rng.matrix::<6, 6>() * 2.0;
        let b: SMatrix<f64, 6, 2> = rng.matrix();
        let mut ctrb = SMatrix::<f64, 6, 12>::zeros();
        let mut block = b;
        for k in 0..6 {
            ctrb.fixed_view_mut::<6, 2>(0, 2 * k).copy_from(&block);
            block = a * block;
        }
        assert_eq!(ctrb.rank(1e-9), 6, "random (A, B) is controllable");
        let l: SMatrix<f64, 6, 6> = rng.matrix();
        let q = l * l.transpose() + SMatrix::<f64, 6, 6>::identity() * 0.1;
        let n: SMatrix<f64, 2, 2> = rng.matrix();
        let r = n * n.transpose() + Matrix2::identity() * 0.5;
        let design = lqr(&a, &b, &q, &r).unwrap();
        let residual = care_residual(&a, &b, &q, &r, &design.riccati);
        worst = worst.max(residual);
        assert!(residual < 1e-9, "residual {residual}");
        assert!((design.riccati - design.riccati.transpose()).amax() < 1e-12);
        assert!(design.riccati.symmetric_eigenvalues().min() > 0.0);
        assert!(design.spectral_abscissa < 0.0);
    }
    println!("worst relative CARE residual {worst:.3e}");
}

/// What the Riccati solver refuses: an unstable mode that B cannot reach (not stabilizable), an
/// indefinite R, an asymmetric Q.
#[test]
fn riccati_solver_rejects_ill_posed_problems() {
    let a = Matrix2::new(1.0, 0.0, 0.0, -1.0);
    let unreachable = Matrix2x1::new(0.0, 1.0);
    let r = Matrix1::new(1.0);
    assert_eq!(
        solve_care(&a, &unreachable, &Matrix2::identity(), &r).unwrap_err(),
        Error::NoStabilizingSolution
    );
    let b = Matrix2x1::new(1.0, 1.0);
    assert_eq!(
        solve_care(&a, &b, &Matrix2::identity(), &Matrix1::new(-1.0)).unwrap_err(),
        Error::NotPositiveDefinite { what: "R" }
    );
    assert_eq!(
        solve_care(&a, &b, &Matrix2::new(1.0, 0.5, 0.0, 1.0), &r).unwrap_err(),
        Error::NotPositiveDefinite { what: "Q" }
    );
}

// ---------------------------------------------------------------------------------------------
// Closed loop on the planar WIP.

const TORQUE_LIMIT: f64 = 2.0; // N·m, total over both wheels

fn tilt_of(run: &wip_runtime::simulate::Run<2, 2, 1, 0>, from: f64) -> f64 {
    run.samples.iter().filter(|s| s.t >= from).fold(0.0f64, |m, s| m.max(s.q[1].abs()))
}

/// LQR on the linearization of the planar WIP upright (Q = diag(1, 100, 1, 1) on
/// (x, α, ẋ, α̇), R = 1), torque saturated at ±2 N·m — below the unsaturated initial command
/// K α₀ ≈ 3.1 N·m, so the limit is active — recovers from a 10° tilt: |α| < 0.5° from 3 s on
/// (checked to 5 s), without falling, and the command never exceeds the limit.
#[test]
fn lqr_balances_the_planar_wip_from_ten_degrees() {
    let plant = planar_wip();
    let lin = linearize(&plant, &Vector2::zeros(), &Vector2::zeros(), &Vector1::zeros()).unwrap();
    let q = Matrix4::from_diagonal(&Vector4::new(1.0, 100.0, 1.0, 1.0));
    let design = lqr(&lin.a, &lin.b, &q, &Matrix1::new(1.0)).unwrap();
    let controller = Saturated::symmetric(
        Lqr::<_, 2, 2, 1, 4>::new(design.gain, Setpoint::origin()),
        Vector1::new(TORQUE_LIMIT),
    );
    let fallen = |_t: f64, q: &Vector2<f64>, _v: &Vector2<f64>| q[1].abs() > FRAC_PI_2;
    let run = Simulation::new(&plant, Vector2::new(0.0, 10f64.to_radians()), Vector2::zeros())
        .until(5.0)
        .controller(&controller)
        .stop_when("fallen", &fallen)
        .run(&mut Dopri5::new(1e-9, 1e-9))
        .unwrap();
    assert_eq!(run.termination, Termination::Completed);
    let late = tilt_of(&run, 3.0).to_degrees();
    let peak_torque = run.samples.iter().fold(0.0f64, |m, s| m.max(s.u[0].abs()));
    println!(
        "LQR: K = {:?}, |α| after 3 s ≤ {late:.4}°, peak torque {peak_torque:.3} N·m",
        design.gain.as_slice()
    );
    assert!(late < 0.5, "tilt {late}° after 3 s");
    assert!(peak_torque <= TORQUE_LIMIT + 1e-12);
    assert!(peak_torque >= TORQUE_LIMIT - 1e-9, "the limit is reached at the start");
}

/// PD on tilt alone, `τ = 12 α + 1.5 α̇` (u = −K_p q − K_d ν with K_p = [0, −12],
/// K_d = [0, −1.5]), saturated at ±2 N·m, also balances — with a looser spec: |α| < 2° from 3 s
/// on. Linearized, α̈ = (a m g l − (a + b/r) k_p) α / D − (a + b/r) k_d α̇ / D, stable for
/// k_p > a m g l / (a + b/r) ≈ 4 N·m/rad; the position is not regulated and drifts.
#[test]
fn pd_balances_the_planar_wip() {
    let plant = planar_wip();
    let pd = Saturated::symmetric(
        Pd::new(Matrix1x2::new(0.0, -12.0), Matrix1x2::new(0.0, -1.5)),
        Vector1::new(TORQUE_LIMIT),
    );
    let fallen = |_t: f64, q: &Vector2<f64>, _v: &Vector2<f64>| q[1].abs() > FRAC_PI_2;
    let run = Simulation::new(&plant, Vector2::new(0.0, 10f64.to_radians()), Vector2::zeros())
        .until(5.0)
        .controller(&pd)
        .stop_when("fallen", &fallen)
        .run(&mut Dopri5::new(1e-9, 1e-9))
        .unwrap();
    assert_eq!(run.termination, Termination::Completed);
    let late = tilt_of(&run, 3.0).to_degrees();
    println!("PD: |α| after 3 s ≤ {late:.4}°, final ẋ = {:.3} m/s", run.last().unwrap().v[0]);
    assert!(late < 2.0, "tilt {late}°");
}

/// Forward-velocity tracking: LQR on (α, ẋ, α̇) only (`lqr_subset`, the position is cyclic:
/// A's x column is zero), Q = diag(100, 10, 1), R = 1, reference x_ref(t) = (0, 0, v, 0) with
/// v = 0.5 m/s. Moving at constant speed upright needs no torque, so the reference is an
/// equilibrium of the closed loop; after settling (t ≥ 6 s, to 10 s) ẋ is within 5% of v.
#[test]
fn lqr_tracks_a_forward_velocity_command() {
    let plant = planar_wip();
    let lin = linearize(&plant, &Vector2::zeros(), &Vector2::zeros(), &Vector1::zeros()).unwrap();
    let q = wip_runtime::nalgebra::Matrix3::from_diagonal(&wip_runtime::nalgebra::Vector3::new(
        100.0, 10.0, 1.0,
    ));
    let design = lqr_subset(&lin.a, &lin.b, [1, 2, 3], &q, &Matrix1::new(1.0)).unwrap();
    assert_eq!(design.gain[(0, 0)], 0.0, "no feedback on position");
    let speed = 0.5;
    let reference = move |_t: f64| (Vector4::new(0.0, 0.0, speed, 0.0), Vector1::zeros());
    let controller = Saturated::symmetric(
        Lqr::<_, 2, 2, 1, 4>::new(design.gain, reference),
        Vector1::new(TORQUE_LIMIT),
    );
    let run = Simulation::new(&plant, Vector2::zeros(), Vector2::zeros())
        .until(10.0)
        .record_every(0.05)
        .controller(&controller)
        .run(&mut Dopri5::new(1e-9, 1e-9))
        .unwrap();
    assert_eq!(run.termination, Termination::Completed);
    let worst = run
        .samples
        .iter()
        .filter(|s| s.t >= 6.0)
        .fold(0.0f64, |m, s| m.max((s.v[0] - speed).abs() / speed));
    println!(
        "tracking: worst relative speed error after 6 s {worst:.2e}, x(10) = {:.3} m",
        run.last().unwrap().q[0]
    );
    assert!(worst < 0.05, "speed error {worst}");
    // A left-out state that drives a kept one is refused.
    assert!(matches!(
        lqr_subset(&lin.a, &lin.b, [0, 2, 3], &q, &Matrix1::new(1.0)),
        Err(Error::InvalidArgument { what: "states", .. })
    ));
}

/// Saturation clamps componentwise and lets NaN through for the plant to report.
#[test]
fn saturation_clamps_each_input() {
    let raw = |_t: f64, _q: &Vector1<f64>, v: &Vector1<f64>| Vector2::new(v[0], -v[0]);
    let sat =
        Saturated { inner: raw, lower: Vector2::new(-1.0, -2.0), upper: Vector2::new(3.0, 0.5) };
    let q = Vector1::zeros();
    assert_eq!(sat.control(0.0, &q, &Vector1::new(10.0)), Vector2::new(3.0, -2.0));
    assert_eq!(sat.control(0.0, &q, &Vector1::new(-10.0)), Vector2::new(-1.0, 0.5));
    assert_eq!(sat.control(0.0, &q, &Vector1::new(0.25)), Vector2::new(0.25, -0.25));
    assert!(sat.control(0.0, &q, &Vector1::new(f64::NAN))[0].is_nan());
    let lqr_u = Lqr::<_, 1, 1, 2, 2>::new(SMatrix::<f64, 2, 2>::identity(), Setpoint::origin());
    assert_eq!(
        lqr_u.control(0.0, &Vector1::new(1.0), &Vector1::new(2.0)),
        Vector2::new(-1.0, -2.0)
    );
    let _: SVector<f64, 2> = lqr_u.control(0.0, &q, &q);
}
