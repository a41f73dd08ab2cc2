//! `#[model(include = "descriptions/full_wip.rs")]`: the attributes of another model, kept in a
//! file of their own so that variants state only what differs.
//!
//! The file holds outer attributes, exactly as they would stand on a struct (`#[model(..)]`,
//! `#[body(..)]`, `#[rolling(..)]`, `#[input(..)]`, `#[constraint(..)]`; comments and other
//! attributes are ignored). The including struct's attributes then apply on top: a `#[body]`
//! naming an included link replaces the keys it gives, other items are added, and
//! `coordinates(..)` and `velocities(..)` are appended to the included ones. A proc macro cannot
//! see another struct's attributes, but it can read a file; the generated code includes the file
//! so that editing it rebuilds every model that includes it.
//!
//! The included tokens carry the span of the `include = ".."` literal: an error in the file is
//! reported there, with the file named in the message where the parser gives one.

use std::path::Path;

use proc_macro2::{Group, Span, TokenStream, TokenTree};
use syn::parse::Parser;
use syn::{Attribute, LitStr};

use super::urdf::{read_beside, tracked_path};
use crate::ctxt::Ctxt;

/// The attributes of the file `lit` names; its path is added to `sources` for rebuild tracking.
pub fn read(
    cx: &Ctxt,
    lit: &LitStr,
    crate_dir: Option<&Path>,
    sources: &mut Vec<String>,
) -> Vec<Attribute> {
    let Some((found, text)) =
        read_beside(cx, lit, crate_dir, "description", "descriptions/robot.rs")
    else {
        return Vec::new();
    };
    let written = lit.value();
    let tokens: TokenStream = match text.parse() {
        Ok(tokens) => tokens,
        Err(error) => {
            cx.error_spanned_by(lit, format!("`{written}` is not valid Rust tokens: {error}"));
            return Vec::new();
        }
    };
    match Attribute::parse_outer.parse2(respan(tokens, lit.span())) {
        Ok(attrs) => {
            sources.push(tracked_path(&written, &found, crate_dir));
            attrs
        }
        Err(error) => {
            cx.error_spanned_by(
                lit,
                format!(
                    "`{written}` must hold only attributes, like `#[body(name = .., ..)]`: {error}"
                ),
            );
            Vec::new()
        }
    }
}

/// `tokens` with every span replaced by `span`.
fn respan(tokens: TokenStream, span: Span) -> TokenStream {
    tokens
        .into_iter()
        .map(|mut tree| {
            if let TokenTree::Group(g) = &tree {
                let mut group = Group::new(g.delimiter(), respan(g.stream(), span));
                group.set_span(span);
                tree = TokenTree::Group(group);
            } else {
                tree.set_span(span);
            }
            tree
        })
        .collect()
}
