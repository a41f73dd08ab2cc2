//! Generated dynamics against hand-written closed forms: the chapter's planar WIP (eqs. 3.63,
//! 3.64, 3.78, 3.80), a textbook two-link arm, the cart-pole and the simple pendulum. The closed
//! forms are typed in here by hand; none of them comes from the generator.

use approx::assert_relative_eq;
use wip_models::{CartPole, Pendulum, PlanarWip, TwoLinkArm};
use wip_runtime::nalgebra::{Matrix2, Vector1, Vector2};
use wip_runtime::Model;
use wip_tests::Rng;

const TOL: f64 = 1e-12;

/// Chapter eqs. 3.78 and 3.80, sagittal part (ω = 0), left-hand sides without the inputs:
/// `(M + 2M_w + m + 2I_w/r²) v̇ + m l cos α α̈ − m l α̇² sin α` and
/// `m l cos α v̇ + (m l² + I_M) α̈ − m g l sin α`, with v = ẋ.
fn chapter_planar(
    p: &PlanarWip,
    q: &Vector2<f64>,
    qd: &Vector2<f64>,
) -> (Matrix2<f64>, Vector2<f64>, Vector2<f64>) {
    let (s, c) = q[1].sin_cos();
    let m11 = p.m_p + 2.0 * p.m_w + p.m + 2.0 * p.i_w / (p.r * p.r);
    let m12 = p.m * p.l * c;
    let m22 = p.m * p.l * p.l + p.i_m;
    let mass = Matrix2::new(m11, m12, m12, m22);
    let cqd = Vector2::new(-p.m * p.l * qd[1] * qd[1] * s, 0.0);
    let g = Vector2::new(0.0, -p.m * p.g * p.l * s);
    (mass, cqd, g)
}

#[test]
fn planar_wip_equals_chapter_eqs_3_78_and_3_80() {
    let mut rng = Rng::new(7);
    for _ in 0..200 {
        let p = PlanarWip {
            m_p: rng.uniform(0.5, 5.0),
            m_w: rng.uniform(0.1, 1.0),
            i_w: rng.uniform(0.001, 0.05),
            r: rng.uniform(0.05, 0.3),
            m: rng.uniform(1.0, 20.0),
            l: rng.uniform(0.1, 1.0),
            i_xx: rng.uniform(0.1, 1.0),
            i_m: rng.uniform(0.1, 1.0),
            i_zz: rng.uniform(0.01, 0.1),
            g: 9.81,
        };
        let q = Vector2::new(rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0));
        let qd = Vector2::new(rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0));
        let (m, cqd, g) = chapter_planar(&p, &q, &qd);
        assert_relative_eq!(p.mass_matrix(&q), m, max_relative = TOL, epsilon = TOL);
        assert_relative_eq!(p.coriolis_vector(&q, &qd), cqd, max_relative = TOL, epsilon = TOL);
        assert_relative_eq!(p.gravity(&q), g, max_relative = TOL, epsilon = TOL);
        // Eq. 3.63 with ω = 0: K = ½Mv² + M_w v² + ½m(v + l cos α α̇)² + ½m(l sin α α̇)² + I_w (v/r)² + ½ I_M α̇².
        let (s, c) = q[1].sin_cos();
        let (v, ad) = (qd[0], qd[1]);
        let k = 0.5 * p.m_p * v * v
            + p.m_w * v * v
            + 0.5 * p.m * (v + p.l * c * ad).powi(2)
            + 0.5 * p.m * (p.l * s * ad).powi(2)
            + p.i_w * (v / p.r).powi(2)
            + 0.5 * p.i_m * ad * ad;
        assert_relative_eq!(p.kinetic_energy(&q, &qd), k, max_relative = TOL);
    }
}

/// Eq. 3.64 gives U = m g l (1 − cos α), which is the potential of a *hanging* pendulum: it has its
/// minimum at α = 0. For the inverted pendulum (centre of mass at height l cos α above the axle)
/// the potential is m g l cos α, maximal upright, and that is what eq. 3.77 (∂L/∂α containing
/// \+ m g l sin α) and eq. 3.80 (− m g l sin α) use. The generator follows the physics: its P is
/// m g l cos α = m g l − U(3.64), so its G is the negative of ∂U(3.64)/∂α and equals eq. 3.80.
#[test]
fn chapter_eq_3_64_has_the_wrong_sign_and_eq_3_80_the_right_one() {
    let p = PlanarWip::default();
    for &alpha in &[-0.7f64, 0.1, 0.4, 1.3] {
        let q = Vector2::new(0.2, alpha);
        let u_3_64 = p.m * p.g * p.l * (1.0 - alpha.cos());
        let p_gen = p.potential_energy(&q);
        assert_relative_eq!(p_gen, p.m * p.g * p.l - u_3_64, max_relative = TOL);
        let du_3_64 = p.m * p.g * p.l * alpha.sin();
        assert_relative_eq!(p.gravity(&q)[1], -du_3_64, max_relative = TOL);
        assert_relative_eq!(p.gravity(&q)[1], -p.m * p.g * p.l * alpha.sin(), max_relative = TOL);
    }
}

#[test]
fn two_link_arm_equals_textbook_closed_form() {
    // Spong, Hutchinson & Vidyasagar (2006), Sect. 7.4.1, eqs. for m_ij, c_ijk and g_k.
    let mut rng = Rng::new(11);
    for _ in 0..200 {
        let a = TwoLinkArm {
            m1: rng.uniform(0.5, 3.0),
            m2: rng.uniform(0.5, 3.0),
            l1: rng.uniform(0.3, 1.5),
            lc1: rng.uniform(0.1, 0.7),
            lc2: rng.uniform(0.1, 0.7),
            i1: rng.uniform(0.01, 0.3),
            i2: rng.uniform(0.01, 0.3),
            g: 9.81,
        };
        let q = Vector2::new(rng.uniform(-3.0, 3.0), rng.uniform(-3.0, 3.0));
        let qd = Vector2::new(rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0));
        let c2 = q[1].cos();
        let m11 = a.m1 * a.lc1.powi(2)
            + a.m2 * (a.l1.powi(2) + a.lc2.powi(2) + 2.0 * a.l1 * a.lc2 * c2)
            + a.i1
            + a.i2;
        let m12 = a.m2 * (a.lc2.powi(2) + a.l1 * a.lc2 * c2) + a.i2;
        let m22 = a.m2 * a.lc2.powi(2) + a.i2;
        let h = -a.m2 * a.l1 * a.lc2 * q[1].sin();
        let c = Matrix2::new(h * qd[1], h * qd[1] + h * qd[0], -h * qd[0], 0.0);
        let g1 = (a.m1 * a.lc1 + a.m2 * a.l1) * a.g * q[0].cos()
            + a.m2 * a.lc2 * a.g * (q[0] + q[1]).cos();
        let g2 = a.m2 * a.lc2 * a.g * (q[0] + q[1]).cos();
        assert_relative_eq!(
            a.mass_matrix(&q),
            Matrix2::new(m11, m12, m12, m22),
            max_relative = TOL,
            epsilon = TOL
        );
        assert_relative_eq!(a.coriolis_matrix(&q, &qd), c, max_relative = TOL, epsilon = TOL);
        assert_relative_eq!(a.gravity(&q), Vector2::new(g1, g2), max_relative = TOL, epsilon = TOL);
    }
}

#[test]
fn cart_pole_equals_closed_form() {
    let p = CartPole::default();
    let mut rng = Rng::new(13);
    for _ in 0..100 {
        let q = Vector2::new(rng.uniform(-2.0, 2.0), rng.uniform(-3.0, 3.0));
        let qd = Vector2::new(rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0));
        let (s, c) = q[1].sin_cos();
        let m = Matrix2::new(
            p.m_c + p.m_p,
            p.m_p * p.l * c,
            p.m_p * p.l * c,
            p.m_p * p.l * p.l + p.i_p,
        );
        assert_relative_eq!(p.mass_matrix(&q), m, max_relative = TOL, epsilon = TOL);
        let cqd = Vector2::new(-p.m_p * p.l * s * qd[1] * qd[1], 0.0);
        assert_relative_eq!(p.coriolis_vector(&q, &qd), cqd, max_relative = TOL, epsilon = TOL);
        assert_relative_eq!(
            p.gravity(&q),
            Vector2::new(0.0, -p.m_p * p.g * p.l * s),
            max_relative = TOL,
            epsilon = TOL
        );
    }
}

#[test]
fn pendulum_equals_closed_form() {
    let p = Pendulum { m: 2.0, l: 0.7, i_c: 0.05, g: 9.81 };
    for &th in &[-2.0f64, -0.3, 0.0, 0.5, 2.5] {
        let q = Vector1::new(th);
        assert_relative_eq!(p.mass_matrix(&q)[(0, 0)], p.m * p.l * p.l + p.i_c, max_relative = TOL);
        assert_relative_eq!(
            p.gravity(&q)[0],
            p.m * p.g * p.l * th.sin(),
            max_relative = TOL,
            epsilon = TOL
        );
        assert_eq!(p.coriolis_vector(&q, &Vector1::new(1.5))[0], 0.0);
        assert_relative_eq!(
            p.potential_energy(&q),
            -p.m * p.g * p.l * th.cos(),
            max_relative = TOL,
            epsilon = TOL
        );
    }
}

#[test]
fn generated_code_runs_in_f32() {
    let p = PlanarWip::default();
    let q = Vector2::new(0.0f32, 0.3);
    let m32 = p.mass_matrix(&q);
    let m64 = p.mass_matrix(&Vector2::new(0.0f64, 0.3));
    for (a, b) in m32.iter().zip(m64.iter()) {
        assert!((*a as f64 - b).abs() <= 1e-5 * b.abs().max(1.0), "{a} vs {b}");
    }
}

#[test]
fn operation_counts_are_exposed_and_minimal_for_the_planar_wip() {
    // M = [[k0, k1 cos α], [k1 cos α, k2]] with parameter-only k: one multiplication and one
    // sin_cos per call, nothing else; G = [0, −k3 sin α]: one multiplication.
    let counts = <PlanarWip as Model<2>>::OPERATION_COUNTS;
    let get = |f: &str| counts.iter().find(|(n, _)| *n == f).map(|(_, c)| *c).expect(f);
    assert_eq!(get("mass_matrix"), [1, 0, 0, 1]);
    assert_eq!(get("gravity"), [1, 0, 0, 1]);
}
