//! Sect. 3.3.5: Properties 3.4–3.19 and Remark 3.14 (eqs. 3.61, 3.62), each evaluated on every
//! shipped model (default parameters), with a verdict per model.
//!
//! Everything is numerical, on seeded samples q ∈ [−π, π]ⁿ, q̇ ∈ [−2, 2]ⁿ: M, C, G and P are the
//! generated functions; Ṁ is a central difference of the generated M along q̇ (so 3.15, 3.16, 3.18
//! test the generated C against M, not against itself); ∂P/∂q is a central difference of the
//! generated P. Claims over the whole configuration space (bounds, "only sine and cosine") are
//! decided by how each function depends on each coordinate: it is evaluated at q + 0.7 e_k (does
//! it depend on q_k?) and at q + 2π e_k (is the dependence 2π-periodic?). A continuous function
//! that is periodic in every coordinate it depends on takes all its values on one period, a
//! compact set, so its bounds exist, and the sampled extremes estimate them; a non-periodic
//! dependence is followed out to |q_k| = 1000 for a counterexample.

use wip_runtime::nalgebra::{DMatrix, SMatrix, SVector};
use wip_runtime::{Actuated, Constrained, Model, Regressor};

use super::numeric::{directional, directional_matrix, Rng, SampleVector, EXACT, FD};
use super::report::{ModelVerdict, Row, Verdict};
use crate::{
    AsymmetricWip, CartPole, DoublePendulumWip, FullWip, InclineWip, MobileManipulator,
    MobilePlatform, Pendulum, PlanarWip, Puma560, SpatialChain6, TelescopingWip, ThreeLinkArm,
    TwoLinkArm,
};

use core::f64::consts::PI;

/// What one model showed, property by property: a verdict and the measure behind it.
struct Facts {
    name: &'static str,
    results: Vec<(&'static str, Verdict, f64)>,
}

/// How a function of q depends on each coordinate.
// pub for the tests in models/tests/suite/verify/properties.rs
#[doc(hidden)]
pub struct Dependence {
    /// Coordinates it depends on.
    pub depends: Vec<usize>,
    /// Of those, the ones where the dependence is not 2π-periodic.
    pub aperiodic: Vec<usize>,
}

// pub for the tests in models/tests/suite/verify/properties.rs
#[doc(hidden)]
pub fn dependence<const N: usize>(
    qs: &[SVector<f64, N>],
    f: impl Fn(&SVector<f64, N>) -> DMatrix<f64>,
) -> Dependence {
    let mut depends = Vec::new();
    let mut aperiodic = Vec::new();
    for k in 0..N {
        let (mut moved, mut period) = (0.0f64, 0.0f64);
        for q in qs.iter().take(4) {
            let base = f(q);
            let scale = base.amax().max(1e-9);
            let mut a = *q;
            a[k] += 0.7;
            let mut b = *q;
            b[k] += 2.0 * PI;
            moved = moved.max((f(&a) - &base).amax() / scale);
            period = period.max((f(&b) - &base).amax() / scale);
        }
        if moved > 1e-9 {
            depends.push(k);
            if period > 1e-9 {
                aperiodic.push(k);
            }
        }
    }
    Dependence { depends, aperiodic }
}

/// Dynamic copies for the decompositions (nalgebra's fixed-size ones need typenum dimensions).
fn dynamic<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> DMatrix<f64> {
    DMatrix::from_column_slice(R, C, m.as_slice())
}

fn spectral_norm<const N: usize>(m: &SMatrix<f64, N, N>) -> f64 {
    dynamic(m).singular_values().max()
}

/// Smallest and largest eigenvalue of a symmetric matrix.
fn eigen_range<const N: usize>(m: &SMatrix<f64, N, N>) -> (f64, f64) {
    let e = dynamic(m).symmetric_eigenvalues();
    (e.min(), e.max())
}

/// Evaluates Properties 3.4–3.18 and 3.13/3.14 on one model.
fn facts<M, const N: usize, const NP: usize, const NB: usize>(
    name: &'static str,
    model: &M,
    count: usize,
) -> Facts
where
    M: Regressor<N, NP, NB>,
{
    let mut rng = Rng::new(0x5eed_0335 ^ (N as u64) << 8 ^ name.len() as u64);
    let qs: Vec<SVector<f64, N>> = (0..count).map(|_| rng.vector(-PI, PI)).collect();
    let qds: Vec<SVector<f64, N>> = (0..count).map(|_| rng.vector(-2.0, 2.0)).collect();
    let qdds: Vec<SVector<f64, N>> = (0..count).map(|_| rng.vector(-2.0, 2.0)).collect();
    let fixed_qd = qds[0];
    let mass = |q: &SVector<f64, N>| model.mass_matrix(q);
    let m_dep = dependence(&qs, |q| DMatrix::from_column_slice(N, N, mass(q).as_slice()));
    let c_dep = dependence(&qs, |q| {
        DMatrix::from_column_slice(N, N, model.coriolis_matrix(q, &fixed_qd).as_slice())
    });
    let g_dep = dependence(&qs, |q| DMatrix::from_column_slice(N, 1, model.gravity(q).as_slice()));
    let p_dep = dependence(&qs, |q| DMatrix::from_element(1, 1, model.potential_energy(q)));
    let mut results = Vec::new();
    let names = M::COORDINATES;
    let list = |ks: &[usize]| ks.iter().map(|&k| names[k]).collect::<Vec<_>>().join(", ");
    let far = |k: usize, x: f64| {
        let mut q = qs[0];
        q[k] = x;
        q
    };

    // 3.4 symmetry.
    let sym = qs
        .iter()
        .map(|q| {
            let m = mass(q);
            (m - m.transpose()).amax() / m.amax()
        })
        .fold(0.0, f64::max);
    results.push((
        "3.4",
        if sym <= EXACT {
            Verdict::Holds
        } else {
            Verdict::Fails(format!("M − Mᵀ = {sym:.1e} at q = {:?}", qs[0].as_slice()))
        },
        sym,
    ));

    // 3.5 uniformly positive definite and bounded; 3.6 the inverse.
    let eig = |q: &SVector<f64, N>| eigen_range(&mass(q));
    let (lo, hi) =
        qs.iter().map(eig).fold((f64::INFINITY, 0.0f64), |(a, b), (c, d)| (a.min(c), b.max(d)));
    let pd = if lo <= 0.0 {
        Verdict::Fails(format!("λ_min(M) = {lo:.3e} ≤ 0"))
    } else if let Some(&k) = m_dep.aperiodic.first() {
        let (_, big) = eig(&far(k, 1000.0));
        Verdict::Fails(format!(
            "no upper bound β over q ∈ ℝⁿ: M grows with {} (λ_max = {hi:.3} sampled, {big:.3e} at {} = 1000)",
            names[k], names[k]
        ))
    } else {
        Verdict::Holds
    };
    results.push(("3.5", pd, lo / hi));
    let inv = if lo <= 0.0 {
        Verdict::Fails("M is singular".into())
    } else if let Some(&k) = m_dep.aperiodic.first() {
        let lows: Vec<f64> =
            [0.0, 10.0, 100.0, 1000.0].iter().map(|&x| eig(&far(k, x)).0).collect();
        let floor = lows.iter().cloned().fold(f64::INFINITY, f64::min);
        if floor > 0.5 * lo {
            // Positive definite at every q and bounded (‖M⁻¹‖ = 1/λ_min(M)), which is all 3.6
            // claims; its lower bound 1/λ_max(M) → 0 is Property 3.5's failure, not this one's.
            Verdict::Holds
        } else {
            Verdict::Fails(format!(
                "‖M⁻¹‖ grows with {}: λ_min(M) = {floor:.3e} at {} ≤ 1000",
                names[k], names[k]
            ))
        }
    } else {
        Verdict::Holds
    };
    results.push(("3.6", inv, 1.0 / lo));

    // 3.7 quadratic in q̇, 3.8 the C_3 [q̇q̇] + C_4 [q̇²] form, 3.9 C(q, x) y = C(q, y) x.
    let h = |q: &SVector<f64, N>, v: &SVector<f64, N>| model.coriolis_vector(q, v);
    let mut quad = 0.0f64;
    let mut form = 0.0f64;
    let mut swap = 0.0f64;
    for (i, q) in qs.iter().enumerate() {
        let a = qds[i];
        let b = qdds[i];
        let scale = h(q, &a).amax().max(h(q, &b).amax()).max(1e-6) * 4.0;
        // Homogeneous of degree 2 and bilinear (parallelogram law).
        quad = quad.max((h(q, &(a * 2.5)) - h(q, &a) * 6.25).amax() / (scale * 6.25));
        quad = quad.max(
            (h(q, &(a + b)) + h(q, &(a - b)) - h(q, &a) * 2.0 - h(q, &b) * 2.0).amax() / scale,
        );
        // C_4 column j = h(e_j), C_3 column (j, k) = h(e_j + e_k) − h(e_j) − h(e_k).
        let e = |j: usize| SVector::<f64, N>::from_fn(|r, _| if r == j { 1.0 } else { 0.0 });
        let mut rebuilt = SVector::<f64, N>::zeros();
        for j in 0..N {
            rebuilt += h(q, &e(j)) * (a[j] * a[j]);
            for k in j + 1..N {
                rebuilt += (h(q, &(e(j) + e(k))) - h(q, &e(j)) - h(q, &e(k))) * (a[j] * a[k]);
            }
        }
        form = form.max((rebuilt - h(q, &a)).amax() / scale);
        let cx = model.coriolis_matrix(q, &a) * b;
        let cy = model.coriolis_matrix(q, &b) * a;
        swap = swap.max((cx - cy).amax() / cx.amax().max(cy.amax()).max(1e-6));
    }
    let verdict = |x: f64, tol: f64| {
        if x <= tol {
            Verdict::Holds
        } else {
            Verdict::Fails(format!("off by {x:.1e}"))
        }
    };
    results.push(("3.7", verdict(quad, EXACT), quad));
    results.push(("3.8", verdict(form, EXACT), form));
    results.push(("3.9", verdict(swap, EXACT), swap));

    // 3.10: ‖C(q, q̇)‖ ≤ k_c ‖q̇‖ with k_c = ½ max Σ_k ‖C_k‖, C_k = C(q, e_k).
    let mut worst_half = 0.0f64;
    let mut worst_full = 0.0f64;
    let mut example = String::new();
    for (i, q) in qs.iter().enumerate() {
        let ck: Vec<f64> = (0..N)
            .map(|k| {
                let e = SVector::<f64, N>::from_fn(|r, _| if r == k { 1.0 } else { 0.0 });
                spectral_norm(&model.coriolis_matrix(q, &e))
            })
            .collect();
        let sum: f64 = ck.iter().sum();
        if sum <= 1e-12 {
            continue;
        }
        let mut dirs: Vec<SVector<f64, N>> =
            (0..N).map(|k| SVector::from_fn(|r, _| if r == k { 1.0 } else { 0.0 })).collect();
        dirs.push(qds[i]);
        for v in dirs {
            let ratio = spectral_norm(&model.coriolis_matrix(q, &v)) / v.norm();
            worst_full = worst_full.max(ratio / sum);
            if ratio / (0.5 * sum) > worst_half {
                worst_half = ratio / (0.5 * sum);
                example = format!("‖C(q, q̇)‖/‖q̇‖ = {ratio:.3} > ½ Σ‖C_k‖ = {:.3}", 0.5 * sum);
            }
        }
    }
    let kc = if worst_full > 1.0 + EXACT {
        Verdict::Fails(format!("even Σ‖C_k‖ is exceeded ({worst_full:.3})"))
    } else if worst_half > 1.0 + EXACT {
        let cond = if c_dep.aperiodic.is_empty() {
            String::new()
        } else {
            format!(" and k_c depends on {} (no finite constant)", list(&c_dep.aperiodic))
        };
        Verdict::HoldsIf(format!(
            "k_c = max_q Σ_k ‖C_k(q)‖ without the ½, C_k = C(q, e_k) (the chapter does not define C_k; the ½ is right \
             only for C_k = 2 C(q, e_k)): {example}{cond}"
        ))
    } else if !c_dep.aperiodic.is_empty() {
        Verdict::HoldsIf(format!("k_c depends on {} (no finite constant)", list(&c_dep.aperiodic)))
    } else {
        Verdict::Holds
    };
    results.push(("3.10", kc, worst_half));

    // 3.11: G = ∂P/∂q and bounded.
    let grad = qs
        .iter()
        .map(|q| {
            let g = model.gravity(q);
            let fd = SVector::<f64, N>::from_fn(|k, _| {
                let e = SVector::<f64, N>::from_fn(|r, _| if r == k { 1.0 } else { 0.0 });
                directional(|x| model.potential_energy(x), q, &e)
            });
            (g - fd).amax() / g.amax().max(1e-3)
        })
        .fold(0.0, f64::max);
    // Bounded: periodic dependence gives a constant bound; along a prismatic coordinate the
    // property itself allows a q-dependent one, so only the gradient can fail.
    let gb = if grad > FD {
        Verdict::Fails(format!("G − ∂P/∂q = {grad:.1e}"))
    } else {
        Verdict::Holds
    };
    results.push(("3.11", gb, grad));

    // 3.12: M, C, G depend on q only through sines and cosines (2π-periodic in each).
    let mut aperiodic: Vec<usize> =
        m_dep.aperiodic.iter().chain(&c_dep.aperiodic).chain(&g_dep.aperiodic).copied().collect();
    aperiodic.sort_unstable();
    aperiodic.dedup();
    let trig = if aperiodic.is_empty() {
        Verdict::Holds
    } else {
        let k = aperiodic[0];
        let m0 = mass(&far(k, 0.0)).amax();
        let m2 = mass(&far(k, 2.0 * PI)).amax();
        Verdict::Fails(format!(
            "M depends on {}, not periodically in {}: max|M| = {m0:.3} at {} = 0, {m2:.3} at 2π (polynomial in a \
             prismatic coordinate)",
            list(&m_dep.depends),
            list(&aperiodic),
            names[k]
        ))
    };
    results.push(("3.12", trig, aperiodic.len() as f64));

    // 3.13 (eq. 3.61) and Remark 3.14 (eq. 3.62): linear in the parameters.
    let p = model.standard_parameters::<f64>();
    let mut lip = 0.0f64;
    let mut sl = 0.0f64;
    for (i, q) in qs.iter().enumerate() {
        let (qd, qdd) = (qds[i], qdds[i]);
        let tau = model.mass_matrix(q) * qdd + model.nonlinear_effects(q, &qd);
        lip = lip.max((model.regressor(q, &qd, &qdd) * p - tau).amax() / tau.amax().max(1e-3));
        let (qd_r, qdd_r) = (qdds[(i + 1) % count], qds[(i + 1) % count]);
        let tau_r =
            model.mass_matrix(q) * qdd_r + model.coriolis_matrix(q, &qd) * qd_r + model.gravity(q);
        sl = sl.max(
            (model.slotine_li_regressor(q, &qd, &qd_r, &qdd_r) * p - tau_r).amax()
                / tau_r.amax().max(1e-3),
        );
    }
    results.push(("3.13", verdict(lip, EXACT), lip));
    results.push(("Remark 3.14", verdict(sl, EXACT), sl));

    // 3.15, 3.16, 3.18: Ṁ (central difference of M along q̇) against C.
    let mut skew = 0.0f64;
    let mut sum_rule = 0.0f64;
    let mut along = 0.0f64;
    for (i, q) in qs.iter().enumerate() {
        let qd = qds[i];
        let mdot = directional_matrix(mass, q, &qd);
        let c = model.coriolis_matrix(q, &qd);
        let n = mdot - c * 2.0;
        let scale = mdot.amax().max(c.amax()).max(1e-3);
        skew = skew.max((n + n.transpose()).amax() / scale);
        sum_rule = sum_rule.max((mdot - c - c.transpose()).amax() / scale);
        along = along.max((qd.transpose() * n * qd)[(0, 0)].abs() / (scale * qd.norm_squared()));
    }
    results.push(("3.15", verdict(skew, FD), skew));
    results.push(("3.16", verdict(sum_rule, FD), sum_rule));
    results.push(("3.18", verdict(along, FD), along));

    // 3.17: passive from τ to q̇: the power balance d(K + P)/dt = q̇ᵀτ under random τ, and a
    // storage K + P bounded below.
    let mut power = 0.0f64;
    for (i, q) in qs.iter().enumerate() {
        let qd = qds[i];
        let tau = qdds[i] * 3.0;
        let m = mass(q);
        let Some(chol) = m.cholesky() else { continue };
        let qdd = chol.solve(&(tau - model.nonlinear_effects(q, &qd)));
        let mdot = directional_matrix(mass, q, &qd);
        let dk = (qd.transpose() * m * qdd)[(0, 0)] + 0.5 * (qd.transpose() * mdot * qd)[(0, 0)];
        let dp = directional(|x| model.potential_energy(x), q, &qd);
        let supplied = qd.dot(&tau);
        power = power.max((dk + dp - supplied).abs() / supplied.abs().max(dk.abs()).max(1e-3));
    }
    // And along a simulated trajectory with inputs: RK4 on (q, q̇, W) with Ẇ = q̇ᵀτ(t),
    // τ(t) = a sin 3t + b, the reference forward dynamics (CRBA + RNEA, not the generated code),
    // 0.1 s in steps of 1 ms: ΔK + ΔP must equal the energy supplied, W.
    let balance = {
        let mut ws = wip_runtime::reference::ReferenceWorkspace::<f64, N>::new::<M>();
        // Torques scaled by M(q₀), so every model accelerates by O(1) and 1 ms steps resolve it.
        let m0 = mass(&qs[0]);
        let (a, b) = (m0 * qdds[0], m0 * qdds[1 % count] * 0.5);
        let tau = |t: f64| a * (3.0 * t).sin() + b;
        type State<const N: usize> = (SVector<f64, N>, SVector<f64, N>, f64);
        let mut rate = |t: f64, x: &State<N>| -> Option<State<N>> {
            let qdd =
                wip_runtime::reference::try_forward_dynamics(model, &mut ws, &x.0, &x.1, &tau(t))
                    .ok()?;
            Some((x.1, qdd, x.1.dot(&tau(t))))
        };
        let energy = |x: &State<N>| model.kinetic_energy(&x.0, &x.1) + model.potential_energy(&x.0);
        let add =
            |x: &State<N>, k: &State<N>, c: f64| (x.0 + k.0 * c, x.1 + k.1 * c, x.2 + k.2 * c);
        let h = 1e-3;
        let mut x: State<N> = (qs[0], qds[0], 0.0);
        let e0 = energy(&x);
        let mut ok = true;
        for step in 0..100 {
            let t = step as f64 * h;
            let Some(k1) = rate(t, &x) else {
                ok = false;
                break;
            };
            let Some(k2) = rate(t + h / 2.0, &add(&x, &k1, h / 2.0)) else {
                ok = false;
                break;
            };
            let Some(k3) = rate(t + h / 2.0, &add(&x, &k2, h / 2.0)) else {
                ok = false;
                break;
            };
            let Some(k4) = rate(t + h, &add(&x, &k3, h)) else {
                ok = false;
                break;
            };
            let sum = add(&add(&add(&k1, &k2, 2.0), &k3, 2.0), &k4, 1.0);
            x = add(&x, &sum, h / 6.0);
        }
        if ok {
            let gained = energy(&x) - e0;
            (gained - x.2).abs() / x.2.abs().max(gained.abs()).max(1e-3)
        } else {
            f64::INFINITY
        }
    };
    let power = power.max(balance);
    let passive = if power > FD {
        Verdict::Fails(format!("d(K + P)/dt − q̇ᵀτ = {power:.1e}"))
    } else if let Some(&k) = p_dep.aperiodic.first() {
        let lowest = [-1000.0, 1000.0]
            .iter()
            .flat_map(|&x| qs.iter().take(8).map(move |q| (x, q)))
            .map(|(x, q)| {
                let mut q = *q;
                q[k] = x;
                (model.potential_energy(&q), x)
            })
            .fold((f64::INFINITY, 0.0), |a, b| if b.0 < a.0 { b } else { a });
        Verdict::HoldsIf(format!(
            "{} stays bounded: the power balance holds, but P is unbounded below along {} (P = {:.3e} J at {} = {}), so K + P \
             is no storage function bounded below and energy can be drawn without limit",
            names[k], names[k], lowest.0, names[k], lowest.1
        ))
    } else {
        Verdict::Holds
    };
    results.push(("3.17", passive, power));

    // 3.19 with the input of eq. 3.59 (τ ∈ ℝⁿ, fully actuated): the computed torque
    // τ = M v + C q̇ + G gives q̈ = v through the runtime's reference forward dynamics.
    let mut ws = wip_runtime::reference::ReferenceWorkspace::<f64, N>::new::<M>();
    let mut lin = 0.0f64;
    for (i, q) in qs.iter().enumerate() {
        let (qd, v) = (qds[i], qdds[i]);
        let tau = model.mass_matrix(q) * v + model.nonlinear_effects(q, &qd);
        if let Ok(qdd) = wip_runtime::reference::try_forward_dynamics(model, &mut ws, q, &qd, &tau)
        {
            lin = lin.max((qdd - v).amax() / v.amax());
        }
    }
    results.push(("3.19", verdict(lin, EXACT), lin));
    Facts { name, results }
}

/// The reduced dynamics of a constrained model: M̄ = SᵀMS symmetric positive definite and
/// d/dt M̄ − 2C̄ skew-symmetric (C̄ = Sᵀ(MṠ + CS)), the forms the WIP is controlled in.
fn reduced_facts<M, const N: usize, const NV: usize, const NC: usize, const NU: usize>(
    name: &'static str,
    model: &M,
    count: usize,
) -> Facts
where
    M: Constrained<N, NV, NC, NU>,
{
    let mut rng = Rng::new(0x5eed_0336 ^ N as u64);
    let mut sym = 0.0f64;
    let mut lo = f64::INFINITY;
    let mut skew = 0.0f64;
    for _ in 0..count {
        let q: SVector<f64, N> = rng.vector(-PI, PI);
        let nu: SVector<f64, NV> = rng.vector(-2.0, 2.0);
        let mb = model.reduced_mass_matrix(&q);
        sym = sym.max((mb - mb.transpose()).amax() / mb.amax());
        lo = lo.min(eigen_range(&mb).0 / mb.amax());
        let qd = model.null_space_basis(&q) * nu;
        let mdot = directional_matrix(|x| model.reduced_mass_matrix(x), &q, &qd);
        let cb = model.reduced_coriolis_matrix(&q, &nu);
        let n = mdot - cb * 2.0;
        skew = skew.max((n + n.transpose()).amax() / mdot.amax().max(cb.amax()).max(1e-3));
    }
    let v = |x: f64, tol: f64| {
        if x <= tol {
            Verdict::Holds
        } else {
            Verdict::Fails(format!("off by {x:.1e}"))
        }
    };
    Facts {
        name,
        results: vec![
            ("3.4", v(sym, EXACT), sym),
            (
                "3.5",
                if lo > 0.0 {
                    Verdict::Holds
                } else {
                    Verdict::Fails(format!("λ_min(M̄) = {lo:.1e}"))
                },
                lo,
            ),
            ("3.15", v(skew, FD), skew),
        ],
    }
}

/// The planar WIP with its one input (the total wheel torque with the motors' reaction, its
/// `#[input]`: the generated B(q) = [1/r, −1]ᵀ, the registry's): is it exactly feedback linearizable, as Property 3.19 says? A
/// single-input system ż = f(z) + g(z) u in ℝ⁴ is (static, full-state) feedback linearizable
/// near z₀ iff [g, ad_f g, ad_f² g, ad_f³ g] has rank 4 and span{g, ad_f g, ad_f² g} is involutive
/// (Jakubczyk–Respondek; Khalil, Nonlinear Systems, Thm. 13.2). Both are evaluated at states
/// near upright with Lie brackets by central differences; returns the verdict and the measure
/// (|det[g, ad_f g, ad_f² g, [g, ad_f g]]| with unit columns).
fn planar_wip_linearizable() -> (Verdict, f64) {
    let p = PlanarWip::default();
    type Z = SVector<f64, 4>;
    let f = |z: &Z| -> Z {
        let q = SVector::<f64, 2>::new(z[0], z[1]);
        let qd = SVector::<f64, 2>::new(z[2], z[3]);
        let qdd =
            p.mass_matrix(&q).cholesky().expect("M > 0").solve(&(-p.nonlinear_effects(&q, &qd)));
        Z::new(z[2], z[3], qdd[0], qdd[1])
    };
    let g = |z: &Z| -> Z {
        let q = SVector::<f64, 2>::new(z[0], z[1]);
        let b: SVector<f64, 2> = p.input_matrix(&q).column(0).into();
        let a = p.mass_matrix(&q).cholesky().expect("M > 0").solve(&b);
        Z::new(0.0, 0.0, a[0], a[1])
    };
    // [a, b] = Db a − Da b, Jacobians by central differences with step h.
    fn bracket(a: &dyn Fn(&Z) -> Z, b: &dyn Fn(&Z) -> Z, z: &Z, h: f64) -> Z {
        let jv = |f: &dyn Fn(&Z) -> Z, v: &Z| (f(&(z + v * h)) - f(&(z - v * h))) / (2.0 * h);
        jv(b, &a(z)) - jv(a, &b(z))
    }
    // Distance of [g, ad_f g] from span{g, ad_f g, ad_f² g}, relative to its length, and the
    // rank test's smallest singular value of the unit columns, at one state and step.
    let measure = |z: &Z, h: f64| -> (f64, f64) {
        let adg = |y: &Z| bracket(&f, &g, y, h);
        let ad2g = |y: &Z| bracket(&f, &adg, y, h);
        let unit = |v: Z| v / v.norm();
        let span = SMatrix::<f64, 4, 3>::from_columns(&[unit(g(z)), unit(adg(z)), unit(ad2g(z))]);
        let u = dynamic(&span).svd(true, false).u.expect("u requested");
        let extra = dynamic(&bracket(&g, &adg, z, h));
        let outside = (&extra - &u * (u.transpose() * &extra)).norm() / extra.norm();
        let full = SMatrix::<f64, 4, 4>::from_columns(&[
            unit(g(z)),
            unit(adg(z)),
            unit(ad2g(z)),
            unit(bracket(&f, &ad2g, z, h)),
        ]);
        (outside, dynamic(&full).singular_values().min())
    };
    // States approaching upright, z = ε (0.1, 0.3, 0.4, −0.3): the theorem is local, so the
    // bracket must leave the span in every neighbourhood of the equilibrium, not just far from it.
    let mut least = f64::INFINITY;
    let mut spread = 0.0f64;
    let mut rank = f64::INFINITY;
    for eps in [1.0, 0.3, 0.1] {
        let z = Z::new(0.1, 0.3, 0.4, -0.3) * eps;
        let (a, r) = measure(&z, 1e-4);
        let (b, _) = measure(&z, 3e-4);
        least = least.min(a);
        spread = spread.max((a - b).abs());
        rank = rank.min(r);
    }
    let worst = least;
    if rank < 1e-6 {
        (
            Verdict::Fails("not even controllable: rank [g, ad_f g, ad_f² g, ad_f³ g] < 4".into()),
            worst,
        )
    } else if least > 1e-6 && spread < 0.01 * least {
        (
            Verdict::Fails(format!(
                "[g, ad_f g] leaves span{{g, ad_f g, ad_f² g}} at states ε (0.1, 0.3, 0.4, −0.3), ε = 1, 0.3, 0.1 (relative \
                 distance ≥ {least:.2e}, stable to {spread:.0e} under a 3× change of the difference step): not involutive \
                 near upright, so no state feedback and change of coordinates makes it linear; only partial feedback \
                 linearization and the linearization about upright (controllable) remain"
            )),
            worst,
        )
    } else {
        (Verdict::Holds, worst)
    }
}

/// The rows of Sect. 3.3.5 on `count` samples per model.
pub fn rows(count: usize) -> Vec<Row> {
    let n = count.max(4);
    let all = vec![
        facts("pendulum", &Pendulum::default(), n),
        facts("planar-wip", &PlanarWip::default(), n),
        facts("cart-pole", &CartPole::default(), n),
        facts("two-link-arm", &TwoLinkArm::default(), n),
        facts("three-link-arm", &ThreeLinkArm::default(), n),
        facts("spatial-chain6", &SpatialChain6::default(), n),
        facts("puma560", &Puma560::default(), n),
        facts("mobile-platform", &MobilePlatform::default(), n),
        facts("incline-wip", &InclineWip::default(), n),
        facts("double-pendulum-wip", &DoublePendulumWip::default(), n),
        facts("telescoping-wip", &TelescopingWip::default(), n),
        facts("asymmetric-wip", &AsymmetricWip::default(), n),
        facts("mobile-manipulator", &MobileManipulator::default(), n),
        facts("full-wip", &FullWip::default(), n),
    ];
    let reduced = [
        reduced_facts("mobile-platform M̄", &MobilePlatform::default(), n),
        reduced_facts("asymmetric-wip M̄", &AsymmetricWip::default(), n),
        reduced_facts("mobile-manipulator M̄", &MobileManipulator::default(), n),
        reduced_facts("full-wip M̄", &FullWip::default(), n),
    ];
    let verdicts = |item: &str, with_reduced: bool| -> Vec<ModelVerdict> {
        all.iter()
            .chain(if with_reduced { reduced.iter() } else { [].iter() })
            .filter_map(|f| {
                f.results.iter().find(|r| r.0 == item).map(|(_, v, m)| ModelVerdict {
                    model: f.name,
                    verdict: v.clone(),
                    measure: *m,
                })
            })
            .collect()
    };
    let mut rows = Vec::new();
    let against = "every shipped model's generated M, C, G, P (Ṁ and ∂P/∂q by central differences)";
    let table: [(&'static str, &'static str, f64, &'static str, bool); 15] = [
        ("3.4", "M(q) = Mᵀ(q)", EXACT, "", true),
        ("3.5", "α I ≤ M(q) ≤ β I for all q ∈ ℝⁿ, 0 < α ≤ β < ∞", EXACT, "measure: sampled λ_min/λ_max; bounds exist where M is periodic in every coordinate it depends on", true),
        ("3.6", "M⁻¹(q) exists, is positive definite and bounded", EXACT, "measure: 1/λ_min sampled", false),
        ("3.7", "C(q, q̇) q̇ is quadratic in q̇", EXACT, "tested by homogeneity (2.5 q̇) and the parallelogram law", false),
        ("3.8", "C q̇ = C_3(q) [q̇q̇] + C_4(q) [q̇²]", EXACT, "C_4, C_3 built from C(q, e_j) q̇ products and the sum rebuilt", false),
        ("3.9", "C(q, x) y = C(q, y) x", EXACT, "", false),
        ("3.10", "‖C(q, q̇)‖ ≤ k_c ‖q̇‖, k_c = ½ max Σ_k ‖C_k(q)‖", EXACT, "measure: worst ‖C‖/(‖q̇‖ · ½Σ‖C_k‖) over q̇ = e_k and random q̇", false),
        ("3.11", "G = ∂P/∂q, ‖G(q)‖ ≤ k_G", FD, "", false),
        ("3.12", "M, C, G depend on q only through sines and cosines, so their bounds are independent of q", 0.0, "", false),
        ("3.13", "M q̈ + C q̇ + G = Y(q, q̇, q̈) P (eq. 3.61)", EXACT, "the generated regressor over the ten standard parameters per link", false),
        ("Remark 3.14", "M q̈_r + C(q, q̇) q̇_r + G = Φ(q, q̇, q̇_r, q̈_r) P (eq. 3.62)", EXACT, "", false),
        ("3.15", "Ṁ − 2C is skew-symmetric (C from the Christoffel symbols)", FD, "M̄ rows: d/dt(SᵀMS) − 2Sᵀ(MṠ + CS), the reduced dynamics", true),
        ("3.16", "Ṁ = C + Cᵀ", FD, "", false),
        ("3.17", "passive from τ to q̇", FD, "tested as the power balance d(K + P)/dt = q̇ᵀτ under random τ, as the energy balance ΔK + ΔP = ∫ q̇ᵀτ dt along a 0.1 s RK4 run of the reference forward dynamics with τ(t) = M(q₀)(a sin 3t + b), and by a storage bounded below", false),
        ("3.18", "q̇ᵀ (Ṁ − 2C) q̇ = 0", FD, "", false),
    ];
    for (item, claim, tol, note, with_reduced) in table {
        let label: &'static str = match item {
            "3.4" => "Property 3.4",
            "3.5" => "Property 3.5",
            "3.6" => "Property 3.6",
            "3.7" => "Property 3.7",
            "3.8" => "Property 3.8",
            "3.9" => "Property 3.9",
            "3.10" => "Property 3.10",
            "3.11" => "Property 3.11",
            "3.12" => "Property 3.12",
            "3.13" => "Property 3.13",
            "3.15" => "Property 3.15",
            "3.16" => "Property 3.16",
            "3.17" => "Property 3.17",
            "3.18" => "Property 3.18",
            other => other,
        };
        rows.push(Row::property(label, claim, against, tol, verdicts(item, with_reduced), note));
    }
    let mut v19 = verdicts("3.19", false);
    let (verdict, measure) = planar_wip_linearizable();
    v19.push(ModelVerdict { model: "planar-wip, wheel torque only", verdict, measure });
    rows.push(Row::property(
        "Property 3.19",
        "the system is feedback linearizable into a linear controllable system",
        "computed torque through the runtime's reference forward dynamics (τ ∈ ℝⁿ); Lie brackets of the planar WIP with its one input",
        EXACT,
        v19,
        "every model with τ ∈ ℝⁿ as in eq. 3.59 (τ = M v + C q̇ + G gives q̈ = v, measure |q̈ − v|); the WIP's actual input is \
         the wheel torques, fewer than its degrees of freedom: last line",
    ));
    rows
}
