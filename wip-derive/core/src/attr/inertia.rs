//! The inertial keys of `#[body(...)]`: `mass`, `com`, `inertia` and `pseudo_inertia`.

use syn::{Attribute, Ident};

use super::ast::{InertiaDecl, PartialInertia, TensorDecl};
use super::expr::{parse_expr, parse_matrix, parse_vector3};
use crate::ctxt::{quoted_list, Ctxt, SpanRange};
use crate::symbol::DIAG;

/// The inertial entries of one `#[body]`, as written.
#[derive(Default)]
pub struct InertiaKeys<'a> {
    /// `mass = ...`
    pub mass: Option<(&'a Ident, &'a syn::Expr)>,
    /// `com = ...`
    pub com: Option<(&'a Ident, &'a syn::Expr)>,
    /// `inertia = ...`
    pub inertia: Option<(&'a Ident, &'a syn::Expr)>,
    /// `pseudo_inertia = ...`
    pub pseudo_inertia: Option<(&'a Ident, &'a syn::Expr)>,
    /// `mass` was written (even if malformed) or suggested for an unknown key.
    pub mass_seen: bool,
    /// `pseudo_inertia` was written (even if malformed) or suggested for an unknown key.
    pub pseudo_seen: bool,
}

/// Combines the inertial keys; reports a conflict with `pseudo_inertia` or a missing mass.
/// `described` is "link `name`" (or "this link").
pub fn parse_inertia(
    cx: &Ctxt,
    attr: &Attribute,
    described: &str,
    keys: &InertiaKeys,
) -> Option<InertiaDecl> {
    if let Some((pseudo_key, pseudo_value)) = keys.pseudo_inertia {
        let conflicting: Vec<String> = [keys.mass, keys.com, keys.inertia]
            .iter()
            .flatten()
            .map(|(k, _)| k.to_string())
            .collect();
        if !conflicting.is_empty() {
            cx.error_spanned_by(
                pseudo_key,
                format!(
                    "`pseudo_inertia` already gives the mass, centre of mass and inertia of {described}: \
                     remove {} or remove `pseudo_inertia`",
                    quoted_list(&conflicting, "and")
                ),
            );
            return None;
        }
        return parse_matrix::<4>(cx, pseudo_key, pseudo_value).map(InertiaDecl::Pseudo);
    }
    let com = keys.com.and_then(|(key, value)| parse_vector3(cx, key, value, "[0, 0, l]"));
    let tensor = keys.inertia.and_then(|(key, value)| parse_tensor(cx, key, value));
    let Some((_, mass)) = keys.mass else {
        if !keys.mass_seen && !keys.pseudo_seen {
            cx.error_spanned_by(
                attr,
                format!("{described} is missing its mass: add `mass = ...` (`mass = 0` for a massless frame)"),
            );
        }
        return None;
    };
    let mass = parse_expr(cx, mass);
    Some(InertiaDecl::Rigid { mass, com, tensor })
}

/// The inertial keys of a `#[body]` that changes a URDF link, each on its own; `None` when it
/// gives none (it changes the frame or parent only).
pub fn parse_partial_inertia(cx: &Ctxt, keys: &InertiaKeys) -> Option<PartialInertia> {
    if keys.mass.is_none() && keys.com.is_none() && keys.inertia.is_none() {
        let (key, value) = keys.pseudo_inertia?;
        let pseudo = parse_matrix::<4>(cx, key, value)?;
        return Some(PartialInertia { pseudo: Some(pseudo), ..PartialInertia::default() });
    }
    if let Some((key, _)) = keys.pseudo_inertia {
        cx.error_spanned_by(
            key,
            "`pseudo_inertia` replaces the mass, centre of mass and inertia at once: remove it or \
             the other inertial keys",
        );
        return None;
    }
    Some(PartialInertia {
        mass: keys.mass.map(|(_, value)| parse_expr(cx, value)),
        com: keys.com.and_then(|(key, value)| parse_vector3(cx, key, value, "[0, 0, l]")),
        tensor: keys.inertia.and_then(|(key, value)| parse_tensor(cx, key, value)),
        pseudo: None,
    })
}

/// `diag(ixx, iyy, izz)` or `[[ixx, ixy, ixz], [iyx, iyy, iyz], [izx, izy, izz]]`.
fn parse_tensor(cx: &Ctxt, key: &Ident, value: &syn::Expr) -> Option<TensorDecl> {
    match value {
        // `diag(ixx, iyy, izz)`
        syn::Expr::Call(call) if matches!(&*call.func, syn::Expr::Path(p) if p.path == DIAG) => {
            let entries: Vec<_> = call.args.iter().map(|a| parse_expr(cx, a)).collect();
            let found = entries.len();
            match entries.try_into() {
                Ok(entries) => Some(TensorDecl::Diag { entries, span: SpanRange::of(value) }),
                Err(_) => {
                    cx.error_spanned_by(
                        value,
                        format!("`diag` needs the 3 principal moments, like `diag(i_xx, i_yy, i_zz)`, found {found}"),
                    );
                    None
                }
            }
        }
        // `[[..], [..], [..]]`
        syn::Expr::Array(_) => parse_matrix::<3>(cx, key, value).map(TensorDecl::Full),
        _ => {
            cx.error_spanned_by(
                value,
                format!(
                    "expected `{key} = diag(i_xx, i_yy, i_zz)` or \
                     `{key} = [[i_xx, i_xy, i_xz], [i_xy, i_yy, i_yz], [i_xz, i_yz, i_zz]]`"
                ),
            );
            None
        }
    }
}
