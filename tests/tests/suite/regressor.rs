//! The linear-in-parameters form: Y P and Φ P against the generated M, C, G (which were derived
//! without the regressor), the base regressor's full column rank and minimality, the reduced
//! regressor of every constrained model against the generated reduced dynamics, and an
//! identification of the planar WIP's base parameters from noisy data.
//!
//! Tolerances: identities between generated functions, 1e-11 relative to max(1, ‖expected‖);
//! the reduced ones, 1e-10 (S, Ṡ and the reduced products sum a few more terms). Rank: singular
//! values of Y_b stacked over 40 random states, full rank when σ_min > 1e-8 σ_max; a column
//! that is a combination of others gives σ_min of order 1e-16 σ_max, an independent one at states
//! and fields of order one gives far more than 1e-8.

use wip_models::{
    AsymmetricWip, CartPole, DoublePendulumWip, FullWip, InclineWip, MobileManipulator,
    MobilePlatform, Pendulum, PlanarWip, TelescopingWip, ThreeLinkArm, TwoLinkArm,
};
use wip_runtime::nalgebra::{DMatrix, DVector, SMatrix, SVector};
use wip_runtime::{Constrained, Model, ReducedRegressor, Regressor};
use wip_tests::{max_abs, Rng, SampleVector};

/// Singular-value ratio below which stacked regressor columns count as dependent.
const RANK: f64 = 1e-8;

/// Numerical rank of `R × C` blocks stacked into one matrix: singular values above
/// `RANK · σ_max`.
fn stacked_rank<const R: usize, const C: usize>(blocks: &[SMatrix<f64, R, C>]) -> (usize, f64) {
    let w = DMatrix::from_fn(blocks.len() * R, C, |r, c| blocks[r / R][(r % R, c)]);
    let sv = w.singular_values();
    let max = sv.max();
    let rank = sv.iter().filter(|&&s| s > RANK * max).count();
    (rank, sv.min() / max)
}

/// Y P, Φ P, Y_b P_b against M, C, G; Y_b P_b = Y P; Y_b of full column rank and Y of rank NB
/// (the regrouping is complete: nothing identifiable was lost and nothing dependent kept).
fn check<M, const N: usize, const NP: usize, const NB: usize>(model: &M, seed: u64)
where
    M: Regressor<N, NP, NB>,
{
    assert!(M::BASE_FULL_RANK, "{}: the macro reports an incomplete regrouping", M::NAME);
    let p = model.standard_parameters::<f64>();
    let pb = model.base_parameters::<f64>();
    let mut rng = Rng::new(seed);
    let mut stacked_b = Vec::new();
    let mut stacked = Vec::new();
    for _ in 0..40 {
        let q: SVector<f64, N> = rng.vector(2.5);
        let qd: SVector<f64, N> = rng.vector(2.0);
        let qdd: SVector<f64, N> = rng.vector(2.0);
        let qd_r: SVector<f64, N> = rng.vector(2.0);
        let qdd_r: SVector<f64, N> = rng.vector(2.0);
        let tau = model.mass_matrix(&q) * qdd + model.coriolis_vector(&q, &qd) + model.gravity(&q);
        let scale = max_abs(&tau).max(1.0);
        let y = model.regressor(&q, &qd, &qdd);
        assert!(max_abs(&(y * p - tau)) < 1e-11 * scale, "{}: Y P ≠ M q̈ + C q̇ + G", M::NAME);
        let phi = model.slotine_li_regressor(&q, &qd, &qd_r, &qdd_r);
        let tau_r = model.mass_matrix(&q) * qdd_r
            + model.coriolis_matrix(&q, &qd) * qd_r
            + model.gravity(&q);
        assert!(
            max_abs(&(phi * p - tau_r)) < 1e-11 * max_abs(&tau_r).max(1.0),
            "{}: Φ P ≠ M q̈_r + C q̇_r + G",
            M::NAME
        );
        let yb = model.base_regressor(&q, &qd, &qdd);
        assert!(max_abs(&(yb * pb - tau)) < 1e-11 * scale, "{}: Y_b P_b ≠ M q̈ + C q̇ + G", M::NAME);
        assert!(max_abs(&(yb * pb - y * p)) < 1e-11 * scale, "{}: Y_b P_b ≠ Y P", M::NAME);
        stacked_b.push(yb);
        stacked.push(y);
    }
    let (rank_b, ratio) = stacked_rank(&stacked_b);
    assert_eq!(rank_b, NB, "{}: base regressor rank-deficient (σ_min/σ_max = {ratio:e})", M::NAME);
    assert_eq!(stacked_rank(&stacked).0, NB, "{}: rank Y ≠ number of base parameters", M::NAME);
}

#[test]
fn regressors_reproduce_the_dynamics_with_minimal_base_parameters() {
    check(&PlanarWip::default(), 61);
    check(&Pendulum::default(), 62);
    check(&TwoLinkArm::default(), 63);
    check(&CartPole::default(), 64);
    check(&DoublePendulumWip::default(), 65);
    check(&FullWip::default(), 66);
    check(&AsymmetricWip::default(), 69);
    check(&MobilePlatform::default(), 70);
    check(&ThreeLinkArm::default(), 71);
    check(&InclineWip::default(), 72);
    check(&TelescopingWip::default(), 73);
    check(&MobileManipulator::default(), 74);
    // From the Newton–Euler regressor, base parameters from the energy model.
    check(&wip_models::Puma560::default(), 75);
    check(&wip_models::SpatialChain6::default(), 76);
}

/// Ȳ P and Ȳ_b P̄_b against M̄ ν̇ + C̄ ν + Ḡ; Ȳ against Sᵀ Y(q, Sν, Sν̇ + Ṡν) computed from the
/// unreduced regressor; Ȳ_b of full column rank and Ȳ of rank NR.
fn check_reduced<
    M,
    const N: usize,
    const NV: usize,
    const NC: usize,
    const NU: usize,
    const NP: usize,
    const NB: usize,
    const NR: usize,
>(
    model: &M,
    seed: u64,
) where
    M: Constrained<N, NV, NC, NU> + Regressor<N, NP, NB> + ReducedRegressor<N, NV, NP, NR>,
{
    assert!(M::REDUCED_BASE_FULL_RANK, "{}: incomplete reduced regrouping", M::NAME);
    let p = model.standard_parameters::<f64>();
    let pr = model.reduced_base_parameters::<f64>();
    let mut rng = Rng::new(seed);
    let mut stacked_b = Vec::new();
    let mut stacked = Vec::new();
    for _ in 0..40 {
        let q: SVector<f64, N> = rng.vector(2.5);
        let nu: SVector<f64, NV> = rng.vector(2.0);
        let nud: SVector<f64, NV> = rng.vector(2.0);
        let want = model.reduced_mass_matrix(&q) * nud
            + model.reduced_coriolis_vector(&q, &nu)
            + model.reduced_gravity(&q);
        let scale = max_abs(&want).max(1.0);
        let yr = model.reduced_regressor(&q, &nu, &nud);
        assert!(max_abs(&(yr * p - want)) < 1e-10 * scale, "{}: Ȳ P ≠ M̄ν̇ + C̄ν + Ḡ", M::NAME);
        let yrb = model.reduced_base_regressor(&q, &nu, &nud);
        assert!(max_abs(&(yrb * pr - want)) < 1e-10 * scale, "{}: Ȳ_b P̄_b ≠ M̄ν̇ + C̄ν + Ḡ", M::NAME);
        let s = model.null_space_basis(&q);
        let qd = s * nu;
        let qdd = s * nud + model.null_space_basis_rate(&q, &qd) * nu;
        let from_y = s.transpose() * model.regressor(&q, &qd, &qdd);
        assert!(
            max_abs(&(yr - from_y)) < 1e-10 * max_abs(&from_y).max(1.0),
            "{}: Ȳ ≠ Sᵀ Y(q, Sν, Sν̇ + Ṡν)",
            M::NAME
        );
        stacked_b.push(yrb);
        stacked.push(yr);
    }
    let (rank_b, ratio) = stacked_rank(&stacked_b);
    assert_eq!(rank_b, NR, "{}: reduced base regressor rank-deficient ({ratio:e})", M::NAME);
    assert_eq!(stacked_rank(&stacked).0, NR, "{}: rank Ȳ ≠ reduced base count", M::NAME);
}

#[test]
fn reduced_regressors_reproduce_the_reduced_dynamics() {
    check_reduced(&FullWip::default(), 67);
    check_reduced(&AsymmetricWip::default(), 75);
    check_reduced(&MobilePlatform::default(), 76);
    check_reduced(&MobileManipulator::default(), 77);
}

#[test]
fn full_wip_reduced_regrouping_merges_wheel_spin_into_travel() {
    // Rolling without slipping ties each wheel's spin to the chassis' travel: θ̇_w = v/r ± ω d/2r,
    // so the spin inertia I_yy enters the translational mass as I_yy/r² (the chapter's
    // M + 2M_w + 2I_w/r² of eq. 3.79) and leaves no column of its own: two fewer base parameters
    // than in full coordinates.
    let full = <FullWip as Regressor<6, 40, 25>>::BASE_PARAMETERS;
    let reduced = <FullWip as ReducedRegressor<6, 3, 40, 23>>::REDUCED_BASE_PARAMETERS;
    assert_eq!(full[0], "chassis.m + pendulum.m + wheel_r.m + wheel_l.m");
    assert_eq!(
        reduced[0],
        "chassis.m + pendulum.m + wheel_r.m + (1/r^2)*wheel_r.I_yy + wheel_l.m + (1/r^2)*wheel_l.I_yy"
    );
    assert!(full.contains(&"wheel_r.I_yy") && !reduced.contains(&"wheel_r.I_yy"));
}

#[test]
fn two_link_arm_base_parameters_are_the_textbook_groups() {
    // Planar 2R arm with gravity in its plane: six base parameters, the classical regrouping of
    // the second link's mass into the first link's first moment and inertia (Khalil & Dombre,
    // "Modeling, Identification and Control of Robots", 2002, §12.5: MX1R = MX1 + a2 M2,
    // ZZ1R = ZZ1 + a2² M2), everything else unidentifiable or kept as is.
    let names = <TwoLinkArm as Regressor<2, 20, 6>>::BASE_PARAMETERS;
    assert_eq!(
        names,
        [
            "upper.mc_x + (l1)*fore.m",
            "upper.mc_y",
            "upper.I_zz + (l1^2)*fore.m",
            "fore.mc_x",
            "fore.mc_y",
            "fore.I_zz"
        ]
    );
}

/// Least squares on noisy torques recovers the planar WIP's base parameters: with noise of
/// standard deviation σ on every torque sample, the estimate's error is of order σ/√samples
/// relative to the regressor's scale; we allow 5 standard errors.
#[test]
fn identification_recovers_base_parameters_within_the_noise() {
    let p = PlanarWip::default();
    let truth = p.base_parameters::<f64>();
    let mut rng = Rng::new(68);
    let samples = 400;
    let sigma = 1e-3;
    let mut w = DMatrix::zeros(2 * samples, truth.len());
    let mut y = DVector::zeros(2 * samples);
    for i in 0..samples {
        let q = SVector::<f64, 2>::new(rng.uniform(-1.0, 1.0), rng.uniform(-0.6, 0.6));
        let qd: SVector<f64, 2> = rng.vector(2.0);
        let qdd: SVector<f64, 2> = rng.vector(4.0);
        let tau = p.mass_matrix(&q) * qdd + p.coriolis_vector(&q, &qd) + p.gravity(&q);
        let yb = p.base_regressor(&q, &qd, &qdd);
        for k in 0..2 {
            // Box–Muller noise from the seeded source.
            let (u1, u2) = (rng.unit().max(1e-300), rng.unit());
            let noise = sigma * (-2.0 * u1.ln()).sqrt() * (2.0 * core::f64::consts::PI * u2).cos();
            y[2 * i + k] = tau[k] + noise;
            for c in 0..truth.len() {
                w[(2 * i + k, c)] = yb[(k, c)];
            }
        }
    }
    let estimate = w.clone().svd(true, true).solve(&y, 1e-12).expect("least squares");
    // Standard errors from (WᵀW)⁻¹ σ².
    let cov = (w.transpose() * &w).try_inverse().expect("full rank") * (sigma * sigma);
    for c in 0..truth.len() {
        let se = cov[(c, c)].sqrt();
        let err = (estimate[c] - truth[c]).abs();
        assert!(
            err < 5.0 * se + 1e-12,
            "base parameter {c}: error {err:e} vs standard error {se:e}"
        );
    }
}
