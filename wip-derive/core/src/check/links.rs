//! The link tree: unique names, parents that exist and close no cycle, frames lowered, every
//! coordinate used, links ordered parents first.

use std::collections::btree_map::{BTreeMap, Entry};

use syn::Ident;

use crate::attr::ast::{self, LinkDecl, ModelDecl};
use crate::ctxt::{did_you_mean, quoted_list, Ctxt};
use crate::model::{self, Elementary, ElementaryKind, Inertia, Link};
use crate::symbol::LINK;

use super::check_inertia;
use super::scope::Scope;

/// The index of the link named `ident` (a constraint's or an input's body), or an error at the
/// name listing the closest link names (or all of them).
pub(super) fn link_index(cx: &Ctxt, links: &[Link], ident: &Ident) -> Option<usize> {
    let found = links.iter().position(|l| l.name == *ident);
    if found.is_none() {
        let names: Vec<String> = links.iter().map(|l| l.name.to_string()).collect();
        let hint = did_you_mean(&ident.to_string(), names.iter().map(String::as_str))
            .unwrap_or_else(|| {
                format!(
                    ": the links are {}",
                    quoted_list(&names.iter().map(String::as_str).collect::<Vec<_>>(), "and")
                )
            });
        cx.error_spanned_by(ident, format!("unknown link `{ident}`{hint}"));
    }
    found
}

/// A link after name resolution, still in written order.
pub(super) struct CheckedLink<'a> {
    decl: &'a LinkDecl,
    name: Ident,
    /// Written index of the parent.
    parent: Option<usize>,
    frame: Vec<Elementary>,
    inertia: Inertia,
}

/// Link names must be unique and every `parent` must name another link, without cycles; then
/// each link's frame and inertia are checked.
///
/// The links, `None` when anything about them is wrong or could not be parsed; and every frame
/// argument, `None` when some frame could not be parsed or lowered.
#[allow(clippy::type_complexity)] // the two results named above
pub(super) fn check_links<'a>(
    cx: &Ctxt,
    scope: &Scope,
    decl: &'a ModelDecl,
) -> (Option<Vec<CheckedLink<'a>>>, Option<Vec<model::Expr>>) {
    let mut complete = true;
    let mut index_of: BTreeMap<String, usize> = BTreeMap::new();
    for (i, link) in decl.links.iter().enumerate() {
        let Some(name) = &link.name else {
            complete = false;
            continue;
        };
        match index_of.entry(name.to_string()) {
            Entry::Occupied(_) => {
                cx.error_spanned_by(
                    name,
                    format!("link `{name}` is declared twice: give each `#[{LINK}(...)]` a different `name`"),
                );
                complete = false;
            }
            Entry::Vacant(slot) => {
                slot.insert(i);
            }
        }
    }
    let all_named = decl.links.iter().all(|l| l.name.is_some());

    let mut parents = Vec::with_capacity(decl.links.len());
    for link in &decl.links {
        let parent = match &link.parent {
            None => None,
            Some(parent) => match index_of.get(&parent.to_string()) {
                Some(&p) => Some(p),
                None => {
                    // With an unnamed link, the parent may well be that one: stay quiet.
                    if all_named {
                        let names: Vec<&str> = index_of.keys().map(String::as_str).collect();
                        let message = match did_you_mean(&parent.to_string(), names.iter().copied()) {
                            Some(suggestion) => format!("unknown parent link `{parent}`{suggestion}"),
                            None => format!(
                                "unknown parent link `{parent}`: the links are {}; remove `parent` to \
                                 attach the link to the base frame",
                                quoted_list(&names, "and")
                            ),
                        };
                        cx.error_spanned_by(parent, message);
                    }
                    complete = false;
                    None
                }
            },
        };
        parents.push(parent);
    }
    if !check_parent_cycles(cx, decl, &parents) {
        complete = false;
    }

    let mut links = Vec::with_capacity(decl.links.len());
    let mut frame_arguments = Some(Vec::new());
    for (link, parent) in decl.links.iter().zip(&parents) {
        let described =
            link.name.as_ref().map_or_else(|| "this link".to_owned(), |n| format!("link `{n}`"));
        let frame = link.frame.as_ref().and_then(|f| check_frame(cx, scope, f));
        match (&frame, &mut frame_arguments) {
            (Some(frame), Some(arguments)) => {
                arguments.extend(frame.iter().map(|e| e.argument.clone()))
            }
            _ => frame_arguments = None,
        }
        let inertia = link.inertia.as_ref().and_then(|i| check_inertia(cx, scope, &described, i));
        match (&link.name, frame, inertia) {
            (Some(name), Some(frame), Some(inertia)) => links.push(CheckedLink {
                decl: link,
                name: name.clone(),
                parent: *parent,
                frame,
                inertia,
            }),
            _ => complete = false,
        }
    }
    (complete.then_some(links), frame_arguments)
}

/// Following `parent` from any link must end at the base frame.
///
/// A cycle of parents has no base to hang from, so the forward kinematics would never end. Each
/// cycle is reported once, at the `parent = ...` of its first link in written order. Returns
/// `false` if there was a cycle.
pub(super) fn check_parent_cycles(cx: &Ctxt, decl: &ModelDecl, parents: &[Option<usize>]) -> bool {
    let n = parents.len();
    // 0 = not visited, 1 = on the current path, 2 = done.
    let mut state = vec![0u8; n];
    let mut ok = true;
    for start in 0..n {
        let mut path = Vec::new();
        let mut at = Some(start);
        while let Some(i) = at {
            match state[i] {
                2 => break,
                1 => {
                    let Some(pos) = path.iter().position(|&p| p == i) else { break };
                    let cycle = &path[pos..];
                    report_cycle(cx, decl, cycle);
                    ok = false;
                    break;
                }
                _ => {
                    state[i] = 1;
                    path.push(i);
                    at = parents[i];
                }
            }
        }
        for i in path {
            state[i] = 2;
        }
    }
    ok
}

pub(super) fn report_cycle(cx: &Ctxt, decl: &ModelDecl, cycle: &[usize]) {
    let Some(&first) = cycle.iter().min() else { return };
    let Some(pos) = cycle.iter().position(|&i| i == first) else { return };
    let name = |i: usize| decl.links[i].name.as_ref().map_or_else(String::new, ToString::to_string);
    let mut chain: Vec<String> =
        cycle[pos..].iter().chain(&cycle[..pos]).map(|&i| format!("`{}`", name(i))).collect();
    let Some(parent) = &decl.links[first].parent else { return };
    let message = if cycle.len() == 1 {
        format!(
            "link `{}` is its own parent: remove `parent = {parent}` or name another link",
            name(first)
        )
    } else {
        chain.push(format!("`{}`", name(first)));
        format!(
            "links {} form a cycle of parents (each arrow points to the parent): one of them must \
             hang from the base frame, so remove one `parent = ...`",
            chain.join(" → ")
        )
    };
    cx.error_spanned_by(parent, message);
}

/// Lowers each factor of a frame; a rotation's angle must be affine in the coordinates.
pub(super) fn check_frame(
    cx: &Ctxt,
    scope: &Scope,
    frame: &[ast::ElementaryDecl],
) -> Option<Vec<Elementary>> {
    let factors: Vec<Option<Elementary>> = frame
        .iter()
        .map(|factor| {
            let argument = scope.lower(cx, &factor.argument);
            if factor.kind == ElementaryKind::Rotation {
                scope.check_rotation_affine(cx, &factor.transform, &factor.argument);
            }
            Some(Elementary { kind: factor.kind, axis: factor.axis, argument: argument? })
        })
        .collect();
    factors.into_iter().collect()
}

/// Every coordinate must appear in some link's frame.
///
/// A coordinate that moves nothing has a zero row and column in the mass matrix, which is then
/// singular and the forward dynamics undefined. Only checked when every frame was parsed, so a
/// coordinate used in a malformed frame is not reported as unused.
pub(super) fn check_coordinates_used(
    cx: &Ctxt,
    coordinates: &[Ident],
    frame_arguments: &[model::Expr],
) {
    for (j, ident) in coordinates.iter().enumerate() {
        let used = frame_arguments.iter().any(|a| a.mentions_coordinate(j));
        if !used {
            cx.error_spanned_by(
                ident,
                format!(
                    "coordinate `{ident}` does not move any link, so the mass matrix would be \
                     singular: use it in a `frame = [...]` or remove it"
                ),
            );
        }
    }
}

/// Orders the links parents first, otherwise as written (the stable topological order: at each
/// step the first written link whose parent is already placed). `None` only if the parents have
/// a cycle, which `check_parent_cycles` has reported.
pub(super) fn order_links(links: Vec<CheckedLink>) -> Option<Vec<Link>> {
    let n = links.len();
    let mut order = Vec::with_capacity(n);
    let mut new_index = vec![None; n];
    while order.len() < n {
        let next = (0..n).find(|&i| {
            new_index[i].is_none() && links[i].parent.is_none_or(|p| new_index[p].is_some())
        })?;
        new_index[next] = Some(order.len());
        order.push(next);
    }
    let mut slots: Vec<Option<CheckedLink>> = links.into_iter().map(Some).collect();
    order
        .into_iter()
        .map(|i| {
            let link = slots[i].take()?;
            let parent = match link.parent {
                Some(p) => Some(new_index[p]?),
                None => None,
            };
            Some(Link {
                name: link.name,
                parent,
                frame: link.frame,
                inertia: link.inertia,
                span: link.decl.span,
            })
        })
        .collect()
}
