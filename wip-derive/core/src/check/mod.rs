//! Stage 2: [`crate::attr::ast::ModelDecl`] → [`crate::model::Model`]: names resolved, links ordered parents first,
//! expressions lowered, and every rule below checked.
//!
//! Each check records its errors in the [`Ctxt`] and the others still run, so one build reports
//! every independent mistake. A value that failed to parse is skipped silently (its error is
//! already recorded), which keeps one mistake from producing a cascade of messages.
//!
//! One concern per file: names and expressions (`scope`), the link tree and its frames
//! (`links`), inertias (`inertia`), constraints and velocities (`constraints`), inputs
//! (`inputs`); this file runs them in order.

mod constraints;
mod inertia;
mod inputs;
mod links;
mod scope;

use std::collections::btree_map::BTreeMap;

use proc_macro2::Span;
use syn::{DeriveInput, Ident};

use crate::attr::{self, ast::ModelDecl};
use crate::ctxt::Ctxt;
use crate::fallback::Shape;
use crate::model::{self, Coordinate, Model, Parameter};
use crate::symbol::PI;

use self::constraints::{check_constraint_rows, check_velocities};
use self::inertia::check_inertia;
use self::inputs::check_inputs;
use self::links::{check_coordinates_used, check_links, order_links};
use self::scope::{Name, Scope};

/// Parses and checks `#[derive(Model)]` input: the checked model, or every error found.
///
/// # Errors
///
/// Every independent mistake in the input, each spanned at the user's tokens: parse errors
/// first, then the errors of the checks.
pub fn from_derive_input(input: &DeriveInput) -> Result<Model, Vec<syn::Error>> {
    check_derive_input(input).map_err(|(errors, _)| errors)
}

/// [`from_derive_input`], with, on failure, the model's sizes as written, for the fallback's
/// stub impls.
///
/// # Errors
///
/// As [`from_derive_input`].
pub fn check_derive_input(input: &DeriveInput) -> Result<Model, (Vec<syn::Error>, Shape)> {
    check_derive_input_in(input, None)
}

/// [`from_derive_input`] with the files a description names (`urdf = ..`, `include = ..`)
/// looked up in `crate_dir` instead of `CARGO_MANIFEST_DIR`: for tools and tests that expand a
/// model outside the proc macro.
///
/// # Errors
///
/// As [`from_derive_input`].
pub fn from_derive_input_in(
    input: &DeriveInput,
    crate_dir: &std::path::Path,
) -> Result<Model, Vec<syn::Error>> {
    check_derive_input_in(input, Some(crate_dir)).map_err(|(errors, _)| errors)
}

fn check_derive_input_in(
    input: &DeriveInput,
    crate_dir: Option<&std::path::Path>,
) -> Result<Model, (Vec<syn::Error>, Shape)> {
    let cx = Ctxt::new();
    let decl = attr::parse(&cx, input, crate_dir);
    let model = decl.as_ref().and_then(|decl| check_model(&cx, decl));
    let shape = || Shape::of_input(input, decl.as_ref());
    cx.check().map_err(|errors| (errors, shape()))?;
    model.ok_or_else(|| {
        let error = syn::Error::new(
            Span::call_site(),
            "internal error in wip-derive: the model could not be built, but no error was reported",
        );
        (vec![error], shape())
    })
}

/// Runs every check; `Some` only when the model could be built completely (the caller still
/// consults the `Ctxt`).
pub fn check_model(cx: &Ctxt, decl: &ModelDecl) -> Option<Model> {
    let parameters = check_parameters(cx, decl);
    let (scope, coordinates) = check_coordinates(cx, decl);

    let gravity = decl.gravity.as_ref().and_then(|g| {
        let lowered = g.each_ref().map(|e| {
            let lowered = scope.lower_constant(cx, e);
            scope.check_constant(cx, e, "gravity", "it is a constant vector in the base frame");
            lowered
        });
        let [x, y, z] = lowered;
        Some([x?, y?, z?])
    });

    let (links, frame_arguments) = check_links(cx, &scope, decl);

    if let (Some(coordinates), Some(arguments)) = (&coordinates, &frame_arguments) {
        // Without any link, "missing `#[body]`" has been reported; every coordinate being
        // unused would only repeat it.
        if !decl.links.is_empty() {
            check_coordinates_used(cx, coordinates, arguments);
        }
    }

    let links = order_links(links?)?;
    let n = coordinates.as_ref().map_or(0, Vec::len);
    // Rows, then inputs, then velocities: one build's errors keep the order they have always
    // had (the attributes' before those of `#[model]`'s `velocities(...)` and `null_space`).
    let rows = check_constraint_rows(cx, &scope, &decl.constraints, &links, n);
    let inputs = check_inputs(cx, &scope, &decl.inputs, &links);
    let constraints = check_velocities(cx, &scope, &decl.constraints, rows, n);
    let limits = joint_limits(decl, coordinates.as_deref().unwrap_or(&[]));
    Some(Model {
        ident: decl.ident.clone(),
        span: decl.span,
        parameters: parameters?,
        coordinates: coordinates?.into_iter().map(|ident| Coordinate { ident }).collect(),
        links,
        gravity: gravity?,
        constraints: constraints?,
        inputs: inputs?,
        sources: decl.sources.clone(),
        limits,
    })
}

/// The URDF's limits, by coordinate index (the URDF reader named only its own coordinates).
fn joint_limits(decl: &ModelDecl, coordinates: &[Ident]) -> Vec<model::JointLimit> {
    decl.limits
        .iter()
        .filter_map(|l| {
            let coordinate = coordinates.iter().position(|c| *c == l.coordinate)?;
            Some(model::JointLimit {
                coordinate,
                lower: l.lower,
                upper: l.upper,
                effort: l.effort,
                velocity: l.velocity,
            })
        })
        .collect()
}

/// Each field becomes a parameter.
///
/// A field named `pi` is rejected: `pi` always means π in expressions, so such a parameter could
/// never be used and would silently be ignored.
fn check_parameters(cx: &Ctxt, decl: &ModelDecl) -> Option<Vec<Parameter>> {
    let mut parameters = Vec::with_capacity(decl.parameters.len());
    let mut complete = true;
    for p in &decl.parameters {
        if p.ident == PI {
            cx.error_spanned_by(
                &p.ident,
                "a parameter cannot be named `pi`, which always means π in expressions: rename the field",
            );
        }
        match p.ty {
            Some(ty) => parameters.push(Parameter { ident: p.ident.clone(), ty, folded: p.folded }),
            None => complete = false,
        }
    }
    complete.then_some(parameters)
}

/// `coordinates(...)` must list at least one name (ensured by `attr`), each once, none equal to a
/// parameter or to `pi`.
///
/// A coordinate with the name of a field would make every expression using that name ambiguous,
/// and `pi` is the constant π. The order written is the order of q in the generated code.
fn check_coordinates(cx: &Ctxt, decl: &ModelDecl) -> (Scope, Option<Vec<Ident>>) {
    let mut names = BTreeMap::new();
    let mut all = Vec::new();
    for (i, p) in decl.parameters.iter().enumerate() {
        names.entry(p.ident.to_string()).or_insert(Name::Parameter(i));
        all.push(p.ident.to_string());
    }
    let mut coordinates: Vec<Ident> = Vec::new();
    let mut complete = decl.coordinates.is_some();
    for ident in decl.coordinates.iter().flatten() {
        let text = ident.to_string();
        if ident == PI {
            cx.error_spanned_by(
                ident,
                "a coordinate cannot be named `pi`, which always means π in expressions: rename it",
            );
            complete = false;
        } else if coordinates.iter().any(|c| c == ident) {
            cx.error_spanned_by(
                ident,
                format!("coordinate `{ident}` is listed twice in `coordinates(...)`: remove one"),
            );
            complete = false;
        } else if let Some(Name::Parameter(_)) = names.get(&text) {
            cx.error_spanned_by(
                ident,
                format!("coordinate `{ident}` has the same name as the parameter field `{ident}`: rename one of them"),
            );
            complete = false;
        } else {
            names.insert(text.clone(), Name::Coordinate(coordinates.len()));
            all.push(text);
            coordinates.push(ident.clone());
        }
    }
    names.insert(PI.0.to_owned(), Name::Pi);
    all.push(PI.0.to_owned());
    let report_unknown = decl.coordinates.is_some();
    (Scope { names, all, report_unknown }, complete.then_some(coordinates))
}
