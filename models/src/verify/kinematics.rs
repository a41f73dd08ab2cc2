//! Sect. 3.2: the mobile platform's constraints, null space, Lie brackets and velocity kinematics
//! (eqs. 3.1–3.22, Remark 3.1), each evaluated against the generated models.
//!
//! The independent side is [`FullWip`]'s `Constrained` implementation, whose A(q) the derive
//! builds from `#[rolling]` (the contact points' velocities, not the chapter's rows) and whose
//! S(q) it solves from A; re-parametrised by the wheel rates it is
//! `W(q) = S(q)[:, v, ω] · (S(q)[θ_r θ_l rows, v, ω])⁻¹`, the rates of every coordinate per unit
//! wheel rate. The chapter's q = (x_o, y_o, θ, θ_r, θ_l) is FullWip's q without α. The Lie
//! brackets use [`MobilePlatform`]'s generated S(q) and Ṡ(q, q̇) (solved by the derive from the
//! rows of eq. 3.5), since the chapter computes them on that S.
//!
//! Units: each hand formula is evaluated with lengths in metres and again in millimetres (r, d,
//! positions and speeds × 1000), the result converted back; see [`Units`].

use wip_runtime::nalgebra::{Matrix2, SMatrix, SVector, Vector2, Vector6};
use wip_runtime::Constrained;

use super::numeric::{rel, rel_all, Rng, SampleVector, EXACT, FD, STEP};
use super::report::{Row, Units};
use crate::{FullWip, MobilePlatform};

const SECTION: &str = "3.2";

/// One kinematic sample: a full WIP with random geometry and state, and the mobile platform with
/// the same wheel radius and track.
// pub (with the fields the tests read) for the tests in models/tests/suite/verify/kinematics.rs
#[doc(hidden)]
pub struct Sample {
    pub full: FullWip,
    platform: MobilePlatform,
    /// FullWip's q = (x, y, θ, α, θ_r, θ_l).
    pub q: Vector6<f64>,
    /// (v, ω) (m/s, rad/s).
    vw: Vector2<f64>,
    /// A rate vector that violates the constraints, for the unit test of the rows (SI).
    qd_free: SVector<f64, 5>,
}

// pub for the tests in models/tests/suite/verify/kinematics.rs
#[doc(hidden)]
pub fn samples(count: usize) -> Vec<Sample> {
    let mut rng = Rng::new(0x5eed_0032);
    (0..count)
        .map(|_| {
            let r = rng.uniform(0.05, 0.2);
            let d = rng.uniform(0.2, 0.6);
            let full = FullWip { r, d, ..FullWip::default() };
            let platform = MobilePlatform { r, d, ..MobilePlatform::default() };
            Sample {
                full,
                platform,
                q: rng.vector(-3.0, 3.0),
                vw: rng.vector(-2.0, 2.0),
                qd_free: rng.vector(-2.0, 2.0),
            }
        })
        .collect()
}

/// The platform's q = (x_o, y_o, θ, θ_r, θ_l) from FullWip's q.
fn platform_q(q: &Vector6<f64>) -> SVector<f64, 5> {
    SVector::<f64, 5>::new(q[0], q[1], q[2], q[4], q[5])
}

/// FullWip's rows in the platform's coordinate order (α dropped).
const ROWS: [usize; 5] = [0, 1, 2, 4, 5];

/// `W(q)`: generated rates of (x, y, θ, θ_r, θ_l) per unit wheel rate (5 × 2), from FullWip's
/// rolling-derived S(q).
// pub for the tests in models/tests/suite/verify/kinematics.rs
#[doc(hidden)]
pub fn wheel_rate_map(s: &Sample) -> SMatrix<f64, 5, 2> {
    let sf = s.full.null_space_basis(&s.q);
    let vw_cols = SMatrix::<f64, 6, 2>::from_fn(|i, j| sf[(i, j)]);
    let wheels = Matrix2::new(sf[(4, 0)], sf[(4, 1)], sf[(5, 0)], sf[(5, 1)]);
    let inv = wheels.try_inverse().expect("wheel rows of S are invertible for r, d > 0");
    let w = vw_cols * inv;
    SMatrix::from_fn(|i, j| w[(ROWS[i], j)])
}

/// Generated rates of (x, y, θ, θ_r, θ_l) per unit (v, ω) (5 × 2), from FullWip's S(q).
// pub for the tests in models/tests/suite/verify/kinematics.rs
#[doc(hidden)]
pub fn velocity_map(s: &Sample) -> SMatrix<f64, 5, 2> {
    let sf = s.full.null_space_basis(&s.q);
    SMatrix::from_fn(|i, j| sf[(ROWS[i], j)])
}

/// Eq. 3.5 as printed: `A(q)` rows (3.2), (3.3), (3.4), q = (x_o, y_o, θ, θ_r, θ_l); d is the
/// platform width (full track), r the wheel radius.
// pub for the tests in models/tests/suite/verify/kinematics.rs
#[doc(hidden)]
pub fn a_3_5(r: f64, d: f64, theta: f64) -> SMatrix<f64, 3, 5> {
    let (s, c) = theta.sin_cos();
    SMatrix::<f64, 3, 5>::from_row_slice(&[
        -s,
        c,
        0.0,
        0.0,
        0.0, //
        c,
        s,
        d / 2.0,
        -r,
        0.0, //
        c,
        s,
        -d / 2.0,
        0.0,
        -r,
    ])
}

/// Eqs. 3.8 and 3.19 (the same matrix): `S(q)`, columns s_1, s_2 per unit θ̇_r, θ̇_l.
// pub for the tests in models/tests/suite/verify/kinematics.rs
#[doc(hidden)]
pub fn s_3_8(r: f64, d: f64, theta: f64) -> SMatrix<f64, 5, 2> {
    let (s, c) = theta.sin_cos();
    SMatrix::<f64, 5, 2>::from_row_slice(&[
        r / 2.0 * c,
        r / 2.0 * c,
        r / 2.0 * s,
        r / 2.0 * s,
        r / d,
        -r / d,
        1.0,
        0.0,
        0.0,
        1.0,
    ])
}

/// Eq. 3.20 as printed: `[φ_r, φ_l] = [[1/r, 1/d], [1/r, −1/d]] [v, ω]`.
// pub for the tests in models/tests/suite/verify/kinematics.rs
#[doc(hidden)]
pub fn wheel_rates_3_20(r: f64, d: f64, vw: &Vector2<f64>) -> Vector2<f64> {
    Matrix2::new(1.0 / r, 1.0 / d, 1.0 / r, -1.0 / d) * vw
}

/// Eq. 3.20 corrected (the inverse of eq. 3.8's wheel rows): `[[1/r, d/(2r)], [1/r, −d/(2r)]]`.
fn wheel_rates_corrected(r: f64, d: f64, vw: &Vector2<f64>) -> Vector2<f64> {
    Matrix2::new(1.0 / r, d / (2.0 * r), 1.0 / r, -d / (2.0 * r)) * vw
}

/// Eq. 3.21 as printed (rows x, y, θ, φ_r, φ_l per unit v, ω); rows 1–3 are eq. 3.22.
fn map_3_21(r: f64, d: f64, theta: f64) -> SMatrix<f64, 5, 2> {
    let (s, c) = theta.sin_cos();
    SMatrix::<f64, 5, 2>::from_row_slice(&[
        c,
        0.0,
        s,
        0.0,
        0.0,
        1.0,
        1.0 / r,
        1.0 / d,
        1.0 / r,
        -1.0 / d,
    ])
}

/// Eq. 3.21 corrected: rows 4–5 with `d/(2r)`.
fn map_3_21_corrected(r: f64, d: f64, theta: f64) -> SMatrix<f64, 5, 2> {
    let mut m = map_3_21(r, d, theta);
    m[(3, 1)] = d / (2.0 * r);
    m[(4, 1)] = -d / (2.0 * r);
    m
}

/// The unit test: `eval(λ)` evaluates a hand formula with every length × λ and returns the
/// result converted back to SI; consistent when λ = 1 and λ = 1000 agree.
// pub for the tests in models/tests/suite/verify/kinematics.rs
#[doc(hidden)]
pub fn units<const R: usize, const C: usize>(eval: impl Fn(f64) -> SMatrix<f64, R, C>) -> Units {
    if rel_all(&eval(1.0), &eval(1000.0)) <= EXACT {
        Units::Consistent
    } else {
        Units::Inconsistent
    }
}

/// Largest relative |row · S_full| over the samples: the chapter's constraint rows (in the
/// platform's coordinates) against the generated null space.
// pub for the tests in models/tests/suite/verify/kinematics.rs
#[doc(hidden)]
pub fn rows_against_null_space<const K: usize>(
    samples: &[Sample],
    rows: impl Fn(&Sample) -> SMatrix<f64, K, 5>,
) -> f64 {
    samples
        .iter()
        .map(|s| {
            let a = rows(s);
            let w = wheel_rate_map(s);
            (a * w).amax() / (a.amax() * w.amax())
        })
        .fold(0.0, f64::max)
}

/// The unit test of constraint rows: `A q̇` for a rate vector that violates the constraints
/// (lengths and speeds × λ), converted back to m/s.
fn rows_units<const K: usize>(
    s: &Sample,
    rows: impl Fn(f64, f64, f64) -> SMatrix<f64, K, 5>,
) -> Units {
    let theta = s.q[2];
    units(|l| {
        let mut qd = s.qd_free;
        qd[0] *= l;
        qd[1] *= l;
        rows(s.full.r * l, s.full.d * l, theta) * qd / l
    })
}

/// Lie bracket `[a, b] = (∂b/∂q) a − (∂a/∂q) b` (eq. 3.10's definition) of two vector fields at q.
fn bracket(
    a: &dyn Fn(&SVector<f64, 5>) -> SVector<f64, 5>,
    b: &dyn Fn(&SVector<f64, 5>) -> SVector<f64, 5>,
    q: &SVector<f64, 5>,
) -> SVector<f64, 5> {
    let d = |f: &dyn Fn(&SVector<f64, 5>) -> SVector<f64, 5>, dir: &SVector<f64, 5>| {
        (f(&(q + dir * STEP)) - f(&(q - dir * STEP))) / (2.0 * STEP)
    };
    d(b, &a(q)) - d(a, &b(q))
}

/// Builds the rows of Sect. 3.2.
pub fn rows(count: usize) -> Vec<Row> {
    let samples = samples(count);
    let mut rows = Vec::new();
    let against_a = "FullWip's A(q), S(q) from #[rolling]";

    rows.push(Row::definition(
        SECTION,
        "3.1",
        "A(q) q̇ = 0, A ∈ R^{3×5}: the form of the constraints (MobilePlatform has NC = 3)",
    ));

    // 3.2: no lateral slip.
    let d32 = rows_against_null_space(&samples, |s| {
        SMatrix::<f64, 1, 5>::from_fn(|_, j| a_3_5(s.full.r, s.full.d, s.q[2])[(0, j)])
    });
    rows.push(
        Row::compared(
            SECTION,
            "3.2",
            "ẏ cos θ − ẋ sin θ = 0 (no lateral slip)",
            against_a,
            EXACT,
            d32,
            d32,
            "",
            "",
        )
        .with_units(rows_units(&samples[0], |r, d, t| {
            SMatrix::<f64, 1, 5>::from_fn(|_, j| a_3_5(r, d, t)[(0, j)])
        })),
    );
    for (item, row, claim) in [
        ("3.3", 1, "ẋ cos θ + ẏ sin θ + (d/2) θ̇ = r θ̇_r (right wheel rolls)"),
        ("3.4", 2, "ẋ cos θ + ẏ sin θ − (d/2) θ̇ = r θ̇_l (left wheel rolls)"),
    ] {
        let diff = rows_against_null_space(&samples, |s| {
            SMatrix::<f64, 1, 5>::from_fn(|_, j| a_3_5(s.full.r, s.full.d, s.q[2])[(row, j)])
        });
        // The same row with d read as half the track, to show which reading is right.
        let half = rows_against_null_space(&samples, |s| {
            SMatrix::<f64, 1, 5>::from_fn(|_, j| a_3_5(s.full.r, s.full.d / 2.0, s.q[2])[(row, j)])
        });
        rows.push(
            Row::compared(
                SECTION,
                item,
                claim,
                against_a,
                EXACT,
                diff,
                diff,
                format!(
                    "right with d the full track and the right wheel at −d/2 (to the right looking forward); \
                     read as half the track it would be off by {half:.1e}"
                ),
                "",
            )
            .with_units(rows_units(&samples[0], |r, d, t| {
                SMatrix::<f64, 1, 5>::from_fn(|_, j| a_3_5(r, d, t)[(row, j)])
            })),
        );
    }
    let d35 = rows_against_null_space(&samples, |s| a_3_5(s.full.r, s.full.d, s.q[2]));
    let rank35 = samples
        .iter()
        .map(|s| a_3_5(s.full.r, s.full.d, s.q[2]).singular_values().min())
        .fold(f64::INFINITY, f64::min);
    rows.push(
        Row::compared(
            SECTION,
            "3.5",
            "A(q) = [rows 3.2, 3.3, 3.4]",
            against_a,
            EXACT,
            d35,
            d35,
            format!("A S_generated = 0 and A has full rank 3 (smallest singular value ≥ {rank35:.2}), so its rows span the generated A's"),
            "",
        )
        .with_units(rows_units(&samples[0], a_3_5)),
    );

    // 3.6 and 3.8: the generated S of the platform (solved by the derive from the rows of 3.5)
    // against the chapter's A and S.
    let d36 = samples
        .iter()
        .map(|s| {
            let sp = s.platform.null_space_basis(&platform_q(&s.q));
            (a_3_5(s.full.r, s.full.d, s.q[2]) * sp).amax()
        })
        .fold(0.0, f64::max);
    rows.push(Row::compared(
        SECTION,
        "3.6",
        "Sᵀ(q) Aᵀ(q) = 0",
        "MobilePlatform's generated S(q) with the chapter's A (3.5)",
        EXACT,
        d36,
        d36,
        "",
        "",
    ));
    // 3.7: the platform's generated S (ν = wheel rates) is admissible for the rolling-derived
    // constraints of FullWip (α's column left out), with the identity in its wheel rows.
    let d37 = samples
        .iter()
        .map(|s| {
            let sp = s.platform.null_space_basis(&platform_q(&s.q));
            let embedded = SMatrix::<f64, 6, 2>::from_fn(|i, j| match i {
                3 => 0.0,
                0..=2 => sp[(i, j)],
                _ => sp[(i - 1, j)],
            });
            let a = s.full.constraint_matrix(&s.q);
            let wheels = SMatrix::<f64, 2, 2>::from_fn(|i, j| sp[(3 + i, j)]);
            ((a * embedded).amax() / (a.amax() * embedded.amax()))
                .max(rel_all(&wheels, &Matrix2::identity()))
        })
        .fold(0.0, f64::max);
    rows.push(Row::compared(
        SECTION,
        "3.7",
        "q̇ = S(q) ν with ν = (θ̇_r, θ̇_l)",
        "MobilePlatform's generated S(q) against FullWip's A(q) from #[rolling]; S's wheel rows the identity",
        EXACT,
        d37,
        d37,
        "",
        "",
    ));
    for (item, claim) in [
        ("3.8", "S(q) = [s_1 s_2] (r/2 cos θ, r/2 sin θ, ±r/d, e_r / e_l)"),
        ("3.19", "q̇ = S(q) (θ̇_r, θ̇_l), the same matrix as 3.8"),
    ] {
        let diff = samples
            .iter()
            .map(|s| {
                let chapter = s_3_8(s.full.r, s.full.d, s.q[2]);
                let platform = s.platform.null_space_basis(&platform_q(&s.q));
                rel_all(&wheel_rate_map(s), &chapter).max(rel_all(&platform, &chapter))
            })
            .fold(0.0, f64::max);
        let finding = if item == "3.19" {
            "typo only: the left-hand side's last entry is printed θ_l for θ̇_l".to_string()
        } else {
            "both FullWip's S (from #[rolling]) and MobilePlatform's (solved from 3.5's rows) give it; the \
             ±r/d row needs d = full track"
                .to_string()
        };
        let s0 = &samples[0];
        rows.push(
            Row::compared(SECTION, item, claim, against_a, EXACT, diff, diff, finding, "")
                .with_units(units(|l| {
                    // S per unit wheel rate: rows x, y in m per rad.
                    let mut m = s_3_8(s0.full.r * l, s0.full.d * l, s0.q[2]);
                    for j in 0..2 {
                        m[(0, j)] /= l;
                        m[(1, j)] /= l;
                    }
                    m
                })),
        );
    }
    rows.push(Row::definition(SECTION, "3.9", "Δ = span{s_1, s_2}"));

    // Lie brackets on the platform's generated S.
    let mut d310 = 0.0f64;
    let mut d311 = 0.0f64;
    let mut involutive = 0.0f64;
    let mut rank4 = f64::INFINITY;
    let mut closure_dim = 0usize;
    let mut level = 0.0f64;
    for s in &samples {
        let (r, d) = (s.full.r, s.full.d);
        let p = &s.platform;
        let q = platform_q(&s.q);
        let col = |j: usize| {
            move |q: &SVector<f64, 5>| -> SVector<f64, 5> { p.null_space_basis(q).column(j).into() }
        };
        let s1 = col(0);
        let s2 = col(1);
        // s_3 with the first derivatives exact, from Ṡ(q, u) = Σ_j ∂S/∂q_j u_j.
        let s3 = |q: &SVector<f64, 5>| -> SVector<f64, 5> {
            let a: SVector<f64, 5> = p.null_space_basis_rate(q, &s1(q)).column(1).into();
            let b: SVector<f64, 5> = p.null_space_basis_rate(q, &s2(q)).column(0).into();
            a - b
        };
        let (sn, cs) = q[2].sin_cos();
        let chapter_s3 = SVector::<f64, 5>::new(-r * r / d * sn, r * r / d * cs, 0.0, 0.0, 0.0);
        d310 = d310.max(rel_all(&s3(&q), &chapter_s3));
        let s4 = bracket(&s1, &s3, &q);
        let chapter_s4 = SVector::<f64, 5>::new(
            -r.powi(3) / (d * d) * cs,
            -r.powi(3) / (d * d) * sn,
            0.0,
            0.0,
            0.0,
        );
        d311 = d311.max(rel_all(&s4, &chapter_s4));
        let span = SMatrix::<f64, 5, 4>::from_columns(&[s1(&q), s2(&q), s3(&q), s4]);
        let sv = span.singular_values();
        rank4 = rank4.min(sv.min() / sv.max());
        closure_dim = closure_dim.max(sv.iter().filter(|x| **x > 1e-6 * sv.max()).count());
        // The holonomic constraint of 3.14, h = θ − r/d (θ_r − θ_l), is constant along all of Δ*.
        let grad_h = SMatrix::<f64, 1, 5>::from_row_slice(&[0.0, 0.0, 1.0, -r / d, r / d]);
        level = level.max((grad_h * span).amax() / span.amax());
        let s4f = |q: &SVector<f64, 5>| bracket(&s1, &s3, q);
        for v in [
            bracket(&s1, &s4f, &q),
            bracket(&s2, &s3, &q),
            bracket(&s2, &s4f, &q),
            bracket(&s3, &s4f, &q),
        ] {
            // Distance of the bracket from span{s_1..s_4}, relative to its size (zero brackets count as in).
            let svd = span.svd(true, false);
            let u = svd.u.expect("u requested");
            let inside = u * (u.transpose() * v);
            involutive = involutive.max((v - inside).norm() / v.norm().max(r.powi(4) / d.powi(3)));
        }
    }
    rows.push(Row::compared(
        SECTION,
        "3.10",
        "s_3 = [s_1, s_2] = (−r²/d sin θ, r²/d cos θ, 0, 0, 0), not in Δ",
        "the bracket of MobilePlatform's generated S columns (∂S/∂q from the generated Ṡ)",
        EXACT,
        d310,
        d310,
        "",
        "",
    ));
    rows.push(Row::compared(
        SECTION,
        "3.11",
        "s_4 = [s_1, s_3] = (−r³/d² cos θ, −r³/d² sin θ, 0, 0, 0)",
        "the bracket of the generated s_1 and s_3 (central difference for ∂s_3/∂q)",
        FD,
        d311,
        d311,
        "",
        "",
    ));
    rows.push(Row::compared(
        SECTION,
        "3.11 (text)",
        "s_1..s_4 linearly independent, span{s_1..s_4} involutive",
        "rank of [s_1 s_2 s_3 s_4] and the brackets [s_1,s_4], [s_2,s_3], [s_2,s_4], [s_3,s_4] projected on it",
        FD,
        involutive + if rank4 > 1e-6 { 0.0 } else { 1.0 },
        involutive,
        format!("smallest/largest singular value of [s_1..s_4] ≥ {rank4:.1e}"),
        "",
    ));
    type Platform = MobilePlatform;
    let holonomic = <Platform as Constrained<5, 2, 3, 2>>::HOLONOMIC;
    rows.push(Row::compared(
        SECTION,
        "Remark 3.1",
        "k = 5 − dim Δ* constraints are holonomic, the rest nonholonomic",
        "dim Δ* from the rank of the generated brackets; the derive's HOLONOMIC; θ − r/d (θ_r − θ_l) constant along Δ*",
        EXACT,
        (5 - closure_dim).abs_diff(holonomic) as f64 + level,
        (5 - closure_dim).abs_diff(holonomic) as f64 + level,
        format!(
            "the platform: numerically dim Δ* = {closure_dim}, so k = {}; the derive finds {holonomic} holonomic \
             constraint(s), and 3.14's θ − r/d (θ_r − θ_l) is constant along every field of Δ* (to {level:.1e})",
            5 - closure_dim
        ),
        "",
    ));
    rows.push(Row::compared(
        SECTION,
        "3.12",
        "Δ* = span{s_1, s_2, s_3, s_4}, so 2 nonholonomic and 1 holonomic constraint",
        "the derive's CLOSURE_DIMENSION, HOLONOMIC, NONHOLONOMIC for MobilePlatform, and the rank of the brackets",
        0.0,
        (<MobilePlatform as Constrained<5, 2, 3, 2>>::CLOSURE_DIMENSION.abs_diff(4)
            + closure_dim.abs_diff(4)
            + <MobilePlatform as Constrained<5, 2, 3, 2>>::HOLONOMIC.abs_diff(1)
            + <MobilePlatform as Constrained<5, 2, 3, 2>>::NONHOLONOMIC.abs_diff(2)) as f64,
        0.0,
        "",
        "",
    ));

    // 3.13–3.18: the holonomic and the two remaining nonholonomic constraints.
    let row313 =
        |r: f64, d: f64, _t: f64| SMatrix::<f64, 1, 5>::from_row_slice(&[0.0, 0.0, d, -r, r]);
    let d313 = rows_against_null_space(&samples, |s| row313(s.full.r, s.full.d, 0.0));
    rows.push(
        Row::compared(
            SECTION,
            "3.13",
            "d θ̇ = r (θ̇_r − θ̇_l), from 3.4 − 3.3",
            against_a,
            EXACT,
            d313,
            d313,
            "",
            "",
        )
        .with_units(rows_units(&samples[0], row313)),
    );
    let row314 = |r: f64, d: f64, _t: f64| {
        SMatrix::<f64, 1, 5>::from_row_slice(&[0.0, 0.0, 1.0, -r / d, r / d])
    };
    let d314 = rows_against_null_space(&samples, |s| row314(s.full.r, s.full.d, 0.0));
    rows.push(Row::compared(
        SECTION,
        "3.14",
        "θ = r/d (θ_r − θ_l) (holonomic; integrated from 3.13)",
        "the gradient of θ − r/d (θ_r − θ_l) against FullWip's S(q), and the derive's integrated constraint",
        EXACT,
        d314,
        d314,
        "the text's initial condition reads \"θ(0) = θ_l(0) = θ_l(0)\" (one of them should be θ_r(0)); \
         with θ(0) = θ_r(0) = θ_l(0) = 0 the constant is zero",
        "",
    ));
    let row315 = |_r: f64, _d: f64, t: f64| {
        let (s, c) = f64::sin_cos(t);
        SMatrix::<f64, 1, 5>::from_row_slice(&[s, -c, 0.0, 0.0, 0.0])
    };
    let d315 = rows_against_null_space(&samples, |s| row315(0.0, 0.0, s.q[2]));
    rows.push(
        Row::compared(
            SECTION,
            "3.15",
            "ẋ_o sin θ − ẏ_o cos θ = 0 (= −(3.2))",
            against_a,
            EXACT,
            d315,
            d315,
            "",
            "",
        )
        .with_units(rows_units(&samples[0], row315)),
    );
    let row316 = |r: f64, _d: f64, t: f64| {
        let (s, c) = f64::sin_cos(t);
        SMatrix::<f64, 1, 5>::from_row_slice(&[c, s, 0.0, -r / 2.0, -r / 2.0])
    };
    let d316 = rows_against_null_space(&samples, |s| row316(s.full.r, 0.0, s.q[2]));
    rows.push(
        Row::compared(
            SECTION,
            "3.16",
            "ẋ_o cos θ + ẏ_o sin θ = r/2 (θ̇_r + θ̇_l), from 3.3 + 3.4",
            against_a,
            EXACT,
            d316,
            d316,
            "the text says \"adding Eq. (3.3) from Eq. (3.4)\"; adding is right",
            "",
        )
        .with_units(rows_units(&samples[0], row316)),
    );
    let d317 = rows_against_null_space(&samples, |s| {
        let a = row315(0.0, 0.0, s.q[2]);
        let b = row316(s.full.r, 0.0, s.q[2]);
        SMatrix::<f64, 2, 5>::from_fn(|i, j| if i == 0 { a[(0, j)] } else { b[(0, j)] })
    });
    rows.push(Row::compared(
        SECTION,
        "3.17",
        "A(q) q̇ = 0 with the rows 3.15, 3.16",
        against_a,
        EXACT,
        d317,
        d317,
        "true, but with q of 3.18 still holding θ this A is 2 × 5 and its null space is 3-dimensional: it \
         describes the platform only together with 3.14 (the chapter reuses the name A(q) of 3.5)",
        "",
    ));
    rows.push(Row::definition(SECTION, "3.18", "q = (x_o, y_o, θ, θ_r, θ_l)"));

    // 3.20–3.22: velocity kinematics in (v, ω).
    let d320 = samples
        .iter()
        .map(|s| {
            let vm = velocity_map(s);
            let generated =
                Vector2::new(vm.row(3).dot(&s.vw.transpose()), vm.row(4).dot(&s.vw.transpose()));
            rel_all(&generated, &wheel_rates_3_20(s.full.r, s.full.d, &s.vw))
        })
        .fold(0.0, f64::max);
    let r320 = samples
        .iter()
        .map(|s| {
            let vm = velocity_map(s);
            let generated =
                Vector2::new(vm.row(3).dot(&s.vw.transpose()), vm.row(4).dot(&s.vw.transpose()));
            rel_all(&generated, &wheel_rates_corrected(s.full.r, s.full.d, &s.vw))
        })
        .fold(0.0, f64::max);
    let s0 = &samples[0];
    let u320 = units(|l| {
        wheel_rates_3_20(s0.full.r * l, s0.full.d * l, &Vector2::new(s0.vw[0] * l, s0.vw[1]))
    });
    let u320c = units(|l| {
        wheel_rates_corrected(s0.full.r * l, s0.full.d * l, &Vector2::new(s0.vw[0] * l, s0.vw[1]))
    });
    rows.push(
        Row::compared(
            SECTION,
            "3.20",
            "(φ̇_r, φ̇_l) = [[1/r, 1/d], [1/r, −1/d]] (v, ω): wheel rates from (v, ω)",
            "FullWip's S(q) rows θ_r, θ_l per unit (v, ω)",
            EXACT,
            d320,
            r320,
            format!(
                "the ω column: 1/d should be d/(2r) (corrected: φ̇_r,l = v/r ± d ω/(2r), the inverse of 3.8's wheel rows); \
                 1/d · ω has units rad/(m·s), not rad/s (corrected form: units {})",
                if u320c == Units::Consistent { "ok" } else { "inconsistent" }
            ),
            "3.20",
        )
        .with_units(u320),
    );
    let mut d321a = 0.0f64;
    let mut d321b = 0.0f64;
    let mut r321b = 0.0f64;
    let mut step = 0.0f64;
    for s in &samples {
        let (r, d, t) = (s.full.r, s.full.d, s.q[2]);
        let generated = velocity_map(s);
        let chapter = map_3_21(r, d, t);
        let top = |m: &SMatrix<f64, 5, 2>| SMatrix::<f64, 3, 2>::from_fn(|i, j| m[(i, j)]);
        let bottom = |m: &SMatrix<f64, 5, 2>| SMatrix::<f64, 2, 2>::from_fn(|i, j| m[(3 + i, j)]);
        d321a = d321a.max(rel_all(&top(&generated), &top(&chapter)));
        d321b = d321b.max(rel_all(&bottom(&generated), &bottom(&chapter)));
        r321b = r321b.max(rel_all(&bottom(&generated), &bottom(&map_3_21_corrected(r, d, t))));
        // The chapter's own step: 3.20 substituted into 3.19 (S of 3.8 times 3.20's matrix).
        let substituted = s_3_8(r, d, t) * Matrix2::new(1.0 / r, 1.0 / d, 1.0 / r, -1.0 / d);
        step = step.max(rel(substituted[(2, 1)], chapter[(2, 1)]));
    }
    rows.push(
        Row::compared(
            SECTION,
            "3.21 (ẋ, ẏ, θ̇)",
            "ẋ_o = v cos θ, ẏ_o = v sin θ, θ̇ = ω",
            "FullWip's S(q) rows x, y, θ per unit (v, ω)",
            EXACT,
            d321a,
            d321a,
            format!(
                "right, but it does not follow from the chapter's own step \"substituting (3.20) into (3.19)\": \
                 that gives θ̇ = 2rω/d² (off by {step:.1e}); it follows from the corrected 3.20"
            ),
            "",
        )
        .with_units(units(|l| {
            // ẋ, ẏ per unit v and θ̇ per unit ω are dimensionless.
            let m = map_3_21(s0.full.r * l, s0.full.d * l, s0.q[2]);
            SMatrix::<f64, 3, 2>::from_fn(|i, j| m[(i, j)])
        })),
    );
    rows.push(
        Row::compared(
            SECTION,
            "3.21 (φ̇_r, φ̇_l)",
            "φ̇_r,l = v/r ± ω/d",
            "FullWip's S(q) rows θ_r, θ_l per unit (v, ω)",
            EXACT,
            d321b,
            r321b,
            "carries 3.20's error: ±1/d should be ±d/(2r)",
            "3.20",
        )
        .with_units(units(|l| {
            let m = map_3_21(s0.full.r * l, s0.full.d * l, s0.q[2]);
            // Rates per unit (v, ω): the v column is (rad/s)/(m/s), × l converts back.
            SMatrix::<f64, 2, 2>::from_fn(|i, j| m[(3 + i, j)] * if j == 0 { l } else { 1.0 })
        })),
    );
    rows.push(Row::compared(
        SECTION,
        "3.22",
        "(ẋ_c, ẏ_c, θ̇) = [[cos θ, 0], [sin θ, 0], [0, 1]] (v, ω)",
        "FullWip's S(q) rows x, y, θ",
        EXACT,
        d321a,
        d321a,
        "right with (x_c, y_c) the axle centre (the chapter's (x_o, y_o); the subscript changes without comment)",
        "",
    ));
    rows
}
