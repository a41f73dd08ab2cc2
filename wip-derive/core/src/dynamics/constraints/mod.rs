//! Velocity constraints (chapter Sect. 3.2), one stage per file: the rows of A(q) and the
//! position constraints φ(q) among them (`rows`), the null-space basis S(q) (eqs. 3.6–3.8) and
//! Ṡ (`null_space`), the Lie brackets of S's columns, the involutive closure Δ* and the integrated
//! holonomic constraints (Remark 3.1, eqs. 3.9–3.14, `closure`), and the reduced dynamics
//! M̄ = SᵀMS, C̄ = Sᵀ(MṠ + CS), Ḡ = SᵀG (`reduce`); B̄ = SᵀB from the input matrix of
//! [`super::inputs`].
//!
//! Ranks (of A, of the distribution) are generic ranks, computed numerically at a few seeded
//! random configurations and parameter values: a rank that holds at random points holds almost
//! everywhere, and that is what "linearly independent" means for rows of functions. Every symbolic
//! result that can be checked exactly (A S = 0, the integrated holonomic constraints) is.

use proc_macro2::Span;

mod closure;

pub use closure::ClosureStop;
mod null_space;
mod reduce;
mod rows;

use super::kinematics::Kinematics;
use crate::model::{Model, Parameter};
use crate::sym::eval::Env;
use crate::sym::{Atom, Poly, Rational, Sym};
/// A constraint problem the user must fix: a message and where.
#[derive(Debug)]
pub struct ConstraintError {
    /// Where to point.
    pub span: Span,
    /// What is wrong and what to write instead.
    pub message: String,
}

/// One vector field of the distribution, with how it was obtained.
#[derive(Clone, Debug)]
pub struct Field {
    /// Label, `s1`, `s2`, … in the chapter's numbering.
    pub label: String,
    /// `None` for a column of S, `Some((i, j))` for `[s_i, s_j]` (0-based labels' indices).
    pub bracket_of: Option<(usize, usize)>,
    /// Its n components.
    pub components: Vec<Poly>,
}

/// A holonomic constraint found by integrating a constant combination of A's rows.
#[derive(Clone, Debug)]
pub struct Holonomic {
    /// The exact one-form ω = Σ_j ω_j dq_j (constant coefficients).
    pub form: Vec<Poly>,
    /// Index of the coordinate solved for.
    pub solved_for: usize,
    /// `q_solved = Σ_j coefficient_j q_j` (other coordinates).
    pub solution: Poly,
}

/// Everything derived from the constraints.
#[derive(Debug)]
pub struct ConstrainedDynamics {
    /// A(q), independent rows only (m × n).
    pub constraint_matrix: Vec<Vec<Poly>>,
    /// For each row of A, the declaration it came from (index into `Model::constraints.rows`).
    pub row_origin: Vec<usize>,
    /// S(q), n × k.
    pub null_space: Vec<Vec<Poly>>,
    /// Ṡ(q, q̇), n × k.
    pub null_space_rate: Vec<Vec<Poly>>,
    /// H with ν = H q̇ (k × n), when the velocities were given by definition.
    pub velocity_map: Option<Vec<Vec<Poly>>>,
    /// The distribution's generators: S's columns, then every bracket that raised the rank.
    pub fields: Vec<Field>,
    /// dim Δ*.
    pub closure_dimension: usize,
    /// Number of holonomic constraints, n − dim Δ*.
    pub holonomic: usize,
    /// Number of nonholonomic constraints, m − holonomic.
    pub nonholonomic: usize,
    /// The holonomic constraints integrated in closed form (may be fewer than `holonomic`).
    pub integrated: Vec<Holonomic>,
    /// Why the closure computation stopped.
    pub closure_stop: ClosureStop,
    /// M̄, C̄ and Ḡ expanded, when the Lagrangian closed forms were derived; otherwise the
    /// emitted reduced functions compose the unreduced ones with S and Ṡ numerically.
    pub reduced: Option<ReducedDynamics>,
    /// B̄ = SᵀB, k × nu.
    pub reduced_input_matrix: Vec<Vec<Poly>>,
    /// det [A; H] when it depends on the configuration: S(q) divides by it and is singular
    /// where it vanishes. `None` when S(q) is polynomial in the state (divides by parameters
    /// only) or given by the user.
    pub singular_where: Option<Poly>,
    /// The rows that state a position φ(q) = 0 (each one's gradient is a row of A), for drift
    /// control: the reduced dynamics keep φ̇ = 0, φ itself drifts with the integrator.
    pub positions: Vec<PositionConstraint>,
}

/// One position-level constraint φ_i(q) = 0.
#[derive(Clone, Debug)]
pub struct PositionConstraint {
    /// φ_i(q).
    pub residual: Poly,
    /// ∂φ_i/∂q_j, j = 0..n.
    pub gradient: Vec<Poly>,
    /// What it holds, for the generated `POSITION_CONSTRAINTS`.
    pub description: String,
    /// Its row of A(q) (the gradient's).
    pub row: usize,
}

/// The expanded M and C, from which the reduced dynamics are derived in closed form.
pub type ExpandedForms<'a> = (&'a [Vec<Poly>], &'a [Vec<Poly>]);

/// The reduced dynamics in closed form (ν as velocity atoms n..n+k).
#[derive(Debug)]
pub struct ReducedDynamics {
    /// M̄ = SᵀMS, k × k.
    pub mass_matrix: Vec<Vec<Poly>>,
    /// C̄(q, ν) = Sᵀ(MṠ + CS) with q̇ = Sν, k × k.
    pub coriolis_matrix: Vec<Vec<Poly>>,
    /// C̄ν.
    pub coriolis_vector: Vec<Poly>,
    /// Ḡ = SᵀG.
    pub gravity: Vec<Poly>,
}

/// Deterministic sample points: parameters in [0.5, 2), coordinates in [−2, 2).
struct Samples {
    points: Vec<(Vec<f64>, Vec<f64>)>,
}

impl Samples {
    fn new(np: usize, n: usize) -> Samples {
        // The workspace's one generator, fixed seed: the same points, so the same ranks, on
        // every build.
        let mut rng = wip_rng::Rng::new(0x2545_f491_4f6c_dd1d);
        let mut next = || rng.unit();
        let points = (0..3)
            .map(|_| {
                let p = (0..np).map(|_| 0.5 + 1.5 * next()).collect();
                let q = (0..n).map(|_| -2.0 + 4.0 * next()).collect();
                (p, q)
            })
            .collect();
        Samples { points }
    }
}

/// Numeric rank of a row set with a relative tolerance.
pub(crate) fn rank(rows: &[Vec<f64>]) -> usize {
    let mut m: Vec<Vec<f64>> = rows.to_vec();
    let cols = m.first().map_or(0, Vec::len);
    let scale = m.iter().flatten().fold(0.0f64, |a, x| a.max(x.abs())).max(1e-300);
    let tol = 1e-9 * scale;
    let mut r = 0;
    for c in 0..cols {
        let Some(p) = (r..m.len()).max_by(|&a, &b| m[a][c].abs().total_cmp(&m[b][c].abs())) else {
            break;
        };
        if m[p][c].abs() <= tol {
            continue;
        }
        m.swap(r, p);
        for i in 0..m.len() {
            if i != r {
                let f = m[i][c] / m[r][c];
                for k in c..cols {
                    m[i][k] -= f * m[r][k];
                }
            }
        }
        r += 1;
        if r == m.len() {
            break;
        }
    }
    r
}

/// Generic rank: the largest rank over the samples.
fn generic_rank(sym: &Sym, vectors: &[Vec<Poly>], samples: &Samples) -> usize {
    samples
        .points
        .iter()
        .map(|(p, q)| {
            let env = Env { params: p, q, qd: &[] };
            let rows: Vec<Vec<f64>> =
                vectors.iter().map(|v| v.iter().map(|x| sym.eval(x, &env)).collect()).collect();
            rank(&rows)
        })
        .max()
        .unwrap_or(0)
}
fn mat_mul(sym: &mut Sym, a: &[Vec<Poly>], b: &[Vec<Poly>]) -> Vec<Vec<Poly>> {
    let (r, inner, c) = (a.len(), b.len(), b.first().map_or(0, Vec::len));
    let mut out = vec![vec![Poly::zero(); c]; r];
    for i in 0..r {
        for j in 0..c {
            let mut s = Poly::zero();
            for k in 0..inner {
                if a[i][k].is_zero() || b[k][j].is_zero() {
                    continue;
                }
                let t = sym.mul(&a[i][k], &b[k][j]);
                s = sym.add(&s, &t);
            }
            out[i][j] = s;
        }
    }
    out
}

fn transpose(a: &[Vec<Poly>]) -> Vec<Vec<Poly>> {
    let c = a.first().map_or(0, Vec::len);
    (0..c).map(|j| a.iter().map(|row| row[j].clone()).collect()).collect()
}
/// Replaces every velocity atom q̇_j (j < n) by `map[j]`.
pub fn substitute_velocities(sym: &mut Sym, p: &Poly, n: usize, map: &[Poly]) -> Poly {
    let mut acc = Poly::zero();
    for (m, c) in p.terms().to_vec() {
        let mut rest = Vec::new();
        let mut factor = Poly::constant(c);
        for &(a, e) in &m {
            match sym.atom(a).atom {
                Atom::Vel(j) if j < n => {
                    for _ in 0..e {
                        factor = sym.mul(&factor, &map[j]);
                    }
                }
                _ => rest.push((a, e)),
            }
        }
        let t = sym.mul_term(&factor, &rest, Rational::ONE);
        acc = sym.add(&acc, &t);
    }
    acc
}
fn is_parameter_monomial(sym: &Sym, p: &Poly) -> bool {
    match p.terms() {
        [(m, _)] => m.iter().all(|&(a, _)| matches!(sym.atom(a).atom, Atom::Param(_) | Atom::Pi)),
        _ => false,
    }
}

/// An invariant that check guarantees was broken: a bug in wip-derive, not in the model.
fn internal(what: &str) -> ConstraintError {
    ConstraintError {
        span: Span::call_site(),
        message: format!("internal error in wip-derive: {what}"),
    }
}

/// Derives the constrained quantities. `m`, `c_matrix` (C(q, q̇) with velocity atoms) and `g`
/// are the full model's.
pub fn derive_constraints(
    sym: &mut Sym,
    model: &Model,
    kin: &Kinematics,
    lagrangian: Option<ExpandedForms<'_>>,
    g: &[Poly],
    input_matrix: &[Vec<Poly>],
) -> Result<Option<ConstrainedDynamics>, ConstraintError> {
    let cons = &model.constraints;
    let n = model.coordinates.len();
    if cons.rows.is_empty() {
        return Ok(None);
    }
    let samples = Samples::new(model.parameters.len(), n);
    let names_p: Vec<String> = model.parameters.iter().map(Parameter::display_name).collect();
    let names_q: Vec<String> = model.coordinates.iter().map(|c| c.ident.to_string()).collect();
    let names = crate::sym::print::Names { params: &names_p, coords: &names_q, values: &[] };

    let rows::Rows { rows, origin, positions } = rows::assemble(sym, model, kin, &samples)?;
    let mrows = rows.len();
    let k = n - mrows;
    if cons.velocities.len() != k {
        let span = cons
            .velocities
            .first()
            .map_or(cons.span.unwrap_or_else(Span::call_site), |v| v.ident.span());
        return Err(ConstraintError {
            span,
            message: format!(
                "{} independent constraints on {n} coordinates leave {k} independent velocities, but \
                 `velocities(...)` names {}: name exactly {k}",
                mrows,
                cons.velocities.len()
            ),
        });
    }

    let solved = null_space::solve(sym, model, &rows, &samples, &names)?;
    let null_space_rate = null_space::rate(sym, &rows, &solved);
    let null_space::NullSpace { basis: null_space, velocity_map, singular_where, .. } = solved;
    let closure::Closure { fields, dimension: dim, stop: closure_stop } =
        closure::involutive_closure(sym, &null_space, &samples);
    let holonomic = n - dim;
    let nonholonomic = mrows - holonomic;

    // Integrated holonomic constraints: constant combinations λᵀA annihilating Δ*.
    let integrated = closure::integrate_holonomic(sym, &rows, &fields, holonomic, &samples);

    let reduced = lagrangian
        .map(|(m, c_matrix)| reduce::reduce(sym, &null_space, &null_space_rate, m, c_matrix, g));
    let st = transpose(&null_space);
    let reduced_input_matrix = if input_matrix.first().is_some_and(|r| !r.is_empty()) {
        mat_mul(sym, &st, input_matrix)
    } else {
        vec![Vec::new(); k]
    };
    Ok(Some(ConstrainedDynamics {
        constraint_matrix: rows,
        row_origin: origin,
        null_space,
        null_space_rate,
        velocity_map,
        fields,
        closure_dimension: dim,
        holonomic,
        nonholonomic,
        integrated,
        closure_stop,
        reduced,
        reduced_input_matrix,
        singular_where,
        positions,
    }))
}
