//! Velocity constraints (chapter Sect. 3.2): A(q), the null-space basis S(q) (eqs. 3.6–3.8) and
//! Ṡ, the Lie brackets of S's columns and the involutive closure Δ* (Remark 3.1, eqs. 3.9–3.14),
//! the input matrix B(q), and the reduced dynamics M̄ = SᵀMS, C̄ = Sᵀ(MṠ + CS), Ḡ = SᵀG, B̄ = SᵀB.
//!
//! Ranks (of A, of the distribution) are generic ranks, computed numerically at a few seeded
//! random configurations and parameter values: a rank that holds at random points holds almost
//! everywhere, and that is what "linearly independent" means for rows of functions. Every symbolic
//! result that can be checked exactly (A S = 0, the integrated holonomic constraints) is.

use std::collections::HashMap;

use proc_macro2::Span;

use super::kinematics::Kinematics;
use crate::model::{ConstraintRow, Model, Parameter};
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
    pub closure_stop: &'static str,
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
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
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

/// Determinants of square minors of `k`, by Laplace expansion along the first remaining row,
/// memoised on (rows, columns) bit masks.
struct Minors<'a> {
    k: &'a [Vec<Poly>],
    memo: HashMap<(u64, u64), Poly>,
}

impl Minors<'_> {
    fn det(&mut self, sym: &mut Sym, rows: u64, cols: u64) -> Poly {
        if rows == 0 {
            return Poly::one();
        }
        if let Some(p) = self.memo.get(&(rows, cols)) {
            return p.clone();
        }
        let r = rows.trailing_zeros() as usize;
        let rest = rows & !(1 << r);
        let mut acc = Poly::zero();
        let mut sign = true;
        for c in 0..64 {
            if cols & (1 << c) == 0 {
                continue;
            }
            let e = &self.k[r][c];
            if !e.is_zero() {
                let e = e.clone();
                let minor = self.det(sym, rest, cols & !(1 << c));
                let t = sym.mul(&e, &minor);
                acc = if sign { sym.add(&acc, &t) } else { sym.sub(&acc, &t) };
            }
            sign = !sign;
        }
        self.memo.insert((rows, cols), acc.clone());
        acc
    }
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

/// Lie bracket `[f, g] = (∂g/∂q) f − (∂f/∂q) g` (chapter eq. 3.10).
fn bracket(sym: &mut Sym, f: &[Poly], g: &[Poly]) -> Vec<Poly> {
    let n = f.len();
    (0..n)
        .map(|a| {
            let mut s = Poly::zero();
            for j in 0..n {
                if !f[j].is_zero() {
                    let d = sym.diff(&g[a], j);
                    let t = sym.mul(&d, &f[j]);
                    s = sym.add(&s, &t);
                }
                if !g[j].is_zero() {
                    let d = sym.diff(&f[a], j);
                    let t = sym.mul(&d, &g[j]);
                    s = sym.sub(&s, &t);
                }
            }
            s
        })
        .collect()
}

fn is_parameter_monomial(sym: &Sym, p: &Poly) -> bool {
    match p.terms() {
        [(m, _)] => m.iter().all(|&(a, _)| matches!(sym.atom(a).atom, Atom::Param(_) | Atom::Pi)),
        _ => false,
    }
}

/// Rows of a rolling wheel: longitudinal (rolling) then lateral (no side slip), each `f · v_c`
/// with `v_c = v + ω × (−ρ ẑ)` the contact point's velocity in the world frame, `a` the axle and
/// `f = a × ẑ` the wheel's forward direction.
fn rolling_rows(
    sym: &mut Sym,
    kin: &Kinematics,
    link: usize,
    radius: &Poly,
    axle: usize,
    n: usize,
) -> Result<Vec<Vec<Poly>>, String> {
    let r = kin.world[link].r.clone();
    let a: Vec<Poly> = (0..3).map(|i| r[i][axle].clone()).collect();
    if !a[2].is_zero() {
        return Err(
            "the wheel's axle is not horizontal: rolling on the ground plane z = 0 needs the \
                    axle (the wheel frame's `axle` axis) to stay horizontal, so that the contact \
                    point is the one straight below the centre (a leaning wheel's contact point \
                    moves around its rim, which is not supported)"
                .into(),
        );
    }
    let mut long = Vec::with_capacity(n);
    let mut lat = Vec::with_capacity(n);
    let mut vertical = Vec::with_capacity(n);
    for j in 0..n {
        let col = kin.jacobian_column(sym, link, j);
        let mut w = vec![Poly::zero(); 3];
        let mut v = vec![Poly::zero(); 3];
        for i in 0..3 {
            for k in 0..3 {
                if r[i][k].is_zero() {
                    continue;
                }
                let t = sym.mul(&r[i][k], &col[k]);
                w[i] = sym.add(&w[i], &t);
                let t = sym.mul(&r[i][k], &col[3 + k]);
                v[i] = sym.add(&v[i], &t);
            }
        }
        // The contact point, ρ below the centre, moves with v_c + ω × (−ρ ẑ)
        // = (v_x − ρ ω_y, v_y + ρ ω_x, v_z).
        let rwy = sym.mul(radius, &w[1]);
        let rwx = sym.mul(radius, &w[0]);
        let cx = sym.sub(&v[0], &rwy);
        let cy = sym.add(&v[1], &rwx);
        // f = a × ẑ = (a_y, −a_x, 0)
        let t1 = sym.mul(&a[1], &cx);
        let t2 = sym.mul(&a[0], &cy);
        long.push(sym.sub(&t1, &t2));
        let t1 = sym.mul(&a[0], &cx);
        let t2 = sym.mul(&a[1], &cy);
        lat.push(sym.add(&t1, &t2));
        vertical.push(v[2].clone());
    }
    // A centre that can move vertically (a wheel on a leg) stays on the ground by the contact's
    // vertical row, v_z = 0: holonomic, the centre's height is the radius. A row that is zero
    // for every coordinate (the lateral one of a planar model) restricts nothing.
    Ok([long, lat, vertical].into_iter().filter(|row| row.iter().any(|p| !p.is_zero())).collect())
}

/// World position of a body point: p + R point.
fn point_position(sym: &mut Sym, kin: &Kinematics, link: usize, point: &[Poly; 3]) -> [Poly; 3] {
    let world = kin.world[link].clone();
    [0, 1, 2].map(|i| {
        let mut s = world.p[i].clone();
        for k in 0..3 {
            if !world.r[i][k].is_zero() && !point[k].is_zero() {
                let t = sym.mul(&world.r[i][k], &point[k]);
                s = sym.add(&s, &t);
            }
        }
        s
    })
}

/// The rows of A(q) of a position-level constraint: for each world axis k of `axes`, the
/// derivatives ∂/∂q_j of the k-th world coordinate of `point` (of link `a`) minus that of `at`
/// (of link `b`, or fixed in the world).
fn holonomic_rows(
    sym: &mut Sym,
    kin: &Kinematics,
    (a, point): (usize, &[Poly; 3]),
    b: Option<(usize, &[Poly; 3])>,
    axes: &[usize],
    n: usize,
) -> Vec<Vec<Poly>> {
    let mut rows = vec![Vec::with_capacity(n); axes.len()];
    for j in 0..n {
        let mut velocity = point_velocity(sym, kin, a, point, j);
        if let Some((b, at)) = b {
            let other = point_velocity(sym, kin, b, at, j);
            velocity = [0, 1, 2].map(|k| sym.sub(&velocity[k], &other[k]));
        }
        for (row, &k) in rows.iter_mut().zip(axes) {
            row.push(velocity[k].clone());
        }
    }
    rows
}

/// World velocity of a body point per unit q̇_j: R (v + ω × p), with ω, v the link's
/// body-frame Jacobian column and R its world orientation.
fn point_velocity(
    sym: &mut Sym,
    kin: &Kinematics,
    link: usize,
    p: &[Poly; 3],
    j: usize,
) -> [Poly; 3] {
    let col = kin.jacobian_column(sym, link, j);
    let w = [&col[0], &col[1], &col[2]];
    let cross = |sym: &mut Sym, a: usize, b: usize| {
        let t1 = sym.mul(w[a], &p[b]);
        let t2 = sym.mul(w[b], &p[a]);
        sym.sub(&t1, &t2)
    };
    let wxp = [cross(sym, 1, 2), cross(sym, 2, 0), cross(sym, 0, 1)];
    let u: Vec<Poly> = (0..3).map(|k| sym.add(&col[3 + k], &wxp[k])).collect();
    let r = kin.world[link].r.clone();
    [0, 1, 2].map(|i| {
        let mut s = Poly::zero();
        for k in 0..3 {
            if !r[i][k].is_zero() {
                let t = sym.mul(&r[i][k], &u[k]);
                s = sym.add(&s, &t);
            }
        }
        s
    })
}

/// A rolling body must be able to spin about its axle: some coordinate turns it about that axis
/// of its own frame.
///
/// Rolling without slipping ties the travel of the wheel centre to its spin, v = r ω; a body that
/// cannot spin gets "travel = 0" instead, so the robot the user meant to drive stands still (a
/// chassis named instead of its wheel is the usual cause). Checked on the body-frame angular
/// Jacobian, exactly: the axle component is zero for every coordinate.
fn check_wheel_spins(
    sym: &mut Sym,
    model: &Model,
    kin: &Kinematics,
    link: usize,
    axle: usize,
    span: Span,
) -> Result<(), ConstraintError> {
    let n = model.coordinates.len();
    if (0..n).any(|j| !kin.jacobian_column(sym, link, j)[axle].is_zero()) {
        return Ok(());
    }
    const AXES: [&str; 3] = ["x", "y", "z"];
    let name = &model.links[link].name;
    let other: Vec<String> = (0..3)
        .filter(|&a| a != axle && kin.world[link].r[2][a].is_zero())
        .filter(|&a| (0..n).any(|j| !kin.jacobian_column(sym, link, j)[a].is_zero()))
        .map(|a| format!("`axle = {}`", AXES[a]))
        .collect();
    let alternative = match other.as_slice() {
        [] => String::new(),
        // Only axes that stay horizontal, as rolling needs.
        some => format!(", or write {} if that is the axis it spins about", some.join(" or ")),
    };
    Err(ConstraintError {
        span,
        message: format!(
            "`{name}` cannot spin about its axle (its {axis} axis): no coordinate turns it about \
             {axis}, so rolling would hold it still; roll the wheel link instead, whose frame \
             ends in a rotation like `rot_{axis}(phi)` with a coordinate `phi`{alternative}",
            axis = AXES[axle],
        ),
    })
}

/// `true` if `row` is a rational multiple of `other`.
fn proportional(sym: &mut Sym, row: &[Poly], other: &[Poly]) -> bool {
    let Some(j) = other.iter().position(|p| !p.is_zero()) else {
        return row.iter().all(Poly::is_zero);
    };
    let (Some((_, a)), Some((_, b))) = (row[j].terms().first(), other[j].terms().first()) else {
        return false;
    };
    let Some(ratio) = a.checked_div(*b) else { return false };
    row.iter().zip(other).all(|(x, y)| {
        let sy = sym.scale(y, ratio);
        *x == sy
    })
}

fn constraint_span(model: &Model, origin: usize) -> Span {
    match &model.constraints.rows[origin] {
        ConstraintRow::Explicit { span, .. }
        | ConstraintRow::Rolling { span, .. }
        | ConstraintRow::Holonomic { span, .. } => *span,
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
    let internal = |what: &str| ConstraintError {
        span: Span::call_site(),
        message: format!("internal error in wip-derive: {what}"),
    };
    if cons.rows.is_empty() {
        return Ok(None);
    }
    let samples = Samples::new(model.parameters.len(), n);
    let names_p: Vec<String> = model.parameters.iter().map(Parameter::display_name).collect();
    let names_q: Vec<String> = model.coordinates.iter().map(|c| c.ident.to_string()).collect();
    let names = crate::sym::print::Names { params: &names_p, coords: &names_q, values: &[] };

    // A(q): explicit rows, rolling rows; drop exact repeats (two wheels on one axle share the
    // lateral row), then insist on independence.
    let mut rows: Vec<Vec<Poly>> = Vec::new();
    let mut origin = Vec::new();
    // φ(q) of each row that states a position (a `#[holonomic]` axis, a wheel's ground
    // contact), for drift control at run time; the row is its gradient.
    let mut positions: Vec<PositionConstraint> = Vec::new();
    for (idx, row) in cons.rows.iter().enumerate() {
        let mut residuals: Vec<Option<PositionConstraint>> = Vec::new();
        let new_rows: Vec<Vec<Poly>> = match row {
            ConstraintRow::Explicit { row, .. } => {
                let polys = row
                    .iter()
                    .map(|e| sym.from_expr(e))
                    .collect::<Option<Vec<_>>>()
                    .ok_or_else(|| internal("a constraint row broke a checked invariant"))?;
                vec![polys]
            }
            ConstraintRow::Holonomic { link, point, other, at, axes, span } => {
                let mut lower = |p: &[crate::model::Expr; 3]| -> Option<[Poly; 3]> {
                    let [x, y, z] = p.each_ref().map(|e| sym.from_expr(e));
                    Some([x?, y?, z?])
                };
                let (point, at) = lower(point)
                    .zip(lower(at))
                    .ok_or_else(|| internal("a point broke a checked invariant"))?;
                let rows =
                    holonomic_rows(sym, kin, (*link, &point), other.map(|o| (o, &at)), axes, n);
                let here = point_position(sym, kin, *link, &point);
                let there = match other {
                    Some(o) => point_position(sym, kin, *o, &at),
                    None => at.clone(),
                };
                let name = &model.links[*link].name;
                let to = other.map_or("the world".to_string(), |o| model.links[o].name.to_string());
                for &k in axes {
                    let axis = ["x", "y", "z"][k];
                    let residual = sym.sub(&here[k], &there[k]);
                    residuals.push(Some(PositionConstraint {
                        gradient: (0..n).map(|j| sym.diff(&residual, j)).collect(),
                        residual,
                        description: format!("{name}'s point minus {to}'s, along {axis}"),
                    }));
                }
                if let Some(k) = rows.iter().position(|row| row.iter().all(Poly::is_zero)) {
                    let axis = ["x", "y", "z"][axes[k]];
                    return Err(ConstraintError {
                        span: *span,
                        message: format!(
                            "this constraint's {axis} row is identically zero: no coordinate moves the \
                             two points apart along {axis}, so it holds by itself; remove `{axis}` \
                             from `axes`"
                        ),
                    });
                }
                rows
            }
            ConstraintRow::Rolling { link, radius, axle, span } => {
                check_wheel_spins(sym, model, kin, *link, *axle, *span)?;
                let radius =
                    sym.from_expr(radius).ok_or_else(|| internal("a radius broke an invariant"))?;
                let wheel_rows = rolling_rows(sym, kin, *link, &radius, *axle, n)
                    .map_err(|message| ConstraintError { span: *span, message })?;
                // The vertical row, when kept, is the last: the centre's height is the radius.
                let vertical = kin.world[*link].p[2].clone();
                let moves = (0..n).any(|j| !sym.diff(&vertical, j).is_zero());
                residuals = vec![None; wheel_rows.len()];
                if moves {
                    if let Some(last) = residuals.last_mut() {
                        let residual = sym.sub(&vertical, &radius);
                        *last = Some(PositionConstraint {
                            gradient: (0..n).map(|j| sym.diff(&residual, j)).collect(),
                            residual,
                            description: format!(
                                "{}'s centre height minus its radius (ground contact)",
                                model.links[*link].name
                            ),
                        });
                    }
                }
                wheel_rows
            }
        };
        residuals.resize(new_rows.len(), None);
        for (r, position) in new_rows.into_iter().zip(residuals) {
            let repeated =
                rows.iter().any(|o| proportional(sym, &r, o) || proportional(sym, o, &r));
            if matches!(row, ConstraintRow::Rolling { .. }) && repeated {
                continue;
            }
            rows.push(r);
            origin.push(idx);
            positions.extend(position);
        }
    }
    for i in 0..rows.len() {
        if generic_rank(sym, &rows[..=i], &samples) <= i {
            return Err(ConstraintError {
                span: constraint_span(model, origin[i]),
                message: format!(
                    "this constraint is linearly dependent on the ones before it (row {} of A(q) \
                     adds nothing): remove it, or change it so it restricts another velocity",
                    i + 1
                ),
            });
        }
    }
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

    // S(q): from the user, checked, or solved from [A; H] q̇ = [0; ν].
    let mut singular_where = None;
    let (null_space, velocity_map) = match &cons.null_space {
        Some(user) => {
            let s: Vec<Vec<Poly>> = user
                .iter()
                .map(|r| r.iter().map(|e| sym.from_expr(e)).collect::<Option<Vec<_>>>())
                .collect::<Option<Vec<_>>>()
                .ok_or_else(|| internal("null_space broke an invariant"))?;
            let as_ = mat_mul(sym, &rows, &s);
            for (i, r) in as_.iter().enumerate() {
                for (j, e) in r.iter().enumerate() {
                    if !e.is_zero() {
                        return Err(ConstraintError {
                            span: cons.span.unwrap_or_else(Span::call_site),
                            message: format!(
                                "the given `null_space` is not in the null space of A(q): (A S)[{}][{}] = {} ≠ 0; \
                                 fix column {} of S (each column s must satisfy A(q) s = 0)",
                                i + 1,
                                j + 1,
                                sym.to_text(e, &names),
                                j + 1
                            ),
                        });
                    }
                }
            }
            let cols = transpose(&s);
            if generic_rank(sym, &cols, &samples) < k {
                return Err(ConstraintError {
                    span: cons.span.unwrap_or_else(Span::call_site),
                    message:
                        "the columns of the given `null_space` are linearly dependent: S(q) must \
                              have full column rank; replace a column that is a combination of the \
                              others by a motion the constraints allow that they do not cover"
                            .into(),
                });
            }
            (s, None)
        }
        None => {
            let mut h = Vec::with_capacity(k);
            for v in &cons.velocities {
                let def =
                    v.definition.as_ref().ok_or_else(|| internal("velocity without definition"))?;
                let p =
                    sym.from_expr(def).ok_or_else(|| internal("velocity broke an invariant"))?;
                let mut row = vec![Poly::zero(); n];
                for (mono, c) in p.terms() {
                    let vels: Vec<_> = mono
                        .iter()
                        .filter(|&&(a, _)| matches!(sym.atom(a).atom, Atom::Vel(_)))
                        .copied()
                        .collect();
                    let [(a, 1)] = vels.as_slice() else {
                        return Err(ConstraintError {
                            span: v.ident.span(),
                            message: format!(
                                "`{}` must be linear in the rates `dot(q)`, a sum of constant × `dot(q)` terms",
                                v.ident
                            ),
                        });
                    };
                    let Atom::Vel(j) = sym.atom(*a).atom else { unreachable!() };
                    let rest: Vec<_> = mono.iter().filter(|&&(b, _)| b != *a).copied().collect();
                    let t = sym.mul_term(&Poly::one(), &rest, *c);
                    row[j] = sym.add(&row[j], &t);
                }
                h.push(row);
            }
            let mut full = rows.clone();
            full.extend(h.iter().cloned());
            let all = (1u64 << n) - 1;
            let mut minors = Minors { k: &full, memo: HashMap::new() };
            let det = minors.det(sym, all, all);
            let vel_names: Vec<String> =
                cons.velocities.iter().map(|v| v.ident.to_string()).collect();
            if det.is_zero() {
                return Err(ConstraintError {
                    span: cons.velocities[0].ident.span(),
                    message: format!(
                        "the velocities ({}) do not determine q̇ together with the constraints: \
                         det [A; H] = 0, so some combination of them is already fixed by A(q) q̇ = 0; \
                         choose rates the constraints leave free",
                        vel_names.join(", ")
                    ),
                });
            }
            // A determinant that depends on the configuration (a closed loop, a leg whose
            // height another leg must match) makes S(q) = adj([A; H]) / det a rational function:
            // 1/det becomes an atom of its own, computed once per call, and S(q) is singular
            // where det vanishes (the pose where the chosen velocities stop determining q̇;
            // reported as `NULL_SPACE_SINGULAR` and by the runtime's checked calls).
            let inv_det = sym.reciprocal(&det).ok_or_else(|| internal("zero determinant"))?;
            if !is_parameter_monomial(sym, &det) {
                singular_where = Some(det.clone());
            }
            // S_{i,κ} = adj([A;H])_{i, m+κ} / det = (−1)^{i+m+κ} det(minor without row m+κ, col i) / det
            let mut s = vec![vec![Poly::zero(); k]; n];
            for kappa in 0..k {
                let row = mrows + kappa;
                for i in 0..n {
                    let minor = minors.det(sym, all & !(1 << row), all & !(1 << i));
                    let mut e = sym.mul(&minor, &inv_det);
                    if (i + row) % 2 == 1 {
                        e = sym.neg(&e);
                    }
                    s[i][kappa] = e;
                }
            }
            (s, Some(h))
        }
    };

    // Ṡ = Σ_j ∂S/∂q_j q̇_j
    let mut null_space_rate = vec![vec![Poly::zero(); k]; n];
    for i in 0..n {
        for kappa in 0..k {
            let mut acc = Poly::zero();
            for j in 0..n {
                let d = sym.diff(&null_space[i][kappa], j);
                if d.is_zero() {
                    continue;
                }
                let v = sym.vel(j);
                let t = sym.mul(&d, &v);
                acc = sym.add(&acc, &t);
            }
            null_space_rate[i][kappa] = acc;
        }
    }

    // Involutive closure Δ*: brackets in the chapter's order, [s1, s2], [s1, s3], [s2, s3], …
    let mut fields: Vec<Field> = (0..k)
        .map(|c| Field {
            label: format!("s{}", c + 1),
            bracket_of: None,
            components: (0..n).map(|i| null_space[i][c].clone()).collect(),
        })
        .collect();
    let mut dim = generic_rank(
        sym,
        &fields.iter().map(|f| f.components.clone()).collect::<Vec<_>>(),
        &samples,
    );
    let mut brackets_computed = 0usize;
    const BRACKET_BUDGET: usize = 64;
    let mut closure_stop = "no bracket adds a direction: the distribution is involutive";
    let mut next = 1;
    'outer: while next < fields.len() && dim < n {
        for i in 0..next {
            if brackets_computed >= BRACKET_BUDGET {
                closure_stop = "bracket budget (64) reached";
                break 'outer;
            }
            brackets_computed += 1;
            let b = bracket(sym, &fields[i].components, &fields[next].components);
            let mut trial: Vec<Vec<Poly>> = fields.iter().map(|f| f.components.clone()).collect();
            trial.push(b.clone());
            let r = generic_rank(sym, &trial, &samples);
            if r > dim {
                dim = r;
                let label = format!("s{}", fields.len() + 1);
                fields.push(Field { label, bracket_of: Some((i, next)), components: b });
                if dim == n {
                    closure_stop = "Δ* spans the whole configuration space";
                    break 'outer;
                }
            }
        }
        next += 1;
    }
    let holonomic = n - dim;
    let nonholonomic = mrows - holonomic;

    // Integrated holonomic constraints: constant combinations λᵀA annihilating Δ*.
    let integrated = integrate_holonomic(sym, &rows, &fields, holonomic, &samples);

    let reduced =
        lagrangian.map(|(m, c_matrix)| reduce(sym, &null_space, &null_space_rate, m, c_matrix, g));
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

/// M̄, C̄, C̄ν and Ḡ from the expanded M and C, with q̇ = S ν (ν_κ the velocity atoms n + κ).
fn reduce(
    sym: &mut Sym,
    null_space: &[Vec<Poly>],
    null_space_rate: &[Vec<Poly>],
    m: &[Vec<Poly>],
    c_matrix: &[Vec<Poly>],
    g: &[Poly],
) -> ReducedDynamics {
    let n = null_space.len();
    let k = null_space.first().map_or(0, Vec::len);
    let nu: Vec<Poly> = (0..k).map(|kappa| sym.vel(n + kappa)).collect();
    let qd_of_nu: Vec<Poly> = (0..n)
        .map(|i| {
            let mut acc = Poly::zero();
            for kappa in 0..k {
                let t = sym.mul(&null_space[i][kappa], &nu[kappa]);
                acc = sym.add(&acc, &t);
            }
            acc
        })
        .collect();
    let st = transpose(null_space);
    let ms = mat_mul(sym, m, null_space);
    let reduced_mass_matrix = mat_mul(sym, &st, &ms);
    let sdot: Vec<Vec<Poly>> = null_space_rate
        .iter()
        .map(|r| r.iter().map(|p| substitute_velocities(sym, p, n, &qd_of_nu)).collect())
        .collect();
    let c_sub: Vec<Vec<Poly>> = c_matrix
        .iter()
        .map(|r| r.iter().map(|p| substitute_velocities(sym, p, n, &qd_of_nu)).collect())
        .collect();
    let msdot = mat_mul(sym, m, &sdot);
    let cs = mat_mul(sym, &c_sub, null_space);
    let inner: Vec<Vec<Poly>> = msdot
        .iter()
        .zip(&cs)
        .map(|(a, b)| a.iter().zip(b).map(|(x, y)| sym.add(x, y)).collect())
        .collect();
    let reduced_coriolis_matrix = mat_mul(sym, &st, &inner);
    let nu_col: Vec<Vec<Poly>> = nu.iter().map(|p| vec![p.clone()]).collect();
    let reduced_coriolis_vector: Vec<Poly> = mat_mul(sym, &reduced_coriolis_matrix, &nu_col)
        .into_iter()
        .map(|mut r| r.remove(0))
        .collect();
    let g_col: Vec<Vec<Poly>> = g.iter().map(|p| vec![p.clone()]).collect();
    let reduced_gravity: Vec<Poly> =
        mat_mul(sym, &st, &g_col).into_iter().map(|mut r| r.remove(0)).collect();
    ReducedDynamics {
        mass_matrix: reduced_mass_matrix,
        coriolis_matrix: reduced_coriolis_matrix,
        coriolis_vector: reduced_coriolis_vector,
        gravity: reduced_gravity,
    }
}

/// Finds constant combinations λ of A's rows with λᵀA independent of q and annihilating every
/// generator of Δ*: exact one-forms, which integrate to `Σ_j ω_j q_j = const` (eq. 3.14 for the
/// chapter's platform). λ is found numerically, rounded to a small rational, and then verified
/// symbolically; nothing unverified is reported.
fn integrate_holonomic(
    sym: &mut Sym,
    a: &[Vec<Poly>],
    fields: &[Field],
    h: usize,
    samples: &Samples,
) -> Vec<Holonomic> {
    if h != 1 {
        // One exact form is the common case (and the chapter's); several would need a basis of
        // the annihilator, which this search does not attempt.
        return Vec::new();
    }
    let m = a.len();
    let n = a.first().map_or(0, Vec::len);
    let (p, q) = &samples.points[0];
    let env = Env { params: p, q, qd: &[] };
    let extra: Vec<&Field> = fields.iter().filter(|f| f.bracket_of.is_some()).collect();
    // W[i][k] = (A g_k)_i; λ solves λᵀ W = 0.
    let w: Vec<Vec<f64>> = (0..m)
        .map(|i| {
            extra
                .iter()
                .map(|f| {
                    (0..n)
                        .map(|j| sym.eval(&a[i][j], &env) * sym.eval(&f.components[j], &env))
                        .sum()
                })
                .collect()
        })
        .collect();
    // Left null vector of W by trying λ with small integer entries in {−2..2}: enough for the
    // sums and differences of wheel rows that occur in practice.
    let mut candidates: Vec<Vec<i128>> = vec![vec![]];
    for _ in 0..m {
        candidates = candidates
            .into_iter()
            .flat_map(|c| {
                (-2..=2).map(move |x| {
                    let mut d = c.clone();
                    d.push(x);
                    d
                })
            })
            .collect();
    }
    for lambda in candidates {
        if lambda.iter().all(|&x| x == 0)
            || lambda.iter().find(|&&x| x != 0).is_some_and(|&x| x < 0)
        {
            continue;
        }
        let ok = (0..extra.len()).all(|kk| {
            let s: f64 = (0..m).map(|i| lambda[i] as f64 * w[i][kk]).sum();
            s.abs() < 1e-9
        });
        if !ok {
            continue;
        }
        let form: Vec<Poly> = (0..n)
            .map(|j| {
                let mut acc = Poly::zero();
                for i in 0..m {
                    let t = sym.scale(&a[i][j], Rational::int(lambda[i]));
                    acc = sym.add(&acc, &t);
                }
                acc
            })
            .collect();
        let constant = form.iter().all(|p| sym.deps_of(p).0 == 0);
        if !constant || form.iter().all(Poly::is_zero) {
            continue;
        }
        let annihilates = fields.iter().all(|f| {
            let mut acc = Poly::zero();
            for j in 0..n {
                let t = sym.mul(&form[j], &f.components[j]);
                acc = sym.add(&acc, &t);
            }
            acc.is_zero()
        });
        if !annihilates {
            continue;
        }
        let Some(solved_for) = form.iter().position(|p| is_parameter_monomial(sym, p)) else {
            continue;
        };
        let Some(inv) = sym.recip(&form[solved_for]) else { continue };
        let mut solution = Poly::zero();
        for (j, w) in form.iter().enumerate() {
            if j == solved_for || w.is_zero() {
                continue;
            }
            let qj = sym.coord(j);
            let t = sym.mul(w, &inv);
            let t = sym.mul(&t, &qj);
            solution = sym.sub(&solution, &t);
        }
        return vec![Holonomic { form, solved_for, solution }];
    }
    Vec::new()
}

/// B(q): one column per input, by virtual work. A torque τ (body frame of link b) with its
/// reaction on link r contributes `τ_w · (ω_b − ω_r)` per unit input (world angular Jacobians); a
/// force f at point p of link b contributes `f · (v_b + ω_b × p)` (body-frame Jacobians).
pub fn input_matrix(
    sym: &mut Sym,
    model: &Model,
    kin: &Kinematics,
) -> Result<Vec<Vec<Poly>>, ConstraintError> {
    let n = model.coordinates.len();
    let mut cols = Vec::new();
    for input in &model.constraints.inputs {
        let internal = || ConstraintError {
            span: input.span,
            message: "internal error in wip-derive: an input broke a checked invariant".into(),
        };
        let dir: Vec<Poly> = input
            .vector
            .iter()
            .map(|e| sym.from_expr(e))
            .collect::<Option<_>>()
            .ok_or_else(internal)?;
        let point: Vec<Poly> = input
            .point
            .iter()
            .map(|e| sym.from_expr(e))
            .collect::<Option<_>>()
            .ok_or_else(internal)?;
        let mut col = Vec::with_capacity(n);
        let rb = kin.world[input.link].r.clone();
        // τ_w = R_b τ
        let tw: Vec<Poly> = (0..3)
            .map(|i| {
                let mut acc = Poly::zero();
                for k in 0..3 {
                    let t = sym.mul(&rb[i][k], &dir[k]);
                    acc = sym.add(&acc, &t);
                }
                acc
            })
            .collect();
        for j in 0..n {
            let jb = kin.jacobian_column(sym, input.link, j);
            let mut e = Poly::zero();
            if input.torque {
                for k in 0..3 {
                    let t = sym.mul(&dir[k], &jb[k]);
                    e = sym.add(&e, &t);
                }
                if let Some(r) = input.reaction {
                    let jr = kin.jacobian_column(sym, r, j);
                    let rr = kin.world[r].r.clone();
                    for i in 0..3 {
                        let mut wi = Poly::zero();
                        for k in 0..3 {
                            let t = sym.mul(&rr[i][k], &jr[k]);
                            wi = sym.add(&wi, &t);
                        }
                        let t = sym.mul(&tw[i], &wi);
                        e = sym.sub(&e, &t);
                    }
                }
            } else {
                // v + ω × p
                let w = &jb[..3];
                let cross = [
                    {
                        let a = sym.mul(&w[1], &point[2]);
                        let b = sym.mul(&w[2], &point[1]);
                        sym.sub(&a, &b)
                    },
                    {
                        let a = sym.mul(&w[2], &point[0]);
                        let b = sym.mul(&w[0], &point[2]);
                        sym.sub(&a, &b)
                    },
                    {
                        let a = sym.mul(&w[0], &point[1]);
                        let b = sym.mul(&w[1], &point[0]);
                        sym.sub(&a, &b)
                    },
                ];
                for k in 0..3 {
                    let vk = sym.add(&jb[3 + k], &cross[k]);
                    let t = sym.mul(&dir[k], &vk);
                    e = sym.add(&e, &t);
                }
            }
            col.push(e);
        }
        // An input must do work on some coordinate (its column of B(q) is not zero): otherwise
        // it can never move the robot, and the user meant another direction, body or reaction.
        if col.iter().all(Poly::is_zero) {
            let name = &model.links[input.link].name;
            let why = match (input.torque, input.reaction) {
                (true, Some(r)) => format!(
                    "no coordinate turns `{name}` relative to `{}` about the torque's direction",
                    model.links[r].name
                ),
                (true, None) => {
                    format!("no coordinate turns `{name}` about the torque's direction")
                }
                (false, _) => format!(
                    "no coordinate moves the point of `{name}` it acts at along the force's direction"
                ),
            };
            let what = if input.torque {
                "point the torque along an axis a coordinate turns the body about (`torque = [0, 1, 0]` \
                 for a `rot_y(q)` in its frame), or apply it to another body"
            } else {
                "point the force along a direction the point can move in (`force = [1, 0, 0]` for a \
                 `trans_x(q)`), or apply it to another body"
            };
            return Err(ConstraintError {
                span: input.span,
                message: format!(
                    "input `{}` does no work: its column of B(q) is zero, since {why}; {what}",
                    input.ident
                ),
            });
        }
        cols.push(col);
    }
    // n × nu
    Ok((0..n).map(|i| cols.iter().map(|c| c[i].clone()).collect()).collect())
}
