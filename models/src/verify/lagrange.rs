//! Sects. 3.3.1–3.3.4: the general Lagrange–Euler derivation (eqs. 3.23–3.60, Remarks 3.2, 3.3).
//!
//! The chapter's formulas are evaluated literally on a few shipped models ([`PlanarWip`],
//! [`TwoLinkArm`], [`FullWip`], [`Puma560`]): link poses `T_i⁰(q)` from the runtime's reference
//! forward kinematics, their derivatives `∂T_i⁰/∂q_j` by central differences, the links'
//! pseudo-inertias `J_i` (eq. 3.46) from the model, and `∂M/∂q` by central differences of the
//! reference CRBA's M. They are compared with the generated M, C, K, P and with the reference
//! RNEA, so a formula is checked against an algorithm that does not use it.

use wip_runtime::nalgebra::{Matrix3, Matrix4, SMatrix, SVector, Vector3, Vector4};
use wip_runtime::reference::{self, ReferenceWorkspace};
use wip_runtime::Model;

use super::numeric::{rel, rel_all, Rng, SampleVector, EXACT, FD, STEP};
use super::report::Row;
use crate::{FullWip, PlanarWip, Puma560, TwoLinkArm};

const GENERAL: &str = "3.3.1";
const ENERGY: &str = "3.3.2–3.3.4";

/// The largest differences one model showed for each literal formula.
#[derive(Default, Clone, Copy)]
struct Worst {
    /// 3.45 (= 3.47's first line): Σ_i ½ trace(Ṫ_i J_i Ṫ_iᵀ) against the reference K.
    k_trace: f64,
    /// 3.47: ½ q̇ᵀ M q̇ (generated M) against the reference K.
    k_quadratic: f64,
    /// 3.48: m_jk = Σ_i trace(∂_j T_i J_i ∂_k T_iᵀ) against the generated M.
    m_trace: f64,
    /// 3.49 as printed (P = −Σ P_i, P_i = −m_i gᵀ T_i r̄_i) against the generated P (differences of P).
    p_printed: f64,
    /// The same with the sign of 3.50's text (P = −Σ m_i gᵀ T_i r̄_i).
    p_corrected: f64,
    /// 3.42/3.59: the generated M q̈ + C q̇ + G against the reference RNEA.
    lagrange: f64,
    /// 3.39: d/dt ∂K/∂q̇ − ∂K/∂q (generated M q̈ + C q̇) against Σ m r̈ᵀ ∂r/∂q (RNEA without gravity).
    inertial: f64,
    /// 3.51: ∂K/∂q̇ (central difference of the reference K) against M q̇.
    momentum: f64,
    /// 3.53: d/dt (M q̇) along a trajectory against M q̈ + Σ ∂_i M q̇_i q̇.
    momentum_rate: f64,
    /// 3.54: ∂K/∂q_k against ½ q̇ᵀ ∂_k M q̇.
    k_gradient: f64,
    /// 3.55 as printed and corrected (first line).
    symmetrize_printed: f64,
    symmetrize_corrected: f64,
    /// 3.56, 3.57, 3.58: the Christoffel form from ∂M (central differences) against the RNEA.
    christoffel_form: f64,
    /// 3.57 against the generated C q̇.
    christoffel_vector: f64,
    /// 3.60: C_kj = Σ_i c_ijk q̇_i against the generated C matrix.
    coriolis_matrix: f64,
}

impl Worst {
    fn max(self, o: Worst) -> Worst {
        Worst {
            k_trace: self.k_trace.max(o.k_trace),
            k_quadratic: self.k_quadratic.max(o.k_quadratic),
            m_trace: self.m_trace.max(o.m_trace),
            p_printed: self.p_printed.max(o.p_printed),
            p_corrected: self.p_corrected.max(o.p_corrected),
            lagrange: self.lagrange.max(o.lagrange),
            inertial: self.inertial.max(o.inertial),
            momentum: self.momentum.max(o.momentum),
            momentum_rate: self.momentum_rate.max(o.momentum_rate),
            k_gradient: self.k_gradient.max(o.k_gradient),
            symmetrize_printed: self.symmetrize_printed.max(o.symmetrize_printed),
            symmetrize_corrected: self.symmetrize_corrected.max(o.symmetrize_corrected),
            christoffel_form: self.christoffel_form.max(o.christoffel_form),
            christoffel_vector: self.christoffel_vector.max(o.christoffel_vector),
            coriolis_matrix: self.coriolis_matrix.max(o.coriolis_matrix),
        }
    }
}

fn unit<const N: usize>(k: usize) -> SVector<f64, N> {
    SVector::from_fn(|r, _| if r == k { 1.0 } else { 0.0 })
}

/// Evaluates the literal formulas on one model at `count` seeded states.
fn evaluate<M: Model<N>, const N: usize>(model: &M, count: usize, seed: u64) -> Worst {
    let mut rng = Rng::new(seed);
    let mut ws = ReferenceWorkspace::<f64, N>::new::<M>();
    let links = M::LINKS.len();
    let mut pseudo = vec![Matrix4::<f64>::zeros(); links];
    model.pseudo_inertias(&mut pseudo);
    let g3: Vector3<f64> = model.gravity_vector();
    let g = Vector4::new(g3[0], g3[1], g3[2], 0.0);
    let mut w = Worst::default();
    let poses = |ws: &mut ReferenceWorkspace<f64, N>, q: &SVector<f64, N>| -> Vec<Matrix4<f64>> {
        reference::forward_kinematics(model, ws, q);
        (0..links).map(|i| ws.link_transform(i)).collect()
    };
    let crba = |ws: &mut ReferenceWorkspace<f64, N>, q: &SVector<f64, N>| {
        reference::mass_matrix(model, ws, q)
    };
    for _ in 0..count {
        let q: SVector<f64, N> = rng.vector(-3.0, 3.0);
        let qd: SVector<f64, N> = rng.vector(-2.0, 2.0);
        let qdd: SVector<f64, N> = rng.vector(-2.0, 2.0);
        // ∂T_i/∂q_j by central differences.
        let dt: Vec<Vec<Matrix4<f64>>> = (0..N)
            .map(|j| {
                let plus = poses(&mut ws, &(q + unit::<N>(j) * STEP));
                let minus = poses(&mut ws, &(q - unit::<N>(j) * STEP));
                plus.iter().zip(&minus).map(|(a, b)| (a - b) / (2.0 * STEP)).collect()
            })
            .collect();
        // 3.45 / 3.47 first line, and 3.48.
        let mut k_trace = 0.0;
        let mut m_trace = SMatrix::<f64, N, N>::zeros();
        for i in 0..links {
            let tdot: Matrix4<f64> = (0..N).map(|j| dt[j][i] * qd[j]).sum();
            k_trace += 0.5 * (tdot * pseudo[i] * tdot.transpose()).trace();
            for j in 0..N {
                for k in 0..N {
                    m_trace[(j, k)] += (dt[j][i] * pseudo[i] * dt[k][i].transpose()).trace();
                }
            }
        }
        let k_ref = reference::kinetic_energy(model, &mut ws, &q, &qd);
        let m_gen = model.mass_matrix(&q);
        w.k_trace = w.k_trace.max(rel(k_trace, k_ref));
        w.k_quadratic = w.k_quadratic.max(rel(model.kinetic_energy(&q, &qd), k_ref));
        w.m_trace = w.m_trace.max(rel_all(&m_trace, &m_gen));
        // 3.49: first moments m_i r̄_i are the last column of J_i.
        let chapter_p = |ws: &mut ReferenceWorkspace<f64, N>, q: &SVector<f64, N>| -> f64 {
            // P = −Σ P_i with P_i = −m_i gᵀ T_i r̄_i, i.e. +Σ gᵀ T_i (m_i r̄_i).
            poses(ws, q).iter().zip(&pseudo).map(|(t, j)| g.dot(&(t * j.column(3)))).sum()
        };
        let q0: SVector<f64, N> = rng.vector(-3.0, 3.0);
        let dp_gen = model.potential_energy(&q) - model.potential_energy(&q0);
        let dp_ch = chapter_p(&mut ws, &q) - chapter_p(&mut ws, &q0);
        let scale_p = dp_gen.abs().max(1.0);
        w.p_printed = w.p_printed.max((dp_gen - dp_ch).abs() / scale_p);
        w.p_corrected = w.p_corrected.max((dp_gen + dp_ch).abs() / scale_p);
        // 3.42 / 3.59 against the RNEA, and 3.39 (the inertial part).
        let tau_ref = reference::inverse_dynamics(model, &mut ws, &q, &qd, &qdd);
        let g_ref = reference::gravity(model, &mut ws, &q);
        let tau_gen = m_gen * qdd + model.nonlinear_effects(&q, &qd);
        w.lagrange = w.lagrange.max(rel_all(&tau_gen, &tau_ref));
        w.inertial = w
            .inertial
            .max(rel_all(&(m_gen * qdd + model.coriolis_vector(&q, &qd)), &(tau_ref - g_ref)));
        // 3.51: ∂K/∂q̇ from the reference K (quadratic in q̇: a unit step is exact).
        let dk_dqd = SVector::<f64, N>::from_fn(|k, _| {
            let e = unit::<N>(k);
            (reference::kinetic_energy(model, &mut ws, &q, &(qd + e))
                - reference::kinetic_energy(model, &mut ws, &q, &(qd - e)))
                / 2.0
        });
        w.momentum = w.momentum.max(rel_all(&dk_dqd, &(m_gen * qd)));
        // ∂M/∂q_i from the reference CRBA.
        let dm: Vec<SMatrix<f64, N, N>> = (0..N)
            .map(|i| {
                let e = unit::<N>(i) * STEP;
                (crba(&mut ws, &(q + e)) - crba(&mut ws, &(q - e))) / (2.0 * STEP)
            })
            .collect();
        // 3.53: d/dt(M q̇) along q(t) = q + t q̇ + ½ t² q̈, by a central difference in t.
        let h = STEP;
        let along = |t: f64, ws: &mut ReferenceWorkspace<f64, N>| {
            crba(ws, &(q + qd * t + qdd * (0.5 * t * t))) * (qd + qdd * t)
        };
        let rate = (along(h, &mut ws) - along(-h, &mut ws)) / (2.0 * h);
        let mut printed53 = m_gen * qdd;
        for i in 0..N {
            printed53 += dm[i] * qd * qd[i];
        }
        w.momentum_rate = w.momentum_rate.max(rel_all(&rate, &printed53));
        // 3.54: ∂K/∂q_k against ½ q̇ᵀ ∂_k M q̇.
        let dk_dq = SVector::<f64, N>::from_fn(|k, _| {
            let e = unit::<N>(k) * STEP;
            (reference::kinetic_energy(model, &mut ws, &(q + e), &qd)
                - reference::kinetic_energy(model, &mut ws, &(q - e), &qd))
                / (2.0 * STEP)
        });
        let half_form =
            SVector::<f64, N>::from_fn(|k, _| 0.5 * (qd.transpose() * dm[k] * qd)[(0, 0)]);
        w.k_gradient = w.k_gradient.max(rel_all(&dk_dq, &half_form));
        // 3.55: Σ_ij ∂m_kj/∂q_i q̇_i q̇_j = ½ Σ_ij [∂m_kj/∂q_i q̇_i q̇_j + ∂m_ki/∂q_i q̇_j q̇_i] as printed
        // (the corrected second term has ∂m_ki/∂q_j).
        let mut lhs = SVector::<f64, N>::zeros();
        let mut printed = SVector::<f64, N>::zeros();
        let mut corrected = SVector::<f64, N>::zeros();
        for k in 0..N {
            for i in 0..N {
                for j in 0..N {
                    lhs[k] += dm[i][(k, j)] * qd[i] * qd[j];
                    printed[k] +=
                        0.5 * (dm[i][(k, j)] * qd[i] * qd[j] + dm[i][(k, i)] * qd[j] * qd[i]);
                    corrected[k] +=
                        0.5 * (dm[i][(k, j)] * qd[i] * qd[j] + dm[j][(k, i)] * qd[j] * qd[i]);
                }
            }
        }
        w.symmetrize_printed = w.symmetrize_printed.max(rel_all(&lhs, &printed));
        w.symmetrize_corrected = w.symmetrize_corrected.max(rel_all(&lhs, &corrected));
        // 3.57: c_ijk = ½ (∂_i m_kj + ∂_j m_ki − ∂_k m_ij); 3.56/3.58 with g_k = ∂P/∂q_k; 3.60.
        let c =
            |i: usize, j: usize, k: usize| 0.5 * (dm[i][(k, j)] + dm[j][(k, i)] - dm[k][(i, j)]);
        let mut cqd = SVector::<f64, N>::zeros();
        let mut cmat = SMatrix::<f64, N, N>::zeros();
        for k in 0..N {
            for j in 0..N {
                for i in 0..N {
                    cqd[k] += c(i, j, k) * qd[i] * qd[j];
                    cmat[(k, j)] += c(i, j, k) * qd[i];
                }
            }
        }
        let grad_p = SVector::<f64, N>::from_fn(|k, _| {
            let e = unit::<N>(k) * STEP;
            (reference::potential_energy(model, &mut ws, &(q + e))
                - reference::potential_energy(model, &mut ws, &(q - e)))
                / (2.0 * STEP)
        });
        w.christoffel_form =
            w.christoffel_form.max(rel_all(&(m_gen * qdd + cqd + grad_p), &tau_ref));
        w.christoffel_vector =
            w.christoffel_vector.max(rel_all(&cqd, &model.coriolis_vector(&q, &qd)));
        w.coriolis_matrix = w.coriolis_matrix.max(rel_all(&cmat, &model.coriolis_matrix(&q, &qd)));
    }
    w
}

/// Eq. 3.46 against a cloud of point masses: `J = Σ m r rᵀ` directly, and from the cloud's
/// I_xx … I_yz, m x̄ … computed with the chapter's definitions (I_xy = +∫ x y dm), with the
/// (3,3) entry corrected (the printed one is compared by [`pseudo_inertia_printed_zz`]).
fn pseudo_inertia_formula(seed: u64) -> f64 {
    let mut rng = Rng::new(seed);
    let mut worst = 0.0f64;
    for _ in 0..8 {
        let mut direct = Matrix4::<f64>::zeros();
        let mut second = Matrix3::<f64>::zeros();
        let mut first = Vector3::<f64>::zeros();
        let mut mass = 0.0;
        for _ in 0..20 {
            let m = rng.uniform(0.1, 2.0);
            let p = Vector3::new(
                rng.uniform(-1.0, 1.0),
                rng.uniform(-1.0, 1.0),
                rng.uniform(-1.0, 1.0),
            );
            let r = Vector4::new(p[0], p[1], p[2], 1.0);
            direct += r * r.transpose() * m;
            second += p * p.transpose() * m;
            first += p * m;
            mass += m;
        }
        let (xx, yy, zz) = (second[(0, 0)], second[(1, 1)], second[(2, 2)]);
        let (i_xx, i_yy, i_zz) = (yy + zz, xx + zz, xx + yy);
        let (i_xy, i_xz, i_yz) = (second[(0, 1)], second[(0, 2)], second[(1, 2)]);
        let chapter = Matrix4::new(
            (-i_xx + i_yy + i_zz) / 2.0,
            i_xy,
            i_xz,
            first[0],
            i_xy,
            (i_xx - i_yy + i_zz) / 2.0,
            i_yz,
            first[1],
            i_xz,
            i_yz,
            (i_xx + i_yy - i_zz) / 2.0,
            first[2],
            first[0],
            first[1],
            first[2],
            mass,
        );
        worst = worst.max(rel_all(&chapter, &direct));
    }
    worst
}

/// The (3,3) entry of eq. 3.46 as printed, `(I_xx + I_yy + I_zz)/2`, against `∫ z² dm`.
fn pseudo_inertia_printed_zz(seed: u64) -> (f64, f64) {
    let mut rng = Rng::new(seed);
    let (mut printed, mut corrected) = (0.0f64, 0.0f64);
    for _ in 0..8 {
        let (mut xx, mut yy, mut zz) = (0.0, 0.0, 0.0);
        for _ in 0..20 {
            let m = rng.uniform(0.1, 2.0);
            let (x, y, z) =
                (rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0));
            xx += m * x * x;
            yy += m * y * y;
            zz += m * z * z;
        }
        let (i_xx, i_yy, i_zz) = (yy + zz, xx + zz, xx + yy);
        printed = printed.max(rel((i_xx + i_yy + i_zz) / 2.0, zz));
        corrected = corrected.max(rel((i_xx + i_yy - i_zz) / 2.0, zz));
    }
    (printed, corrected)
}

/// The rows of Sects. 3.3.1–3.3.4.
pub fn rows(count: usize) -> Vec<Row> {
    let n = count.clamp(2, 20);
    let w = evaluate(&PlanarWip::default(), n, 0x5eed_3301)
        .max(evaluate(&TwoLinkArm::default(), n, 0x5eed_3302))
        .max(evaluate(&FullWip::default(), n, 0x5eed_3303))
        .max(evaluate(&Puma560::default(), n.min(6), 0x5eed_3304));
    let models = "PlanarWip, TwoLinkArm, FullWip, Puma560";
    let mut rows = Vec::new();
    let def = |item, claim| Row::definition(GENERAL, item, claim);
    let nc = |item, claim, reason: &str| Row::not_checkable(GENERAL, item, claim, reason);
    rows.push(def("3.23", "f_i(r_1 … r_l) = 0: holonomic constraints"));
    rows.push(def(
        "3.24",
        "r_i = r_i(q): coordinates of the particles in n generalized coordinates",
    ));
    rows.push(nc("3.25", "d/dt f_i = Σ ∂f_i/∂r_j dr_j/dt = 0", "the chain rule, no model quantity (the first term is printed with a stray q: \"q∂f_i/∂r_1\")"));
    rows.push(def("3.26", "ω_1 dr_1 + … + ω_k dr_k = 0 is nonholonomic if not integrable (the arguments of ω_k should run to r_l)"));
    rows.push(def("3.27", "virtual displacements Δr consistent with the constraints"));
    rows.push(def("3.28", "δr_i = Σ_j ∂r_i/∂q_j δq_j"));
    rows.push(nc(
        "3.29",
        "Σ F_iᵀ δr_i = 0 in equilibrium",
        "a principle (virtual work), stated for particles in equilibrium; no model quantity",
    ));
    let work = super::newton_euler::constraint_force_work(n);
    rows.push(Row::compared(
        GENERAL,
        "3.30",
        "Σ f_icᵀ δr_i = 0: constraint forces do no virtual work",
        "FullWip's rolling contacts: the generated Q_c = M q̈ + C q̇ + G − B u along the generated motion, Sᵀ Q_c = 0",
        EXACT,
        work,
        work,
        "an assumption (ideal constraints), which the rolling contacts satisfy",
        "",
    ));
    rows.push(nc("3.31", "Σ f_ieᵀ δr_i = 0", "the principle of virtual work; the text says \"substituting Eq. (3.31) into (3.30)\" for (3.30) into (3.29)"));
    rows.push(nc(
        "3.32",
        "Σ f_ieᵀ δr_i − Σ ṗ_i δr_i = 0 (d'Alembert)",
        "a principle; checked in its Lagrangian form through 3.39 and 3.42",
    ));
    rows.push(def("3.33", "ψ_j = Σ_i f_ieᵀ ∂r_i/∂q_j: the generalized force (printed with Σ_{i=1}^{k} and ∂q_i for Σ_{i=1}^{l} and ∂q_j)"));
    rows.push(def("3.34", "η_j = Σ_i m_i r̈_iᵀ ∂r_i/∂q_j (same index slips as 3.33)"));
    rows.push(nc(
        "3.35",
        "∂v_i/∂q̇_j = ∂r_i/∂q_j",
        "an identity of calculus (true), no model quantity",
    ));
    rows.push(nc(
        "3.36",
        "v_i = Σ_j ∂r_i/∂q_j q̇_j",
        "an identity (true; printed with Σ_{i=1}^{n} for Σ_{j=1}^{n})",
    ));
    rows.push(nc("3.37", "d/dt ∂r_i/∂q_j = ∂v_i/∂q_j", "an identity of calculus (true)"));
    rows.push(nc(
        "3.38",
        "η_j = Σ (d/dt[m_i v_iᵀ ∂v_i/∂q̇_j] − m_i v_iᵀ ∂v_i/∂q_j)",
        "an intermediate identity, checked through its result 3.39",
    ));
    rows.push(Row::compared(
        GENERAL,
        "3.39",
        "η = d/dt ∂K/∂q̇ − ∂K/∂q (Lagrange's form of the inertial forces)",
        "generated M q̈ + C q̇ against the reference RNEA without gravity (Σ m r̈ᵀ ∂r/∂q, Newton–Euler)",
        EXACT,
        w.inertial,
        w.inertial,
        format!("on {models}"),
        "",
    ));
    rows.push(nc(
        "3.40",
        "[d/dt ∂K/∂q̇ − ∂K/∂q − ψ]ᵀ δq = 0",
        "an intermediate step (3.32 with 3.33, 3.34, 3.39), checked through 3.42",
    ));
    rows.push(Row::compared(
        GENERAL,
        "3.41",
        "d/dt ∂L/∂q̇ − ∂L/∂q = 0 with L = K − P, ψ = −∂P/∂q",
        "generated M q̈ + C q̇ + G (from K and P) against the reference RNEA with gravity",
        EXACT,
        w.lagrange,
        w.lagrange,
        "",
        "",
    ));
    rows.push(Row::compared(
        GENERAL,
        "3.42",
        "d/dt ∂L/∂q̇ − ∂L/∂q = τ",
        "generated M q̈ + C q̇ + G against the reference RNEA τ(q, q̇, q̈)",
        EXACT,
        w.lagrange,
        w.lagrange,
        format!("on {models}"),
        "",
    ));
    rows.push(nc(
        "Remark 3.2",
        "the Lagrangian of given equations of motion is not unique",
        "a remark with nothing to evaluate",
    ));
    rows.push(nc(
        "Remark 3.3",
        "F is the gradient of P, F = −∂P(r)/∂q, iff …",
        "a remark, and garbled: the condition is not stated, and P(r) is differentiated by q",
    ));

    // 3.3.2–3.3.4.
    rows.push(Row::not_checkable(
        ENERGY,
        "3.43",
        "dK_i = ½ trace[Σ_j Σ_k ∂T_i/∂q_j (r rᵀ dm) ∂T_iᵀ/∂q_k q̇_j q̇_k]",
        "a mass element's energy; checked integrated, as 3.45",
    ));
    rows.push(Row::definition(ENERGY, "3.44", "J_i = ∫ r_i r_iᵀ dm, the 4 × 4 pseudo-inertia"));
    rows.push(Row::compared(
        ENERGY,
        "3.45",
        "K_i = ½ trace[Σ_j Σ_k ∂T_i/∂q_j J_i ∂T_iᵀ/∂q_k q̇_j q̇_k]",
        "the reference kinetic energy from spatial velocities (RBDA §5.3), T_i⁰ from the reference kinematics, ∂T by central differences",
        FD,
        w.k_trace,
        w.k_trace,
        format!("summed over the links of {models}; the first sum is printed Σ_{{i=1}}^{{n}} for Σ_{{j=1}}^{{n}}"),
        "",
    ));
    let d346 = pseudo_inertia_formula(0x5eed_3346);
    let (zz_printed, zz_corrected) = pseudo_inertia_printed_zz(0x5eed_3347);
    rows.push(Row::compared(
        ENERGY,
        "3.46",
        "J_i in terms of I_xx … I_yz, m x̄ …, with J_33 = (I_xx + I_yy + I_zz)/2",
        "Σ m r rᵀ of random point-mass clouds, their I's computed with the chapter's definitions (I_xy = +∫ x y dm)",
        EXACT,
        zz_printed.max(d346),
        zz_corrected.max(d346),
        "J_33 = ∫ z² dm is (I_xx + I_yy − I_zz)/2, not (I_xx + I_yy + I_zz)/2 (the printed entry equals ∫(x² + y² + z²) dm); \
         every other entry is right with the chapter's I_xy = +∫ x y dm, the opposite sign to the usual inertia tensor",
        "3.46",
    ));
    rows.push(Row::compared(
        ENERGY,
        "3.47",
        "K = ½ Σ_i trace[…] = ½ q̇ᵀ M(q) q̇",
        "the generated M against the reference kinetic energy",
        EXACT,
        w.k_quadratic,
        w.k_quadratic,
        "",
        "",
    ));
    rows.push(Row::compared(
        ENERGY,
        "3.48",
        "m_jk = Σ_i trace[∂T_i/∂q_j J_i ∂T_iᵀ/∂q_k]",
        "the generated M (∂T by central differences of the reference kinematics)",
        FD,
        w.m_trace,
        w.m_trace,
        "",
        "",
    ));
    rows.push(Row::compared(
        ENERGY,
        "3.49",
        "P = −Σ_i P_i with P_i = −m_i gᵀ T_i⁰ r̄_i",
        "the generated P, as differences P(q) − P(q₀)",
        EXACT,
        w.p_printed,
        w.p_corrected,
        "double negative: as printed P = +Σ m_i gᵀ T_i⁰ r̄_i, which decreases with height (g points down); corrected \
         P = −Σ m_i gᵀ T_i⁰ r̄_i, as the text before 3.50 writes it",
        "3.49",
    ));
    rows.push(Row::compared(
        ENERGY,
        "3.50",
        "L = ½ q̇ᵀ M q̇ − P with P = −Σ m_i g T_i⁰ r̄_i",
        "3.47 and the corrected 3.49 (rows above), i.e. the generated K and P",
        EXACT,
        w.k_quadratic.max(w.p_corrected),
        w.k_quadratic.max(w.p_corrected),
        "",
        "",
    ));
    rows.push(Row::compared(
        ENERGY,
        "3.51",
        "∂L/∂q̇_k = Σ_j m_kj q̇_j",
        "∂K/∂q̇ of the reference kinetic energy (exact difference: K is quadratic in q̇) against the generated M q̇",
        EXACT,
        w.momentum,
        w.momentum,
        "",
        "",
    ));
    rows.push(Row::compared(
        ENERGY,
        "3.52–3.53",
        "d/dt ∂L/∂q̇_k = Σ_j m_kj q̈_j + Σ_j Σ_i ∂m_kj/∂q_i q̇_i q̇_j",
        "d/dt (M q̇) along q(t) = q + t q̇ + ½t² q̈ (reference CRBA, central difference in t)",
        FD,
        w.momentum_rate,
        w.momentum_rate,
        "",
        "",
    ));
    rows.push(Row::compared(
        ENERGY,
        "3.54",
        "∂L/∂q_k = ½ Σ_i Σ_j ∂m_ij/∂q_k q̇_i q̇_j − ∂P/∂q_k",
        "∂K/∂q_k of the reference kinetic energy (central difference)",
        FD,
        w.k_gradient,
        w.k_gradient,
        "printed with Σ_i Σ_i for Σ_i Σ_j",
        "",
    ));
    rows.push(Row::compared(
        ENERGY,
        "3.55",
        "Σ Σ ∂m_kj/∂q_i q̇_i q̇_j = ½ Σ Σ [∂m_kj/∂q_i q̇_i q̇_j + ∂m_ki/∂q_i q̇_j q̇_i]",
        "both sides with ∂M from the reference CRBA (central differences)",
        FD,
        w.symmetrize_printed,
        w.symmetrize_corrected,
        "index slip in the first line: the second term must be ∂m_ki/∂q_j (swap i and j); the second line, \
         ½ Σ Σ [∂m_kj/∂q_i + ∂m_ki/∂q_j] q̇_i q̇_j, is right",
        "3.55",
    ));
    rows.push(Row::compared(
        ENERGY,
        "3.56",
        "Σ m_kj q̈_j + Σ Σ c_ijk q̇_i q̇_j + ∂P/∂q_k = τ_k",
        "the reference RNEA, with c_ijk from ∂M by central differences and ∂P/∂q likewise",
        FD,
        w.christoffel_form,
        w.christoffel_form,
        "the last line is printed Σ_{i=1}^{n} m_kj q̈_j for Σ_{j=1}^{n}",
        "",
    ));
    rows.push(Row::compared(
        ENERGY,
        "3.57",
        "c_ijk = ½ [∂m_kj/∂q_i + ∂m_ki/∂q_j − ∂m_ij/∂q_k]",
        "Σ c_ijk q̇_i q̇_j against the generated C q̇",
        FD,
        w.christoffel_vector,
        w.christoffel_vector,
        "",
        "",
    ));
    rows.push(Row::compared(
        ENERGY,
        "3.58",
        "Σ m_kj q̈_j + Σ Σ c_ijk q̇_i q̇_j + g_k = τ_k, g_k = ∂P/∂q_k",
        "the reference RNEA (as 3.56)",
        FD,
        w.christoffel_form,
        w.christoffel_form,
        "",
        "",
    ));
    rows.push(Row::compared(
        ENERGY,
        "3.59",
        "M(q) q̈ + C(q, q̇) q̇ + G(q) = τ",
        "the generated M, C q̇, G against the reference RNEA",
        EXACT,
        w.lagrange,
        w.lagrange,
        "",
        "",
    ));
    rows.push(Row::compared(
        ENERGY,
        "3.60",
        "c_kj = Σ_i c_ijk q̇_i",
        "the generated C(q, q̇) matrix",
        FD,
        w.coriolis_matrix,
        w.coriolis_matrix,
        "the third term is printed m_ij/∂q_k for ∂m_ij/∂q_k",
        "",
    ));
    rows
}
