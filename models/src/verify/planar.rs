//! Sect. 3.3.6: the energies, generalized forces and Lagrangian steps of the chapter's WIP model
//! (eqs. 3.63–3.80), each against the generated [`FullWip`] (and [`PlanarWip`] for ω = 0), and each
//! derived step against the chapter's own previous equation.
//!
//! The chapter's state is x = (α, v, ω, α̇) with rates ẋ = (α̇, v̇, ω̇, α̈); its symbols map onto
//! FullWip's fields as in the module [`super`] (I_p = `i_pz + 2 i_wd + i_zz`). The generated side
//! is FullWip's `K(q, S(q) ν)`, `P(q)`, `M̄`, `C̄ν`, `Ḡ`, `B̄`; derivatives of the generated L are
//! taken by central differences of those functions, the same operation the chapter applies to its
//! L, so a step and its model counterpart are compared like for like.

use wip_runtime::nalgebra::{Vector2, Vector3, Vector4, Vector6};
use wip_runtime::{Constrained, Model};

use super::numeric::{partial, partial_step, rel, rel_all, Rng, SampleVector, EXACT, FD};
use super::report::Row;
use super::{samples, yaw_inertia_excess, yaw_inertia_slope, Line, Sample, Verdict};
use crate::{FullWip, PlanarWip};

const SECTION: &str = "3.3.6";

/// Step for derivatives in the velocities: the energies are quadratic in them, so any step is
/// exact up to rounding, and a large one keeps nested differences accurate.
const VEL_STEP: f64 = 0.5;

/// The chapter's I_p: yaw inertia of chassis, wheels about a diameter and pendulum at α = 0.
// pub for the tests in models/tests/suite/verify/planar.rs
#[doc(hidden)]
pub fn i_p(p: &FullWip) -> f64 {
    p.i_pz + 2.0 * p.i_wd + p.i_zz
}

/// `M_w + I_w / r²`.
fn wheel(p: &FullWip) -> f64 {
    p.m_w + p.i_w / (p.r * p.r)
}

/// Eq. 3.63: `K = ½Mv² + M_w v² + ½m(v + l cos α α̇)² + ½m(−l sin α α̇)² + I_w (v/r)² + ½I_M α̇²
/// + ½I_p ω² + 2(M_w + I_w/r²) d² ω²`, x = (α, v, ω, α̇), the chapter's d read as `d_ch`.
// pub for the tests in models/tests/suite/verify/planar.rs
#[doc(hidden)]
pub fn k_3_63(p: &FullWip, d_ch: f64, x: &Vector4<f64>) -> f64 {
    let (a, v, w, ad) = (x[0], x[1], x[2], x[3]);
    let (s, c) = a.sin_cos();
    0.5 * p.m_p * v * v
        + p.m_w * v * v
        + 0.5 * p.m * (v + p.l * c * ad).powi(2)
        + 0.5 * p.m * (p.l * s * ad).powi(2)
        + p.i_w * (v / p.r).powi(2)
        + 0.5 * p.i_m * ad * ad
        + 0.5 * i_p(p) * w * w
        + 2.0 * wheel(p) * d_ch * d_ch * w * w
}

/// The kinetic part of eq. 3.68: as 3.63 with the yaw terms `½(I_p + 2(M_w + I_w/r²) d²) ω²`.
fn k_3_68(p: &FullWip, d_ch: f64, x: &Vector4<f64>) -> f64 {
    let w = x[2];
    k_3_63(p, d_ch, x) - 2.0 * wheel(p) * d_ch * d_ch * w * w
        + 0.5 * 2.0 * wheel(p) * d_ch * d_ch * w * w
}

/// Eq. 3.64: `U = m g l (1 − cos α)`.
// pub for the tests in models/tests/suite/verify/planar.rs
#[doc(hidden)]
pub fn u_3_64(p: &FullWip, alpha: f64) -> f64 {
    p.m * p.g * p.l * (1.0 - alpha.cos())
}

/// Eq. 3.68: `L = K − U`.
// pub for the tests in models/tests/suite/verify/planar.rs
#[doc(hidden)]
pub fn l_3_68(p: &FullWip, d_ch: f64, x: &Vector4<f64>) -> f64 {
    k_3_68(p, d_ch, x) - u_3_64(p, x[0])
}

/// Eq. 3.69: `∂L/∂v = Mv + 2M_w v + m(v + l α̇ cos α) + 2 I_w/r² v`.
// pub for the tests in models/tests/suite/verify/planar.rs
#[doc(hidden)]
pub fn eq_3_69(p: &FullWip, x: &Vector4<f64>) -> f64 {
    let (a, v, ad) = (x[0], x[1], x[3]);
    p.m_p * v + 2.0 * p.m_w * v + p.m * (v + p.l * ad * a.cos()) + 2.0 * p.i_w / (p.r * p.r) * v
}

/// Eq. 3.70: `d/dt ∂L/∂v = (M + 2M_w + m + 2I_w/r²) v̇ + m l (−α̇² sin α + α̈ cos α)`.
fn eq_3_70(p: &FullWip, x: &Vector4<f64>, xd: &Vector4<f64>) -> f64 {
    let (s, c) = x[0].sin_cos();
    (p.m_p + 2.0 * p.m_w + p.m + 2.0 * p.i_w / (p.r * p.r)) * xd[1]
        + p.m * p.l * (-x[3] * x[3] * s + xd[3] * c)
}

/// Eq. 3.72: `∂L/∂ω = (I_p + 2(M_w + I_w/r²) d²) ω`.
fn eq_3_72(p: &FullWip, d_ch: f64, x: &Vector4<f64>) -> f64 {
    (i_p(p) + 2.0 * wheel(p) * d_ch * d_ch) * x[2]
}

/// Eq. 3.73: `d/dt ∂L/∂ω = I_p ω̇ + 2(M_w + I_w/r²) d² ω̇`.
fn eq_3_73(p: &FullWip, d_ch: f64, xd: &Vector4<f64>) -> f64 {
    i_p(p) * xd[2] + 2.0 * wheel(p) * d_ch * d_ch * xd[2]
}

/// Eq. 3.75: `∂L/∂α̇ = m l v cos α + m l² α̇ + I_M α̇`.
fn eq_3_75(p: &FullWip, x: &Vector4<f64>) -> f64 {
    p.m * p.l * x[1] * x[0].cos() + p.m * p.l * p.l * x[3] + p.i_m * x[3]
}

/// Eq. 3.76: `d/dt ∂L/∂α̇ = m l v̇ cos α + m l v (−sin α) α̇ + m l² α̈ + I_M α̈`.
fn eq_3_76(p: &FullWip, x: &Vector4<f64>, xd: &Vector4<f64>) -> f64 {
    let (s, c) = x[0].sin_cos();
    p.m * p.l * xd[1] * c - p.m * p.l * x[1] * s * x[3] + p.m * p.l * p.l * xd[3] + p.i_m * xd[3]
}

/// Eq. 3.77: `∂L/∂α = m(v + l α̇ cos α)(−l α̇ sin α) + m(l α̇ sin α)(l α̇ cos α) + m g l sin α`.
fn eq_3_77(p: &FullWip, x: &Vector4<f64>) -> f64 {
    let (a, v, ad) = (x[0], x[1], x[3]);
    let (s, c) = a.sin_cos();
    p.m * (v + p.l * ad * c) * (-p.l * ad * s)
        + p.m * (p.l * ad * s) * (p.l * ad * c)
        + p.m * p.g * p.l * s
}

/// Eqs. 3.65–3.67: the generalized forces per unit input (τ_r, τ_l, d_r, d_l), rows x, θ, α.
// pub for the tests in models/tests/suite/verify/planar.rs
#[doc(hidden)]
pub fn forces_3_65(p: &FullWip, d_ch: f64) -> [Vector4<f64>; 3] {
    let r = p.r;
    [
        Vector4::new(1.0 / r, 1.0 / r, 1.0, 1.0),
        Vector4::new(-2.0 * d_ch / r, 2.0 * d_ch / r, -2.0 * d_ch, 2.0 * d_ch),
        Vector4::zeros(),
    ]
}

fn with_alpha(q: &Vector6<f64>, alpha: f64) -> Vector6<f64> {
    let mut q = *q;
    q[3] = alpha;
    q
}

/// The generated kinetic energy `K(q, S(q) ν)` at the sample's q with α and ν from x.
// pub for the tests in models/tests/suite/verify/planar.rs
#[doc(hidden)]
pub fn k_gen(s: &Sample, x: &Vector4<f64>) -> f64 {
    let q = with_alpha(&s.q, x[0]);
    let nu = Vector3::new(x[1], x[2], x[3]);
    s.p.kinetic_energy(&q, &(s.p.null_space_basis(&q) * nu))
}

/// The generated potential energy, relative to upright.
// pub for the tests in models/tests/suite/verify/planar.rs
#[doc(hidden)]
pub fn p_gen(s: &Sample, alpha: f64) -> f64 {
    s.p.potential_energy(&with_alpha(&s.q, alpha)) - s.p.potential_energy(&with_alpha(&s.q, 0.0))
}

// pub for the tests in models/tests/suite/verify/planar.rs
#[doc(hidden)]
pub fn l_gen(s: &Sample, x: &Vector4<f64>) -> f64 {
    k_gen(s, x) - p_gen(s, x[0])
}

// pub for the tests in models/tests/suite/verify/planar.rs
#[doc(hidden)]
pub fn state(s: &Sample) -> (Vector4<f64>, Vector4<f64>) {
    (
        Vector4::new(s.q[3], s.nu[0], s.nu[1], s.nu[2]),
        Vector4::new(s.nu[2], s.nud[0], s.nud[1], s.nud[2]),
    )
}

/// `∂f/∂x_k` (k ≥ 1 a velocity: exact step; k = 0 the tilt: central difference).
// pub for the tests in models/tests/suite/verify/planar.rs
#[doc(hidden)]
pub fn d(f: &dyn Fn(&Vector4<f64>) -> f64, x: &Vector4<f64>, k: usize) -> f64 {
    if k == 0 {
        partial(f, x, 0)
    } else {
        partial_step(f, x, k, VEL_STEP)
    }
}

/// `d/dt ∂f/∂x_k` along ẋ: the tilt part by a central difference, the velocity part exactly.
fn ddt_d(f: &dyn Fn(&Vector4<f64>) -> f64, x: &Vector4<f64>, xd: &Vector4<f64>, k: usize) -> f64 {
    let g = |y: &Vector4<f64>| d(f, y, k);
    let mut along = 0.0;
    for j in 0..4 {
        along += xd[j] * d(&g, x, j);
    }
    along
}

/// Largest relative difference of two scalars over the samples.
// pub for the tests in models/tests/suite/verify/planar.rs
#[doc(hidden)]
pub fn max_rel(samples: &[Sample], f: impl Fn(&Sample) -> (f64, f64)) -> f64 {
    samples
        .iter()
        .map(|s| {
            let (a, b) = f(s);
            rel(a, b)
        })
        .fold(0.0, f64::max)
}

/// Summarises the term-group lines of [`super::chapter_report`] for one equation.
fn summarize(lines: &[Line], equation: &str) -> (f64, f64, String) {
    let mine: Vec<&Line> = lines.iter().filter(|l| l.equation == equation).collect();
    let difference = mine.iter().map(|l| l.difference).fold(0.0, f64::max);
    let residual = mine
        .iter()
        .map(|l| if l.verdict == Verdict::Agrees { 0.0 } else { l.residual })
        .fold(0.0, f64::max);
    let mut notes: Vec<String> = Vec::new();
    for l in mine.iter().filter(|l| l.verdict != Verdict::Agrees) {
        let note = format!("{} ({}): {}", l.term, l.row, l.explanation);
        if !notes.iter().any(|n| n.ends_with(l.explanation)) {
            notes.push(note);
        }
    }
    (difference, residual, notes.join("; "))
}

/// Builds the rows of Sect. 3.3.6; `lines` is the term-group comparison of eqs. 3.78–3.80.
pub fn rows(count: usize, lines: &[Line]) -> Vec<Row> {
    let samples = samples(count, 0x5eed_0336);
    let mut rows = Vec::new();
    let half = |s: &Sample| s.p.d / 2.0;
    let against_k = "FullWip's generated K(q, S(q)ν) = ½ q̇ᵀ M q̇";

    // 3.63, sagittal part: against the planar model too.
    let mut rng = Rng::new(0x5eed_3363);
    let d363s = samples
        .iter()
        .map(|s| {
            let p = &s.p;
            let planar = PlanarWip {
                m_p: p.m_p,
                m_w: p.m_w,
                i_w: p.i_w,
                r: p.r,
                m: p.m,
                l: p.l,
                i_xx: p.i_xx,
                i_m: p.i_m,
                i_zz: p.i_zz,
                g: p.g,
            };
            let q = Vector2::new(rng.uniform(-1.0, 1.0), s.q[3]);
            let qd = Vector2::new(s.nu[0], s.nu[2]);
            let x = Vector4::new(s.q[3], s.nu[0], 0.0, s.nu[2]);
            rel(planar.kinetic_energy(&q, &qd), k_3_63(p, p.d, &x))
                .max(rel(k_gen(s, &x), k_3_63(p, p.d, &x)))
        })
        .fold(0.0, f64::max);
    rows.push(Row::compared(
        SECTION,
        "3.63 (ω = 0)",
        "K, sagittal terms: ½(M + 2M_w + m + 2I_w/r²) v² + m l cos α v α̇ + ½(m l² + I_M) α̇²",
        "PlanarWip's and FullWip's generated K",
        EXACT,
        d363s,
        d363s,
        "",
        "",
    ));
    let corrected_k = |s: &Sample, x: &Vector4<f64>| {
        k_3_68(&s.p, half(s), x) + 0.5 * yaw_inertia_excess(&s.p, x[0]) * x[2] * x[2]
    };
    let d363 = max_rel(&samples, |s| {
        let (x, _) = state(s);
        (k_gen(s, &x), k_3_63(&s.p, half(s), &x))
    });
    let d363_full = max_rel(&samples, |s| {
        let (x, _) = state(s);
        (k_gen(s, &x), k_3_63(&s.p, s.p.d, &x))
    });
    let r363 = max_rel(&samples, |s| {
        let (x, _) = state(s);
        (k_gen(s, &x), corrected_k(s, &x))
    });
    rows.push(Row::compared(
        SECTION,
        "3.63",
        "K = … + ½ I_p ω² + 2(M_w + I_w/r²) d² ω²",
        against_k,
        EXACT,
        d363,
        r363,
        format!(
            "yaw terms: the wheels' 2(M_w + I_w/r²) d² ω² is twice (M_w + I_w/r²) b² ω² with b = d the half track \
             (×8 with d the full track: each wheel moves at ±(d/2) ω; off by {d363_full:.1e} in that reading), and the \
             pendulum's tilt-dependent yaw inertia ½ ΔI(α) ω², ΔI = (m l² + I_xx − I_zz) sin²α − 2 I_xz sin α cos α, is \
             missing. Corrected: K = sagittal terms + ½ (I_p + ΔI(α)) ω² + (M_w + I_w/r²) (d/2)² ω², d the full track"
        ),
        "3.63",
    ));
    let d364 = max_rel(&samples, |s| (p_gen(s, s.q[3]), u_3_64(&s.p, s.q[3])));
    let r364 = max_rel(&samples, |s| (p_gen(s, s.q[3]), -u_3_64(&s.p, s.q[3])));
    rows.push(Row::compared(
        SECTION,
        "3.64",
        "U = m g l (1 − cos α)",
        "FullWip's generated P(q) − P(q)|_{α=0}",
        EXACT,
        d364,
        r364,
        "wrong sign: that is a hanging pendulum's potential; with α from upright the centre of mass is at l cos α, \
         so U = m g l (cos α − 1) (the chapter's own 3.77 and 3.80 use this sign)",
        "3.64",
    ));

    // 3.65–3.67: generalized forces against B̄, and the method (Lagrange in v, ω).
    let mut u_rng = Rng::new(0x5eed_3365);
    let inputs: Vec<Vector4<f64>> = samples.iter().map(|_| u_rng.vector(-2.0, 2.0)).collect();
    for (k, item, claim) in [
        (0usize, "3.65", "Q_x = τ_l/r + τ_r/r + d_l + d_r"),
        (1, "3.66", "Q_θ = 2d (τ_l/r − τ_r/r + d_l − d_r)"),
        (2, "3.67", "Q_α = 0"),
    ] {
        let generated = |s: &Sample, u: &Vector4<f64>| {
            s.p.reduced_input_matrix(&s.q).row(k).dot(&u.transpose())
        };
        let diff = samples
            .iter()
            .zip(&inputs)
            .map(|(s, u)| rel(generated(s, u), forces_3_65(&s.p, half(s))[k].dot(u)))
            .fold(0.0, f64::max);
        let corrected = |s: &Sample, u: &Vector4<f64>| -> f64 {
            let p = &s.p;
            match k {
                0 => forces_3_65(p, p.d)[0].dot(u),
                1 => p.d / 2.0 * ((u[0] - u[1]) / p.r + u[2] - u[3]),
                _ => -(u[0] + u[1]),
            }
        };
        let residual = samples
            .iter()
            .zip(&inputs)
            .map(|(s, u)| rel(generated(s, u), corrected(s, u)))
            .fold(0.0, f64::max);
        let (finding, enters) = match k {
            0 => ("", ""),
            1 => (
                "factor −2 with d the half track (−4 with d the full track): a spurious 2 (each wheel's force has \
                 moment arm d/2 of the full track, once), and the opposite heading sign to eqs. 3.3–3.5 (the right \
                 wheel at −d/2 turns the vehicle counter-clockwise, +θ). Corrected: Q_θ = (d/2)((τ_r − τ_l)/r + d_r − d_l), \
                 d the full track",
                "3.66",
            ),
            _ => (
                "the motors' reaction is missing: each wheel torque acts on its wheel and −τ on the body, so \
                 Q_α = −(τ_r + τ_l) (zero only if the stator sat on a body that cannot pitch)",
                "3.67",
            ),
        };
        rows.push(Row::compared(
            SECTION,
            item,
            claim,
            "FullWip's generated B̄ = Sᵀ B (virtual work of each input)",
            EXACT,
            diff,
            residual,
            finding,
            enters,
        ));
    }
    // The method: Lagrange's equations in (x, θ, α) with rates (v, ω, α̇), applied to the
    // generated L itself, against the generated reduced dynamics.
    let mut dmeth = 0.0f64;
    let mut rmeth = 0.0f64;
    for s in &samples {
        let (x, xd) = state(s);
        let f = |y: &Vector4<f64>| l_gen(s, y);
        let el = Vector3::new(
            ddt_d(&f, &x, &xd, 1),
            ddt_d(&f, &x, &xd, 2),
            ddt_d(&f, &x, &xd, 3) - d(&f, &x, 0),
        );
        let generated = s.p.reduced_mass_matrix(&s.q) * s.nud
            + s.p.reduced_coriolis_vector(&s.q, &s.nu)
            + s.p.reduced_gravity(&s.q);
        dmeth = dmeth.max(rel_all(&generated, &el));
        let (a, v, w) = (s.q[3], s.nu[0], s.nu[1]);
        let ml = s.p.m * s.p.l;
        let hamel = Vector3::new(-ml * a.sin() * w * w, ml * a.sin() * v * w, 0.0);
        rmeth = rmeth.max(rel_all(&generated, &(el + hamel)));
    }
    rows.push(Row::compared(
        SECTION,
        "3.65–3.67 (LHS)",
        "d/dt ∂L/∂q̇ − ∂L/∂q with q = (x, θ, α) and q̇ = (v, ω, α̇)",
        "the same operator applied to the generated L, against the generated M̄ ν̇ + C̄ ν + Ḡ",
        FD,
        dmeth,
        rmeth,
        "v and ω are quasi-velocities, not the rates of coordinates (the platform is nonholonomic, 3.15), so \
         Lagrange's equations in them miss the terms −m l sin α ω² (v row) and +m l sin α v ω (ω row); with those \
         (Hamel's or Maggi's form, as the derive's Sᵀ(M Ṡ + C S) has them) the generated dynamics comes out exactly",
        "3.65–3.66",
    ));

    // 3.68 against the model and against 3.63 − 3.64.
    let d368 = max_rel(&samples, |s| {
        let (x, _) = state(s);
        (l_gen(s, &x), l_3_68(&s.p, half(s), &x))
    });
    let r368 = max_rel(&samples, |s| {
        let (x, _) = state(s);
        (l_gen(s, &x), corrected_k(s, &x) + u_3_64(&s.p, x[0]))
    });
    rows.push(Row::compared(
        SECTION,
        "3.68",
        "L = K − U with ½(I_p + 2(M_w + I_w/r²) d²) ω²",
        "FullWip's generated K − P",
        EXACT,
        d368,
        r368,
        "its wheel yaw term is right with d the half track; still missing ½ ΔI(α) ω² (from 3.63) and U has \
         3.64's sign",
        "3.63, 3.64",
    ));
    let step368 = max_rel(&samples, |s| {
        let (x, _) = state(s);
        (l_3_68(&s.p, half(s), &x), k_3_63(&s.p, half(s), &x) - u_3_64(&s.p, x[0]))
    });
    rows.push(Row::compared(
        SECTION,
        "3.68 ← 3.63, 3.64",
        "L = (3.63) − (3.64)",
        "the chapter's 3.63 − 3.64",
        EXACT,
        step368,
        0.0,
        "does not follow: 3.68's wheel yaw term (M_w + I_w/r²) d² ω² is half of 3.63's 2(M_w + I_w/r²) d² ω² \
         (3.68 silently corrects 3.63)",
        "3.68",
    ));

    // 3.69–3.77: each partial derivative against the generated L and against the chapter's 3.68.
    type Hand = fn(&FullWip, f64, &Vector4<f64>, &Vector4<f64>) -> f64;
    let derivatives: [(&'static str, &'static str, Hand, usize, bool); 9] = [
        (
            "3.69",
            "∂L/∂v = (M + 2M_w + m + 2I_w/r²) v + m l α̇ cos α",
            |p, _, x, _| eq_3_69(p, x),
            1,
            false,
        ),
        (
            "3.70",
            "d/dt ∂L/∂v = (M + 2M_w + m + 2I_w/r²) v̇ + m l (α̈ cos α − α̇² sin α)",
            |p, _, x, xd| eq_3_70(p, x, xd),
            1,
            true,
        ),
        ("3.71", "∂L/∂x = 0", |_, _, _, _| 0.0, 4, false),
        ("3.72", "∂L/∂ω = (I_p + 2(M_w + I_w/r²) d²) ω", |p, dc, x, _| eq_3_72(p, dc, x), 2, false),
        (
            "3.73",
            "d/dt ∂L/∂ω = (I_p + 2(M_w + I_w/r²) d²) ω̇",
            |p, dc, _, xd| eq_3_73(p, dc, xd),
            2,
            true,
        ),
        ("3.74", "∂L/∂θ = 0", |_, _, _, _| 0.0, 5, false),
        ("3.75", "∂L/∂α̇ = m l v cos α + (m l² + I_M) α̇", |p, _, x, _| eq_3_75(p, x), 3, false),
        (
            "3.76",
            "d/dt ∂L/∂α̇ = m l v̇ cos α − m l v α̇ sin α + (m l² + I_M) α̈",
            |p, _, x, xd| eq_3_76(p, x, xd),
            3,
            true,
        ),
        (
            "3.77",
            "∂L/∂α = −m l v α̇ sin α + m g l sin α (expanded)",
            |p, _, x, _| eq_3_77(p, x),
            0,
            false,
        ),
    ];
    for (item, claim, hand, k, rate) in derivatives {
        // k: 0 = α, 1..=3 = v, ω, α̇; 4 = x, 5 = θ (coordinates absent from the chapter's L).
        let model_value = |s: &Sample| -> f64 {
            let (x, xd) = state(s);
            let f = |y: &Vector4<f64>| l_gen(s, y);
            match (k, rate) {
                (4 | 5, _) => {
                    let idx = if k == 4 { 0 } else { 2 };
                    let g = |q: &Vector6<f64>| {
                        let nu = s.nu;
                        s.p.kinetic_energy(q, &(s.p.null_space_basis(q) * nu))
                            - s.p.potential_energy(q)
                    };
                    // L is constant in x and θ, so a large step costs nothing and keeps the
                    // rounding of the difference (≈ 1e-16 |L| / h) far below the tolerance.
                    partial_step(g, &s.q, idx, 1e-2)
                }
                (_, true) => ddt_d(&f, &x, &xd, k),
                (_, false) => d(&f, &x, k),
            }
        };
        let chapter_value = |s: &Sample| {
            let (x, xd) = state(s);
            hand(&s.p, half(s), &x, &xd)
        };
        // The chapter's own step: the same operation on its L (3.68).
        let step_value = |s: &Sample| -> f64 {
            let (x, xd) = state(s);
            let f = |y: &Vector4<f64>| l_3_68(&s.p, half(s), y);
            match (k, rate) {
                (4 | 5, _) => 0.0,
                (_, true) => ddt_d(&f, &x, &xd, k),
                (_, false) => d(&f, &x, k),
            }
        };
        let diff = max_rel(&samples, |s| (model_value(s), chapter_value(s)));
        let step = max_rel(&samples, |s| (step_value(s), chapter_value(s)));
        // 3.77 with the gravity term of 3.68 (−m g l sin α) is what the step gives.
        let step_corrected = if item == "3.77" {
            max_rel(&samples, |s| {
                (step_value(s), chapter_value(s) - 2.0 * s.p.m * s.p.g * s.p.l * s.q[3].sin())
            })
        } else {
            step
        };
        let (residual, finding, enters) = match item {
            "3.72" => (
                max_rel(&samples, |s| {
                    let (x, _) = state(s);
                    (model_value(s), chapter_value(s) + yaw_inertia_excess(&s.p, x[0]) * x[2])
                }),
                "missing ΔI(α) ω (from 3.63); the wheel term is right with d the half track (×4 with the full track)",
                "3.63",
            ),
            "3.73" => (
                max_rel(&samples, |s| {
                    let (x, xd) = state(s);
                    let extra = yaw_inertia_excess(&s.p, x[0]) * xd[2] + yaw_inertia_slope(&s.p, x[0]) * x[3] * x[2];
                    (model_value(s), chapter_value(s) + extra)
                }),
                "missing ΔI(α) ω̇ + dΔI/dα α̇ ω (from 3.63's constant I_p)",
                "3.63",
            ),
            "3.77" => (
                max_rel(&samples, |s| {
                    let (x, _) = state(s);
                    (model_value(s), chapter_value(s) + 0.5 * yaw_inertia_slope(&s.p, x[0]) * x[2] * x[2])
                }),
                "missing ½ dΔI/dα ω² (from 3.63); its gravity term +m g l sin α is physically right",
                "3.63",
            ),
            _ => (diff, "", ""),
        };
        rows.push(Row::compared(
            SECTION,
            item,
            claim,
            "the same derivative of the generated L (central differences)",
            FD,
            diff,
            residual,
            finding,
            enters,
        ));
        if k < 4 {
            let (step_finding, step_enters) = if item == "3.77" {
                (
                    "does not follow from 3.68: −∂U/∂α of 3.64's U is −m g l sin α, 3.77 writes +m g l sin α (the \
                     step flips the sign back, cancelling 3.64's error)",
                    "3.77",
                )
            } else {
                ("", "")
            };
            rows.push(Row::compared(
                SECTION,
                match item {
                    "3.69" => "3.69 ← 3.68",
                    "3.70" => "3.70 ← 3.69",
                    "3.72" => "3.72 ← 3.68",
                    "3.73" => "3.73 ← 3.72",
                    "3.75" => "3.75 ← 3.68",
                    "3.76" => "3.76 ← 3.75",
                    _ => "3.77 ← 3.68",
                },
                match item {
                    "3.69" => "3.69 is ∂L/∂v of the chapter's L (3.68)",
                    "3.70" => "3.70 is d/dt ∂L/∂v of the chapter's L (3.68, 3.69)",
                    "3.72" => "3.72 is ∂L/∂ω of the chapter's L (3.68)",
                    "3.73" => "3.73 is d/dt ∂L/∂ω of the chapter's L (3.68, 3.72)",
                    "3.75" => "3.75 is ∂L/∂α̇ of the chapter's L (3.68)",
                    "3.76" => "3.76 is d/dt ∂L/∂α̇ of the chapter's L (3.68, 3.75)",
                    _ => "3.77 is ∂L/∂α of the chapter's L (3.68)",
                },
                "central differences of the chapter's L",
                FD,
                step,
                step_corrected,
                step_finding,
                step_enters,
            ));
        }
    }

    // 3.78–3.80: the final equations, from the term-group lines, and each against its steps.
    for (item, equation, claim, enters) in [
        (
            "3.78",
            "3.78 / 3.106",
            "(M + 2M_w + m + 2I_w/r²) v̇ + m l α̈ cos α − m l α̇² sin α = (τ_l + τ_r)/r + d_l + d_r",
            "3.65–3.66 (the v ω-terms of Lagrange in quasi-velocities)",
        ),
        (
            "3.79",
            "3.79, d = half track",
            "(I_p + 2(M_w + I_w/r²) d²) ω̇ = 2d (τ_l/r − τ_r/r + d_l − d_r)",
            "3.63 (ΔI, d half track), 3.65–3.66 (m l sin α v ω), 3.66 (factor 2, heading sign)",
        ),
        (
            "3.80",
            "3.80 / 3.107",
            "m l v̇ cos α + (m l² + I_M) α̈ − m g l sin α = 0",
            "3.63 (−½ dΔI/dα ω²), 3.67 (motor reaction)",
        ),
    ] {
        let (difference, residual, finding) = summarize(lines, equation);
        rows.push(Row::compared(
            SECTION,
            item,
            claim,
            "FullWip's generated M̄ ν̇ + C̄ ν + Ḡ = B̄ u, term group by term group",
            super::TOLERANCE,
            difference,
            residual,
            finding,
            enters,
        ));
    }
    let full_track = lines
        .iter()
        .filter(|l| l.equation == "3.79, d = full track" && l.verdict != Verdict::Agrees)
        .count();
    // The steps: 3.78 = 3.70 − 3.71 = 3.65, 3.79 = 3.73 − 3.74 = 3.66, 3.80 = 3.76 − 3.77 = 3.67.
    let step_final = samples
        .iter()
        .map(|s| {
            let p = &s.p;
            let (x, xd) = state(s);
            let e78 = super::eq_3_78(s);
            let lhs78 = e78.inertia.dot(&s.nud) + e78.velocity + e78.gravity;
            let e79 = super::eq_3_79(s, half(s));
            let lhs79 = e79.inertia.dot(&s.nud);
            let e80 = super::eq_3_80(s);
            let lhs80 = e80.inertia.dot(&s.nud) + e80.gravity;
            rel(lhs78, eq_3_70(p, &x, &xd))
                .max(rel(lhs79, eq_3_73(p, half(s), &xd)))
                .max(rel(lhs80, eq_3_76(p, &x, &xd) - eq_3_77(p, &x)))
                .max(rel_all(&e78.input, &forces_3_65(p, half(s))[0]))
                .max(rel_all(&e79.input, &forces_3_65(p, half(s))[1]))
        })
        .fold(0.0, f64::max);
    rows.push(Row::compared(
        SECTION,
        "3.78–3.80 ← 3.65–3.77",
        "3.78 = 3.70 − 3.71 = Q_x, 3.79 = 3.73 − 3.74 = Q_θ, 3.80 = 3.76 − 3.77 = Q_α",
        "the chapter's own 3.65–3.77",
        EXACT,
        step_final,
        step_final,
        format!(
            "each follows from its steps; every difference of 3.78–3.80 is made earlier ({full_track} term groups of 3.79 also \
             differ when d is read as the full track)"
        ),
        "",
    ));
    rows
}
