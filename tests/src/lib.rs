//! Support for the cross-crate tests in `tests/`: seeded random samples and the structural checks
//! every generated model must pass, each against an independent computation (finite differences of
//! the generated M and P, or the closed-form identities of the chapter's Sect. 3.3.5).
#![warn(missing_docs)]

use wip_runtime::nalgebra::{DMatrix, DVector, SMatrix, SVector};
use wip_runtime::reference::{self, ReferenceWorkspace};
use wip_runtime::urdf::UrdfRobot;
use wip_runtime::{Constrained, ElementaryKind, Model};

/// The workspace's seeded random generator (SplitMix64, `wip-rng`), so every test sees the same
/// samples.
pub use wip_rng::Rng;

/// [`Rng`] samples as the nalgebra vectors the tests compare.
pub trait SampleVector {
    /// A vector with entries uniform in [−a, a), drawn in index order.
    fn vector<const N: usize>(&mut self, a: f64) -> SVector<f64, N>;
}

impl SampleVector for Rng {
    fn vector<const N: usize>(&mut self, a: f64) -> SVector<f64, N> {
        SVector::from_fn(|_, _| self.uniform(-a, a))
    }
}

/// Largest absolute entry.
pub fn max_abs<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> f64 {
    m.iter().fold(0.0, |a, x| a.max(x.abs()))
}

/// `‖a − b‖_max / max(1, ‖b‖_max)`: relative where values are large, absolute near zero.
pub fn rel_err<const R: usize, const C: usize>(
    a: &SMatrix<f64, R, C>,
    b: &SMatrix<f64, R, C>,
) -> f64 {
    max_abs(&(a - b)) / max_abs(b).max(1.0)
}

/// Central-difference derivative of M along q̇: `Ṁ ≈ (M(q + h q̇) − M(q − h q̇)) / 2h`.
pub fn mass_matrix_rate<M: Model<N>, const N: usize>(
    model: &M,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
) -> SMatrix<f64, N, N> {
    let h = 1e-6;
    (model.mass_matrix(&(q + qd * h)) - model.mass_matrix(&(q - qd * h))) / (2.0 * h)
}

/// Central-difference gradient of a scalar function of q.
pub fn gradient<const N: usize>(
    f: impl Fn(&SVector<f64, N>) -> f64,
    q: &SVector<f64, N>,
) -> SVector<f64, N> {
    let h = 1e-6;
    SVector::from_fn(|j, _| {
        let mut e = SVector::<f64, N>::zeros();
        e[j] = h;
        (f(&(q + e)) - f(&(q - e))) / (2.0 * h)
    })
}

/// The worst residuals of the structural checks over `samples` random states, each normalised
/// by the size of what it compares.
#[derive(Clone, Copy, Debug, Default)]
pub struct Structure {
    /// Property 3.4 checked against the reference CRBA, each triangle on its own:
    /// `max(‖upper(M − M_CRBA)‖, ‖lower(M − M_CRBA)‖) / ‖M_CRBA‖`. The emitter writes both
    /// triangles of M from one value, so `M − Mᵀ` would be zero whatever that value is; against
    /// an independent M, a wrong entry shows in the triangle that holds it.
    pub triangles: f64,
    /// Smallest eigenvalue of M over the samples (Property 3.5; must be > 0).
    pub min_eigenvalue: f64,
    /// `‖N + Nᵀ‖ / ‖Ṁ‖` with `N = Ṁ − 2C`, Ṁ by central differences (Property 3.15).
    pub skew: f64,
    /// `‖G − ∇P‖ / ‖G‖`, ∇P by central differences (Property 3.11).
    pub gravity_gradient: f64,
    /// `‖C q̇ − (Ṁ q̇ − ½ ∂(q̇ᵀ M q̇)/∂q)‖ / ‖C q̇‖`: the Lagrange equations (3.52–3.56) by finite
    /// differences of the generated M alone.
    pub lagrange: f64,
    /// `‖coriolis_vector − coriolis_matrix · q̇‖ / ‖C q̇‖`.
    pub coriolis_consistency: f64,
    /// `‖C − Σ_i c_i·k q̇_i‖ / ‖C‖` between the Christoffel symbols and C (eq. 3.60).
    pub christoffel_consistency: f64,
    /// `‖prepared − reference‖ / ‖reference‖` for M (CRBA), C q̇ + G (RNEA) and G, with
    /// [`Model::prepare`]'s constants: the direct methods call the same `*_with` functions and
    /// would agree with any constants, right or stale, so the comparison is with the reference
    /// algorithms, run on the model's description (frames and pseudo-inertias).
    pub prepared: f64,
}

/// Runs the structural checks on random states with |q| < `q_range`, |q̇| < 1.
pub fn structure<M: Model<N>, const N: usize>(
    model: &M,
    samples: usize,
    q_range: f64,
    seed: u64,
) -> Structure {
    let mut rng = Rng::new(seed);
    let mut s = Structure { min_eigenvalue: f64::INFINITY, ..Default::default() };
    let prepared = model.prepare::<f64>();
    let mut ws = ReferenceWorkspace::<f64, N>::new::<M>();
    for _ in 0..samples {
        let q: SVector<f64, N> = rng.vector(q_range);
        let qd: SVector<f64, N> = rng.vector(1.0);
        let m = model.mass_matrix(&q);
        let m_ref = reference::mass_matrix(model, &mut ws, &q);
        let scale = max_abs(&m_ref).max(1e-300);
        let d = m - m_ref;
        s.triangles =
            s.triangles.max(max_abs(&d.upper_triangle()).max(max_abs(&d.lower_triangle())) / scale);
        let eig = DMatrix::from_iterator(N, N, m.iter().copied()).symmetric_eigenvalues().min();
        s.min_eigenvalue = s.min_eigenvalue.min(eig);
        let c = model.coriolis_matrix(&q, &qd);
        let mdot = mass_matrix_rate(model, &q, &qd);
        let nmat = mdot - c * 2.0;
        s.skew = s.skew.max(max_abs(&(nmat + nmat.transpose())) / max_abs(&mdot).max(1.0));
        let g = model.gravity(&q);
        let grad_p = gradient(|x| model.potential_energy(x), &q);
        s.gravity_gradient = s.gravity_gradient.max(rel_err(&grad_p, &g));
        let cqd = model.coriolis_vector(&q, &qd);
        let dk = gradient(|x| (qd.transpose() * model.mass_matrix(x) * qd)[(0, 0)], &q);
        let lagrange = mdot * qd - dk * 0.5;
        s.lagrange = s.lagrange.max(rel_err(&lagrange, &cqd));
        s.coriolis_consistency = s.coriolis_consistency.max(rel_err(&(c * qd), &cqd));
        let ch = model.christoffel(&q);
        let c_from =
            SMatrix::<f64, N, N>::from_fn(|k, j| (0..N).map(|i| ch[i][j][k] * qd[i]).sum());
        s.christoffel_consistency = s.christoffel_consistency.max(rel_err(&c_from, &c));
        let nle_ref = reference::nonlinear_effects(model, &mut ws, &q, &qd);
        let g_ref = reference::gravity(model, &mut ws, &q);
        let dp = rel_err(&prepared.mass_matrix(&q), &m_ref)
            .max(rel_err(&(prepared.coriolis_vector(&q, &qd) + prepared.gravity(&q)), &nle_ref))
            .max(rel_err(&prepared.nonlinear_effects(&q, &qd), &nle_ref))
            .max(rel_err(&prepared.gravity(&q), &g_ref));
        s.prepared = s.prepared.max(dp);
    }
    s
}

impl Structure {
    /// Asserts every residual is within `fd_tol` (finite-difference checks) or `exact_tol`
    /// (identities that hold to rounding), and that M is positive definite.
    pub fn assert_ok(&self, name: &str, exact_tol: f64, fd_tol: f64) {
        assert!(
            self.triangles <= exact_tol,
            "{name}: a triangle of M differs from the reference CRBA's: {self:?}"
        );
        assert!(self.min_eigenvalue > 0.0, "{name}: M not positive definite: {self:?}");
        assert!(self.skew <= fd_tol, "{name}: Ṁ − 2C not skew-symmetric: {self:?}");
        assert!(self.gravity_gradient <= fd_tol, "{name}: G ≠ ∇P: {self:?}");
        assert!(
            self.lagrange <= fd_tol,
            "{name}: C q̇ disagrees with the Lagrange equations: {self:?}"
        );
        assert!(self.coriolis_consistency <= exact_tol, "{name}: C q̇ ≠ C·q̇: {self:?}");
        assert!(self.christoffel_consistency <= exact_tol, "{name}: C ≠ Σ c_ijk q̇_i: {self:?}");
        assert!(
            self.prepared <= exact_tol,
            "{name}: the prepared M, C q̇ + G or G differs from the reference: {self:?}"
        );
    }
}

/// Worst relative errors of M (CRBA), C q̇ + G (RNEA), G, M q̈ + C q̇ + G, K + P, the one-call
/// `nonlinear_effects` (RNEA) and the generated forward dynamics (RNEA and a dense Cholesky
/// solve of the CRBA M) against the runtime's numerical reference algorithms, over seeded random
/// states.
pub fn compare_with_reference<M: Model<N>, const N: usize>(
    model: &M,
    samples: usize,
    seed: u64,
) -> [f64; 7] {
    let mut ws = ReferenceWorkspace::<f64, N>::new::<M>();
    let mut rng = Rng::new(seed);
    let mut worst = [0.0f64; 7];
    for _ in 0..samples {
        let q = rng.vector::<N>(3.0);
        let qd = rng.vector::<N>(2.0);
        let qdd = rng.vector::<N>(2.0);
        let m = model.mass_matrix(&q);
        worst[0] = worst[0].max(rel_err(&m, &reference::mass_matrix(model, &mut ws, &q)));
        let nle = model.coriolis_vector(&q, &qd) + model.gravity(&q);
        worst[1] =
            worst[1].max(rel_err(&nle, &reference::nonlinear_effects(model, &mut ws, &q, &qd)));
        worst[2] =
            worst[2].max(rel_err(&model.gravity(&q), &reference::gravity(model, &mut ws, &q)));
        let tau = m * qdd + nle;
        worst[3] = worst[3]
            .max(rel_err(&tau, &reference::inverse_dynamics(model, &mut ws, &q, &qd, &qdd)));
        let k = model.kinetic_energy(&q, &qd) + model.potential_energy(&q);
        let k_ref = reference::kinetic_energy(model, &mut ws, &q, &qd)
            + reference::potential_energy(model, &mut ws, &q);
        worst[4] = worst[4].max((k - k_ref).abs() / k_ref.abs().max(1.0));
        // The one-call form, whichever derivation the macro emitted for it.
        let combined = model.nonlinear_effects(&q, &qd);
        worst[5] = worst[5]
            .max(rel_err(&combined, &reference::nonlinear_effects(model, &mut ws, &q, &qd)));
        let qdd_ref = reference::try_forward_dynamics(model, &mut ws, &q, &qd, &tau)
            .expect("M is positive definite at every sample");
        let qdd_gen = model.try_forward_dynamics(&q, &qd, &tau).expect("finite forward dynamics");
        worst[6] = worst[6].max(rel_err(&qdd_gen, &qdd_ref));
    }
    worst
}

/// Asserts every error of [`compare_with_reference`] is within `tol` (relative).
pub fn assert_agrees<M: Model<N>, const N: usize>(model: &M, samples: usize, seed: u64, tol: f64) {
    let w = compare_with_reference(model, samples, seed);
    let labels = [
        "M (CRBA)",
        "C q̇ + G (RNEA)",
        "G (RNEA)",
        "M q̈ + C q̇ + G (RNEA)",
        "K + P",
        "nonlinear_effects (RNEA)",
        "forward_dynamics (RNEA + Cholesky)",
    ];
    for (l, e) in labels.iter().zip(w) {
        assert!(
            e <= tol,
            "{}: {l} differs from the reference by {e:e} (tolerance {tol:e})",
            M::NAME
        );
    }
}

/// One classical Runge–Kutta step of the reduced dynamics q̇ = S ν, M̄ ν̇ = B̄ u − (C̄ν + Ḡ)
/// with constant inputs `u`: the tests' integrator, independent of the runtime's simulators.
pub fn reduced_rk4_step<M, const N: usize, const NV: usize, const NC: usize, const NU: usize>(
    model: &M,
    (q, nu): (&mut SVector<f64, N>, &mut SVector<f64, NV>),
    u: &SVector<f64, NU>,
    dt: f64,
) where
    M: Constrained<N, NV, NC, NU>,
{
    let f = |q: &SVector<f64, N>, nu: &SVector<f64, NV>| {
        let rhs = model.reduced_input_matrix(q) * u - model.reduced_nonlinear_effects(q, nu);
        let nud = model.reduced_mass_matrix(q).cholesky().expect("M̄ SPD").solve(&rhs);
        (model.null_space_basis(q) * nu, nud)
    };
    let (k1q, k1v) = f(q, nu);
    let (k2q, k2v) = f(&(*q + k1q * (dt / 2.0)), &(*nu + k1v * (dt / 2.0)));
    let (k3q, k3v) = f(&(*q + k2q * (dt / 2.0)), &(*nu + k2v * (dt / 2.0)));
    let (k4q, k4v) = f(&(*q + k3q * dt), &(*nu + k3v * dt));
    *q += (k1q + k2q * 2.0 + k3q * 2.0 + k4q) * (dt / 6.0);
    *nu += (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (dt / 6.0);
}

/// A S = 0, M̄ = SᵀMS, C̄ν = Sᵀ(M Ṡ ν + C(q, Sν) S ν), Ḡ = SᵀG, the one-call C̄ν + Ḡ, B̄ = SᵀB, Ṡ by finite
/// differences, and d/dt M̄ − 2C̄ skew-symmetric.
pub fn check_reduced<M, const N: usize, const NV: usize, const NC: usize, const NU: usize>(
    model: &M,
    seed: u64,
) where
    M: Constrained<N, NV, NC, NU>,
{
    let mut rng = Rng::new(seed);
    let mut accepted = 0;
    for _ in 0..1000 {
        if accepted == 50 {
            break;
        }
        let q: SVector<f64, N> = rng.vector(2.0);
        let nu: SVector<f64, NV> = rng.vector(1.5);
        let s = model.null_space_basis(&q);
        // A null space that divides by a configuration-dependent determinant grows without bound
        // near its singular poses, and with it the finite-difference error of the Ṡ and
        // d/dt M̄ checks: keep to poses where S is moderate (|S| ≤ 20).
        if M::NULL_SPACE_SINGULAR.is_some() && max_abs(&s) > 20.0 {
            continue;
        }
        accepted += 1;
        let a = model.constraint_matrix(&q);
        assert!(max_abs(&(a * s)) < 1e-13, "{}: A S ≠ 0", M::NAME);
        let qd = s * nu;
        let m = model.mass_matrix(&q);
        let mb = model.reduced_mass_matrix(&q);
        assert!(
            max_abs(&(mb - s.transpose() * m * s)) < 1e-12 * max_abs(&mb).max(1.0),
            "{}: M̄ ≠ SᵀMS",
            M::NAME
        );
        let h = 1e-6;
        let sdot_fd = (model.null_space_basis(&(q + qd * h))
            - model.null_space_basis(&(q - qd * h)))
            / (2.0 * h);
        let sdot = model.null_space_basis_rate(&q, &qd);
        assert!(
            max_abs(&(sdot - sdot_fd)) < 1e-7 * max_abs(&sdot).max(1.0),
            "{}: Ṡ = {sdot} differs from finite differences {sdot_fd} at {q}",
            M::NAME,
        );
        let cnu = model.reduced_coriolis_vector(&q, &nu);
        let want = s.transpose() * (m * sdot * nu + model.coriolis_vector(&q, &qd));
        assert!(
            max_abs(&(cnu - want)) < 1e-11 * max_abs(&want).max(1.0),
            "{}: C̄ν ≠ Sᵀ(MṠν + C q̇)",
            M::NAME
        );
        let cb = model.reduced_coriolis_matrix(&q, &nu);
        assert!(
            max_abs(&(cb * nu - cnu)) < 1e-11 * max_abs(&cnu).max(1.0),
            "{}: C̄ ν ≠ C̄ν",
            M::NAME
        );
        let gb = model.reduced_gravity(&q);
        assert!(max_abs(&(gb - s.transpose() * model.gravity(&q))) < 1e-12 * max_abs(&gb).max(1.0));
        let nb = model.reduced_nonlinear_effects(&q, &nu);
        let want = s.transpose() * (m * sdot * nu + model.nonlinear_effects(&q, &qd));
        assert!(
            max_abs(&(nb - want)) < 1e-11 * max_abs(&want).max(1.0),
            "{}: C̄ν + Ḡ ≠ Sᵀ(MṠν + C q̇ + G)",
            M::NAME
        );
        let bb = model.reduced_input_matrix(&q);
        assert!(
            max_abs(&(bb - s.transpose() * model.input_matrix(&q))) < 1e-12 * max_abs(&bb).max(1.0)
        );
        let mbdot = (model.reduced_mass_matrix(&(q + qd * h))
            - model.reduced_mass_matrix(&(q - qd * h)))
            / (2.0 * h);
        let nmat: SMatrix<f64, NV, NV> = mbdot - cb * 2.0;
        assert!(
            max_abs(&(nmat + nmat.transpose())) < 1e-6 * max_abs(&mbdot).max(1.0),
            "{}: d/dt M̄ − 2C̄ not skew",
            M::NAME
        );
    }
    assert_eq!(accepted, 50, "{}: too few poses away from S(q)'s singular set", M::NAME);
}

/// The reduced dynamics against the unreduced ones with constraint forces, by the runtime's
/// reference algorithms: at seeded random (q, ν, u), with q̇ = S ν,
///
///   M q̈ − Aᵀ λ = B u − h(q, q̇),   A q̈ = −Ȧ q̇,
///
/// (M from the reference CRBA, h from the reference RNEA at q̈ = 0, Ȧ q̇ exactly by a dual-number
/// derivative of the generated A along q̇) solved for q̈ and the multipliers λ, must give the
/// q̈ = S ν̇ + Ṡ ν of the reduced equations M̄ ν̇ = B̄ u − (C̄ν + Ḡ), to 1e-9 relative. This
/// checks S, Ṡ and the reduced forms against physics that knows nothing of S: only A, B and the
/// links enter. Returns the largest |λ| met (the constraint forces are not zero in general, so
/// a caller can assert the check exercised them).
pub fn check_against_multipliers<
    M,
    const N: usize,
    const NV: usize,
    const NC: usize,
    const NU: usize,
>(
    model: &M,
    seed: u64,
) -> f64
where
    M: Constrained<N, NV, NC, NU>,
{
    use wip_runtime::linearize::Dual64;
    let mut rng = Rng::new(seed);
    let mut ws = ReferenceWorkspace::<f64, N>::new::<M>();
    let (mut accepted, mut largest_force) = (0, 0.0f64);
    for _ in 0..400 {
        if accepted == 20 {
            break;
        }
        let q: SVector<f64, N> = rng.vector(2.0);
        let nu: SVector<f64, NV> = rng.vector(1.5);
        let u: SVector<f64, NU> = rng.vector(1.0);
        let s = model.null_space_basis(&q);
        if M::NULL_SPACE_SINGULAR.is_some() && max_abs(&s) > 20.0 {
            continue; // near S's singular set the comparison measures conditioning
        }
        accepted += 1;
        let qd = s * nu;
        // Ȧ q̇ = (d/dε) A(q + ε q̇) q̇ at ε = 0.
        let q_dual = SVector::<Dual64, N>::from_fn(|i, _| Dual64::new(q[i], qd[i]));
        let a_dual = model.constraint_matrix(&q_dual);
        let a = a_dual.map(|x| x.re);
        let a_rate_qd = a_dual.map(|x| x.eps) * qd;
        let m = reference::mass_matrix(model, &mut ws, &q);
        let h = reference::inverse_dynamics(model, &mut ws, &q, &qd, &SVector::zeros());
        let rhs_force = model.input_matrix(&q) * u - h;
        // KKT system [M −Aᵀ; A 0] [q̈; λ] = [B u − h; −Ȧ q̇].
        let size = N + NC;
        let mut kkt = DMatrix::<f64>::zeros(size, size);
        let mut rhs = wip_runtime::nalgebra::DVector::<f64>::zeros(size);
        for i in 0..N {
            for j in 0..N {
                kkt[(i, j)] = m[(i, j)];
            }
            for r in 0..NC {
                kkt[(i, N + r)] = -a[(r, i)];
                kkt[(N + r, i)] = a[(r, i)];
            }
            rhs[i] = rhs_force[i];
        }
        for r in 0..NC {
            rhs[N + r] = -a_rate_qd[r];
        }
        let solution = kkt.lu().solve(&rhs).expect("KKT matrix regular where A has full rank");
        let qdd_kkt = SVector::<f64, N>::from_fn(|i, _| solution[i]);
        let lambda_max = (0..NC).map(|r| solution[N + r].abs()).fold(0.0, f64::max);
        largest_force = largest_force.max(lambda_max);

        let rhs_reduced =
            model.reduced_input_matrix(&q) * u - model.reduced_nonlinear_effects(&q, &nu);
        let nud = model.reduced_mass_matrix(&q).cholesky().expect("M̄ SPD").solve(&rhs_reduced);
        let qdd_reduced = s * nud + model.null_space_basis_rate(&q, &qd) * nu;
        let err = max_abs(&(qdd_reduced - qdd_kkt)) / max_abs(&qdd_kkt).max(1.0);
        assert!(
            err < 1e-9,
            "{}: reduced q̈ = {qdd_reduced} differs from the multiplier solution {qdd_kkt} by {err:e} at q = {q}",
            M::NAME
        );
    }
    assert_eq!(accepted, 20, "{}: too few poses away from S(q)'s singular set", M::NAME);
    largest_force
}

/// The runtime's URDF loader on `path` (general rotation matrices and axes, no elementary
/// decomposition), with `base` elementary joints in front: the description a URDF model's
/// generated code is compared with in [`agrees_with_loader`].
///
/// # Panics
/// If the file does not load, or the base does not apply (a test's mistake).
pub fn loader(path: &str, base: &[(ElementaryKind, usize, &str)]) -> UrdfRobot {
    let robot = UrdfRobot::from_file(path).unwrap_or_else(|e| panic!("{e}"));
    if base.is_empty() {
        robot
    } else {
        robot.with_base(base).unwrap_or_else(|e| panic!("{e}"))
    }
}

/// `‖a − b‖_max / ‖b‖_max`.
fn relative(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).amax() / b.amax().max(f64::MIN_POSITIVE)
}

/// The generated M, C q̇ + G, G and C q̇ against the loader's CRBA/RNEA at seeded states, to
/// 1e-12 relative; the coordinates must be the loader's, in its order.
///
/// # Panics
/// Where they differ (the test's failure).
pub fn agrees_with_loader<M: Model<N>, const N: usize>(model: &M, robot: &UrdfRobot, seed: u64) {
    assert_eq!(M::COORDINATES.as_slice(), robot.coordinates(), "{}: coordinates", M::NAME);
    let mut rng = Rng::new(seed);
    let col = |v: SVector<f64, N>| DMatrix::from_column_slice(N, 1, v.as_slice());
    let dcol = |v: DVector<f64>| DMatrix::from_column_slice(N, 1, v.as_slice());
    for _ in 0..10 {
        let (q, qd): (SVector<f64, N>, SVector<f64, N>) = (rng.vector(2.0), rng.vector(2.0));
        let (dq, dqd) =
            (DVector::from_column_slice(q.as_slice()), DVector::from_column_slice(qd.as_slice()));
        let m = model.mass_matrix(&q);
        let m = DMatrix::from_column_slice(N, N, m.as_slice());
        let pairs = [
            ("M", m, robot.mass_matrix(&dq).unwrap()),
            (
                "C q̇ + G",
                col(model.nonlinear_effects(&q, &qd)),
                dcol(robot.nonlinear_effects(&dq, &dqd).unwrap()),
            ),
            ("G", col(model.gravity(&q)), dcol(robot.gravity(&dq).unwrap())),
            (
                "C q̇",
                col(model.coriolis_vector(&q, &qd)),
                dcol(robot.coriolis_vector(&dq, &dqd).unwrap()),
            ),
        ];
        for (what, generated, reference) in pairs {
            let e = relative(&generated, &reference);
            assert!(e < 1e-12, "{}: {what} differs from the loader's by {e:e}", M::NAME);
        }
    }
}
