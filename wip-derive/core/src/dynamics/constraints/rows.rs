//! The rows of A(q): explicit Pfaffian rows, a rolling wheel's (longitudinal, lateral, and the
//! ground contact when its centre moves vertically), and a position-level constraint's (the
//! gradient of the gap between two points), with φ(q) for each row that states a position.

use proc_macro2::Span;

use super::{generic_rank, internal, ConstraintError, PositionConstraint, Samples};
use crate::dynamics::kinematics::Kinematics;
use crate::dynamics::lower::LowerExpr;
use crate::model::{ConstraintRow, Model};
use crate::sym::{Poly, Sym};

/// A(q) with where each row came from and the position constraints among its rows.
pub(super) struct Rows {
    /// Independent rows of A(q), n entries each.
    pub rows: Vec<Vec<Poly>>,
    /// Index into `model.constraints.rows` of the declaration each row came from.
    pub origin: Vec<usize>,
    /// φ(q) of the rows that state a position.
    pub positions: Vec<PositionConstraint>,
}

/// Assembles A(q) from the declarations, drops exact repeats of rolling rows (two wheels on one
/// axle share the lateral row), and insists on independence.
pub(super) fn assemble(
    sym: &mut Sym,
    model: &Model,
    kin: &Kinematics,
    samples: &Samples,
) -> Result<Rows, ConstraintError> {
    let cons = &model.constraints;
    let n = model.coordinates.len();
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
                    .map(|e| sym.lower_expr(e))
                    .collect::<Option<Vec<_>>>()
                    .ok_or_else(|| internal("a constraint row broke a checked invariant"))?;
                vec![polys]
            }
            ConstraintRow::Holonomic { link, point, other, at, axes, span } => {
                let mut lower = |p: &[crate::model::Expr; 3]| -> Option<[Poly; 3]> {
                    let [x, y, z] = p.each_ref().map(|e| sym.lower_expr(e));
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
                let radius = sym
                    .lower_expr(radius)
                    .ok_or_else(|| internal("a radius broke an invariant"))?;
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
        if generic_rank(sym, &rows[..=i], samples) <= i {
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
    Ok(Rows { rows, origin, positions })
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
