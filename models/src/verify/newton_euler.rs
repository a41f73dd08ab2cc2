//! Sect. 3.4: the Newton–Euler derivation (eqs. 3.81–3.107), each equation evaluated with the
//! generated [`FullWip`]'s motion and forces, so the report shows the step where each difference
//! of 3.97, 3.106 and 3.107 is made.
//!
//! For each sample (random parameters, q, ν and inputs u = (τ_r, τ_l, d_r, d_l)) the motion is the
//! generated one: `ν̇ = M̄⁻¹ (B̄ u − C̄ ν − Ḡ)`, `q̈ = S ν̇ + Ṡ ν`. The ground's forward friction forces
//! come from the generated unconstrained dynamics: `Q_c = M q̈ + C q̇ + G − B u` is the constraint
//! force in q, and a forward contact force H under a wheel of radius r acts on that wheel's angle
//! as `−H r`, so `H_r = −Q_c[θ_r] / r`, `H_l = −Q_c[θ_l] / r`. The chapter's one-dimensional
//! quantities along the heading: `ẍ = v̇` (axle centre), `ẍ_r,l = v̇ ± (d/2) ω̇` (wheel centres at
//! ∓d/2), the pendulum's centre of mass `a_p = v̇ + l cos α α̈ − l sin α α̇² − l sin α ω²`; the
//! interaction forces by Newton's law for the bodies they act on: `F_r,l = d_r,l + H_r,l − M_w ẍ_r,l`
//! (eqs. 3.82, 3.84 read as the definition of F) and `F_p = −m a_p`. Eq. 3.87 (the platform's
//! Newton equation) then checks all of these against the generated dynamics at once: it holds
//! only if the generated motion conserves the vehicle's forward momentum balance.
//!
//! Every equation is written as terms that sum to zero; a row compares the sum with the largest
//! term, and tests the terms' dimensional homogeneity by scaling every length by 1000.
//!
//! Heading sign: Sect. 3.4 measures θ clockwise (eq. 3.91: θ = (x_l − x_r)/d), the opposite of
//! Sect. 3.2 (eq. 3.3: the right wheel at −d/2 runs faster when θ̇ > 0). Eq. 3.91 is compared in
//! Sect. 3.2's sign, where the difference is made; the later equations in the chapter's Sect. 3.4
//! sign (θ_ch = −θ), so that each shows only its own errors. `d` is the full track throughout, as
//! 3.91 needs; where an equation is right only with d the half track, the row says so.

use wip_runtime::nalgebra::{Vector3, Vector4};
use wip_runtime::{Actuated, Constrained, Model};

use super::numeric::{Rng, SampleVector, EXACT};
use super::report::{Row, Units};
use super::{samples, yaw_inertia_excess, yaw_inertia_slope, Line};
use crate::FullWip;

const SECTION: &str = "3.4";

/// One sample's quantities in the chapter's symbols (Table 3.1), SI units.
// pub (with the fields the tests read) for the tests in models/tests/suite/verify/newton_euler.rs
#[doc(hidden)]
#[derive(Clone, Copy, Debug)]
pub struct Q {
    m_p: f64,
    m_w: f64,
    pub i_w: f64,
    pub r: f64,
    /// Full track.
    pub d: f64,
    pub m: f64,
    pub l: f64,
    i_m: f64,
    g: f64,
    /// I_p = i_pz + 2 i_wd + i_zz.
    pub i_p: f64,
    /// ΔI(α) and dΔI/dα (kg·m²).
    pub di: f64,
    pub di_slope: f64,
    pub alpha: f64,
    pub v: f64,
    /// ω in Sect. 3.2's sign.
    pub w: f64,
    pub ad: f64,
    pub vd: f64,
    wd: f64,
    pub add: f64,
    th_r: f64,
    pub th_l: f64,
    pub tau_r: f64,
    pub tau_l: f64,
    d_r: f64,
    d_l: f64,
    pub h_r: f64,
    pub h_l: f64,
    pub f_r: f64,
    pub f_l: f64,
    pub f_p: f64,
}

impl Q {
    /// Every length × λ: lengths, speeds, accelerations, forces × λ, inertias and torques × λ².
    fn scaled(&self, k: f64) -> Q {
        let k2 = k * k;
        Q {
            i_w: self.i_w * k2,
            r: self.r * k,
            d: self.d * k,
            l: self.l * k,
            i_m: self.i_m * k2,
            g: self.g * k,
            i_p: self.i_p * k2,
            di: self.di * k2,
            di_slope: self.di_slope * k2,
            v: self.v * k,
            vd: self.vd * k,
            tau_r: self.tau_r * k2,
            tau_l: self.tau_l * k2,
            d_r: self.d_r * k,
            d_l: self.d_l * k,
            h_r: self.h_r * k,
            h_l: self.h_l * k,
            f_r: self.f_r * k,
            f_l: self.f_l * k,
            f_p: self.f_p * k,
            ..*self
        }
    }

    /// ẍ_r, ẍ_l: the wheel centres' accelerations along the heading.
    fn x_r(&self) -> f64 {
        self.vd + self.d / 2.0 * self.wd
    }
    fn x_l(&self) -> f64 {
        self.vd - self.d / 2.0 * self.wd
    }
    /// θ̈ in the chapter's Sect. 3.4 sign (clockwise), θ̇ likewise.
    pub fn thdd(&self) -> f64 {
        -self.wd
    }
    pub fn thd(&self) -> f64 {
        -self.w
    }
    fn k(&self) -> f64 {
        self.m_w + self.i_w / (self.r * self.r)
    }
}

// pub for the tests in models/tests/suite/verify/newton_euler.rs
#[doc(hidden)]
pub fn quantities(count: usize) -> Vec<Q> {
    let mut rng = Rng::new(0x5eed_0034);
    samples(count, 0x5eed_0340)
        .into_iter()
        .map(|s| {
            let p: &FullWip = &s.p;
            let u = Vector4::new(
                rng.uniform(-1.0, 1.0),
                rng.uniform(-1.0, 1.0),
                rng.uniform(-5.0, 5.0),
                rng.uniform(-5.0, 5.0),
            );
            let q = s.q;
            let nu = s.nu;
            let mbar = p.reduced_mass_matrix(&q);
            let rhs = p.reduced_input_matrix(&q) * u
                - p.reduced_coriolis_vector(&q, &nu)
                - p.reduced_gravity(&q);
            let nud: Vector3<f64> = mbar.cholesky().expect("M̄ is positive definite").solve(&rhs);
            let sm = p.null_space_basis(&q);
            let qd = sm * nu;
            let qdd = sm * nud + p.null_space_basis_rate(&q, &qd) * nu;
            let qc = p.mass_matrix(&q) * qdd + p.coriolis_vector(&q, &qd) + p.gravity(&q)
                - p.input_matrix(&q) * u;
            let (h_r, h_l) = (-qc[4] / p.r, -qc[5] / p.r);
            let (alpha, v, w, ad) = (q[3], nu[0], nu[1], nu[2]);
            let (vd, wd, add) = (nud[0], nud[1], nud[2]);
            let a_p = vd + p.l * alpha.cos() * add - p.l * alpha.sin() * (ad * ad + w * w);
            let x_r = vd + p.d / 2.0 * wd;
            let x_l = vd - p.d / 2.0 * wd;
            Q {
                m_p: p.m_p,
                m_w: p.m_w,
                i_w: p.i_w,
                r: p.r,
                d: p.d,
                m: p.m,
                l: p.l,
                i_m: p.i_m,
                g: p.g,
                i_p: p.i_pz + 2.0 * p.i_wd + p.i_zz,
                di: yaw_inertia_excess(p, alpha),
                di_slope: yaw_inertia_slope(p, alpha),
                alpha,
                v,
                w,
                ad,
                vd,
                wd,
                add,
                th_r: qdd[4],
                th_l: qdd[5],
                tau_r: u[0],
                tau_l: u[1],
                d_r: u[2],
                d_l: u[3],
                h_r,
                h_l,
                f_r: u[2] + h_r - p.m_w * x_r,
                f_l: u[3] + h_l - p.m_w * x_l,
                f_p: -p.m * a_p,
            }
        })
        .collect()
}

/// Eq. 3.30 for the rolling wheels: the generated constraint force `Q_c = M q̈ + C q̇ + G − B u`
/// does no work along any admissible velocity, `Sᵀ Q_c = 0` (relative to |Q_c|).
pub fn constraint_force_work(count: usize) -> f64 {
    let mut rng = Rng::new(0x5eed_0330);
    samples(count, 0x5eed_3300)
        .iter()
        .map(|s| {
            let p = &s.p;
            let u = rng.vector::<4>(-2.0, 2.0);
            let rhs = p.reduced_input_matrix(&s.q) * u
                - p.reduced_coriolis_vector(&s.q, &s.nu)
                - p.reduced_gravity(&s.q);
            let nud: Vector3<f64> =
                p.reduced_mass_matrix(&s.q).cholesky().expect("M̄ > 0").solve(&rhs);
            let sm = p.null_space_basis(&s.q);
            let qd = sm * s.nu;
            let qdd = sm * nud + p.null_space_basis_rate(&s.q, &qd) * s.nu;
            let qc = p.mass_matrix(&s.q) * qdd + p.coriolis_vector(&s.q, &qd) + p.gravity(&s.q)
                - p.input_matrix(&s.q) * u;
            (sm.transpose() * qc).amax() / qc.amax().max(1e-3)
        })
        .fold(0.0, f64::max)
}

/// An equation as terms summing to zero.
// pub for the tests in models/tests/suite/verify/newton_euler.rs
#[doc(hidden)]
pub type Terms = fn(&Q) -> Vec<f64>;

/// Largest |Σ terms| / max|term| over the samples.
// pub for the tests in models/tests/suite/verify/newton_euler.rs
#[doc(hidden)]
pub fn imbalance(qs: &[Q], terms: Terms) -> f64 {
    qs.iter()
        .map(|q| {
            let t = terms(q);
            let scale = t.iter().fold(1e-3f64, |a, x| a.max(x.abs()));
            t.iter().sum::<f64>().abs() / scale
        })
        .fold(0.0, f64::max)
}

/// Dimensional homogeneity: every non-zero term must scale by the same power of the length unit.
// pub for the tests in models/tests/suite/verify/newton_euler.rs
#[doc(hidden)]
pub fn homogeneity(q: &Q, terms: Terms) -> Units {
    let a = terms(q);
    let b = terms(&q.scaled(1000.0));
    let ratios: Vec<f64> =
        a.iter().zip(&b).filter(|(x, _)| x.abs() > 1e-12).map(|(x, y)| y / x).collect();
    let first = ratios.first().copied().unwrap_or(1.0);
    if ratios.iter().all(|r| (r - first).abs() <= 1e-9 * first.abs()) {
        Units::Consistent
    } else {
        Units::Inconsistent
    }
}

/// One equation of the chain: the chapter's terms, the corrected terms (None: the chapter's are
/// right), what it is checked against, and the finding.
struct Eq {
    item: &'static str,
    claim: &'static str,
    chapter: Terms,
    corrected: Option<Terms>,
    finding: &'static str,
    enters: &'static str,
}

const AGAINST: &str = "FullWip's generated motion, H from its constraint forces, F by Newton's law";

/// Builds the rows of Sect. 3.4; `lines` is the term-group comparison of 3.97, 3.106, 3.107.
pub fn rows(count: usize, lines: &[Line]) -> Vec<Row> {
    let qs = quantities(count);
    let mut rows = Vec::new();
    let chain: Vec<Eq> = vec![
        Eq {
            item: "3.81",
            claim: "I_w θ̈_l = F_l − H_l r",
            chapter: |q| vec![q.i_w * q.th_l, -q.f_l, q.h_l * q.r],
            corrected: Some(|q| vec![q.i_w * q.th_l, -q.tau_l, q.h_l * q.r]),
            finding: "F_l (a force, N) stands where the motor torque τ_l (N·m) belongs: corrected I_w θ̈_l = τ_l − H_l r, \
                      the form 3.92 and 3.100 use",
            enters: "3.81",
        },
        Eq {
            item: "3.83",
            claim: "I_w θ̈_r = F_r − H_r r",
            chapter: |q| vec![q.i_w * q.th_r, -q.f_r, q.h_r * q.r],
            corrected: Some(|q| vec![q.i_w * q.th_r, -q.tau_r, q.h_r * q.r]),
            finding: "as 3.81: corrected I_w θ̈_r = τ_r − H_r r",
            enters: "3.83",
        },
        Eq {
            item: "3.85",
            claim: "−m l cos α α̈ + m l α̇² sin α − m ẍ = F_p",
            chapter: |q| vec![-q.m * q.l * q.alpha.cos() * q.add, q.m * q.l * q.ad * q.ad * q.alpha.sin(), -q.m * q.vd, -q.f_p],
            corrected: Some(|q| {
                vec![
                    -q.m * q.l * q.alpha.cos() * q.add,
                    q.m * q.l * q.ad * q.ad * q.alpha.sin(),
                    q.m * q.l * q.alpha.sin() * q.w * q.w,
                    -q.m * q.vd,
                    -q.f_p,
                ]
            }),
            finding: "the pendulum's centre of mass, l sin α ahead of the axle, also accelerates by −l sin α ω² along the \
                      heading when the vehicle turns: corrected −m l cos α α̈ + m l sin α (α̇² + ω²) − m ẍ = F_p",
            enters: "3.85",
        },
        Eq {
            item: "3.87",
            claim: "M ẍ = F_l + F_r + F_p",
            chapter: |q| vec![q.m_p * q.vd, -q.f_l, -q.f_r, -q.f_p],
            corrected: None,
            finding: "with F from the wheels' and the pendulum's Newton equations this is the vehicle's forward momentum \
                      balance (M + 2M_w) v̇ + m a_p = H_l + H_r + d_l + d_r, which the generated motion satisfies",
            enters: "",
        },
        Eq {
            item: "3.89",
            claim: "I_M θ̈ = d (F_l − F_r) (read I_M as I_p, θ clockwise)",
            chapter: |q| vec![q.i_p * q.thdd(), -q.d * (q.f_l - q.f_r)],
            corrected: Some(|q| {
                vec![
                    (q.i_p + q.di) * q.thdd(),
                    q.di_slope * q.ad * q.thd(),
                    q.m * q.l * q.alpha.sin() * q.v * q.thd(),
                    -q.d / 2.0 * (q.f_l - q.f_r),
                ]
            }),
            finding: "three errors: the yaw inertia is I_p (Table 3.1), not I_M (the pitch inertia); each wheel force acts at \
                      d/2 of the full track that 3.91–3.96 use, so d (F_l − F_r) should be (d/2)(F_l − F_r) (with d the half \
                      track this term is right but then 3.91 is not: the chain uses one letter for two lengths); and the \
                      body's tilt-dependent yaw terms are missing. Corrected: (I_p + ΔI(α)) θ̈ + dΔI/dα α̇ θ̇ + m l sin α v θ̇ = \
                      (d/2)(F_l − F_r)",
            enters: "3.89",
        },
        Eq {
            item: "3.90",
            claim: "θ_l = x_l / r, θ_r = x_r / r (rolling), differentiated twice",
            chapter: |q| vec![q.th_l, -q.x_l() / q.r, q.th_r, -q.x_r() / q.r],
            corrected: None,
            finding: "",
            enters: "",
        },
        Eq {
            item: "3.91",
            claim: "θ = (x_l − x_r) / d, differentiated twice (θ as in Sect. 3.2)",
            chapter: |q| vec![q.wd, -(q.x_l() - q.x_r()) / q.d],
            corrected: Some(|q| vec![q.wd, -(q.x_r() - q.x_l()) / q.d]),
            finding: "opposite heading sign to eqs. 3.3–3.5 (there the right wheel, at −d/2, runs ahead when θ grows): \
                      corrected θ = (x_r − x_l)/d, d the full track. From here on Sect. 3.4 measures θ clockwise; this is \
                      where the sign of 3.97's τ_l − τ_r comes from",
            enters: "3.91",
        },
        Eq {
            item: "3.92",
            claim: "I_w (θ̈_l − θ̈_r) = τ_l − τ_r − (H_l − H_r) r",
            chapter: |q| vec![q.i_w * (q.th_l - q.th_r), -(q.tau_l - q.tau_r), (q.h_l - q.h_r) * q.r],
            corrected: None,
            finding: "right; it is 3.81 − 3.83 with τ in place of their F (it does not follow from them as printed)",
            enters: "",
        },
        Eq {
            item: "3.93",
            claim: "M_w (ẍ_l − ẍ_r) = d_l − d_r − (F_l − F_r) + H_l − H_r",
            chapter: |q| vec![q.m_w * (q.x_l() - q.x_r()), -(q.d_l - q.d_r), q.f_l - q.f_r, -(q.h_l - q.h_r)],
            corrected: None,
            finding: "3.82 − 3.84",
            enters: "",
        },
        Eq {
            item: "3.94",
            claim: "I_w (d/r) θ̈ = τ_l − τ_r − (H_l − H_r) r",
            chapter: |q| vec![q.i_w * q.d / q.r * q.thdd(), -(q.tau_l - q.tau_r), (q.h_l - q.h_r) * q.r],
            corrected: None,
            finding: "right in Sect. 3.4's heading sign with d the full track; the text cites \"Eqs. (3.90) and (3.97)\" for \
                      (3.90) and (3.91)",
            enters: "",
        },
        Eq {
            item: "3.95",
            claim: "d M_w θ̈ = d_l − d_r − (F_l − F_r) + H_l − H_r",
            chapter: |q| vec![q.d * q.m_w * q.thdd(), -(q.d_l - q.d_r), q.f_l - q.f_r, -(q.h_l - q.h_r)],
            corrected: None,
            finding: "right in Sect. 3.4's heading sign with d the full track",
            enters: "",
        },
        Eq {
            item: "3.96",
            claim: "d (I_w/r² + M_w) θ̈ = (τ_l − τ_r)/r − (F_l − F_r) + d_l − d_r",
            chapter: |q| vec![q.d * q.k() * q.thdd(), -(q.tau_l - q.tau_r) / q.r, q.f_l - q.f_r, -(q.d_l - q.d_r)],
            corrected: None,
            finding: "3.94 / r + 3.95; right with d the full track",
            enters: "",
        },
        Eq {
            item: "3.97 (d full)",
            claim: "I_θ θ̈ = (d/r)(τ_l − τ_r) + d (d_l − d_r), I_θ = I_p + d² (M_w + I_w/r²)",
            chapter: |q| {
                vec![(q.i_p + q.d * q.d * q.k()) * q.thdd(), -q.d / q.r * (q.tau_l - q.tau_r), -q.d * (q.d_l - q.d_r)]
            },
            corrected: Some(|q| {
                vec![
                    (q.i_p + q.di + q.d * q.d / 2.0 * q.k()) * q.thdd(),
                    q.di_slope * q.ad * q.thd(),
                    q.m * q.l * q.alpha.sin() * q.v * q.thd(),
                    -q.d / (2.0 * q.r) * (q.tau_l - q.tau_r),
                    -q.d / 2.0 * (q.d_l - q.d_r),
                ]
            }),
            finding: "3.96 · d + 3.89 with 3.89's moment arm d: with d the full track (as 3.91–3.96 need) every term but I_p \
                      is twice the truth. Corrected (θ clockwise): (I_p + ΔI(α) + (M_w + I_w/r²) d²/2) θ̈ + dΔI/dα α̇ θ̇ + \
                      m l sin α v θ̇ = (d/2r)(τ_l − τ_r) + (d/2)(d_l − d_r); the half-track reading is compared below",
            enters: "3.89 (moment arm, tilt terms), 3.91 (heading sign)",
        },
        Eq {
            item: "3.98",
            claim: "θ_l + θ_r = (x_l + x_r)/r, differentiated twice",
            chapter: |q| vec![q.th_l + q.th_r, -(q.x_l() + q.x_r()) / q.r],
            corrected: None,
            finding: "the text cites \"Eq. (3.97)\" for (3.90)",
            enters: "",
        },
        Eq {
            item: "3.99",
            claim: "x = (x_l + x_r)/2, differentiated twice",
            chapter: |q| vec![q.vd, -(q.x_l() + q.x_r()) / 2.0],
            corrected: None,
            finding: "",
            enters: "",
        },
        Eq {
            item: "3.100",
            claim: "I_w (θ̈_l + θ̈_r) = τ_l + τ_r − (H_l + H_r) r",
            chapter: |q| vec![q.i_w * (q.th_l + q.th_r), -(q.tau_l + q.tau_r), (q.h_l + q.h_r) * q.r],
            corrected: None,
            finding: "right (3.81 + 3.83 with τ for F, as in 3.92)",
            enters: "",
        },
        Eq {
            item: "3.101",
            claim: "M_w (ẍ_l + ẍ_r) = d_l + d_r − (F_l + F_r) + H_l + H_r",
            chapter: |q| vec![q.m_w * (q.x_l() + q.x_r()), -(q.d_l + q.d_r), q.f_l + q.f_r, -(q.h_l + q.h_r)],
            corrected: None,
            finding: "",
            enters: "",
        },
        Eq {
            item: "3.102",
            claim: "(2 I_w / r) ẍ = τ_l + τ_r − (H_l + H_r) r",
            chapter: |q| vec![2.0 * q.i_w / q.r * q.vd, -(q.tau_l + q.tau_r), (q.h_l + q.h_r) * q.r],
            corrected: None,
            finding: "",
            enters: "",
        },
        Eq {
            item: "3.103",
            claim: "2 M_w ẍ = d_l + d_r − (F_l + F_r) + H_l + H_r",
            chapter: |q| vec![2.0 * q.m_w * q.vd, -(q.d_l + q.d_r), q.f_l + q.f_r, -(q.h_l + q.h_r)],
            corrected: None,
            finding: "",
            enters: "",
        },
        Eq {
            item: "3.104",
            claim: "2 (I_w/r² + M_w) ẍ = (τ_l + τ_r)/r − (F_l + F_r) + d_l + d_r",
            chapter: |q| vec![2.0 * q.k() * q.vd, -(q.tau_l + q.tau_r) / q.r, q.f_l + q.f_r, -(q.d_l + q.d_r)],
            corrected: None,
            finding: "3.102 / r + 3.103 (the text says \"integrating\"; it is a sum)",
            enters: "",
        },
        Eq {
            item: "3.105",
            claim: "(M + m) ẍ + m l cos α α̈ − m l α̇² sin α = F_l + F_r",
            chapter: |q| {
                vec![(q.m_p + q.m) * q.vd, q.m * q.l * q.alpha.cos() * q.add, -q.m * q.l * q.ad * q.ad * q.alpha.sin(), -(q.f_l + q.f_r)]
            },
            corrected: Some(|q| {
                vec![
                    (q.m_p + q.m) * q.vd,
                    q.m * q.l * q.alpha.cos() * q.add,
                    -q.m * q.l * (q.ad * q.ad + q.w * q.w) * q.alpha.sin(),
                    -(q.f_l + q.f_r),
                ]
            }),
            finding: "3.87 − 3.85: inherits the missing −m l sin α ω²",
            enters: "3.85",
        },
    ];
    for e in &chain {
        let diff = imbalance(&qs, e.chapter);
        let residual = e.corrected.map_or(diff, |c| imbalance(&qs, c));
        rows.push(
            Row::compared(
                SECTION, e.item, e.claim, AGAINST, EXACT, diff, residual, e.finding, e.enters,
            )
            .with_units(homogeneity(&qs[0], e.chapter)),
        );
    }
    for (item, claim, reason) in [
        ("3.82", "M_w ẍ_l = d_l − F_l + H_l", "defines F_l: Newton's law for the left wheel's centre along the heading; F_l is not a model quantity, so this is how the rows above obtain it (the lateral contact force is outside the chapter's one-dimensional model)"),
        ("3.84", "M_w ẍ_r = d_r − F_r + H_r", "defines F_r, as 3.82 does F_l"),
        ("3.86", "m l² α̈ + m l cos α ẍ − m g l sin α = M_p", "M_p (the moment between the chapter's point-mass pendulum and its pitching \"platform\" I_M) is no model quantity, so 3.86 and 3.88 are checked through their sum 3.107; of 3.107's differences, −½ dΔI/dα ω² (the pitching moment of the turning body's yaw inertia) belongs here"),
        ("3.88", "I_M α̈ = −M_p", "checked through 3.107 (see 3.86); the motors' reaction −(τ_l + τ_r) on the body that carries their stators belongs here"),
    ] {
        rows.push(Row::not_checkable(SECTION, item, claim, reason));
    }

    // The chapter's own algebra: each combination from the equations it names (as printed),
    // relative to the largest term involved.
    let combination = |q: &Q, k: usize| -> f64 {
        let terms = |i: &str| match i {
            // 3.106 and 3.107 as printed, and 3.86, 3.88 with an arbitrary M_p (it cancels;
            // τ_r's value stands in for it).
            "3.106" => vec![
                q.m * q.l * q.alpha.cos() * q.add,
                (q.m_p + q.m + 2.0 * q.k()) * q.vd,
                -q.m * q.l * q.ad * q.ad * q.alpha.sin(),
                -(q.tau_l + q.tau_r) / q.r,
                -q.d_l - q.d_r,
            ],
            "3.107" => vec![
                (q.m * q.l * q.l + q.i_m) * q.add,
                q.m * q.l * q.alpha.cos() * q.vd,
                -q.m * q.g * q.l * q.alpha.sin(),
            ],
            "3.86" => vec![
                q.m * q.l * q.l * q.add,
                q.m * q.l * q.alpha.cos() * q.vd,
                -q.m * q.g * q.l * q.alpha.sin(),
                -q.tau_r,
            ],
            "3.88" => vec![q.i_m * q.add, q.tau_r],
            _ => (chain.iter().find(|c| c.item == i).expect("in the chain").chapter)(q),
        };
        let (target, parts): (&str, Vec<(&str, f64)>) = match k {
            0 => ("3.96", vec![("3.94", 1.0 / q.r), ("3.95", 1.0)]),
            1 => ("3.97 (d full)", vec![("3.96", q.d), ("3.89", 1.0)]),
            2 => ("3.104", vec![("3.102", 1.0 / q.r), ("3.103", 1.0)]),
            3 => ("3.105", vec![("3.87", 1.0), ("3.85", -1.0)]),
            4 => ("3.106", vec![("3.104", 1.0), ("3.105", 1.0)]),
            _ => ("3.107", vec![("3.86", 1.0), ("3.88", 1.0)]),
        };
        let mut scale = terms(target).iter().fold(1e-3f64, |a, x| a.max(x.abs()));
        let mut value = terms(target).iter().sum::<f64>();
        for (name, factor) in parts {
            let t = terms(name);
            scale = t.iter().fold(scale, |a, x| a.max((x * factor).abs()));
            value -= factor * t.iter().sum::<f64>();
        }
        value.abs() / scale
    };
    for (k, item, claim) in [
        (0usize, "3.96 ← 3.94, 3.95", "3.94 / r + 3.95"),
        (1, "3.97 ← 3.96, 3.89", "3.96 · d + 3.89"),
        (2, "3.104 ← 3.102, 3.103", "3.102 / r + 3.103"),
        (3, "3.105 ← 3.85, 3.87", "3.87 − 3.85"),
        (4, "3.106 ← 3.104, 3.105", "3.104 + 3.105"),
        (5, "3.107 ← 3.86, 3.88", "3.86 + 3.88 (M_p cancels)"),
    ] {
        let diff = qs.iter().map(|q| combination(q, k)).fold(0.0, f64::max);
        rows.push(Row::compared(
            SECTION,
            item,
            claim,
            "the chapter's equations as printed, at the same values",
            EXACT,
            diff,
            diff,
            if k == 1 {
                "the algebra is right; the factor is made in 3.89 (see there)"
            } else {
                ""
            },
            "",
        ));
    }

    // The final equations, from the term-group comparison.
    for (item, equation, claim, enters) in [
        ("3.97", "3.97, d = half track", "θ̈ = d/(r I_θ)(τ_l − τ_r) + (d/I_θ)(d_l − d_r), d read as half the track", "3.89 (wheels' yaw inertia halved: 3.89's arm and 3.91's d are different lengths; tilt terms), 3.91 (heading sign)"),
        ("3.106", "3.78 / 3.106", "m l cos α α̈ + (M + m + 2(I_w/r² + M_w)) ẍ = m l α̇² sin α + (τ_l + τ_r)/r + d_l + d_r", "3.85 (−m l sin α ω²)"),
        ("3.107", "3.80 / 3.107", "(m l² + I_M) α̈ + m l cos α ẍ = m g l sin α", "3.86 (−½ dΔI/dα ω²), 3.88 (motor reaction)"),
    ] {
        let mine: Vec<&Line> = lines.iter().filter(|l| l.equation == equation).collect();
        let difference = mine.iter().map(|l| l.difference).fold(0.0, f64::max);
        let residual = mine
            .iter()
            .map(|l| if l.verdict == super::Verdict::Agrees { 0.0 } else { l.residual })
            .fold(0.0, f64::max);
        let finding: Vec<String> = mine
            .iter()
            .filter(|l| l.verdict != super::Verdict::Agrees)
            .map(|l| format!("{}: {}", l.term, l.explanation))
            .fold(Vec::new(), |mut acc, n| {
                if !acc.iter().any(|a: &String| a.split_once(": ").map(|x| x.1) == n.split_once(": ").map(|x| x.1)) {
                    acc.push(n);
                }
                acc
            });
        rows.push(Row::compared(
            SECTION,
            item,
            claim,
            "FullWip's generated M̄ ν̇ + C̄ ν + Ḡ = B̄ u, term group by term group",
            super::TOLERANCE,
            difference,
            residual,
            finding.join("; "),
            enters,
        ));
    }
    // The closing claim: 3.97, 3.106, 3.107 are identical with 3.79, 3.78, 3.80 (3.107 is 3.80
    // term for term; 3.106 and 3.97 are compared as terms summing to zero at the same values).
    let (mut claim_diff, mut claim_residual) = (0.0f64, 0.0f64);
    for q in &qs {
        let b = q.d / 2.0;
        let (sa, ca) = q.alpha.sin_cos();
        let e106 = [
            q.m * q.l * ca * q.add,
            (q.m_p + q.m + 2.0 * q.k()) * q.vd,
            -q.m * q.l * q.ad * q.ad * sa,
            -(q.tau_l + q.tau_r) / q.r,
            -q.d_l - q.d_r,
        ];
        let e78 = [
            (q.m_p + 2.0 * q.m_w + q.m + 2.0 * q.i_w / (q.r * q.r)) * q.vd,
            q.m * q.l * q.add * ca,
            -q.m * q.l * q.ad * q.ad * sa,
            -(q.tau_l + q.tau_r) / q.r,
            -q.d_l - q.d_r,
        ];
        // 3.97 times I_θ and 3.79, both with d read as half the track b.
        let e97 = [
            (q.i_p + b * b * q.k()) * q.thdd(),
            -b / q.r * (q.tau_l - q.tau_r),
            -b * (q.d_l - q.d_r),
        ];
        let e79 = [
            (q.i_p + 2.0 * q.k() * b * b) * q.thdd(),
            -2.0 * b / q.r * (q.tau_l - q.tau_r),
            -2.0 * b * (q.d_l - q.d_r),
        ];
        // The explanation: 3.97 with its wheel term and its inputs doubled is 3.79.
        let e97_doubled = [(q.i_p + 2.0 * b * b * q.k()) * q.thdd(), 2.0 * e97[1], 2.0 * e97[2]];
        let sum = |v: &[f64]| v.iter().sum::<f64>();
        let scale = |a: &[f64], b: &[f64]| a.iter().chain(b).fold(1e-3f64, |m, x| m.max(x.abs()));
        let d106 = (sum(&e106) - sum(&e78)).abs() / scale(&e106, &e78);
        let d97 = (sum(&e97) - sum(&e79)).abs() / scale(&e97, &e79);
        let r97 = (sum(&e97_doubled) - sum(&e79)).abs() / scale(&e97_doubled, &e79);
        claim_diff = claim_diff.max(d106).max(d97);
        claim_residual = claim_residual.max(d106).max(r97);
    }
    rows.push(Row::compared(
        SECTION,
        "3.4 (closing)",
        "3.97, 3.106, 3.107 are identical with 3.78, 3.79, 3.80",
        "the chapter's printed equations, at the same values",
        EXACT,
        claim_diff,
        claim_residual,
        "3.106 = 3.78 and 3.107 = 3.80 hold; 3.97 and 3.79 are not the same equation: with the same d, 3.79's wheel yaw \
         inertia term and its inputs are twice 3.97's (3.79 has 3.66's spurious 2; 3.97 has 3.89's halved arm)",
        "3.66, 3.89",
    ));
    // In the chapter's order; a step row follows the equation it derives.
    rows.sort_by_key(|r| equation_key(r.item));
    rows
}

/// `"3.104 ← …"` → (3, 104); the closing claim last.
fn equation_key(item: &str) -> (u32, u32) {
    let head = item.split([' ', '(']).next().unwrap_or("");
    let mut parts = head.split('.');
    match (parts.next().and_then(|a| a.parse().ok()), parts.next().and_then(|b| b.parse().ok())) {
        (Some(a), Some(b)) if b > 4 => (a, b),
        _ => (u32::MAX, 0),
    }
}
