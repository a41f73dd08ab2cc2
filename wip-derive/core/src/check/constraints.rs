//! Constraints and velocities as declared (what needs the kinematics is checked in
//! `dynamics::constraints`).

use proc_macro2::Span;
use syn::Ident;

use crate::attr::ast::Func;
use crate::attr::ast::{self, ExprKind};
use crate::ctxt::Ctxt;
use crate::model::{self, ConstraintRow, Constraints, Link, Velocity};

use super::inertia::zeros;
use super::links::link_index;
use super::scope::{Name, Scope};

/// Resolves the constraint rows.
///
/// Rules, and why:
/// - an explicit row has one entry per coordinate, and its `sin`/`cos` arguments are affine in the
///   coordinates (the engine's angles); it may not use `dot(..)`, since A(q) multiplies q̇;
/// - radii and points are constants (they describe the hardware);
/// - a holonomic constraint joins a body to another body or to the world, not to itself.
///
/// What needs the kinematics (a rolling body can spin about its axle, as many velocities as
/// n − rank A and a full-rank S) is checked in `dynamics::constraints`, where A(q) is built.
pub(super) fn check_constraint_rows(
    cx: &Ctxt,
    scope: &Scope,
    decl: &ast::ConstraintsDecl,
    links: &[Link],
    n: usize,
) -> Option<Vec<ConstraintRow>> {
    let resolve_link = |ident: &Ident| link_index(cx, links, ident);
    let constant = |e: &ast::Expr, what: &str| scope.lower_hardware_constant(cx, e, what);
    let mut complete = true;
    let mut rows = Vec::new();
    for row in &decl.rows {
        match row {
            ast::RowDecl::Explicit { row, span } => {
                if row.len() != n {
                    cx.error_at(
                        *span,
                        format!(
                            "a constraint row needs one entry per coordinate ({n}), found {}: write \
                             `row = [..]` with {n} entries, in the order of `coordinates(...)` (0 \
                             for a coordinate the constraint does not involve)",
                            row.len()
                        ),
                    );
                    complete = false;
                    continue;
                }
                let mut entries = Vec::with_capacity(n);
                for e in row {
                    scope.check_state_expression(cx, e, false);
                    match scope.lower(cx, e) {
                        Some(x) => entries.push(x),
                        None => complete = false,
                    }
                }
                rows.push(ConstraintRow::Explicit { row: entries, span: *span });
            }
            ast::RowDecl::Holonomic { body, point, to, at, axes, span } => {
                let link = resolve_link(body);
                let other = to.as_ref().map(&resolve_link);
                let lower = |p: &Option<[ast::Expr; 3]>| -> Option<[model::Expr; 3]> {
                    match p {
                        Some(p) => {
                            let [x, y, z] = p.each_ref().map(|e| constant(e, "a point"));
                            Some([x?, y?, z?])
                        }
                        None => Some(zeros()),
                    }
                };
                if to.as_ref() == Some(body) {
                    cx.error_spanned_by(
                        to.as_ref().expect("compared"),
                        "a body's two points keep their distance anyway: name another body in \
                         `to`, or leave `to` out to hold the point to the world",
                    );
                    complete = false;
                }
                match (link, other, lower(point), lower(at)) {
                    (Some(link), None, Some(point), Some(at)) if to.is_none() => {
                        rows.push(ConstraintRow::Holonomic {
                            link,
                            point,
                            other: None,
                            at,
                            axes: axes.clone(),
                            span: *span,
                        });
                    }
                    (Some(link), Some(Some(o)), Some(point), Some(at)) => {
                        rows.push(ConstraintRow::Holonomic {
                            link,
                            point,
                            other: Some(o),
                            at,
                            axes: axes.clone(),
                            span: *span,
                        });
                    }
                    _ => complete = false,
                }
            }
            ast::RowDecl::Rolling { body, radius, axle, span } => {
                let link = resolve_link(body);
                let radius = constant(radius, "a wheel radius");
                match (link, radius) {
                    (Some(link), Some(radius)) => {
                        rows.push(ConstraintRow::Rolling { link, radius, axle: *axle, span: *span })
                    }
                    _ => complete = false,
                }
            }
        }
    }
    complete.then_some(rows)
}

/// Resolves the independent velocities and a user-given S(q), and completes the constraints with
/// the rows checked by [`check_constraint_rows`] (`None` when they were not all valid).
///
/// Rules, and why:
/// - independent velocities are either coordinates (their rates) or linear combinations of
///   `dot(q)` with constant coefficients, so that S(q) follows from A(q) by linear algebra;
///   with a user-given `null_space`, they only name its columns;
/// - velocities without constraints, or constraints without velocities, are errors: the reduced
///   dynamics needs both.
pub(super) fn check_velocities(
    cx: &Ctxt,
    scope: &Scope,
    decl: &ast::ConstraintsDecl,
    rows: Option<Vec<ConstraintRow>>,
    n: usize,
) -> Option<Constraints> {
    let mut complete = true;
    let mut velocities = Vec::new();
    let user_null_space = decl.null_space.is_some();
    if let Some(list) = &decl.velocities {
        for v in list {
            if velocities.iter().any(|w: &Velocity| w.ident == v.name) {
                cx.error_spanned_by(
                    &v.name,
                    format!(
                        "velocity `{}` is named twice in `velocities(...)`: remove one",
                        v.name
                    ),
                );
                complete = false;
            }
            let definition = match (&v.definition, user_null_space) {
                (_, true) => {
                    if v.definition.is_some() {
                        cx.error_spanned_by(&v.name, "with `null_space = [..]` given, `velocities(...)` only names its columns: write the names alone");
                    }
                    None
                }
                (None, false) => match scope.resolve(&v.name) {
                    Some(Name::Coordinate(j)) => Some(model::Expr::Velocity(j)),
                    _ => {
                        cx.error_spanned_by(&v.name, format!("`{}` is not a coordinate: write a coordinate, whose rate is then independent, or `{} = ..` in terms of `dot(q)`", v.name, v.name));
                        complete = false;
                        None
                    }
                },
                (Some(def), false) => {
                    scope.check_state_expression(cx, def, true);
                    let lowered = scope.lower(cx, def);
                    if lowered.is_none() {
                        complete = false;
                    }
                    lowered
                }
            };
            velocities.push(Velocity { ident: v.name.clone(), definition });
        }
    }
    let null_space = match &decl.null_space {
        Some((rows, span)) => {
            let k = velocities.len();
            if rows.len() != n || rows.iter().any(|r| r.len() != k) {
                cx.error_spanned_by(*span, format!("`null_space` must have {n} rows (one per coordinate) of {k} entries (one per name in `velocities(...)`)"));
                complete = false;
                None
            } else {
                let mut out = Vec::new();
                for r in rows {
                    let mut row = Vec::new();
                    for e in r {
                        scope.check_state_expression(cx, e, false);
                        match scope.lower(cx, e) {
                            Some(x) => row.push(x),
                            None => complete = false,
                        }
                    }
                    out.push(row);
                }
                Some(out)
            }
        }
        None => None,
    };
    if !decl.rows.is_empty() && decl.velocities.is_none() {
        if let Some(span) = decl.first {
            cx.error_at(span, "constraints need independent velocities: add `velocities(...)` to `#[model(...)]`, e.g. `velocities(v = r / 2 * (dot(theta_r) + dot(theta_l)), omega = r / d * (dot(theta_r) - dot(theta_l)), alpha)`");
        }
        complete = false;
    }
    if decl.rows.is_empty() && decl.velocities.is_some() {
        cx.error_at(decl.first.unwrap_or_else(Span::call_site), "`velocities(...)` without constraints: add `#[rolling(..)]` or `#[constraint(row = [..])]`, or remove `velocities(...)`");
        complete = false;
    }
    let rows = rows?;
    complete.then_some(Constraints { rows, velocities, null_space, span: decl.first })
}

impl Scope {
    /// `sin`/`cos` arguments must be affine in the coordinates; `dot(q)` only where `allow_dot`;
    /// outside `dot`, a definition of a velocity may not mention coordinates.
    pub(super) fn check_state_expression(&self, cx: &Ctxt, e: &ast::Expr, allow_dot: bool) {
        match &e.kind {
            ExprKind::Func(Func::Sin | Func::Cos, a) if self.degree(a) > 1 || contains_func(a) => {
                cx.error_spanned_by(
                    a.span,
                    format!(
                        "the argument of `{e}` must be affine in the coordinates, like `theta` or `x / r + alpha`"
                    ),
                );
            }
            ExprKind::Func(Func::Dot, _) if !allow_dot => {
                cx.error_spanned_by(
                    e.span,
                    format!(
                        "`{e}` is not allowed here: rows of A(q) and S(q) depend on q only (A(q) q̇ = 0)"
                    ),
                );
            }
            ExprKind::Ident(ident) if allow_dot => {
                if let Some(Name::Coordinate(_)) = self.resolve(ident) {
                    cx.error_spanned_by(ident, format!("a velocity is a combination of `dot(..)` with constant coefficients: write `dot({ident})` for the rate of `{ident}`"));
                }
            }
            ExprKind::Paren(a) | ExprKind::Neg(a) | ExprKind::Pow(a, _) => {
                self.check_state_expression(cx, a, allow_dot)
            }
            ExprKind::Binary(_, a, b) => {
                self.check_state_expression(cx, a, allow_dot);
                self.check_state_expression(cx, b, allow_dot);
            }
            _ => {}
        }
    }
}

pub(super) fn contains_func(e: &ast::Expr) -> bool {
    match &e.kind {
        ExprKind::Func(..) => true,
        ExprKind::Paren(a) | ExprKind::Neg(a) | ExprKind::Pow(a, _) => contains_func(a),
        ExprKind::Binary(_, a, b) => contains_func(a) || contains_func(b),
        _ => false,
    }
}
