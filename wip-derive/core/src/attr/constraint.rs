//! `#[constraint(...)]`, `#[rolling(...)]`, `#[holonomic(...)]`, and the `velocities(...)` and
//! `null_space = [...]` keys of `#[model]`.

use syn::{Attribute, Ident};

use super::ast::{ConstraintsDecl, Expr, RowDecl, VelocityDecl};
use super::expr::{parse_expr, parse_state_expr, parse_vector3};
use super::{attr_span, entries, ident_value, value_of, Entry, EntryValue, Keys};
use crate::ctxt::{Ctxt, SpanRange};
use crate::symbol::{
    AT, AXES, AXLE, BODY, CONSTRAINT, CONSTRAINT_KEYS, HOLONOMIC, HOLONOMIC_KEYS, POINT, RADIUS,
    ROLLING, ROLLING_KEYS, ROW, TO,
};

/// `#[constraint(row = [a_1, a_2, .., a_n])]`: entries may use `sin(..)` and `cos(..)`.
pub fn parse_constraint(cx: &Ctxt, attr: &Attribute, out: &mut ConstraintsDecl) {
    out.first.get_or_insert(attr_span(attr));
    let mut keys = Keys::default();
    let mut row = None;
    let Some(list) = entries(cx, attr, "#[constraint(row = [-sin(theta), cos(theta), 0])]") else {
        return;
    };
    for entry in &list {
        let Some((key, word)) = keys.key_of(cx, entry, CONSTRAINT, CONSTRAINT_KEYS) else {
            continue;
        };
        if word == ROW {
            // `row = [e, e, ..]`
            match value_of(cx, entry, key, "[-sin(theta), cos(theta), 0]") {
                Some(syn::Expr::Array(a)) => {
                    row = Some(a.elems.iter().map(|e| parse_state_expr(cx, e)).collect::<Vec<_>>())
                }
                Some(other) => cx.error_spanned_by(
                    other,
                    "expected `row = [a_1, .., a_n]`, one entry per coordinate: the row of A(q) in A(q) q̇ = 0",
                ),
                None => {}
            }
        }
    }
    match row {
        Some(row) => out.rows.push(RowDecl::Explicit { row, span: attr_span(attr) }),
        None if !keys.seen(ROW) => cx.error_spanned_by(
            attr,
            "`#[constraint(...)]` needs `row = [..]`: the coefficients of q̇ in A(q) q̇ = 0, one per coordinate",
        ),
        None => {}
    }
}

/// `#[rolling(body = wheel_r, radius = r, axle = y)]`
pub fn parse_rolling(cx: &Ctxt, attr: &Attribute, out: &mut ConstraintsDecl) {
    out.first.get_or_insert(attr_span(attr));
    let mut keys = Keys::default();
    let (mut body, mut radius, mut axle) = (None, None, Some(1));
    let Some(list) = entries(cx, attr, "#[rolling(body = wheel, radius = r)]") else {
        return;
    };
    for entry in &list {
        let Some((key, word)) = keys.key_of(cx, entry, ROLLING, ROLLING_KEYS) else {
            continue;
        };
        let Some(value) = value_of(cx, entry, key, "..") else { continue };
        match word {
            // `body = wheel`
            BODY => body = ident_value(cx, key, value, "wheel"),
            // `radius = r`
            RADIUS => radius = Some(parse_expr(cx, value)),
            // `axle = x | y | z`
            AXLE => {
                axle = match ident_value(cx, key, value, "y").map(|i| i.to_string()) {
                    Some(a) if a == "x" => Some(0),
                    Some(a) if a == "y" => Some(1),
                    Some(a) if a == "z" => Some(2),
                    Some(_) => {
                        cx.error_spanned_by(value, "`axle` is the wheel's spin axis in its own frame: write `axle = x`, `axle = y` or `axle = z`");
                        None
                    }
                    None => None,
                }
            }
            _ => {}
        }
    }
    for (k, seen) in [(BODY, keys.seen(BODY)), (RADIUS, keys.seen(RADIUS))] {
        if !seen {
            cx.error_spanned_by(attr, format!("`#[rolling(...)]` needs `{k} = ..`, like `#[rolling(body = wheel, radius = r)]`"));
        }
    }
    if let (Some(body), Some(radius), Some(axle)) = (body, radius, axle) {
        out.rows.push(RowDecl::Rolling { body, radius, axle, span: attr_span(attr) });
    }
}

/// `#[holonomic(body = coupler, point = [l, 0, 0], to = rocker, at = [0, 0, 0], axes = [x, z])]`
/// (a loop closure) or `#[holonomic(body = foot, axes = [z])]` (a point on the ground plane).
pub fn parse_holonomic(cx: &Ctxt, attr: &Attribute, out: &mut ConstraintsDecl) {
    out.first.get_or_insert(attr_span(attr));
    let mut keys = Keys::default();
    let (mut body, mut point, mut to, mut at) = (None, None, None, None);
    let mut axes = Some(vec![0, 1, 2]);
    let usage = "#[holonomic(body = coupler, point = [l, 0, 0], to = rocker, axes = [x, z])]";
    let Some(list) = entries(cx, attr, usage) else {
        return;
    };
    for entry in &list {
        let Some((key, word)) = keys.key_of(cx, entry, HOLONOMIC, HOLONOMIC_KEYS) else {
            continue;
        };
        let Some(value) = value_of(cx, entry, key, "..") else { continue };
        match word {
            // `body = coupler`
            BODY => body = ident_value(cx, key, value, "coupler"),
            // `point = [x, y, z]` in the body's frame
            POINT => point = parse_vector3(cx, key, value, "[l, 0, 0]"),
            // `to = rocker`
            TO => to = ident_value(cx, key, value, "rocker"),
            // `at = [x, y, z]` in `to`'s frame (or the world's)
            AT => at = parse_vector3(cx, key, value, "[0, 0, 0]"),
            // `axes = [x, z]`
            AXES => axes = parse_axes(cx, value),
            _ => {}
        }
    }
    if !keys.seen(BODY) {
        cx.error_spanned_by(attr, format!("`#[holonomic(...)]` needs `body = ..`, like `{usage}`"));
    }
    if let (Some(body), Some(axes)) = (body, axes) {
        out.rows.push(RowDecl::Holonomic { body, point, to, at, axes, span: attr_span(attr) });
    }
}

/// `[x, z]`: distinct world axes, at least one.
fn parse_axes(cx: &Ctxt, value: &syn::Expr) -> Option<Vec<usize>> {
    let hint = "`axes` lists the world axes the two points share, like `axes = [x, z]`";
    let syn::Expr::Array(array) = value else {
        cx.error_spanned_by(value, hint);
        return None;
    };
    let mut axes = Vec::new();
    for e in &array.elems {
        let axis = match e {
            syn::Expr::Path(p) if p.path.is_ident("x") => 0,
            syn::Expr::Path(p) if p.path.is_ident("y") => 1,
            syn::Expr::Path(p) if p.path.is_ident("z") => 2,
            _ => {
                cx.error_spanned_by(e, format!("{hint}: each is `x`, `y` or `z`"));
                return None;
            }
        };
        if axes.contains(&axis) {
            cx.error_spanned_by(e, "this axis is listed twice in `axes`: remove one");
            return None;
        }
        axes.push(axis);
    }
    if axes.is_empty() {
        cx.error_spanned_by(value, format!("{hint}: it needs at least one"));
        return None;
    }
    Some(axes)
}

/// `velocities(theta_r, theta_l)` or `velocities(v = r / 2 * (dot(theta_r) + dot(theta_l)), ..)`
pub fn parse_velocities(cx: &Ctxt, entry: &Entry) -> Option<Vec<VelocityDecl>> {
    let EntryValue::List(tokens) = &entry.value else {
        cx.error_spanned_by(
            entry.span,
            "expected `velocities(v = .., omega = .., ..)` or `velocities(theta_r, theta_l)`",
        );
        return None;
    };
    let parsed = syn::parse::Parser::parse2(
        syn::punctuated::Punctuated::<syn::Expr, syn::Token![,]>::parse_terminated,
        tokens.clone(),
    );
    let list = match parsed {
        Ok(list) => list,
        Err(e) => {
            cx.syn_error(e);
            return None;
        }
    };
    let mut out = Vec::new();
    for e in list {
        match &e {
            syn::Expr::Path(p) if p.qself.is_none() && p.path.get_ident().is_some() => {
                let name = p.path.get_ident().cloned()?;
                out.push(VelocityDecl { name, definition: None });
            }
            syn::Expr::Assign(a) => match &*a.left {
                syn::Expr::Path(p) if p.qself.is_none() && p.path.get_ident().is_some() => {
                    let name = p.path.get_ident().cloned()?;
                    out.push(VelocityDecl { name, definition: Some(parse_state_expr(cx, &a.right)) });
                }
                other => cx.error_spanned_by(other, "expected a velocity name, like `v = r / 2 * (dot(theta_r) + dot(theta_l))`"),
            },
            other => cx.error_spanned_by(other, "expected a coordinate name or `name = ..` in terms of `dot(q)`, like `v = r / 2 * (dot(theta_r) + dot(theta_l))`"),
        }
    }
    if out.is_empty() {
        cx.error_spanned_by(
            entry.span,
            "`velocities(...)` is empty: name the independent velocities",
        );
        return None;
    }
    Some(out)
}

/// `null_space = [[s_11, .., s_1k], .., [s_n1, .., s_nk]]`: S(q), one row per coordinate.
pub fn parse_null_space(
    cx: &Ctxt,
    key: &Ident,
    value: &syn::Expr,
) -> Option<(Vec<Vec<Expr>>, SpanRange)> {
    let syn::Expr::Array(rows) = value else {
        cx.error_spanned_by(
            value,
            format!("expected `{key} = [[..], ..]`, one row of S(q) per coordinate"),
        );
        return None;
    };
    let mut out = Vec::new();
    for row in &rows.elems {
        match row {
            syn::Expr::Array(r) => {
                out.push(r.elems.iter().map(|e| parse_state_expr(cx, e)).collect())
            }
            other => {
                cx.error_spanned_by(other, "expected a row `[s_1, .., s_k]`");
                return None;
            }
        }
    }
    Some((out, SpanRange::of(value)))
}
