//! The numerical reference (RNEA, CRBA, energies, `check_physical`) against dynamics written by
//! hand from textbook mechanics, independent of the derive macro.
//!
//! Every model here implements `Mechanism<N>` by hand, and `Model<N>` where the textbook gives
//! closed forms: its `mass_matrix_with`, `gravity_with`, ... are those closed forms, so they are
//! the independent side of each comparison (the 3-D body's M, G and P are methods of its own, as
//! it has no closed-form C). Where no closed form is written (the 3-D chain, a `Mechanism`
//! only), the independent side is the trace formula
//! `m_jk = Σ_i tr(∂T_i/∂q_j J_i ∂T_i/∂q_kᵀ)` built from homogeneous 4×4 matrices (nalgebra's
//! `Rotation3`, no spatial algebra) and central finite differences of it.
//!
//! Tolerances: an entry passes when `|got − want| ≤ rel · max(1, max |want|)` over the compared
//! quantity (all parameters are O(1) in SI units). `rel = 1e-10` against closed forms, `1e-6`
//! against central differences with step `1e-5` (truncation O(h²) ≈ 1e-10, rounding
//! O(ε/h) ≈ 1e-11, so a real error shows as ≥ 1e-3).

use std::cell::Cell;
use std::fmt::Write as _;

use nalgebra::{Matrix3, Matrix4, Rotation3, SMatrix, SVector, Unit, Vector3, Vector4};
use wip_rng::Rng;
use wip_runtime::reference::{
    self, forward_kinematics, inverse_dynamics, kinetic_energy, mass_matrix, potential_energy,
    try_forward_dynamics, ReferenceWorkspace,
};
use wip_runtime::{
    check_physical, check_pseudo_inertia, Elementary, ElementaryKind, Error, FrameArgument,
    InertiaDefect, LinkSpec, Mechanism, Model, Scalar,
};

// ---------------------------------------------------------------------------------------------
// Allocation counting: the reference's hot paths must not allocate once a workspace exists.

struct CountingAllocator;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: forwards to the system allocator; the counter is a const-initialized thread local of a
// `Copy` type, whose access never allocates.
unsafe impl std::alloc::GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: std::alloc::Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        // SAFETY: same contract as ours.
        unsafe { std::alloc::System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: std::alloc::Layout) {
        // SAFETY: same contract as ours.
        unsafe { std::alloc::System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

// ---------------------------------------------------------------------------------------------
// Helpers.

/// [`Rng`] (the workspace's seeded generator) samples as nalgebra vectors.
trait SampleVector {
    /// Entries uniform in `[−half_width, half_width)`, in index order.
    fn vector<const N: usize>(&mut self, half_width: f64) -> SVector<f64, N>;
}

impl SampleVector for Rng {
    fn vector<const N: usize>(&mut self, half_width: f64) -> SVector<f64, N> {
        SVector::from_fn(|_, _| self.uniform(-half_width, half_width))
    }
}

const SAMPLES: usize = 200;
const CLOSED_FORM: f64 = 1e-10;
const FINITE_DIFFERENCE: f64 = 1e-6;
const STEP: f64 = 1e-5;

fn cv<T: Scalar>(x: f64) -> T {
    nalgebra::convert(x)
}

const fn rot(axis: usize, argument: usize) -> Elementary {
    Elementary { kind: ElementaryKind::Rotation, axis, argument }
}

const fn trans(axis: usize, argument: usize) -> Elementary {
    Elementary { kind: ElementaryKind::Translation, axis, argument }
}

fn arg<T: Scalar, const N: usize>(
    value: T,
    gradient: [T; N],
    convective: T,
) -> FrameArgument<T, N> {
    FrameArgument { value, gradient: SVector::from(gradient), convective }
}

/// A rotational inertia about the centre of mass with the given principal moments (kg·m²),
/// turned by roll–pitch–yaw angles so that every product of inertia is non-zero.
fn full_inertia(principal: [f64; 3], rpy: [f64; 3]) -> Matrix3<f64> {
    let r = Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]).into_inner();
    r * Matrix3::from_diagonal(&Vector3::from(principal)) * r.transpose()
}

/// Pseudo-inertia from mass `m`, centre of mass `c` and rotational inertia `I_c` about the centre
/// of mass, all in the link frame: `Σ = ½ tr(I_c) 1 − I_c + m c cᵀ`, `J = [Σ m c; m cᵀ m]`
/// (parallel-axis theorem on `Σ = ∫ p pᵀ dm`, with `I = tr(Σ) 1 − Σ` inverted).
fn pseudo_inertia<T: Scalar>(m: f64, c: [f64; 3], inertia_com: &Matrix3<f64>) -> Matrix4<T> {
    let c = Vector3::from(c);
    let sigma =
        Matrix3::identity() * (0.5 * inertia_com.trace()) - inertia_com + c * c.transpose() * m;
    let mut j = Matrix4::zeros();
    j.fixed_view_mut::<3, 3>(0, 0).copy_from(&sigma);
    j.fixed_view_mut::<3, 1>(0, 3).copy_from(&(c * m));
    j.fixed_view_mut::<1, 3>(3, 0).copy_from(&(c * m).transpose());
    j[(3, 3)] = m;
    j.map(cv)
}

/// Term-by-term comparison; on failure prints every entry with its difference.
#[track_caller]
fn assert_close<const R: usize, const C: usize>(
    what: &str,
    got: &SMatrix<f64, R, C>,
    want: &SMatrix<f64, R, C>,
    rel: f64,
) {
    let tolerance = rel * want.amax().max(1.0);
    if (got - want).amax() <= tolerance {
        return;
    }
    let mut report = format!("{what}: tolerance {tolerance:e}\n");
    for r in 0..R {
        for c in 0..C {
            let (g, w) = (got[(r, c)], want[(r, c)]);
            let verdict = if (g - w).abs() <= tolerance { "agrees" } else { "DIFFERS" };
            let _ = writeln!(
                report,
                "  [{r}][{c}] got {g:+.15e} want {w:+.15e} diff {:+.3e} {verdict}",
                g - w
            );
        }
    }
    panic!("{report}");
}

#[track_caller]
fn assert_close_scalar(what: &str, got: f64, want: f64, rel: f64) {
    assert_close(what, &SMatrix::<f64, 1, 1>::new(got), &SMatrix::<f64, 1, 1>::new(want), rel);
}

/// `C(q, q̇) q̇ = Ṁ q̇ − ½ ∂(q̇ᵀ M q̇)/∂q` (the Euler–Lagrange equations with `K = ½ q̇ᵀ M q̇`) by
/// central differences of `mass`.
fn coriolis_by_differences<const N: usize>(
    mass: impl Fn(&SVector<f64, N>) -> SMatrix<f64, N, N>,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
) -> SVector<f64, N> {
    let m_dot = (mass(&(q + qd * STEP)) - mass(&(q - qd * STEP))) / (2.0 * STEP);
    let gradient = SVector::<f64, N>::from_fn(|k, _| {
        let mut e = SVector::<f64, N>::zeros();
        e[k] = STEP;
        let quadratic = |m: SMatrix<f64, N, N>| qd.dot(&(m * qd));
        (quadratic(mass(&(q + e))) - quadratic(mass(&(q - e)))) / (2.0 * STEP)
    });
    m_dot * qd - gradient * 0.5
}

/// `G(q) = ∂P/∂q` by central differences of `potential`.
fn gravity_by_differences<const N: usize>(
    potential: impl Fn(&SVector<f64, N>) -> f64,
    q: &SVector<f64, N>,
) -> SVector<f64, N> {
    SVector::from_fn(|k, _| {
        let mut e = SVector::<f64, N>::zeros();
        e[k] = STEP;
        (potential(&(q + e)) - potential(&(q - e))) / (2.0 * STEP)
    })
}

/// Homogeneous matrix of an elementary transform and its derivative by the argument:
/// `Rot(u, a)` with `d/da = Rot(u, a) [u]×`, `Trans(u, a)` with `d/da = [0 u; 0 0]`.
fn homogeneous(elementary: &Elementary, a: f64) -> (Matrix4<f64>, Matrix4<f64>) {
    let mut u = Vector3::zeros();
    u[elementary.axis] = 1.0;
    let mut t = Matrix4::identity();
    let mut dt = Matrix4::zeros();
    match elementary.kind {
        ElementaryKind::Rotation => {
            let r = Rotation3::from_axis_angle(&Unit::new_normalize(u), a).into_inner();
            t.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
            dt.fixed_view_mut::<3, 3>(0, 0).copy_from(&(r * u.cross_matrix()));
        }
        ElementaryKind::Translation => {
            t.fixed_view_mut::<3, 1>(0, 3).copy_from(&(u * a));
            dt.fixed_view_mut::<3, 1>(0, 3).copy_from(&u);
        }
    }
    (t, dt)
}

/// The Lagrangian side, from homogeneous matrices only: link poses `T_i(q)`, the trace formula
/// `M_jk = Σ_i tr(∂T_i/∂q_j J_i ∂T_i/∂q_kᵀ)` and `P = −Σ_i gᵀ (T_i J_i e₄)₀..₃`.
struct Lagrangian<const N: usize> {
    poses: Vec<Matrix4<f64>>,
    mass_matrix: SMatrix<f64, N, N>,
    potential: f64,
}

fn lagrangian<M: Mechanism<N>, const N: usize>(model: &M, q: &SVector<f64, N>) -> Lagrangian<N> {
    let mut arguments = vec![FrameArgument::default(); M::FRAME_ARGUMENTS];
    model.frame_arguments(q, &SVector::zeros(), &mut arguments);
    let mut inertias = vec![Matrix4::zeros(); M::LINKS.len()];
    model.pseudo_inertias(&mut inertias);
    let g = model.gravity_vector::<f64>();
    let mut poses: Vec<Matrix4<f64>> = Vec::new();
    let mut derivatives: Vec<[Matrix4<f64>; N]> = Vec::new();
    for link in M::LINKS {
        let (mut t, mut dt) = match link.parent {
            Some(p) => (poses[p], derivatives[p]),
            None => (Matrix4::identity(), [Matrix4::zeros(); N]),
        };
        for elementary in link.frame {
            let a = &arguments[elementary.argument];
            let (e, de) = homogeneous(elementary, a.value);
            for (j, d) in dt.iter_mut().enumerate() {
                *d = *d * e + t * de * a.gradient[j];
            }
            t *= e;
        }
        poses.push(t);
        derivatives.push(dt);
    }
    let mass_matrix = SMatrix::from_fn(|j, k| {
        derivatives
            .iter()
            .zip(&inertias)
            .map(|(dt, ji)| (dt[j] * ji * dt[k].transpose()).trace())
            .sum()
    });
    let potential = -poses
        .iter()
        .zip(&inertias)
        .map(|(t, ji)| g.dot(&(t * ji * Vector4::w()).xyz()))
        .sum::<f64>();
    Lagrangian { poses, mass_matrix, potential }
}

/// Checks `mass_matrix`, `inverse_dynamics`, `nonlinear_effects`, `gravity` and both
/// energies of the reference against the model's hand-written closed forms at one sample, and
/// `M` symmetric positive definite.
fn check_against_closed_forms<M: Model<N>, const N: usize>(
    model: &M,
    ws: &mut ReferenceWorkspace<f64, N>,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    qdd: &SVector<f64, N>,
) {
    let m = model.mass_matrix(q);
    let c = model.coriolis_vector(q, qd);
    let g = model.gravity(q);
    let crba = mass_matrix(model, ws, q);
    assert_close("CRBA M vs closed form", &crba, &m, CLOSED_FORM);
    assert_close("CRBA M symmetric", &crba, &crba.transpose(), 1e-14);
    assert!(crba.cholesky().is_some(), "CRBA M not positive definite at q = {q}");
    assert_close(
        "RNEA M q̈ + C q̇ + G",
        &inverse_dynamics(model, ws, q, qd, qdd),
        &(m * qdd + c + g),
        CLOSED_FORM,
    );
    assert_close(
        "RNEA C q̇ + G",
        &reference::nonlinear_effects(model, ws, q, qd),
        &(c + g),
        CLOSED_FORM,
    );
    assert_close("RNEA G", &reference::gravity(model, ws, q), &g, CLOSED_FORM);
    // The closed-form C matrix and Christoffel symbols against the closed-form C q̇: a check of
    // the hand derivation itself, so that the other comparisons rest on consistent formulas.
    assert_close("closed-form C(q, q̇) q̇", &(model.coriolis_matrix(q, qd) * qd), &c, CLOSED_FORM);
    let christoffel = model.christoffel(q);
    let from_symbols = SVector::<f64, N>::from_fn(|k, _| {
        (0..N)
            .flat_map(|i| (0..N).map(move |j| (i, j)))
            .map(|(i, j)| christoffel[i][j][k] * qd[i] * qd[j])
            .sum()
    });
    assert_close("closed-form Σ c_ijk q̇_i q̇_j", &from_symbols, &c, CLOSED_FORM);
    let kinetic = 0.5 * qd.dot(&(m * qd));
    assert_close_scalar(
        "kinetic energy vs ½ q̇ᵀ M q̇",
        kinetic_energy(model, ws, q, qd),
        kinetic,
        CLOSED_FORM,
    );
    assert_close_scalar(
        "potential energy",
        potential_energy(model, ws, q),
        model.potential_energy(q),
        CLOSED_FORM,
    );
    // The trace formula on the same kinematic description: a third, independent route.
    let lagrangian = lagrangian(model, q);
    assert_close("trace-formula M vs closed form", &lagrangian.mass_matrix, &m, CLOSED_FORM);
    assert_close_scalar(
        "trace-formula P vs closed form",
        lagrangian.potential,
        model.potential_energy(q),
        CLOSED_FORM,
    );
    forward_kinematics(model, ws, q);
    for (i, pose) in lagrangian.poses.iter().enumerate() {
        assert_close(M::LINKS[i].name, &ws.link_transform(i), pose, CLOSED_FORM);
    }
}

fn run_closed_form_samples<M: Model<N>, const N: usize>(model: &M, seed: u64) {
    let mut ws = ReferenceWorkspace::<f64, N>::new::<M>();
    let mut rng = Rng::new(seed);
    for _ in 0..SAMPLES {
        let q = rng.vector::<N>(std::f64::consts::PI);
        let qd = rng.vector::<N>(2.0);
        let qdd = rng.vector::<N>(3.0);
        check_against_closed_forms(model, &mut ws, &q, &qd, &qdd);
    }
}

// ---------------------------------------------------------------------------------------------
// A simple pendulum: rot_y(θ), centre of mass at [0, 0, l] (upright at θ = 0), rotational
// inertia about the centre of mass with products of inertia, gravity [0, 0, −g].
//
// p_c = [l sin θ, 0, l cos θ]  ⇒  M = m l² + I_yy,  C = 0,  P = m g l cos θ,  G = −m g l sin θ.

struct Pendulum {
    mass: f64,
    length: f64,
    inertia: Matrix3<f64>,
    gravity: f64,
}

#[derive(Clone, Debug)]
struct PendulumConstants<T> {
    m: T,
    l: T,
    iyy: T,
    g: T,
}

impl Pendulum {
    fn new() -> Self {
        Self {
            mass: 1.3,
            length: 0.7,
            inertia: full_inertia([0.02, 0.05, 0.06], [0.3, -0.2, 0.9]),
            gravity: 9.81,
        }
    }
}

impl Mechanism<1> for Pendulum {
    const NAME: &'static str = "Pendulum";
    const COORDINATES: [&'static str; 1] = ["theta"];
    const LINKS: &'static [LinkSpec] =
        &[LinkSpec { name: "bob", parent: None, frame: &[rot(1, 0)] }];
    const FRAME_ARGUMENTS: usize = 1;

    fn frame_arguments<T: Scalar>(
        &self,
        q: &SVector<T, 1>,
        qd: &SVector<T, 1>,
        out: &mut [FrameArgument<T, 1>],
    ) {
        Self::frame_arguments_with(&self.constants(), q, qd, out)
    }

    fn pseudo_inertias<T: Scalar>(&self, out: &mut [Matrix4<T>]) {
        out[0] = pseudo_inertia(self.mass, [0.0, 0.0, self.length], &self.inertia);
    }

    fn gravity_vector<T: Scalar>(&self) -> Vector3<T> {
        Vector3::new(T::zero(), T::zero(), cv(-self.gravity))
    }
}

impl Model<1> for Pendulum {
    type Constants<T: Scalar> = PendulumConstants<T>;
    const EQUATIONS_TEXT: &'static str = "M = m l^2 + I_yy; C = 0; G = -m g l sin(theta)";
    const EQUATIONS_LATEX: &'static str = r"M = m l^2 + I_{yy},\ C = 0,\ G = -m g l \sin\theta";

    fn constants<T: Scalar>(&self) -> PendulumConstants<T> {
        PendulumConstants {
            m: cv(self.mass),
            l: cv(self.length),
            iyy: cv(self.inertia[(1, 1)]),
            g: cv(self.gravity),
        }
    }

    fn mass_matrix_with<T: Scalar>(
        k: &PendulumConstants<T>,
        _q: &SVector<T, 1>,
    ) -> SMatrix<T, 1, 1> {
        SMatrix::<T, 1, 1>::new(k.m * k.l * k.l + k.iyy)
    }

    fn coriolis_matrix_with<T: Scalar>(
        _k: &PendulumConstants<T>,
        _q: &SVector<T, 1>,
        _qd: &SVector<T, 1>,
    ) -> SMatrix<T, 1, 1> {
        SMatrix::zeros()
    }

    fn coriolis_vector_with<T: Scalar>(
        _k: &PendulumConstants<T>,
        _q: &SVector<T, 1>,
        _qd: &SVector<T, 1>,
    ) -> SVector<T, 1> {
        SVector::zeros()
    }

    fn gravity_with<T: Scalar>(k: &PendulumConstants<T>, q: &SVector<T, 1>) -> SVector<T, 1> {
        SVector::<T, 1>::new(-k.m * k.g * k.l * q[0].sin())
    }

    fn christoffel_with<T: Scalar>(
        _k: &PendulumConstants<T>,
        _q: &SVector<T, 1>,
    ) -> [[[T; 1]; 1]; 1] {
        [[[T::zero()]]]
    }

    fn potential_energy_with<T: Scalar>(k: &PendulumConstants<T>, q: &SVector<T, 1>) -> T {
        k.m * k.g * k.l * q[0].cos()
    }

    fn frame_arguments_with<T: Scalar>(
        _k: &PendulumConstants<T>,
        q: &SVector<T, 1>,
        _qd: &SVector<T, 1>,
        out: &mut [FrameArgument<T, 1>],
    ) {
        out[0] = arg(q[0], [T::one()], T::zero());
    }
}

// ---------------------------------------------------------------------------------------------
// The two-link planar arm of Spong, Hutchinson & Vidyasagar, "Robot Modeling and Control", 2006,
// §7.4 (their eqs. for m_ij, c_ijk, g_i): links in the x–y plane, rot_z(q1) · trans_x(l1) ·
// rot_z(q2), centres of mass at [lc_i, 0, 0], gravity [0, −g, 0]. The inertias about the centres
// of mass have non-zero products (they must not enter planar dynamics), I_i = I_zz.
//
//   m11 = m1 lc1² + m2 (l1² + lc2² + 2 l1 lc2 cos q2) + I1 + I2
//   m12 = m21 = m2 (lc2² + l1 lc2 cos q2) + I2,   m22 = m2 lc2² + I2
//   h = −m2 l1 lc2 sin q2:  c121 = c211 = c221 = h,  c112 = −h,  others 0
//   C = [h q̇2, h q̇2 + h q̇1; −h q̇1, 0]
//   g1 = (m1 lc1 + m2 l1) g cos q1 + m2 lc2 g cos(q1 + q2),  g2 = m2 lc2 g cos(q1 + q2)
//   P = (m1 lc1 + m2 l1) g sin q1 + m2 lc2 g sin(q1 + q2)

#[derive(Clone)]
struct Arm {
    m1: f64,
    m2: f64,
    l1: f64,
    lc1: f64,
    lc2: f64,
    inertia1: Matrix3<f64>,
    inertia2: Matrix3<f64>,
    gravity: f64,
}

#[derive(Clone, Debug)]
struct ArmConstants<T> {
    m1: T,
    m2: T,
    l1: T,
    lc1: T,
    lc2: T,
    i1: T,
    i2: T,
    g: T,
}

impl Arm {
    fn new() -> Self {
        Self {
            m1: 2.1,
            m2: 1.4,
            l1: 0.9,
            lc1: 0.45,
            lc2: 0.38,
            inertia1: full_inertia([0.11, 0.12, 0.2], [0.4, 0.1, -0.3]),
            inertia2: full_inertia([0.05, 0.08, 0.1], [-0.2, 0.5, 0.7]),
            gravity: 9.81,
        }
    }
}

impl<T: Scalar> ArmConstants<T> {
    fn h(&self, q: &SVector<T, 2>) -> T {
        -self.m2 * self.l1 * self.lc2 * q[1].sin()
    }
}

impl Mechanism<2> for Arm {
    const NAME: &'static str = "Arm";
    const COORDINATES: [&'static str; 2] = ["q1", "q2"];
    const LINKS: &'static [LinkSpec] = &[
        LinkSpec { name: "upper", parent: None, frame: &[rot(2, 0)] },
        LinkSpec { name: "fore", parent: Some(0), frame: &[trans(0, 1), rot(2, 2)] },
    ];
    const FRAME_ARGUMENTS: usize = 3;

    fn frame_arguments<T: Scalar>(
        &self,
        q: &SVector<T, 2>,
        qd: &SVector<T, 2>,
        out: &mut [FrameArgument<T, 2>],
    ) {
        Self::frame_arguments_with(&self.constants(), q, qd, out)
    }

    fn pseudo_inertias<T: Scalar>(&self, out: &mut [Matrix4<T>]) {
        out[0] = pseudo_inertia(self.m1, [self.lc1, 0.0, 0.0], &self.inertia1);
        out[1] = pseudo_inertia(self.m2, [self.lc2, 0.0, 0.0], &self.inertia2);
    }

    fn gravity_vector<T: Scalar>(&self) -> Vector3<T> {
        Vector3::new(T::zero(), cv(-self.gravity), T::zero())
    }
}

impl Model<2> for Arm {
    type Constants<T: Scalar> = ArmConstants<T>;
    const EQUATIONS_TEXT: &'static str = "Spong, Hutchinson & Vidyasagar 2006, section 7.4";
    const EQUATIONS_LATEX: &'static str = "Spong, Hutchinson \\& Vidyasagar 2006, \\S 7.4";

    fn constants<T: Scalar>(&self) -> ArmConstants<T> {
        ArmConstants {
            m1: cv(self.m1),
            m2: cv(self.m2),
            l1: cv(self.l1),
            lc1: cv(self.lc1),
            lc2: cv(self.lc2),
            i1: cv(self.inertia1[(2, 2)]),
            i2: cv(self.inertia2[(2, 2)]),
            g: cv(self.gravity),
        }
    }

    fn mass_matrix_with<T: Scalar>(k: &ArmConstants<T>, q: &SVector<T, 2>) -> SMatrix<T, 2, 2> {
        let two = cv::<T>(2.0);
        let c2 = q[1].cos();
        let m11 = k.m1 * k.lc1 * k.lc1
            + k.m2 * (k.l1 * k.l1 + k.lc2 * k.lc2 + two * k.l1 * k.lc2 * c2)
            + k.i1
            + k.i2;
        let m12 = k.m2 * (k.lc2 * k.lc2 + k.l1 * k.lc2 * c2) + k.i2;
        let m22 = k.m2 * k.lc2 * k.lc2 + k.i2;
        SMatrix::<T, 2, 2>::new(m11, m12, m12, m22)
    }

    fn coriolis_matrix_with<T: Scalar>(
        k: &ArmConstants<T>,
        q: &SVector<T, 2>,
        qd: &SVector<T, 2>,
    ) -> SMatrix<T, 2, 2> {
        let h = k.h(q);
        SMatrix::<T, 2, 2>::new(h * qd[1], h * qd[1] + h * qd[0], -h * qd[0], T::zero())
    }

    fn coriolis_vector_with<T: Scalar>(
        k: &ArmConstants<T>,
        q: &SVector<T, 2>,
        qd: &SVector<T, 2>,
    ) -> SVector<T, 2> {
        let h = k.h(q);
        SVector::<T, 2>::new(h * (cv::<T>(2.0) * qd[0] * qd[1] + qd[1] * qd[1]), -h * qd[0] * qd[0])
    }

    fn gravity_with<T: Scalar>(k: &ArmConstants<T>, q: &SVector<T, 2>) -> SVector<T, 2> {
        let c12 = (q[0] + q[1]).cos();
        SVector::<T, 2>::new(
            (k.m1 * k.lc1 + k.m2 * k.l1) * k.g * q[0].cos() + k.m2 * k.lc2 * k.g * c12,
            k.m2 * k.lc2 * k.g * c12,
        )
    }

    fn christoffel_with<T: Scalar>(k: &ArmConstants<T>, q: &SVector<T, 2>) -> [[[T; 2]; 2]; 2] {
        let (z, h) = (T::zero(), k.h(q));
        // c[i][j][k]: c121 = c211 = c221 = h, c112 = −h.
        [[[z, -h], [h, z]], [[h, z], [h, z]]]
    }

    fn potential_energy_with<T: Scalar>(k: &ArmConstants<T>, q: &SVector<T, 2>) -> T {
        (k.m1 * k.lc1 + k.m2 * k.l1) * k.g * q[0].sin() + k.m2 * k.lc2 * k.g * (q[0] + q[1]).sin()
    }

    fn frame_arguments_with<T: Scalar>(
        k: &ArmConstants<T>,
        q: &SVector<T, 2>,
        _qd: &SVector<T, 2>,
        out: &mut [FrameArgument<T, 2>],
    ) {
        let (z, o) = (T::zero(), T::one());
        out[0] = arg(q[0], [o, z], z);
        out[1] = arg(k.l1, [z, z], z);
        out[2] = arg(q[1], [z, o], z);
    }
}

// ---------------------------------------------------------------------------------------------
// A cart-pole: q = [x, θ], cart trans_x(x) with an (irrelevant) offset centre of mass c_c, pole
// rot_y(θ) with centre of mass [0, 0, l] (upright at θ = 0), gravity [0, 0, −g].
//
// p_pole = [x + l sin θ, 0, l cos θ]  ⇒
//   M = [m_c + m_p, m_p l cos θ; m_p l cos θ, m_p l² + I_yy]
//   C q̇ = [−m_p l sin θ θ̇², 0],  C = [0, −m_p l sin θ θ̇; 0, 0],  c221 = −m_p l sin θ
//   P = m_c g c_c,z + m_p g l cos θ,  G = [0, −m_p g l sin θ]

#[derive(Clone)]
struct CartPole {
    cart_mass: f64,
    cart_com: [f64; 3],
    cart_inertia: Matrix3<f64>,
    pole_mass: f64,
    pole_length: f64,
    pole_inertia: Matrix3<f64>,
    gravity: f64,
}

#[derive(Clone, Debug)]
struct CartPoleConstants<T> {
    mc: T,
    mp: T,
    cz: T,
    l: T,
    iyy: T,
    g: T,
}

impl CartPole {
    fn new() -> Self {
        Self {
            cart_mass: 3.2,
            cart_com: [0.1, -0.05, 0.2],
            cart_inertia: full_inertia([0.1, 0.2, 0.25], [0.1, 0.2, 0.3]),
            pole_mass: 0.6,
            pole_length: 0.55,
            pole_inertia: full_inertia([0.03, 0.03, 0.002], [0.2, -0.1, 0.4]),
            gravity: 9.81,
        }
    }
}

impl Mechanism<2> for CartPole {
    const NAME: &'static str = "CartPole";
    const COORDINATES: [&'static str; 2] = ["x", "theta"];
    const LINKS: &'static [LinkSpec] = &[
        LinkSpec { name: "cart", parent: None, frame: &[trans(0, 0)] },
        LinkSpec { name: "pole", parent: Some(0), frame: &[rot(1, 1)] },
    ];
    const FRAME_ARGUMENTS: usize = 2;

    fn frame_arguments<T: Scalar>(
        &self,
        q: &SVector<T, 2>,
        qd: &SVector<T, 2>,
        out: &mut [FrameArgument<T, 2>],
    ) {
        Self::frame_arguments_with(&self.constants(), q, qd, out)
    }

    fn pseudo_inertias<T: Scalar>(&self, out: &mut [Matrix4<T>]) {
        out[0] = pseudo_inertia(self.cart_mass, self.cart_com, &self.cart_inertia);
        out[1] = pseudo_inertia(self.pole_mass, [0.0, 0.0, self.pole_length], &self.pole_inertia);
    }

    fn gravity_vector<T: Scalar>(&self) -> Vector3<T> {
        Vector3::new(T::zero(), T::zero(), cv(-self.gravity))
    }
}

impl Model<2> for CartPole {
    type Constants<T: Scalar> = CartPoleConstants<T>;
    const EQUATIONS_TEXT: &'static str = "cart-pole, hand-derived";
    const EQUATIONS_LATEX: &'static str = "cart-pole, hand-derived";

    fn constants<T: Scalar>(&self) -> CartPoleConstants<T> {
        CartPoleConstants {
            mc: cv(self.cart_mass),
            mp: cv(self.pole_mass),
            cz: cv(self.cart_com[2]),
            l: cv(self.pole_length),
            iyy: cv(self.pole_inertia[(1, 1)]),
            g: cv(self.gravity),
        }
    }

    fn mass_matrix_with<T: Scalar>(
        k: &CartPoleConstants<T>,
        q: &SVector<T, 2>,
    ) -> SMatrix<T, 2, 2> {
        let m12 = k.mp * k.l * q[1].cos();
        SMatrix::<T, 2, 2>::new(k.mc + k.mp, m12, m12, k.mp * k.l * k.l + k.iyy)
    }

    fn coriolis_matrix_with<T: Scalar>(
        k: &CartPoleConstants<T>,
        q: &SVector<T, 2>,
        qd: &SVector<T, 2>,
    ) -> SMatrix<T, 2, 2> {
        let z = T::zero();
        SMatrix::<T, 2, 2>::new(z, -k.mp * k.l * q[1].sin() * qd[1], z, z)
    }

    fn coriolis_vector_with<T: Scalar>(
        k: &CartPoleConstants<T>,
        q: &SVector<T, 2>,
        qd: &SVector<T, 2>,
    ) -> SVector<T, 2> {
        SVector::<T, 2>::new(-k.mp * k.l * q[1].sin() * qd[1] * qd[1], T::zero())
    }

    fn gravity_with<T: Scalar>(k: &CartPoleConstants<T>, q: &SVector<T, 2>) -> SVector<T, 2> {
        SVector::<T, 2>::new(T::zero(), -k.mp * k.g * k.l * q[1].sin())
    }

    fn christoffel_with<T: Scalar>(
        k: &CartPoleConstants<T>,
        q: &SVector<T, 2>,
    ) -> [[[T; 2]; 2]; 2] {
        let z = T::zero();
        [[[z, z], [z, z]], [[z, z], [-k.mp * k.l * q[1].sin(), z]]]
    }

    fn potential_energy_with<T: Scalar>(k: &CartPoleConstants<T>, q: &SVector<T, 2>) -> T {
        k.mc * k.g * k.cz + k.mp * k.g * k.l * q[1].cos()
    }

    fn frame_arguments_with<T: Scalar>(
        _k: &CartPoleConstants<T>,
        q: &SVector<T, 2>,
        _qd: &SVector<T, 2>,
        out: &mut [FrameArgument<T, 2>],
    ) {
        let (z, o) = (T::zero(), T::one());
        out[0] = arg(q[0], [o, z], z);
        out[1] = arg(q[1], [z, o], z);
    }
}

// ---------------------------------------------------------------------------------------------
// A bead on a spiral: rot_z(q) · trans_x(r(q)), r = r0 + κ q², so the second argument is a
// non-linear function of q (∇a = 2κq, convective 2κ q̇²). Centre of mass at the link origin,
// rotational inertia I_c (I_zz enters), gravity [0, −g, 0].
//
// p = r [cos q, sin q, 0], ω = q̇ z  ⇒  M = m (r'² + r²) + I_zz,
// C q̇ = ½ M' q̇² = m r' (r'' + r) q̇²,  c111 = m r' (r'' + r),
// P = m g r sin q,  G = m g (r' sin q + r cos q).

struct Spiral {
    mass: f64,
    r0: f64,
    kappa: f64,
    inertia: Matrix3<f64>,
    gravity: f64,
}

#[derive(Clone, Debug)]
struct SpiralConstants<T> {
    m: T,
    r0: T,
    kappa: T,
    izz: T,
    g: T,
}

impl<T: Scalar> SpiralConstants<T> {
    /// `(r, r', r'')`.
    fn radius(&self, q: T) -> (T, T, T) {
        let two = cv::<T>(2.0);
        (self.r0 + self.kappa * q * q, two * self.kappa * q, two * self.kappa)
    }

    fn christoffel(&self, q: T) -> T {
        let (r, dr, ddr) = self.radius(q);
        self.m * dr * (ddr + r)
    }
}

impl Mechanism<1> for Spiral {
    const NAME: &'static str = "Spiral";
    const COORDINATES: [&'static str; 1] = ["q"];
    const LINKS: &'static [LinkSpec] =
        &[LinkSpec { name: "bead", parent: None, frame: &[rot(2, 0), trans(0, 1)] }];
    const FRAME_ARGUMENTS: usize = 2;

    fn frame_arguments<T: Scalar>(
        &self,
        q: &SVector<T, 1>,
        qd: &SVector<T, 1>,
        out: &mut [FrameArgument<T, 1>],
    ) {
        Self::frame_arguments_with(&self.constants(), q, qd, out)
    }

    fn pseudo_inertias<T: Scalar>(&self, out: &mut [Matrix4<T>]) {
        out[0] = pseudo_inertia(self.mass, [0.0; 3], &self.inertia);
    }

    fn gravity_vector<T: Scalar>(&self) -> Vector3<T> {
        Vector3::new(T::zero(), cv(-self.gravity), T::zero())
    }
}

impl Model<1> for Spiral {
    type Constants<T: Scalar> = SpiralConstants<T>;
    const EQUATIONS_TEXT: &'static str = "bead on a spiral, hand-derived";
    const EQUATIONS_LATEX: &'static str = "bead on a spiral, hand-derived";

    fn constants<T: Scalar>(&self) -> SpiralConstants<T> {
        SpiralConstants {
            m: cv(self.mass),
            r0: cv(self.r0),
            kappa: cv(self.kappa),
            izz: cv(self.inertia[(2, 2)]),
            g: cv(self.gravity),
        }
    }

    fn mass_matrix_with<T: Scalar>(k: &SpiralConstants<T>, q: &SVector<T, 1>) -> SMatrix<T, 1, 1> {
        let (r, dr, _) = k.radius(q[0]);
        SMatrix::<T, 1, 1>::new(k.m * (dr * dr + r * r) + k.izz)
    }

    fn coriolis_matrix_with<T: Scalar>(
        k: &SpiralConstants<T>,
        q: &SVector<T, 1>,
        qd: &SVector<T, 1>,
    ) -> SMatrix<T, 1, 1> {
        SMatrix::<T, 1, 1>::new(k.christoffel(q[0]) * qd[0])
    }

    fn coriolis_vector_with<T: Scalar>(
        k: &SpiralConstants<T>,
        q: &SVector<T, 1>,
        qd: &SVector<T, 1>,
    ) -> SVector<T, 1> {
        SVector::<T, 1>::new(k.christoffel(q[0]) * qd[0] * qd[0])
    }

    fn gravity_with<T: Scalar>(k: &SpiralConstants<T>, q: &SVector<T, 1>) -> SVector<T, 1> {
        let (r, dr, _) = k.radius(q[0]);
        let (s, c) = q[0].sin_cos();
        SVector::<T, 1>::new(k.m * k.g * (dr * s + r * c))
    }

    fn christoffel_with<T: Scalar>(k: &SpiralConstants<T>, q: &SVector<T, 1>) -> [[[T; 1]; 1]; 1] {
        [[[k.christoffel(q[0])]]]
    }

    fn potential_energy_with<T: Scalar>(k: &SpiralConstants<T>, q: &SVector<T, 1>) -> T {
        k.m * k.g * k.radius(q[0]).0 * q[0].sin()
    }

    fn frame_arguments_with<T: Scalar>(
        k: &SpiralConstants<T>,
        q: &SVector<T, 1>,
        qd: &SVector<T, 1>,
        out: &mut [FrameArgument<T, 1>],
    ) {
        let (r, dr, ddr) = k.radius(q[0]);
        out[0] = arg(q[0], [T::one()], T::zero());
        out[1] = arg(r, [dr], ddr * qd[0] * qd[0]);
    }
}

// ---------------------------------------------------------------------------------------------
// A 3-D body on two rotations, rot_z(q1) · rot_x(q2), full inertia tensor I_c, off-axis centre of
// mass c, gravity along no coordinate axis. König's theorem with R = R_z(q1) R_x(q2):
//
//   J_v = [R_z' R_x c, R_z R_x' c],  J_ω (body frame) = [[0, 1], [sin q2, 0], [cos q2, 0]]
//   M = m J_vᵀ J_v + J_ωᵀ I_c J_ω,   P = −m gᵀ R c,   G = −m [gᵀ R_z' R_x c, gᵀ R_z R_x' c]
//
// C q̇ has no closed form here: it is checked against central differences of this M. So the body
// implements only the `Mechanism`, and M, G and P are its own methods.

struct Body3 {
    mass: f64,
    com: [f64; 3],
    inertia: Matrix3<f64>,
    gravity: [f64; 3],
}

#[derive(Clone, Debug)]
struct Body3Constants<T: Scalar> {
    m: T,
    c: Vector3<T>,
    inertia: Matrix3<T>,
    g: Vector3<T>,
}

impl Body3 {
    fn new() -> Self {
        Self {
            mass: 1.7,
            com: [0.12, -0.07, 0.21],
            inertia: full_inertia([0.04, 0.06, 0.09], [0.7, -0.4, 1.2]),
            gravity: [1.2, -0.7, -9.6],
        }
    }

    fn constants(&self) -> Body3Constants<f64> {
        Body3Constants {
            m: self.mass,
            c: Vector3::from(self.com),
            inertia: self.inertia,
            g: Vector3::from(self.gravity),
        }
    }

    /// König: `M = m J_vᵀ J_v + J_ωᵀ I_c J_ω`.
    fn mass_matrix(&self, q: &SVector<f64, 2>) -> SMatrix<f64, 2, 2> {
        let k = self.constants();
        let (_, jv, jw) = k.jacobians(q);
        jv.transpose() * jv * k.m + jw.transpose() * k.inertia * jw
    }

    /// `G = −m J_vᵀ g`.
    fn gravity(&self, q: &SVector<f64, 2>) -> SVector<f64, 2> {
        let k = self.constants();
        let (_, jv, _) = k.jacobians(q);
        -(jv.transpose() * k.g) * k.m
    }

    /// `P = −m gᵀ R c`.
    fn potential_energy(&self, q: &SVector<f64, 2>) -> f64 {
        let k = self.constants();
        let (r, _, _) = k.jacobians(q);
        -k.m * k.g.dot(&(r * k.c))
    }

    /// `R = R_z(q1) R_x(q2)` by nalgebra's axis–angle constructor, for the finite-difference
    /// kinetic energy.
    fn rotation(q: &SVector<f64, 2>) -> Matrix3<f64> {
        (Rotation3::from_axis_angle(&Vector3::z_axis(), q[0])
            * Rotation3::from_axis_angle(&Vector3::x_axis(), q[1]))
        .into_inner()
    }
}

/// `(R_z(a), dR_z/da)`.
fn rot_z<T: Scalar>(a: T) -> (Matrix3<T>, Matrix3<T>) {
    let (s, c, z, o) = (a.sin(), a.cos(), T::zero(), T::one());
    (Matrix3::new(c, -s, z, s, c, z, z, z, o), Matrix3::new(-s, -c, z, c, -s, z, z, z, z))
}

/// `(R_x(a), dR_x/da)`.
fn rot_x<T: Scalar>(a: T) -> (Matrix3<T>, Matrix3<T>) {
    let (s, c, z, o) = (a.sin(), a.cos(), T::zero(), T::one());
    (Matrix3::new(o, z, z, z, c, -s, z, s, c), Matrix3::new(z, z, z, z, -s, -c, z, c, -s))
}

impl<T: Scalar> Body3Constants<T> {
    /// `(R, J_v, J_ω)`.
    fn jacobians(&self, q: &SVector<T, 2>) -> (Matrix3<T>, SMatrix<T, 3, 2>, SMatrix<T, 3, 2>) {
        let ((rz, drz), (rx, drx)) = (rot_z(q[0]), rot_x(q[1]));
        let jv = SMatrix::<T, 3, 2>::from_columns(&[drz * rx * self.c, rz * drx * self.c]);
        let (z, o) = (T::zero(), T::one());
        let jw = SMatrix::<T, 3, 2>::new(z, o, q[1].sin(), z, q[1].cos(), z);
        (rz * rx, jv, jw)
    }
}

impl Mechanism<2> for Body3 {
    const NAME: &'static str = "Body3";
    const COORDINATES: [&'static str; 2] = ["q1", "q2"];
    const LINKS: &'static [LinkSpec] =
        &[LinkSpec { name: "body", parent: None, frame: &[rot(2, 0), rot(0, 1)] }];
    const FRAME_ARGUMENTS: usize = 2;

    fn frame_arguments<T: Scalar>(
        &self,
        q: &SVector<T, 2>,
        _qd: &SVector<T, 2>,
        out: &mut [FrameArgument<T, 2>],
    ) {
        let (z, o) = (T::zero(), T::one());
        out[0] = arg(q[0], [o, z], z);
        out[1] = arg(q[1], [z, o], z);
    }

    fn pseudo_inertias<T: Scalar>(&self, out: &mut [Matrix4<T>]) {
        out[0] = pseudo_inertia(self.mass, self.com, &self.inertia);
    }

    fn gravity_vector<T: Scalar>(&self) -> Vector3<T> {
        Vector3::from(self.gravity).map(cv)
    }
}

// ---------------------------------------------------------------------------------------------
// A 3-D chain exercising everything the kinematic description allows: a link fixed to the
// ground, constant offsets, a link with an empty frame riding on its parent, arguments that are
// linear combinations and non-linear functions of q, and argument indices out of storage order.
//
//   pedestal: ground, frame []                         (constant potential only)
//   yaw:      pedestal, trans_z(0.3) · rot_z(q0)
//   shoulder: yaw, trans_y(0.1) · rot_x(q1) · trans_z(0.05)
//   payload:  shoulder, frame []
//   slider:   shoulder, rot_y(0.3 q1 − q2) · trans_z(0.2 + q2 + 0.1 q0²)
//
// No closed form: M and P come from the trace formula (`lagrangian`), C q̇ and G from its
// central differences.

struct Chain {
    masses: [f64; 5],
    coms: [[f64; 3]; 5],
    inertias: [Matrix3<f64>; 5],
}

impl Chain {
    fn new() -> Self {
        Self {
            masses: [5.0, 1.1, 0.8, 0.3, 0.5],
            coms: [
                [0.0, 0.02, 0.1],
                [0.03, -0.02, 0.1],
                [0.01, 0.04, -0.03],
                [0.1, 0.05, 0.02],
                [-0.02, 0.03, 0.1],
            ],
            inertias: [
                full_inertia([0.2, 0.2, 0.3], [0.0, 0.0, 0.0]),
                full_inertia([0.01, 0.02, 0.025], [0.3, 0.2, 0.1]),
                full_inertia([0.008, 0.01, 0.012], [-0.5, 0.4, 0.9]),
                full_inertia([0.001, 0.002, 0.0025], [1.0, -0.3, 0.2]),
                full_inertia([0.004, 0.005, 0.002], [0.2, 0.7, -0.6]),
            ],
        }
    }
}

impl Mechanism<3> for Chain {
    const NAME: &'static str = "Chain";
    const COORDINATES: [&'static str; 3] = ["q0", "q1", "q2"];
    const LINKS: &'static [LinkSpec] = &[
        LinkSpec { name: "pedestal", parent: None, frame: &[] },
        LinkSpec { name: "yaw", parent: Some(0), frame: &[trans(2, 4), rot(2, 0)] },
        LinkSpec {
            name: "shoulder",
            parent: Some(1),
            frame: &[trans(1, 5), rot(0, 1), trans(2, 6)],
        },
        LinkSpec { name: "payload", parent: Some(2), frame: &[] },
        LinkSpec { name: "slider", parent: Some(2), frame: &[rot(1, 2), trans(2, 3)] },
    ];
    const FRAME_ARGUMENTS: usize = 7;

    fn frame_arguments<T: Scalar>(
        &self,
        q: &SVector<T, 3>,
        qd: &SVector<T, 3>,
        out: &mut [FrameArgument<T, 3>],
    ) {
        let (z, o) = (T::zero(), T::one());
        out[4] = arg(cv(0.3), [z, z, z], z);
        out[0] = arg(q[0], [o, z, z], z);
        out[5] = arg(cv(0.1), [z, z, z], z);
        out[1] = arg(q[1], [z, o, z], z);
        out[6] = arg(cv(0.05), [z, z, z], z);
        out[2] = arg(cv::<T>(0.3) * q[1] - q[2], [z, cv(0.3), -o], z);
        out[3] = arg(
            cv::<T>(0.2) + q[2] + cv::<T>(0.1) * q[0] * q[0],
            [cv::<T>(0.2) * q[0], z, o],
            cv::<T>(0.2) * qd[0] * qd[0],
        );
    }

    fn pseudo_inertias<T: Scalar>(&self, out: &mut [Matrix4<T>]) {
        for (i, j) in out.iter_mut().enumerate().take(5) {
            *j = pseudo_inertia(self.masses[i], self.coms[i], &self.inertias[i]);
        }
    }

    fn gravity_vector<T: Scalar>(&self) -> Vector3<T> {
        Vector3::new(cv(0.4), cv(-0.3), cv(-9.8))
    }
}

// ---------------------------------------------------------------------------------------------
// Closed-form comparisons.

#[test]
fn pendulum_matches_closed_form() {
    run_closed_form_samples(&Pendulum::new(), 1);
}

#[test]
fn planar_arm_matches_spong() {
    run_closed_form_samples(&Arm::new(), 2);
}

#[test]
fn cart_pole_matches_closed_form() {
    run_closed_form_samples(&CartPole::new(), 3);
}

#[test]
fn spiral_with_nonlinear_argument_matches_closed_form() {
    let model = Spiral {
        mass: 0.9,
        r0: 0.4,
        kappa: 0.15,
        inertia: full_inertia([0.01, 0.012, 0.015], [0.5, 0.2, 0.1]),
        gravity: 9.81,
    };
    run_closed_form_samples(&model, 4);
}

#[test]
fn planar_arm_in_f32() {
    // The algorithms are generic over the scalar: in f32 they agree with the f64 closed form to
    // single precision (1e-4 relative).
    let model = Arm::new();
    let mut ws = ReferenceWorkspace::<f32, 2>::new::<Arm>();
    let mut rng = Rng::new(5);
    for _ in 0..SAMPLES {
        let (q, qd, qdd) = (rng.vector::<2>(3.0), rng.vector::<2>(2.0), rng.vector::<2>(3.0));
        let want = model.mass_matrix(&q) * qdd + model.coriolis_vector(&q, &qd) + model.gravity(&q);
        let got =
            inverse_dynamics(&model, &mut ws, &q.cast(), &qd.cast(), &qdd.cast()).cast::<f64>();
        assert_close("f32 RNEA", &got, &want, 1e-4);
        assert_close(
            "f32 CRBA",
            &mass_matrix(&model, &mut ws, &q.cast()).cast::<f64>(),
            &model.mass_matrix(&q),
            1e-4,
        );
    }
}

// ---------------------------------------------------------------------------------------------
// The 3-D body and chain: energy identity, positive definiteness, differences of the Lagrangian.

#[test]
fn body3_mass_matrix_and_energy() {
    let model = Body3::new();
    let mut ws = ReferenceWorkspace::<f64, 2>::new::<Body3>();
    let mut rng = Rng::new(6);
    let c = Vector3::from(model.com);
    for _ in 0..SAMPLES {
        let (q, qd) = (rng.vector::<2>(std::f64::consts::PI), rng.vector::<2>(2.0));
        let crba = mass_matrix(&model, &mut ws, &q);
        assert_close("CRBA M vs König", &crba, &model.mass_matrix(&q), CLOSED_FORM);
        assert_close("CRBA M symmetric", &crba, &crba.transpose(), 1e-14);
        let eigenvalues = crba.symmetric_eigen().eigenvalues;
        assert!(eigenvalues.min() > 0.0, "M not positive definite: eigenvalues {eigenvalues}");
        // K from the motion of the body alone: Ṙ by central differences of R(q + t q̇),
        // ω (body frame) = vee(Rᵀ Ṙ), v_c = Ṙ c, K = ½ m |v_c|² + ½ ωᵀ I_c ω.
        let r = Body3::rotation(&q);
        let r_dot =
            (Body3::rotation(&(q + qd * STEP)) - Body3::rotation(&(q - qd * STEP))) / (2.0 * STEP);
        let w = r.transpose() * r_dot;
        let omega =
            Vector3::new(w[(2, 1)] - w[(1, 2)], w[(0, 2)] - w[(2, 0)], w[(1, 0)] - w[(0, 1)]) * 0.5;
        let v = r_dot * c;
        let koenig =
            0.5 * model.mass * v.norm_squared() + 0.5 * omega.dot(&(model.inertia * omega));
        let reference = kinetic_energy(&model, &mut ws, &q, &qd);
        assert_close_scalar(
            "spatial K vs König by differences",
            reference,
            koenig,
            FINITE_DIFFERENCE,
        );
        assert_close_scalar(
            "spatial K vs ½ q̇ᵀ M_CRBA q̇",
            reference,
            0.5 * qd.dot(&(crba * qd)),
            CLOSED_FORM,
        );
        assert_close_scalar(
            "P",
            potential_energy(&model, &mut ws, &q),
            model.potential_energy(&q),
            CLOSED_FORM,
        );
        assert_close(
            "RNEA G",
            &reference::gravity(&model, &mut ws, &q),
            &model.gravity(&q),
            CLOSED_FORM,
        );
    }
}

#[test]
fn body3_bias_matches_lagrangian_differences() {
    let model = Body3::new();
    let mut ws = ReferenceWorkspace::<f64, 2>::new::<Body3>();
    let mut rng = Rng::new(7);
    for _ in 0..SAMPLES {
        let (q, qd, qdd) =
            (rng.vector::<2>(std::f64::consts::PI), rng.vector::<2>(2.0), rng.vector::<2>(3.0));
        let coriolis = coriolis_by_differences(|q| model.mass_matrix(q), &q, &qd);
        let gravity = gravity_by_differences(|q| model.potential_energy(q), &q);
        assert_close("G vs ∂P/∂q", &gravity, &model.gravity(&q), FINITE_DIFFERENCE);
        let bias = reference::nonlinear_effects(&model, &mut ws, &q, &qd);
        assert_close(
            "RNEA C q̇ + G vs differences",
            &bias,
            &(coriolis + gravity),
            FINITE_DIFFERENCE,
        );
        let tau = inverse_dynamics(&model, &mut ws, &q, &qd, &qdd);
        assert_close(
            "RNEA M q̈ + C q̇ + G",
            &tau,
            &(model.mass_matrix(&q) * qdd + coriolis + gravity),
            FINITE_DIFFERENCE,
        );
    }
}

#[test]
fn chain_matches_trace_formula_and_differences() {
    let model = Chain::new();
    let mut ws = ReferenceWorkspace::<f64, 3>::new::<Chain>();
    assert_eq!(ws.elementary_count(), 7);
    let mut rng = Rng::new(8);
    for _ in 0..SAMPLES {
        let (q, qd, qdd) = (rng.vector::<3>(2.0), rng.vector::<3>(2.0), rng.vector::<3>(3.0));
        let lagrangian = lagrangian(&model, &q);
        let m = lagrangian.mass_matrix;
        let crba = mass_matrix(&model, &mut ws, &q);
        assert_close("CRBA M vs trace formula", &crba, &m, CLOSED_FORM);
        assert!(crba.symmetric_eigen().eigenvalues.min() > 0.0, "M not positive definite at {q}");
        let coriolis = coriolis_by_differences(|q| lagrangian_mass(&model, q), &q, &qd);
        let gravity = gravity_by_differences(|q| lagrangian_potential(&model, q), &q);
        assert_close(
            "RNEA G vs ∂P/∂q",
            &reference::gravity(&model, &mut ws, &q),
            &gravity,
            FINITE_DIFFERENCE,
        );
        assert_close(
            "RNEA C q̇ + G",
            &reference::nonlinear_effects(&model, &mut ws, &q, &qd),
            &(coriolis + gravity),
            FINITE_DIFFERENCE,
        );
        let tau = inverse_dynamics(&model, &mut ws, &q, &qd, &qdd);
        assert_close(
            "RNEA M q̈ + C q̇ + G",
            &tau,
            &(m * qdd + coriolis + gravity),
            FINITE_DIFFERENCE,
        );
        assert_close_scalar(
            "K vs ½ q̇ᵀ M q̇",
            kinetic_energy(&model, &mut ws, &q, &qd),
            0.5 * qd.dot(&(m * qd)),
            CLOSED_FORM,
        );
        assert_close_scalar(
            "P vs trace formula",
            potential_energy(&model, &mut ws, &q),
            lagrangian.potential,
            CLOSED_FORM,
        );
        for (i, pose) in lagrangian.poses.iter().enumerate() {
            assert_close(Chain::LINKS[i].name, &ws.link_transform(i), pose, CLOSED_FORM);
        }
    }
}

fn lagrangian_mass<M: Mechanism<N>, const N: usize>(
    model: &M,
    q: &SVector<f64, N>,
) -> SMatrix<f64, N, N> {
    lagrangian(model, q).mass_matrix
}

fn lagrangian_potential<M: Mechanism<N>, const N: usize>(model: &M, q: &SVector<f64, N>) -> f64 {
    lagrangian(model, q).potential
}

#[test]
fn elementary_mass_matrix_maps_to_mass_matrix() {
    // M = Gᵀ H G with G = ∂a/∂q taken from the frame arguments.
    let model = Chain::new();
    let mut ws = ReferenceWorkspace::<f64, 3>::new::<Chain>();
    let q = SVector::<f64, 3>::new(0.3, -0.8, 0.5);
    let m = mass_matrix(&model, &mut ws, &q);
    let h = ws.elementary_mass_matrix().into_owned();
    assert_eq!(h, h.transpose());
    let mut arguments = [FrameArgument::default(); 7];
    model.frame_arguments(&q, &SVector::zeros(), &mut arguments);
    // Rows of G in elementary (storage) order: links in order, then their frames.
    let rows: Vec<usize> =
        Chain::LINKS.iter().flat_map(|l| l.frame.iter().map(|e| e.argument)).collect();
    let g = nalgebra::DMatrix::from_fn(7, 3, |e, j| arguments[rows[e]].gradient[j]);
    let from_h = g.transpose() * h * g;
    assert_close("Gᵀ H G", &SMatrix::<f64, 3, 3>::from_fn(|i, j| from_h[(i, j)]), &m, CLOSED_FORM);
}

#[test]
fn forward_dynamics_inverts_inverse_dynamics() {
    let model = Chain::new();
    let mut ws = ReferenceWorkspace::<f64, 3>::new::<Chain>();
    let mut rng = Rng::new(9);
    for _ in 0..SAMPLES {
        let (q, qd, qdd) = (rng.vector::<3>(2.0), rng.vector::<3>(2.0), rng.vector::<3>(3.0));
        let tau = inverse_dynamics(&model, &mut ws, &q, &qd, &qdd);
        let back = try_forward_dynamics(&model, &mut ws, &q, &qd, &tau).unwrap();
        assert_close("M⁻¹ (τ − C q̇ − G)", &back, &qdd, 1e-9);
    }
}

#[test]
fn forward_dynamics_reports_errors() {
    let mut ws = ReferenceWorkspace::<f64, 1>::new::<Pendulum>();
    let good = SVector::<f64, 1>::new(0.2);
    let nan = SVector::<f64, 1>::new(f64::NAN);
    let model = Pendulum::new();
    assert_eq!(
        try_forward_dynamics(&model, &mut ws, &nan, &good, &good),
        Err(Error::NonFinite { input: "q", index: 0 })
    );
    assert_eq!(
        try_forward_dynamics(&model, &mut ws, &good, &good, &SVector::<f64, 1>::new(f64::INFINITY)),
        Err(Error::NonFinite { input: "tau", index: 0 })
    );
    let massless = Pendulum { mass: 0.0, inertia: Matrix3::zeros(), ..Pendulum::new() };
    assert_eq!(
        try_forward_dynamics(&massless, &mut ws, &good, &good, &good),
        Err(Error::SingularMassMatrix)
    );
    assert_eq!(
        Error::SingularMassMatrix.to_string(),
        "mass matrix is singular or not positive definite"
    );
}

#[test]
fn hot_paths_do_not_allocate() {
    let model = Chain::new();
    let mut ws = ReferenceWorkspace::<f64, 3>::new::<Chain>();
    let (q, qd, qdd) = (
        SVector::<f64, 3>::new(0.1, 0.2, 0.3),
        SVector::<f64, 3>::new(-0.4, 0.5, 0.6),
        SVector::<f64, 3>::new(0.7, -0.8, 0.9),
    );
    let before = allocations();
    let _ = inverse_dynamics(&model, &mut ws, &q, &qd, &qdd);
    let _ = reference::nonlinear_effects(&model, &mut ws, &q, &qd);
    let _ = reference::gravity(&model, &mut ws, &q);
    let _ = mass_matrix(&model, &mut ws, &q);
    let _ = kinetic_energy(&model, &mut ws, &q, &qd);
    let _ = potential_energy(&model, &mut ws, &q);
    let _ = try_forward_dynamics(&model, &mut ws, &q, &qd, &qdd);
    assert_eq!(allocations() - before, 0, "a reference algorithm allocated");
}

// ---------------------------------------------------------------------------------------------
// Malformed link descriptions.

struct Malformed<const K: usize>;

const MALFORMED_LINKS: [&[LinkSpec]; 4] = [
    &[
        LinkSpec { name: "early", parent: Some(1), frame: &[rot(2, 0)] },
        LinkSpec { name: "late", parent: None, frame: &[rot(2, 1)] },
    ],
    &[LinkSpec { name: "tilted", parent: None, frame: &[rot(3, 0)] }],
    &[LinkSpec { name: "far", parent: None, frame: &[rot(2, 5)] }],
    &[LinkSpec { name: "short", parent: None, frame: &[rot(2, 0)] }],
];
const MALFORMED_ARGUMENTS: [usize; 4] = [2, 1, 1, 2];

impl<const K: usize> Mechanism<1> for Malformed<K> {
    const NAME: &'static str = "Malformed";
    const COORDINATES: [&'static str; 1] = ["q"];
    const LINKS: &'static [LinkSpec] = MALFORMED_LINKS[K];
    const FRAME_ARGUMENTS: usize = MALFORMED_ARGUMENTS[K];

    fn frame_arguments<T: Scalar>(
        &self,
        _: &SVector<T, 1>,
        _: &SVector<T, 1>,
        _: &mut [FrameArgument<T, 1>],
    ) {
        unreachable!("`try_new` rejects the malformed links before any use")
    }

    fn pseudo_inertias<T: Scalar>(&self, _: &mut [Matrix4<T>]) {
        unreachable!("`try_new` rejects the malformed links before any use")
    }

    fn gravity_vector<T: Scalar>(&self) -> Vector3<T> {
        unreachable!("`try_new` rejects the malformed links before any use")
    }
}

#[test]
fn malformed_links_are_rejected() {
    let error = |e: Result<ReferenceWorkspace<f64, 1>, Error>| e.unwrap_err();
    assert_eq!(
        error(ReferenceWorkspace::try_new::<Malformed<0>>()),
        Error::InvalidLink { link: "early", reason: "its parent must come before it in LINKS" }
    );
    assert!(matches!(
        error(ReferenceWorkspace::try_new::<Malformed<1>>()),
        Error::InvalidLink { link: "tilted", .. }
    ));
    assert!(matches!(
        error(ReferenceWorkspace::try_new::<Malformed<2>>()),
        Error::InvalidLink { link: "far", .. }
    ));
    assert!(matches!(
        error(ReferenceWorkspace::try_new::<Malformed<3>>()),
        Error::DimensionMismatch { expected: 1, found: 2, .. }
    ));
    assert_eq!(
        error(ReferenceWorkspace::try_new::<Malformed<0>>()).to_string(),
        "link `early` is malformed: its parent must come before it in LINKS"
    );
}

#[test]
#[should_panic(expected = "reference workspace built for `Pendulum` used with model `Spiral`")]
fn workspace_of_another_model_panics() {
    let mut ws = ReferenceWorkspace::<f64, 1>::new::<Pendulum>();
    let spiral =
        Spiral { mass: 1.0, r0: 1.0, kappa: 0.0, inertia: Matrix3::identity(), gravity: 9.81 };
    let _ = reference::gravity(&spiral, &mut ws, &SVector::zeros());
}

// ---------------------------------------------------------------------------------------------
// Physical consistency.

#[test]
fn check_physical_accepts_valid_models() {
    check_physical(&Pendulum::new()).unwrap();
    check_physical(&Arm::new()).unwrap();
    check_physical(&CartPole::new()).unwrap();
    check_physical(&Body3::new()).unwrap();
    check_physical(&Chain::new()).unwrap();
    // Boundary cases written with round numbers: a point mass off the origin, a thin rod
    // (I_zz = 0, I_xx + I_zz = I_yy exactly), a massless link.
    let point = Pendulum { inertia: Matrix3::zeros(), ..Pendulum::new() };
    check_physical(&point).unwrap();
    let rod = Pendulum {
        inertia: Matrix3::from_diagonal(&Vector3::new(0.1, 0.1, 0.0)),
        ..Pendulum::new()
    };
    check_physical(&rod).unwrap();
    check_pseudo_inertia("massless", &Matrix4::<f64>::zeros()).unwrap();
}

#[test]
fn check_physical_rejects_negative_mass() {
    let model = CartPole { pole_mass: -0.6, ..CartPole::new() };
    let error = check_physical(&model).unwrap_err();
    assert_eq!(
        error,
        Error::NonPhysicalInertia {
            link: "pole",
            defect: InertiaDefect::NegativeMass { mass: -0.6 }
        }
    );
    assert_eq!(
        error.to_string(),
        "link `pole` has a non-physical inertia: mass -0.6 kg is negative"
    );
}

#[test]
fn check_physical_rejects_triangle_inequality_violation() {
    // I_c = diag(0.01, 0.01, 0.05): I_xx + I_yy < I_zz. With the centre of mass on x the second
    // moment about the link origin keeps Σ_zz = ½ (0.01 + 0.01 − 0.05) = −0.015 < 0.
    let arm =
        Arm { inertia2: Matrix3::from_diagonal(&Vector3::new(0.01, 0.01, 0.05)), ..Arm::new() };
    match check_physical(&arm).unwrap_err() {
        Error::NonPhysicalInertia {
            link: "fore",
            defect: InertiaDefect::TriangleInequality { eigenvalue },
        } => {
            assert!((eigenvalue + 0.015).abs() < 1e-12, "eigenvalue {eigenvalue}");
        }
        other => panic!("unexpected {other:?}"),
    }
    // Centre of mass on z: m l² lifts Σ_zz above zero, so Σ ⪰ 0, but J (equivalently the inertia
    // about the centre of mass) is still indefinite.
    let pendulum = Pendulum {
        inertia: Matrix3::from_diagonal(&Vector3::new(0.01, 0.01, 0.05)),
        ..Pendulum::new()
    };
    let error = check_physical(&pendulum).unwrap_err();
    assert!(
        matches!(
            error,
            Error::NonPhysicalInertia {
                link: "bob",
                defect: InertiaDefect::NotPositiveSemidefinite { .. }
            }
        ),
        "{error:?}"
    );
    assert!(error.to_string().starts_with(
        "link `bob` has a non-physical inertia: pseudo-inertia is not positive semidefinite"
    ));
}

#[test]
fn check_pseudo_inertia_reports_each_defect() {
    let valid: Matrix4<f64> =
        pseudo_inertia(1.0, [0.1, 0.2, 0.3], &full_inertia([0.1, 0.2, 0.25], [0.1, 0.2, 0.3]));
    check_pseudo_inertia("valid", &valid).unwrap();
    let mut nan = valid;
    nan[(1, 2)] = f64::NAN;
    assert_eq!(
        check_pseudo_inertia("nan", &nan),
        Err(Error::NonPhysicalInertia {
            link: "nan",
            defect: InertiaDefect::NonFinite { row: 1, column: 2 }
        })
    );
    let mut skew = valid;
    skew[(0, 3)] += 1e-3;
    assert!(matches!(
        check_pseudo_inertia("skew", &skew),
        Err(Error::NonPhysicalInertia {
            link: "skew",
            defect: InertiaDefect::Asymmetric { row: 0, column: 3, .. }
        })
    ));
    let mut rounding = valid;
    rounding[(0, 3)] += 1e-14;
    check_pseudo_inertia("rounding", &rounding).unwrap();
    // Massless, but with a first moment: no body has that.
    let mut ghost = Matrix4::<f64>::zeros();
    ghost[(0, 0)] = 0.1;
    ghost[(0, 3)] = 0.2;
    ghost[(3, 0)] = 0.2;
    assert!(matches!(
        check_pseudo_inertia("ghost", &ghost),
        Err(Error::NonPhysicalInertia {
            link: "ghost",
            defect: InertiaDefect::NotPositiveSemidefinite { .. }
        })
    ));
}
