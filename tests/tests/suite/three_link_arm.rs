//! The three-link planar arm (modified DH rows) against its closed form, typed in by hand here.
//!
//! The closed form is the textbook derivation for a planar revolute chain, as in Spong,
//! Hutchinson & Vidyasagar, *Robot Modeling and Control*, 2006, Ch. 7 (Sect. 7.4, the planar
//! elbow manipulator, extended to three links): `D(q) = Σ_i m_i J_{v,i}ᵀ J_{v,i} + I_i J_{ω,i}ᵀ
//! J_{ω,i}` with the centre of mass of link i at `Σ_{k<i} l_k (cos φ_k, sin φ_k) + lc_i (cos φ_i,
//! sin φ_i)`, `φ_i = q_1 + … + q_i`, and `J_ω,i = [1 … 1 0 … 0]` (i ones); the Christoffel symbols
//! of the first kind `c_ijk = ½ (∂d_kj/∂q_i + ∂d_ki/∂q_j − ∂d_ij/∂q_k)` and `C_kj = Σ_i c_ijk q̇_i`;
//! `P = g Σ_i m_i y_{c,i}` with gravity along −y.

use approx::assert_relative_eq;
use wip_models::ThreeLinkArm;
use wip_runtime::nalgebra::{Matrix3, Vector3};
use wip_runtime::Model;
use wip_tests::{structure, Rng, SampleVector};

const TOL: f64 = 1e-12;

/// `D(q)` and its partial derivatives `∂D/∂q_1 = 0`, `∂D/∂q_2`, `∂D/∂q_3`.
///
/// With `α = m3 l1 lc3`, `β = m2 l1 lc2 + m3 l1 l2`, `γ = m3 l2 lc3`:
///
/// - `d11 = I1 + I2 + I3 + m1 lc1² + m2 (l1² + lc2²) + m3 (l1² + l2² + lc3²) + 2β c2 + 2α c23 + 2γ c3`
/// - `d12 = I2 + I3 + m2 lc2² + m3 (l2² + lc3²) + β c2 + α c23 + 2γ c3`
/// - `d13 = I3 + m3 lc3² + α c23 + γ c3`
/// - `d22 = I2 + I3 + m2 lc2² + m3 (l2² + lc3²) + 2γ c3`
/// - `d23 = I3 + m3 lc3² + γ c3`
/// - `d33 = I3 + m3 lc3²`
fn mass_matrix(p: &ThreeLinkArm, q: &Vector3<f64>) -> (Matrix3<f64>, [Matrix3<f64>; 3]) {
    let (s2, c2) = q[1].sin_cos();
    let (s3, c3) = q[2].sin_cos();
    let (s23, c23) = (q[1] + q[2]).sin_cos();
    let alpha = p.m3 * p.l1 * p.lc3;
    let beta = p.m2 * p.l1 * p.lc2 + p.m3 * p.l1 * p.l2;
    let gamma = p.m3 * p.l2 * p.lc3;
    let d33 = p.i3 + p.m3 * p.lc3 * p.lc3;
    let d23 = d33 + gamma * c3;
    let d22 = p.i2
        + p.i3
        + p.m2 * p.lc2 * p.lc2
        + p.m3 * (p.l2 * p.l2 + p.lc3 * p.lc3)
        + 2.0 * gamma * c3;
    let d13 = d33 + alpha * c23 + gamma * c3;
    let d12 = p.i2
        + p.i3
        + p.m2 * p.lc2 * p.lc2
        + p.m3 * (p.l2 * p.l2 + p.lc3 * p.lc3)
        + beta * c2
        + alpha * c23
        + 2.0 * gamma * c3;
    let d11 = p.i1
        + p.i2
        + p.i3
        + p.m1 * p.lc1 * p.lc1
        + p.m2 * (p.l1 * p.l1 + p.lc2 * p.lc2)
        + p.m3 * (p.l1 * p.l1 + p.l2 * p.l2 + p.lc3 * p.lc3)
        + 2.0 * beta * c2
        + 2.0 * alpha * c23
        + 2.0 * gamma * c3;
    let d = Matrix3::new(d11, d12, d13, d12, d22, d23, d13, d23, d33);
    // ∂/∂q2: only the c2 and c23 terms.
    let (a2, b2) = (-alpha * s23, -beta * s2);
    let dq2 = Matrix3::new(2.0 * (b2 + a2), b2 + a2, a2, b2 + a2, 0.0, 0.0, a2, 0.0, 0.0);
    // ∂/∂q3: the c23 and c3 terms.
    let (a3, g3) = (-alpha * s23, -gamma * s3);
    let dq3 = Matrix3::new(
        2.0 * (a3 + g3),
        a3 + 2.0 * g3,
        a3 + g3,
        a3 + 2.0 * g3,
        2.0 * g3,
        g3,
        a3 + g3,
        g3,
        0.0,
    );
    (d, [Matrix3::zeros(), dq2, dq3])
}

/// `C_kj = Σ_i c_ijk q̇_i` from the hand-written `∂D/∂q`.
fn coriolis_matrix(dd: &[Matrix3<f64>; 3], qd: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::from_fn(|k, j| {
        (0..3).map(|i| 0.5 * (dd[i][(k, j)] + dd[j][(k, i)] - dd[k][(i, j)]) * qd[i]).sum()
    })
}

/// `G = ∂P/∂q`, `P = g (m1 lc1 s1 + m2 (l1 s1 + lc2 s12) + m3 (l1 s1 + l2 s12 + lc3 s123))`.
fn gravity(p: &ThreeLinkArm, q: &Vector3<f64>) -> Vector3<f64> {
    let c1 = q[0].cos();
    let c12 = (q[0] + q[1]).cos();
    let c123 = (q[0] + q[1] + q[2]).cos();
    let g3 = p.m3 * p.lc3 * c123;
    let g2 = (p.m2 * p.lc2 + p.m3 * p.l2) * c12 + g3;
    let g1 = (p.m1 * p.lc1 + (p.m2 + p.m3) * p.l1) * c1 + g2;
    Vector3::new(g1, g2, g3) * p.g
}

fn random_arm(rng: &mut Rng) -> ThreeLinkArm {
    let l1 = rng.uniform(0.3, 2.0);
    let l2 = rng.uniform(0.3, 2.0);
    ThreeLinkArm {
        m1: rng.uniform(0.5, 5.0),
        m2: rng.uniform(0.5, 5.0),
        m3: rng.uniform(0.5, 5.0),
        l1,
        l2,
        lc1: rng.uniform(0.0, l1),
        lc2: rng.uniform(0.0, l2),
        lc3: rng.uniform(0.0, 1.5),
        i1: rng.uniform(0.01, 1.0),
        i2: rng.uniform(0.01, 1.0),
        i3: rng.uniform(0.01, 1.0),
        g: rng.uniform(1.0, 20.0),
    }
}

#[test]
fn three_link_arm_equals_closed_form() {
    let mut rng = Rng::new(33);
    for sample in 0..300 {
        let p = if sample == 0 { ThreeLinkArm::default() } else { random_arm(&mut rng) };
        let q = rng.vector::<3>(3.0);
        let qd = rng.vector::<3>(2.0);
        let (d, dd) = mass_matrix(&p, &q);
        let c = coriolis_matrix(&dd, &qd);
        assert_relative_eq!(p.mass_matrix(&q), d, max_relative = TOL, epsilon = TOL);
        assert_relative_eq!(p.coriolis_matrix(&q, &qd), c, max_relative = TOL, epsilon = TOL);
        assert_relative_eq!(p.coriolis_vector(&q, &qd), c * qd, max_relative = TOL, epsilon = TOL);
        assert_relative_eq!(p.gravity(&q), gravity(&p, &q), max_relative = TOL, epsilon = TOL);
        let k = 0.5 * (qd.transpose() * d * qd)[(0, 0)];
        assert_relative_eq!(p.kinetic_energy(&q, &qd), k, max_relative = TOL, epsilon = TOL);
    }
}

/// The hand-written `∂D/∂q` is itself checked against central differences of the hand-written D,
/// so that a slip in it cannot hide a slip in the generated C.
#[test]
fn closed_form_derivatives_are_consistent() {
    let mut rng = Rng::new(34);
    let p = random_arm(&mut rng);
    let h = 1e-6;
    for _ in 0..20 {
        let q = rng.vector::<3>(3.0);
        let (_, dd) = mass_matrix(&p, &q);
        for (j, dj) in dd.iter().enumerate() {
            let mut e = Vector3::zeros();
            e[j] = h;
            let fd = (mass_matrix(&p, &(q + e)).0 - mass_matrix(&p, &(q - e)).0) / (2.0 * h);
            assert_relative_eq!(*dj, fd, epsilon = 1e-8);
        }
    }
}

#[test]
fn three_link_arm_structure() {
    structure(&ThreeLinkArm::default(), 100, 3.0, 35).assert_ok("three-link arm", 1e-12, 1e-6);
}
