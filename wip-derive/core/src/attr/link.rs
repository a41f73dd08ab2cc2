//! `#[body(name = .., parent = .., frame = [..], mass = .., com = [..], inertia = ..)]`.

use syn::{Attribute, Ident};

use super::ast::{ElementaryDecl, LinkDecl};
use super::dh;
use super::expr::parse_expr;
use super::inertia::{parse_inertia, parse_partial_inertia, InertiaKeys};
use super::{entries, value_of, Keys};
use crate::ctxt::{did_you_mean, quoted_list, Ctxt};
use crate::model::ElementaryKind;
use crate::symbol::{
    COM, FRAME, INERTIA, LINK, LINK_KEYS, MASS, NAME, PARENT, PSEUDO_INERTIA, TRANSFORMS,
};

/// Parses one `#[body(...)]`; missing required keys are reported here, except on a body that
/// names a link of the model's URDF (`in_urdf`): that one keeps whatever it does not give.
pub fn parse_link(cx: &Ctxt, attr: &Attribute, in_urdf: &dyn Fn(&Ident) -> bool) -> LinkDecl {
    let mut keys_seen = Keys::default();
    let mut name = None;
    let mut parent = None;
    let mut frame = None;
    let mut keys = InertiaKeys::default();
    let metas = entries(cx, attr, &format!("#[{LINK}(name = .., frame = [..], mass = ..)]"));
    let parsed = metas.is_some();
    for entry in metas.iter().flatten() {
        let Some((key, word)) = keys_seen.key_of(cx, entry, LINK, LINK_KEYS) else {
            continue;
        };
        match word {
            // `name = pendulum`
            NAME => {
                name =
                    value_of(cx, entry, key, "pendulum").and_then(|v| parse_link_name(cx, key, v))
            }
            // `parent = platform`
            PARENT => {
                parent =
                    value_of(cx, entry, key, "platform").and_then(|v| parse_link_name(cx, key, v))
            }
            // `frame = [trans_x(x), rot_y(alpha), dh(a, alpha, d, theta), ...]`
            FRAME => {
                frame = value_of(cx, entry, key, "[rot_y(alpha)]").and_then(|v| parse_frame(cx, v));
            }
            // `mass = m`
            MASS => keys.mass = value_of(cx, entry, key, "m").map(|v| (key, v)),
            // `com = [x, y, z]`
            COM => keys.com = value_of(cx, entry, key, "[0, 0, l]").map(|v| (key, v)),
            // `inertia = diag(ixx, iyy, izz)` or `inertia = [[..], [..], [..]]`
            INERTIA => {
                keys.inertia = value_of(cx, entry, key, "diag(i_xx, i_yy, i_zz)").map(|v| (key, v))
            }
            // `pseudo_inertia = [[..], [..], [..], [..]]`
            PSEUDO_INERTIA => {
                keys.pseudo_inertia =
                    value_of(cx, entry, key, "[[..], [..], [..], [..]]").map(|v| (key, v));
            }
            _ => cx.error_spanned_by(
                key,
                format!("internal error: key `{key}` accepted but not handled"),
            ),
        }
    }
    let described = name.as_ref().map_or_else(|| "this link".to_owned(), |n| format!("link `{n}`"));
    let span = attr.bracket_token.span.join();
    if let Some(name) = name.as_ref().filter(|n| in_urdf(n)) {
        let replaced = parse_partial_inertia(cx, &keys);
        let inertia = None;
        return LinkDecl { span, name: Some(name.clone()), parent, frame, inertia, replaced };
    }
    if parsed && !keys_seen.seen(NAME) && !keys_seen.suggested(NAME) {
        cx.error_spanned_by(
            attr,
            format!("`#[{LINK}(...)]` needs `name = ...`: name the link, like `name = pendulum`"),
        );
    }
    if parsed && !keys_seen.seen(FRAME) && !keys_seen.suggested(FRAME) {
        cx.error_spanned_by(
            attr,
            format!(
                "{described} needs `frame = [...]`: list the transforms from its parent's frame, \
                 like `frame = [rot_y(alpha)]` (`frame = []` for a link fixed to its parent)"
            ),
        );
    }
    keys.mass_seen = keys_seen.seen(MASS) || keys_seen.suggested(MASS);
    keys.pseudo_seen = keys_seen.seen(PSEUDO_INERTIA) || keys_seen.suggested(PSEUDO_INERTIA);
    let inertia = if parsed { parse_inertia(cx, attr, &described, &keys) } else { None };
    LinkDecl { span, name, parent, frame, inertia, replaced: None }
}

/// A link name: a plain identifier.
fn parse_link_name(cx: &Ctxt, key: &Ident, value: &syn::Expr) -> Option<Ident> {
    match value {
        syn::Expr::Path(p) if p.qself.is_none() && p.path.get_ident().is_some() => {
            p.path.get_ident().cloned()
        }
        syn::Expr::Lit(syn::ExprLit { lit: syn::Lit::Str(s), .. }) => {
            let text = s.value();
            let example =
                if syn::parse_str::<Ident>(&text).is_ok() { text } else { "pendulum".to_owned() };
            cx.error_spanned_by(
                value,
                format!("write `{key} = {example}`, a link name without quotes"),
            );
            None
        }
        _ => {
            cx.error_spanned_by(value, format!("expected a link name, like `{key} = pendulum`"));
            None
        }
    }
}

/// `[rot_y(alpha), trans_x(l), dh(a, alpha, d, theta), ...]`; `None` if any factor is malformed.
pub(super) fn parse_frame(cx: &Ctxt, value: &syn::Expr) -> Option<Vec<ElementaryDecl>> {
    let syn::Expr::Array(array) = value else {
        cx.error_spanned_by(
            value,
            "expected a list of transforms in brackets, like `frame = [trans_x(x), rot_y(alpha)]`",
        );
        return None;
    };
    let factors: Vec<Option<Vec<ElementaryDecl>>> =
        array.elems.iter().map(|e| parse_factor(cx, e)).collect();
    let factors: Option<Vec<Vec<ElementaryDecl>>> = factors.into_iter().collect();
    factors.map(|f| f.into_iter().flatten().collect())
}

/// One entry of `frame = [...]`: an elementary transform `rot_x(e)`, `rot_y(e)`, `rot_z(e)`,
/// `trans_x(e)`, `trans_y(e)` or `trans_z(e)`, or a Denavit–Hartenberg row
/// `dh(a, alpha, d, theta)` or `mdh(a, alpha, d, theta)` (see [`dh`]), as the elementary
/// transforms it stands for.
fn parse_factor(cx: &Ctxt, e: &syn::Expr) -> Option<Vec<ElementaryDecl>> {
    let all = || quoted_list(&TRANSFORMS.iter().map(|t| t.keyword.0).collect::<Vec<_>>(), "or");
    let syn::Expr::Call(call) = e else {
        cx.error_spanned_by(
            e,
            format!("expected a transform like `rot_y(alpha)` or `trans_x(x)`: {}", all()),
        );
        return None;
    };
    let transform = match &*call.func {
        syn::Expr::Path(p) if p.qself.is_none() => p.path.get_ident(),
        _ => None,
    };
    let Some(transform) = transform else {
        cx.error_spanned_by(&call.func, format!("expected a transform: {}", all()));
        return None;
    };
    // `dh(a, alpha, d, theta)`, `mdh(a, alpha, d, theta)`
    if dh::is_row(transform) {
        return dh::parse_row(cx, transform, call);
    }
    let Some(elementary) = TRANSFORMS.iter().find(|t| transform == t.keyword) else {
        let candidates = TRANSFORMS.iter().map(|t| t.keyword.0).chain(dh::ROWS.iter().map(|r| r.0));
        let message = match did_you_mean(&transform.to_string(), candidates) {
            Some(suggestion) => format!("unknown transform `{transform}`{suggestion}"),
            None => format!("unknown transform `{transform}`: expected {}", all()),
        };
        cx.error_spanned_by(transform, message);
        for arg in &call.args {
            parse_expr(cx, arg);
        }
        return None;
    };
    // `rot_y(alpha)`, `trans_x(l)`
    if call.args.len() != 1 {
        cx.error_spanned_by(
            call,
            format!(
                "`{transform}` takes one argument, the {}, like `{transform}(q)`",
                match elementary.kind {
                    ElementaryKind::Rotation => "angle",
                    ElementaryKind::Translation => "distance",
                }
            ),
        );
        return None;
    }
    let argument = parse_expr(cx, &call.args[0]);
    Some(vec![ElementaryDecl {
        transform: transform.clone(),
        kind: elementary.kind,
        axis: elementary.axis,
        argument,
    }])
}
