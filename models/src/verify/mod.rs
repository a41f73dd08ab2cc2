//! The verification reports against Chapter 3.
//!
//! [`chapter`] is the whole chapter, one [`Row`] per numbered equation, remark and property,
//! grouped by section (see [`report`] for what a row says): [`kinematics`] (Sect. 3.2),
//! [`lagrange`] (Sects. 3.3.1–3.3.4), [`properties`] (Sect. 3.3.5), [`planar`] (Sect. 3.3.6) and
//! [`newton_euler`] (Sect. 3.4), each against the generated models or the runtime's reference
//! algorithms. `wip verify` prints it with [`render_chapter`].
//!
//! [`chapter_report`] below is the detailed term-group comparison of the final equations, which
//! the rows of 3.78–3.80, 3.97, 3.106 and 3.107 summarise: the full WIP's generated reduced
//! dynamics against the chapter's hand-derived equations, equation by equation and term by term.
//!
//! The generated side is [`FullWip`]'s `Constrained` implementation, `M̄ ν̇ + C̄ ν + Ḡ = B̄ u` with
//! ν = (v, ω, α̇) and u = (τ_r, τ_l, d_r, d_l). The chapter's side is typed in below by hand, one
//! function per equation, from eqs. 3.78, 3.79, 3.80 (Lagrange) and 3.97, 3.106, 3.107
//! (Newton–Euler), each with its symbols mapped onto the model's fields:
//!
//! | chapter | model | note |
//! |---|---|---|
//! | M | `m_p` | chassis mass |
//! | M_w, I_w | `m_w`, `i_w` | one wheel |
//! | m, l, I_M | `m`, `l`, `i_m` | pendulum |
//! | I_p | `i_pz + 2 i_wd + i_zz` | yaw inertia of chassis, wheels (about a diameter) and pendulum at α = 0 |
//! | d (3.3–3.5) | `d` | full track |
//! | d (3.79, 3.97) | `d / 2` or `d` | both readings are evaluated |
//!
//! Each term group (inertia M̄·ν̇, velocity terms C̄ν, gravity Ḡ, each input column of B̄) is
//! evaluated on seeded random samples of parameters and states. A group *agrees* when the
//! difference is below `1e-10` relative to the group's size. When it differs, the report names the
//! hand-derived terms that explain the difference (the physics the chapter's model leaves out, or
//! an erratum), and evaluates what is left after subtracting them: an explanation is only called
//! confirmed when that residual is below the same tolerance.

pub mod assumptions;
pub mod kinematics;
pub mod lagrange;
pub mod newton_euler;
pub mod numeric;
pub mod planar;
pub mod properties;
pub mod report;

pub use report::{
    chapter_json, counts, render_chapter, render_chapter_markdown, section, Counts, ModelVerdict,
    Row, Status, Units,
};

use wip_runtime::nalgebra::{SMatrix, SVector, Vector3, Vector4, Vector6};
use wip_runtime::Constrained;

use crate::FullWip;

/// Relative tolerance for "agrees" and for a confirmed explanation.
pub const TOLERANCE: f64 = 1e-10;

/// What a comparison found.
#[derive(Clone, Debug, PartialEq)]
pub enum Verdict {
    /// Generated and chapter agree to [`TOLERANCE`].
    Agrees,
    /// They differ, and the named terms account for the whole difference.
    Explained,
    /// They differ and the explanation offered does not account for all of it (a real finding).
    Unexplained,
}

/// One line of the report.
#[derive(Clone, Debug)]
pub struct Line {
    /// The chapter equation(s).
    pub equation: &'static str,
    /// Which row of the reduced dynamics (v, ω or α̇).
    pub row: &'static str,
    /// The term group.
    pub term: &'static str,
    /// Largest |generated − chapter| over the samples, relative to the group's size.
    pub difference: f64,
    /// What explains a difference (empty when it agrees).
    pub explanation: &'static str,
    /// Largest |generated − chapter − explanation|, relative, over the samples.
    pub residual: f64,
    /// The conclusion.
    pub verdict: Verdict,
}

/// A sample: parameters, configuration, velocities and accelerations.
// pub (with the fields the tests read) for the tests in models/tests/suite/verify/planar.rs
#[doc(hidden)]
pub struct Sample {
    pub p: FullWip,
    pub q: Vector6<f64>,
    nu: Vector3<f64>,
    pub nud: Vector3<f64>,
}

// pub for the tests in models/tests/suite/verify/planar.rs
#[doc(hidden)]
pub fn samples(count: usize, seed: u64) -> Vec<Sample> {
    let mut rng = numeric::Rng::new(seed);
    let mut next = move |lo: f64, hi: f64| rng.uniform(lo, hi);
    (0..count)
        .map(|_| {
            let p = FullWip {
                m_p: next(0.5, 3.0),
                i_pz: next(0.005, 0.05),
                m_w: next(0.1, 1.0),
                i_w: next(0.0005, 0.01),
                i_wd: next(0.0003, 0.005),
                r: next(0.05, 0.2),
                d: next(0.2, 0.6),
                m: next(2.0, 20.0),
                l: next(0.1, 0.8),
                i_xx: next(0.1, 0.5),
                i_m: next(0.1, 0.5),
                i_zz: next(0.02, 0.09),
                i_xz: next(-0.01, 0.01),
                g: 9.81,
            };
            let q = Vector6::from_fn(|_, _| next(-1.5, 1.5));
            let nu = Vector3::from_fn(|_, _| next(-2.0, 2.0));
            let nud = Vector3::from_fn(|_, _| next(-2.0, 2.0));
            Sample { p, q, nu, nud }
        })
        .collect()
}

/// One equation of the chapter in the reduced form's row layout: inertia row (coefficients of
/// v̇, ω̇, α̈), velocity terms, gravity term, input row (τ_r, τ_l, d_r, d_l).
// pub (with the field the tests read) for the tests in models/tests/suite/verify/planar.rs
#[doc(hidden)]
pub struct Hand {
    pub inertia: Vector3<f64>,
    velocity: f64,
    gravity: f64,
    input: Vector4<f64>,
}

/// Eq. 3.78 (= 3.106): `(M + 2M_w + m + 2I_w/r²) v̇ + m l cos α α̈ − m l α̇² sin α = τ_l/r + τ_r/r + d_l + d_r`.
// pub for the tests in models/tests/suite/verify/planar.rs
#[doc(hidden)]
pub fn eq_3_78(s: &Sample) -> Hand {
    let p = &s.p;
    let (sa, ca) = s.q[3].sin_cos();
    Hand {
        inertia: Vector3::new(
            p.m_p + 2.0 * p.m_w + p.m + 2.0 * p.i_w / (p.r * p.r),
            0.0,
            p.m * p.l * ca,
        ),
        velocity: -p.m * p.l * s.nu[2] * s.nu[2] * sa,
        gravity: 0.0,
        input: Vector4::new(1.0 / p.r, 1.0 / p.r, 1.0, 1.0),
    }
}

/// Eq. 3.79: `(I_p + 2(M_w + I_w/r²) d²) ω̇ = 2d (τ_l/r − τ_r/r + d_l − d_r)`, with the chapter's
/// d read as `d_ch`.
fn eq_3_79(s: &Sample, d_ch: f64) -> Hand {
    let p = &s.p;
    let i_p = p.i_pz + 2.0 * p.i_wd + p.i_zz;
    Hand {
        inertia: Vector3::new(0.0, i_p + 2.0 * (p.m_w + p.i_w / (p.r * p.r)) * d_ch * d_ch, 0.0),
        velocity: 0.0,
        gravity: 0.0,
        input: Vector4::new(-2.0 * d_ch / p.r, 2.0 * d_ch / p.r, -2.0 * d_ch, 2.0 * d_ch),
    }
}

/// Eq. 3.97 times I_θ: `I_θ θ̈ = (d/r)(τ_l − τ_r) + d (d_l − d_r)`, `I_θ = I_p + d²(M_w + I_w/r²)`.
fn eq_3_97(s: &Sample, d_ch: f64) -> Hand {
    let p = &s.p;
    let i_p = p.i_pz + 2.0 * p.i_wd + p.i_zz;
    Hand {
        inertia: Vector3::new(0.0, i_p + d_ch * d_ch * (p.m_w + p.i_w / (p.r * p.r)), 0.0),
        velocity: 0.0,
        gravity: 0.0,
        input: Vector4::new(-d_ch / p.r, d_ch / p.r, -d_ch, d_ch),
    }
}

/// Eq. 3.80 (= 3.107): `m l cos α v̇ + (m l² + I_M) α̈ − m g l sin α = 0`.
fn eq_3_80(s: &Sample) -> Hand {
    let p = &s.p;
    let (sa, ca) = s.q[3].sin_cos();
    Hand {
        inertia: Vector3::new(p.m * p.l * ca, 0.0, p.m * p.l * p.l + p.i_m),
        velocity: 0.0,
        gravity: -p.m * p.g * p.l * sa,
        input: Vector4::zeros(),
    }
}

/// The pendulum's yaw inertia about the vertical through the axle, beyond its value at α = 0:
/// `ΔI(α) = (m l² + I_xx − I_zz) sin²α − 2 I_xz sin α cos α` (from ω_body = (−ω sin α, α̇, ω cos α)
/// and the centre of mass at l sin α ahead of the axle).
fn yaw_inertia_excess(p: &FullWip, alpha: f64) -> f64 {
    let (s, c) = alpha.sin_cos();
    (p.m * p.l * p.l + p.i_xx - p.i_zz) * s * s - 2.0 * p.i_xz * s * c
}

/// `dΔI/dα`.
fn yaw_inertia_slope(p: &FullWip, alpha: f64) -> f64 {
    let (s, c) = alpha.sin_cos();
    2.0 * (p.m * p.l * p.l + p.i_xx - p.i_zz) * s * c - 2.0 * p.i_xz * (c * c - s * s)
}

struct Generated {
    inertia: SMatrix<f64, 3, 3>,
    velocity: SVector<f64, 3>,
    gravity: SVector<f64, 3>,
    input: SMatrix<f64, 3, 4>,
}

fn generated(s: &Sample) -> Generated {
    Generated {
        inertia: s.p.reduced_mass_matrix(&s.q),
        velocity: s.p.reduced_coriolis_vector(&s.q, &s.nu),
        gravity: s.p.reduced_gravity(&s.q),
        input: s.p.reduced_input_matrix(&s.q),
    }
}

/// Compares one term group over all samples; `explain` returns the hand-derived difference.
fn compare(
    equation: &'static str,
    row: &'static str,
    term: &'static str,
    samples: &[Sample],
    values: impl Fn(&Sample) -> (f64, f64),
    explanation: &'static str,
    explain: impl Fn(&Sample) -> f64,
) -> Line {
    let (mut difference, mut residual) = (0.0f64, 0.0f64);
    for s in samples {
        let (gen, hand) = values(s);
        let scale = gen.abs().max(hand.abs()).max(1e-3);
        difference = difference.max((gen - hand).abs() / scale);
        residual = residual.max((gen - hand - explain(s)).abs() / scale);
    }
    let verdict = if difference <= TOLERANCE {
        Verdict::Agrees
    } else if residual <= TOLERANCE {
        Verdict::Explained
    } else {
        Verdict::Unexplained
    };
    let explanation = if verdict == Verdict::Agrees { "" } else { explanation };
    Line { equation, row, term, difference, explanation, residual, verdict }
}

/// The whole chapter's report (see [`report`]): every numbered equation, remark and property of
/// Chapter 3, section by section, on `count` seeded samples per check (the verdicts do not depend
/// on `count`; 8 is enough for the tests, `wip verify` uses 40).
pub fn chapter(count: usize) -> Vec<Row> {
    let lines = chapter_report(count);
    let mut rows = kinematics::rows(count);
    rows.extend(lagrange::rows(count));
    rows.extend(properties::rows(count));
    rows.extend(planar::rows(count, &lines));
    rows.extend(newton_euler::rows(count, &lines));
    rows.extend(assumptions::rows(count));
    rows
}

/// Builds the report on `count` seeded samples.
pub fn chapter_report(count: usize) -> Vec<Line> {
    let samples = samples(count, 0x5eed_0003);
    let mut lines = Vec::new();
    let inputs = ["input τ_r", "input τ_l", "input d_r", "input d_l"];
    let none = |_: &Sample| 0.0;

    // v row: eqs. 3.78 and 3.106.
    let eq = "3.78 / 3.106";
    lines.push(compare(
        eq,
        "v",
        "inertia M̄ ν̇",
        &samples,
        |s| (generated(s).inertia.row(0).dot(&s.nud.transpose()), eq_3_78(s).inertia.dot(&s.nud)),
        "",
        none,
    ));
    lines.push(compare(eq, "v", "velocity terms C̄ ν", &samples, |s| (generated(s).velocity[0], eq_3_78(s).velocity),
        "−m l sin α ω²: the centripetal term of the pendulum's lateral velocity l sin α ω as the heading turns; \
         the chapter treats v as ẋ in a fixed direction and drops it",
        |s| -s.p.m * s.p.l * s.q[3].sin() * s.nu[1] * s.nu[1]));
    lines.push(compare(
        eq,
        "v",
        "gravity Ḡ",
        &samples,
        |s| (generated(s).gravity[0], eq_3_78(s).gravity),
        "",
        none,
    ));
    for (i, name) in inputs.iter().enumerate() {
        lines.push(compare(
            eq,
            "v",
            name,
            &samples,
            |s| (generated(s).input[(0, i)], eq_3_78(s).input[i]),
            "",
            none,
        ));
    }

    // ω row: eq. 3.79 with d read as half and as full track, and eq. 3.97.
    for (eq, hand) in [
        ("3.79, d = half track", (|s: &Sample| eq_3_79(s, s.p.d / 2.0)) as fn(&Sample) -> Hand),
        ("3.79, d = full track", |s: &Sample| eq_3_79(s, s.p.d)),
        ("3.97, d = half track", |s: &Sample| eq_3_97(s, s.p.d / 2.0)),
    ] {
        let wheel_part = move |s: &Sample| -> f64 {
            // generated wheel yaw inertia minus the chapter's: (M_w + I_w/r²)(d²/2) − chapter's
            let p = &s.p;
            let k = p.m_w + p.i_w / (p.r * p.r);
            let chapter = hand(s).inertia[1] - (p.i_pz + 2.0 * p.i_wd + p.i_zz);
            k * p.d * p.d / 2.0 - chapter
        };
        let inertia_expl: &'static str = match eq {
            "3.79, d = half track" => "ΔI(α) ω̇ with ΔI = (m l² + I_xx − I_zz) sin²α − 2 I_xz sin α cos α: the pendulum's yaw inertia depends on its tilt; the chapter's I_p is constant",
            "3.79, d = full track" => "ΔI(α) ω̇ as above, and the wheels' yaw inertia is 2(M_w + I_w/r²)(d/2)², a quarter of 2(M_w + I_w/r²)d²: with wheels at ±d/2 (eqs. 3.3–3.5) eq. 3.79's d must be half the track",
            _ => "ΔI(α) ω̇ as above, and the wheels' part: eq. 3.97 counts d²(M_w + I_w/r²) once; two wheels at ±d/2 give twice that (the algebra from 3.96 to 3.97 is right: 3.89's moment arm d and 3.91's d are different lengths, see the Sect. 3.4 rows)",
        };
        lines.push(compare(
            eq,
            "ω",
            "inertia M̄ ν̇",
            &samples,
            |s| (generated(s).inertia.row(1).dot(&s.nud.transpose()), hand(s).inertia.dot(&s.nud)),
            inertia_expl,
            move |s| (yaw_inertia_excess(&s.p, s.q[3]) + wheel_part(s)) * s.nud[1],
        ));
        lines.push(compare(eq, "ω", "velocity terms C̄ ν", &samples, |s| (generated(s).velocity[1], hand(s).velocity),
            "dΔI/dα α̇ ω + m l sin α v ω: the change of the tilt-dependent yaw inertia, and the moment of the \
             pendulum's lateral momentum m l sin α ω about the moving axle centre; the chapter has neither",
            |s| yaw_inertia_slope(&s.p, s.q[3]) * s.nu[2] * s.nu[1] + s.p.m * s.p.l * s.q[3].sin() * s.nu[0] * s.nu[1]));
        lines.push(compare(
            eq,
            "ω",
            "gravity Ḡ",
            &samples,
            |s| (generated(s).gravity[1], hand(s).gravity),
            "",
            none,
        ));
        let input_expl: &'static str = match eq {
            "3.97, d = half track" => "sign only: the right wheel (at −d/2, eq. 3.3) turns the vehicle counter-clockwise (+θ) in eqs. 3.3–3.5 and in the model; eq. 3.97 has τ_l − τ_r, the opposite heading sign",
            "3.79, d = half track" => "factor −2: the opposite heading sign as in 3.97, and a spurious factor 2 (eq. 3.66's 2d; the moment arm of each wheel force is d/2 of the full track)",
            _ => "factor −4: the opposite heading sign, the spurious 2 of eq. 3.66, and d read as the full track",
        };
        for (i, name) in inputs.iter().enumerate() {
            lines.push(compare(
                eq,
                "ω",
                name,
                &samples,
                |s| (generated(s).input[(1, i)], hand(s).input[i]),
                input_expl,
                move |s| {
                    let p = &s.p;
                    let gen = [p.d / (2.0 * p.r), -p.d / (2.0 * p.r), p.d / 2.0, -p.d / 2.0][i];
                    gen - hand(s).input[i]
                },
            ));
        }
    }

    // α row: eqs. 3.80 and 3.107.
    let eq = "3.80 / 3.107";
    lines.push(compare(
        eq,
        "α̇",
        "inertia M̄ ν̇",
        &samples,
        |s| (generated(s).inertia.row(2).dot(&s.nud.transpose()), eq_3_80(s).inertia.dot(&s.nud)),
        "",
        none,
    ));
    lines.push(compare(eq, "α̇", "velocity terms C̄ ν", &samples, |s| (generated(s).velocity[2], eq_3_80(s).velocity),
        "−½ dΔI/dα ω²: the centrifugal pitching moment when the vehicle turns (a planar model has ω = 0)",
        |s| -0.5 * yaw_inertia_slope(&s.p, s.q[3]) * s.nu[1] * s.nu[1]));
    lines.push(compare(
        eq,
        "α̇",
        "gravity Ḡ",
        &samples,
        |s| (generated(s).gravity[2], eq_3_80(s).gravity),
        "",
        none,
    ));
    for (i, name) in inputs.iter().enumerate() {
        lines.push(compare(eq, "α̇", name, &samples, |s| (generated(s).input[(2, i)], eq_3_80(s).input[i]),
            "−τ: the motors sit in the pendulum body, so each wheel torque's reaction pitches the body; eq. 3.80 \
             has no input (the reaction is lost, or assumed taken by a chassis that cannot pitch)",
            move |_| if i < 2 { -1.0 } else { 0.0 }));
    }
    lines
}

/// The report as text, one line per comparison, with a summary.
pub fn render(lines: &[Line]) -> String {
    let mut out = String::from(
        "Full WIP (links, rolling constraints, ν = (v, ω, α̇)) against the chapter's hand-derived equations\n\
         difference and residual are max relative |generated − chapter| and |… − explanation| over the samples\n\n",
    );
    for l in lines {
        let verdict = match l.verdict {
            Verdict::Agrees => "agrees".to_string(),
            Verdict::Explained => format!(
                "differs ({:.1e}); explained (residual {:.1e}): {}",
                l.difference, l.residual, l.explanation
            ),
            Verdict::Unexplained => format!(
                "DIFFERS ({:.1e}), NOT explained (residual {:.1e}): {}",
                l.difference, l.residual, l.explanation
            ),
        };
        out.push_str(&format!(
            "eq. {:<22} row {:<3} {:<20} {}\n",
            l.equation, l.row, l.term, verdict
        ));
    }
    let agree = lines.iter().filter(|l| l.verdict == Verdict::Agrees).count();
    let explained = lines.iter().filter(|l| l.verdict == Verdict::Explained).count();
    let unexplained = lines.len() - agree - explained;
    out.push_str(&format!(
        "\n{} comparisons: {agree} agree, {explained} differ with the difference explained, {unexplained} unexplained\n",
        lines.len()
    ));
    out
}
