//! The PUMA 560 (standard DH rows, Armstrong–Khatib–Burdick parameters as in Corke's Robotics
//! Toolbox) against published numbers and independent computations.
//!
//! Where each expected value comes from:
//!
//! - **RTB-Python**: `tests/test_DHRobot.py` of petercorke/robotics-toolbox-python
//!   (`test_gravload`, `test_inertia`, `test_itorque`, `test_coriolis`), the Python toolbox's
//!   own numerical RNE on `rtb.models.DH.Puma560()`, printed to 4 decimals, at its
//!   `qn = [0, π/4, π, 0, π/4, 0]`.
//! - **RTB-MATLAB**: `unit_test/SerialLinkTest.m` of petercorke/robotics-toolbox-matlab
//!   (`Test_gravload`, `Test_inertia`, `Test_itorque`, `Test_coriolis`), the MATLAB toolbox's RNE
//!   on `mdl_puma560`, 4 decimals, at `[0, π/4, −π, 1, π/4, 0]` and `[0, π/2, −π, 1, π/2, 0]`.
//! - **Hand-derived G**: the potential energy of the six links written out by hand from the DH
//!   table (link heights in the base frame) and differentiated by hand, in [`gravity_by_hand`];
//!   it is first checked against the published gravity loads, then used at `qz`, `qr` and `qs`.
//! - **Reference**: `wip_runtime::reference` (CRBA for M, RNEA for C q̇ + G), which reads only the
//!   elementary transforms and pseudo-inertias, at `qz`, `qr`, `qs`, `qn` and random states.
//!
//! The toolbox adds the motor inertia `Jm G²` (published `Jm` and gear ratio `G` of each joint,
//! `mdl_puma560.m`) to the diagonal of `inertia()` and to `itorque()`; our model is the rigid-body
//! part only, so that term is added to our M before comparing. It has no velocity term, so
//! `coriolis()` compares directly (the toolbox's `coriolis()` also removes friction: its
//! published C has no viscous diagonal). The toolbox's `coriolis()` assembles C from RNE calls
//! with unit joint rates, `C(:, j) = Σ_k Γ_{:, jk} q̇_k`, which is the Christoffel-symbol C of
//! eq. 3.60, so the matrices themselves are compared, not only C q̇.
//!
//! Tolerances: a value printed to 4 decimals is within 0.5e-4 of the toolbox's exact value, so
//! agreement with the same model is within [`PUBLISHED`] = 0.5e-4 plus rounding of ours.

use wip_models::Puma560;
use wip_runtime::nalgebra::{SMatrix, SVector};
use wip_runtime::reference::{self, ReferenceWorkspace};
use wip_runtime::Model;
use wip_tests::{max_abs, rel_err, structure, Rng, SampleVector};

type Vector6 = SVector<f64, 6>;
type Matrix6 = SMatrix<f64, 6, 6>;

use core::f64::consts::{FRAC_PI_2 as PI_2, FRAC_PI_4 as PI_4, PI};

/// Half a unit in the 4th decimal, plus f64 rounding.
const PUBLISHED: f64 = 0.5e-4 + 1e-12;
/// Generated against the reference algorithms and the hand-derived gravity (both exact up to
/// rounding of sums of ~100 terms of size ~10).
const EXACT: f64 = 1e-12;

/// The toolbox's named poses (`mdl_puma560.m`).
const QZ: [f64; 6] = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
const QR: [f64; 6] = [0.0, PI_2, -PI_2, 0.0, 0.0, 0.0];
const QS: [f64; 6] = [0.0, 0.0, -PI_2, 0.0, 0.0, 0.0];
const QN: [f64; 6] = [0.0, PI_4, PI, 0.0, PI_4, 0.0];
/// The poses of the MATLAB toolbox's unit tests.
const QA: [f64; 6] = [0.0, PI_4, -PI, 1.0, PI_4, 0.0];
const QB: [f64; 6] = [0.0, PI_2, -PI, 1.0, PI_2, 0.0];

/// Motor inertia reflected to each joint, `Jm G²`, from the published `Jm` (kg·m²) and gear
/// ratios `G` of `mdl_puma560.m`.
fn armature() -> Vector6 {
    let jm = [200e-6, 200e-6, 200e-6, 33e-6, 33e-6, 33e-6];
    let gear = [-62.6111, 107.815, -53.7063, 76.0364, 71.923, 76.686];
    Vector6::from_fn(|i, _| jm[i] * gear[i] * gear[i])
}

fn v(q: [f64; 6]) -> Vector6 {
    Vector6::from_row_slice(&q)
}

fn m(rows: [[f64; 6]; 6]) -> Matrix6 {
    Matrix6::from_fn(|i, j| rows[i][j])
}

/// `|a − b|` entry by entry, largest.
fn worst<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>, b: &SMatrix<f64, R, C>) -> f64 {
    max_abs(&(a - b))
}

fn assert_close<const R: usize, const C: usize>(
    what: &str,
    ours: &SMatrix<f64, R, C>,
    expected: &SMatrix<f64, R, C>,
    tol: f64,
) {
    let e = worst(ours, expected);
    assert!(
        e <= tol,
        "{what}: differs by {e:e} (tolerance {tol:e})\nours {ours}\nexpected {expected}"
    );
}

/// `G(q) = ∂P/∂q` written by hand from the DH table. With q1 = 0 (nothing depends on q1: joint 1
/// is vertical), the base-frame heights of the link frames' axes are `h(x₂) = s2`, `h(y₂) = c2`,
/// `h(x₃) = s23`, `h(z₃) = c23`, `h(y₃) = 0`, `h(z₅) = h(z₆) = c5 c23 − s5 c4 s23`, and of the
/// origins `h(o₂) = a2 s2`, `h(o₃) = a2 s2 + a3 s23`, `h(o₄) = h(o₅) = h(o₆) = h(o₃) + d4 c23`,
/// so with `θ = q2 + q3`
///
/// `P/g = m2 ((a2 + rx2) s2 + ry2 c2) + (m3 + m4 + m5 + m6) a2 s2 + F(θ, q4, q5)`,
/// `F = m3 ((a3 + rx3) sθ + rz3 cθ) + m4 (a3 sθ + (d4 + ry4) cθ) + m5 (a3 sθ + d4 cθ)
///    + m6 (a3 sθ + d4 cθ + rz6 (c5 cθ − s5 c4 sθ))`.
fn gravity_by_hand(p: &Puma560, q: &Vector6) -> Vector6 {
    let (s2, c2) = q[1].sin_cos();
    let (st, ct) = (q[1] + q[2]).sin_cos();
    let (s4, c4) = q[3].sin_cos();
    let (s5, c5) = q[4].sin_cos();
    let df_dtheta = p.m3 * ((p.a3 + p.rx3) * ct - p.rz3 * st)
        + p.m4 * (p.a3 * ct - (p.d4 + p.ry4) * st)
        + p.m5 * (p.a3 * ct - p.d4 * st)
        + p.m6 * (p.a3 * ct - p.d4 * st + p.rz6 * (-c5 * st - s5 * c4 * ct));
    let g2 = p.m2 * ((p.a2 + p.rx2) * c2 - p.ry2 * s2)
        + (p.m3 + p.m4 + p.m5 + p.m6) * p.a2 * c2
        + df_dtheta;
    let g4 = p.m6 * p.rz6 * s5 * s4 * st;
    let g5 = p.m6 * p.rz6 * (-s5 * ct - c5 * c4 * st);
    Vector6::new(0.0, g2, df_dtheta, g4, g5, 0.0) * p.g
}

#[test]
fn gravity_matches_published_gravload() {
    let p = Puma560::default();
    // RTB-Python `test_gravload`: `puma.gravload(qn)`.
    let qn = v(QN);
    let published = v([-0.0000, 31.6399, 6.0351, 0.0000, 0.0283, 0.0]);
    assert_close("G(qn) vs RTB-Python gravload", &p.gravity(&qn), &published, PUBLISHED);
    assert_close(
        "hand G(qn) vs RTB-Python gravload",
        &gravity_by_hand(&p, &qn),
        &published,
        PUBLISHED,
    );
    // RTB-MATLAB `Test_gravload`.
    for (q, published) in [
        (QA, [-0.0000, 31.6334, 6.0286, -0.0119, 0.0218, 0.0]),
        (QB, [0.0000, 7.7198, 8.7439, -0.0238, -0.0000, 0.0]),
    ] {
        let (q, published) = (v(q), v(published));
        assert_close("G vs RTB-MATLAB gravload", &p.gravity(&q), &published, PUBLISHED);
        assert_close(
            "hand G vs RTB-MATLAB gravload",
            &gravity_by_hand(&p, &q),
            &published,
            PUBLISHED,
        );
    }
}

#[test]
fn gravity_matches_hand_derivation_at_named_poses_and_random_states() {
    let p = Puma560::default();
    for q in [QZ, QR, QS, QN, QA, QB] {
        let q = v(q);
        assert_close("G vs hand-derived G", &p.gravity(&q), &gravity_by_hand(&p, &q), EXACT);
    }
    let mut rng = Rng::new(560);
    for _ in 0..200 {
        let q = rng.vector::<6>(3.0);
        assert_close("G vs hand-derived G", &p.gravity(&q), &gravity_by_hand(&p, &q), EXACT);
    }
}

#[test]
fn mass_matrix_matches_published_inertia() {
    let p = Puma560::default();
    let motors = Matrix6::from_diagonal(&armature());
    // RTB-Python `test_inertia`: `puma.inertia(qn)`, motor inertia included.
    let published_qn = m([
        [3.6594, -0.4044, 0.1006, -0.0025, 0.0000, -0.0000],
        [-0.4044, 4.4137, 0.3509, 0.0000, 0.0024, 0.0000],
        [0.1006, 0.3509, 0.9378, 0.0000, 0.0015, 0.0000],
        [-0.0025, 0.0000, 0.0000, 0.1925, 0.0000, 0.0000],
        [0.0000, 0.0024, 0.0015, 0.0000, 0.1713, 0.0000],
        [-0.0000, 0.0000, 0.0000, 0.0000, 0.0000, 0.1941],
    ]);
    let ours = p.mass_matrix(&v(QN)) + motors;
    assert_close("M(qn) + Jm G² vs RTB-Python inertia", &ours, &published_qn, PUBLISHED);
    // RTB-MATLAB `Test_inertia`.
    let published_qa = m([
        [3.6591, -0.4042, 0.1013, -0.0021, -0.0015, -0.0000],
        [-0.4042, 4.4128, 0.3504, -0.0008, 0.0017, 0.0000],
        [0.1013, 0.3504, 0.9377, -0.0008, 0.0008, 0.0000],
        [-0.0021, -0.0008, -0.0008, 0.1925, 0.0000, 0.0000],
        [-0.0015, 0.0017, 0.0008, 0.0000, 0.1713, 0.0000],
        [-0.0000, 0.0000, 0.0000, 0.0000, 0.0000, 0.1941],
    ]);
    let published_qb = m([
        [2.6621, -0.6880, 0.0035, -0.0007, -0.0010, 0.0000],
        [-0.6880, 4.4114, 0.3487, -0.0010, 0.0015, 0.0000],
        [0.0035, 0.3487, 0.9359, -0.0010, 0.0003, 0.0000],
        [-0.0007, -0.0010, -0.0010, 0.1926, 0.0000, 0.0000],
        [-0.0010, 0.0015, 0.0003, 0.0000, 0.1713, 0.0000],
        [0.0000, 0.0000, 0.0000, 0.0000, 0.0000, 0.1941],
    ]);
    for (q, published) in [(QA, published_qa), (QB, published_qb)] {
        let ours = p.mass_matrix(&v(q)) + motors;
        assert_close("M + Jm G² vs RTB-MATLAB inertia", &ours, &published, PUBLISHED);
    }
}

#[test]
fn inertia_torque_matches_published_itorque() {
    let p = Puma560::default();
    let with_motors =
        |q: [f64; 6], qdd: Vector6| p.mass_matrix(&v(q)) * qdd + armature().component_mul(&qdd);
    // RTB-Python `test_itorque`: `puma.itorque(qn, [1, 2, 3, 1, 2, 3])`.
    let qdd = v([1.0, 2.0, 3.0, 1.0, 2.0, 3.0]);
    let published = v([3.1500, 9.4805, 3.6189, 0.1901, 0.3519, 0.5823]);
    assert_close("M(qn) q̈ vs RTB-Python itorque", &with_motors(QN, qdd), &published, PUBLISHED);
    // RTB-MATLAB `Test_itorque`: `p560.itorque(qa, 0.5 * ones)`.
    let qdd = Vector6::repeat(0.5);
    let published = v([1.6763, 2.1799, 0.6947, 0.0944, 0.0861, 0.0971]);
    assert_close("M(qa) q̈ vs RTB-MATLAB itorque", &with_motors(QA, qdd), &published, PUBLISHED);
}

#[test]
fn coriolis_matrix_matches_published_coriolis() {
    let p = Puma560::default();
    // RTB-Python `test_coriolis`: `puma.coriolis(qn, [1, 2, 3, 1, 2, 3])`.
    let qd = v([1.0, 2.0, 3.0, 1.0, 2.0, 3.0]);
    let published = m([
        [-0.1735, -2.0494, -0.1178, -0.0002, -0.0045, 0.0001],
        [0.6274, 1.1572, 1.9287, -0.0015, -0.0003, -0.0000],
        [-0.3608, -0.7734, -0.0018, -0.0009, -0.0064, -0.0000],
        [0.0011, 0.0005, -0.0001, 0.0002, 0.0002, -0.0001],
        [-0.0002, 0.0028, 0.0046, -0.0002, -0.0000, -0.0000],
        [0.0001, 0.0000, 0.0000, 0.0000, 0.0000, 0.0],
    ]);
    let q = v(QN);
    assert_close(
        "C(qn, q̇) vs RTB-Python coriolis",
        &p.coriolis_matrix(&q, &qd),
        &published,
        PUBLISHED,
    );
    // The published C q̇ carries the rounding of 6 entries times |q̇| ≤ 3.
    let tol = PUBLISHED * qd.abs().sum();
    assert_close(
        "C q̇ vs RTB-Python coriolis · q̇",
        &p.coriolis_vector(&q, &qd),
        &(published * qd),
        tol,
    );
    // RTB-MATLAB `Test_coriolis`. The MATLAB toolbox of that test assembled a different
    // factorisation of the same C q̇ (each product term q̇_j q̇_k in one column only, hence its
    // zero diagonal), so only C q̇ is comparable; rounding as above.
    let published_qa_05 = m([
        [-0.0000, -0.9116, 0.2167, 0.0016, -0.0019, 0.0000],
        [0.3138, 0.0000, 0.5786, -0.0024, -0.0016, 0.0000],
        [-0.1805, -0.1929, 0.0000, -0.0006, -0.0025, 0.0000],
        [0.0003, 0.0009, 0.0003, 0.0000, 0.0007, -0.0000],
        [0.0001, 0.0001, 0.0008, -0.0006, -0.0000, -0.0000],
        [0.0, 0.0000, 0.0000, 0.0000, 0.0000, 0.0],
    ]);
    let published_qa_01 = m([
        [-0.0000, -0.1823, 0.0433, 0.0003, -0.0004, 0.0000],
        [0.0628, 0.0000, 0.1157, -0.0005, -0.0003, 0.0000],
        [-0.0361, -0.0386, 0.0000, -0.0001, -0.0005, 0.0000],
        [0.0001, 0.0002, 0.0001, 0.0000, 0.0001, -0.0000],
        [0.0000, 0.0000, 0.0002, -0.0001, -0.0000, -0.0000],
        [0.0, 0.0000, 0.0000, 0.0000, 0.0000, 0.0],
    ]);
    let published_qb_02 = m([
        [-0.0000, -0.1700, -0.0795, 0.0014, -0.0003, -0.0000],
        [0.0734, 0.0000, 0.2309, -0.0016, -0.0012, 0.0000],
        [-0.0021, -0.0770, 0.0000, -0.0005, -0.0012, 0.0000],
        [-0.0001, 0.0008, 0.0004, 0.0000, 0.0004, -0.0000],
        [0.0002, 0.0002, 0.0007, -0.0004, 0.0000, 0.0000],
        [0.0, -0.0000, -0.0000, 0.0000, -0.0000, 0.0],
    ]);
    for (q, rate, published) in
        [(QA, 0.5, published_qa_05), (QA, 0.1, published_qa_01), (QB, 0.2, published_qb_02)]
    {
        let qd = Vector6::repeat(rate);
        let ours = p.coriolis_vector(&v(q), &qd);
        let tol = PUBLISHED * qd.abs().sum();
        assert_close("C q̇ vs RTB-MATLAB coriolis · q̇", &ours, &(published * qd), tol);
    }
}

/// Worst relative error of the generated M, C q̇ + G and G against the reference algorithms at `q`
/// and the given rates.
fn against_reference(
    p: &Puma560,
    ws: &mut ReferenceWorkspace<f64, 6>,
    q: &Vector6,
    qd: &Vector6,
) -> f64 {
    let m = rel_err(&p.mass_matrix(q), &reference::mass_matrix(p, ws, q));
    let nle = p.coriolis_vector(q, qd) + p.gravity(q);
    let bias = rel_err(&nle, &reference::nonlinear_effects(p, ws, q, qd));
    let g = rel_err(&p.gravity(q), &reference::gravity(p, ws, q));
    m.max(bias).max(g)
}

#[test]
fn named_poses_agree_with_reference() {
    let p = Puma560::default();
    let mut ws = ReferenceWorkspace::<f64, 6>::new::<Puma560>();
    let mut rng = Rng::new(5600);
    for q in [QZ, QR, QS, QN] {
        for qd in [Vector6::zeros(), Vector6::repeat(1.0), rng.vector::<6>(2.0)] {
            let e = against_reference(&p, &mut ws, &v(q), &qd);
            assert!(e <= EXACT, "PUMA 560 at {q:?}: differs from the reference by {e:e}");
        }
    }
}

#[test]
fn random_states_agree_with_reference() {
    let p = Puma560::default();
    let mut ws = ReferenceWorkspace::<f64, 6>::new::<Puma560>();
    let mut rng = Rng::new(5601);
    for _ in 0..200 {
        let q = rng.vector::<6>(3.0);
        let qd = rng.vector::<6>(2.0);
        let e = against_reference(&p, &mut ws, &q, &qd);
        assert!(e <= EXACT, "PUMA 560 at {q}: differs from the reference by {e:e}");
    }
}

#[test]
fn structure_holds() {
    structure(&Puma560::default(), 50, 3.0, 561).assert_ok("PUMA 560", 1e-12, 1e-6);
}

/// The toolbox's link 1 inertia is not a physical tensor on its own (see the model's docs); every
/// other link is.
#[test]
fn only_link_1_is_flagged_non_physical() {
    let error =
        wip_runtime::check_physical(&Puma560::default()).expect_err("link 1 is not physical");
    assert!(error.to_string().contains("link1"), "{error}");
}
