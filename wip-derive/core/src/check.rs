//! Stage 2: [`ast::ModelDecl`] → [`model::Model`]: names resolved, links ordered parents first,
//! expressions lowered, and every rule below checked.
//!
//! Each check records its errors in the [`Ctxt`] and the others still run, so one build reports
//! every independent mistake. A value that failed to parse is skipped silently (its error is
//! already recorded), which keeps one mistake from producing a cascade of messages.

use std::collections::btree_map::{BTreeMap, Entry};

use proc_macro2::Span;
use syn::{DeriveInput, Ident};

use crate::attr::ast::Func;
use crate::attr::{
    self,
    ast::{self, BinOp, ExprKind, InertiaDecl, LinkDecl, MatrixDecl, ModelDecl, TensorDecl},
};
use crate::ctxt::{did_you_mean, quoted_list, Ctxt, SpanRange};
use crate::fallback::Shape;
use crate::model::{
    self, ConstraintRow, Constraints, Coordinate, Elementary, ElementaryKind, Inertia, Input, Link,
    Model, Parameter, Velocity,
};
use crate::sym::rational::Rational;
use crate::symbol::{LINK, PI};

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

/// What a name in an expression refers to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Name {
    Parameter(usize),
    Coordinate(usize),
    Pi,
}

/// The names expressions may use.
struct Scope {
    names: BTreeMap<String, Name>,
    /// Every name, for suggestions: parameters, then coordinates, then `pi`.
    all: Vec<String>,
    /// `false` when `coordinates(...)` is missing or malformed: then an unknown name is most
    /// likely a coordinate, and reporting each use would only repeat that error.
    report_unknown: bool,
}

/// What an expression being lowered stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Value {
    /// A frame's argument, a constraint row: coordinates may appear.
    MayDependOnState,
    /// A mass, centre of mass, inertia, gravity, a radius, an input's direction or point: an
    /// unknown name there can only be a missing field, never a coordinate, and the message must
    /// not offer one.
    Constant,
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
    let constraints = check_constraints(cx, &scope, &decl.constraints, &links, n);
    let limits = joint_limits(decl, coordinates.as_deref().unwrap_or(&[]));
    Some(Model {
        ident: decl.ident.clone(),
        span: decl.span,
        parameters: parameters?,
        coordinates: coordinates?.into_iter().map(|ident| Coordinate { ident }).collect(),
        links,
        gravity: gravity?,
        constraints: constraints?,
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

/// A link after name resolution, still in written order.
struct CheckedLink<'a> {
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
fn check_links<'a>(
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
fn check_parent_cycles(cx: &Ctxt, decl: &ModelDecl, parents: &[Option<usize>]) -> bool {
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

fn report_cycle(cx: &Ctxt, decl: &ModelDecl, cycle: &[usize]) {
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
fn check_frame(cx: &Ctxt, scope: &Scope, frame: &[ast::ElementaryDecl]) -> Option<Vec<Elementary>> {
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

/// Lowers and checks a link's inertia.
fn check_inertia(cx: &Ctxt, scope: &Scope, described: &str, decl: &InertiaDecl) -> Option<Inertia> {
    match decl {
        InertiaDecl::Rigid { mass, com, tensor } => {
            let mass_expr = scope.lower_constant(cx, mass);
            scope.check_constant(
                cx,
                mass,
                &format!("the mass of {described}"),
                CONSTANT_IN_LINK_FRAME,
            );
            if let Some(m) = &mass_expr {
                check_mass_sign(cx, described, mass, m);
            }
            let com_expr = match com {
                None => Some(zeros()),
                Some(com) => {
                    let lowered = com.each_ref().map(|e| {
                        let lowered = scope.lower_constant(cx, e);
                        let what = format!("the centre of mass of {described}");
                        scope.check_constant(cx, e, &what, CONSTANT_IN_LINK_FRAME);
                        lowered
                    });
                    let [x, y, z] = lowered;
                    Some([x?, y?, z?])
                }
            };
            let tensor_expr = match tensor {
                None => Some([zeros(), zeros(), zeros()]),
                Some(TensorDecl::Diag { entries, span }) => {
                    let what = format!("the inertia of {described}");
                    let d = lower_all(cx, scope, entries, &what)?;
                    let [a, b, c] = d;
                    let tensor = [
                        [a, model::Expr::zero(), model::Expr::zero()],
                        [model::Expr::zero(), b, model::Expr::zero()],
                        [model::Expr::zero(), model::Expr::zero(), c],
                    ];
                    let diagonal = [&entries[0], &entries[1], &entries[2]];
                    check_tensor_physical(cx, described, &tensor, diagonal, *span, true);
                    Some(tensor)
                }
                Some(TensorDecl::Full(matrix)) => {
                    let what = format!("the inertia of {described}");
                    let tensor = lower_matrix(cx, scope, matrix, &what)?;
                    if check_symmetric(
                        cx,
                        described,
                        "inertia tensor",
                        &tensor,
                        matrix,
                        inertia_entry_name,
                    ) {
                        let diagonal =
                            [&matrix.entries[0][0], &matrix.entries[1][1], &matrix.entries[2][2]];
                        check_tensor_physical(cx, described, &tensor, diagonal, matrix.span, false);
                    }
                    Some(tensor)
                }
            };
            Some(Inertia::Rigid { mass: mass_expr?, com: com_expr?, tensor: tensor_expr? })
        }
        InertiaDecl::Pseudo(matrix) => {
            let what = format!("the pseudo-inertia of {described}");
            let j = lower_matrix(cx, scope, matrix, &what)?;
            if check_symmetric(cx, described, "pseudo-inertia", &j, matrix, pseudo_entry_name) {
                check_pseudo_inertia_psd(cx, described, &j, matrix.span);
            }
            Some(Inertia::Pseudo(j))
        }
    }
}

const CONSTANT_IN_LINK_FRAME: &str =
    "mass, centre of mass and inertia are constants of the link frame";

fn zeros() -> [model::Expr; 3] {
    [model::Expr::zero(), model::Expr::zero(), model::Expr::zero()]
}

/// Lowers `N` entries that must not depend on the coordinates; reports every failure.
fn lower_all<const N: usize>(
    cx: &Ctxt,
    scope: &Scope,
    entries: &[ast::Expr; N],
    what: &str,
) -> Option<[model::Expr; N]> {
    let lowered: Vec<Option<model::Expr>> = entries
        .iter()
        .map(|e| {
            let lowered = scope.lower_constant(cx, e);
            scope.check_constant(cx, e, what, CONSTANT_IN_LINK_FRAME);
            lowered
        })
        .collect();
    lowered.into_iter().collect::<Option<Vec<_>>>()?.try_into().ok()
}

fn lower_matrix<const N: usize>(
    cx: &Ctxt,
    scope: &Scope,
    matrix: &MatrixDecl<N>,
    what: &str,
) -> Option<[[model::Expr; N]; N]> {
    let rows: Vec<Option<[model::Expr; N]>> =
        matrix.entries.iter().map(|row| lower_all(cx, scope, row, what)).collect();
    rows.into_iter().collect::<Option<Vec<_>>>()?.try_into().ok()
}

/// A literal mass must not be negative.
///
/// Negative mass makes the mass matrix indefinite, so the forward dynamics would be meaningless;
/// only constant masses can be checked here, the runtime checks the parameter values.
fn check_mass_sign(cx: &Ctxt, described: &str, written: &ast::Expr, mass: &model::Expr) {
    if mass.as_constant().is_some_and(Rational::is_negative) {
        cx.error_spanned_by(
            written.span,
            format!(
                "{described} has negative mass `{written}`: a mass must be ≥ 0 (`mass = 0` for a massless frame)"
            ),
        );
    }
}

/// `I_xy` for row 0, column 1.
fn inertia_entry_name(i: usize, j: usize) -> String {
    const AXES: [char; 3] = ['x', 'y', 'z'];
    format!("I_{}{} (row {}, column {})", AXES[i], AXES[j], i + 1, j + 1)
}

fn pseudo_entry_name(i: usize, j: usize) -> String {
    format!("row {}, column {}", i + 1, j + 1)
}

/// A full inertia tensor or a pseudo-inertia must be symmetric, entry by entry as written.
///
/// Both are symmetric by definition; an asymmetric one is a typo (usually a sign), and using
/// either triangle silently would hide it. The comparison is structural (`y * m` is not `m * y`),
/// so the message asks for the same expression in both places. Returns `true` if symmetric.
fn check_symmetric<const N: usize>(
    cx: &Ctxt,
    described: &str,
    what: &str,
    lowered: &[[model::Expr; N]; N],
    written: &MatrixDecl<N>,
    entry_name: fn(usize, usize) -> String,
) -> bool {
    let mut symmetric = true;
    for (i, row) in lowered.iter().enumerate() {
        for (j, entry) in row.iter().enumerate().skip(i + 1) {
            if *entry != lowered[j][i] {
                symmetric = false;
                cx.error_spanned_by(
                    written.entries[j][i].span,
                    format!(
                        "{what} of {described} is not symmetric: {} is `{}` but {} is `{}`; write the \
                         same expression in both",
                        entry_name(i, j),
                        written.entries[i][j],
                        entry_name(j, i),
                        written.entries[j][i],
                    ),
                );
            }
        }
    }
    symmetric
}

/// A literal inertia tensor must be one that a rigid body can have.
///
/// The moments of inertia on the diagonal must not be negative, and the whole tensor must make
/// `Σ = tr(I)/2·E − I = ∫ r rᵀ dm` positive semidefinite (chapter eq. 3.46: Σ is the upper-left
/// block of the pseudo-inertia). For a diagonal tensor that is the triangle inequality between
/// the moments. Only tensors whose entries are all numbers are checked (the runtime checks
/// parameter values); a violation would make the mass matrix indefinite for some motion.
fn check_tensor_physical(
    cx: &Ctxt,
    described: &str,
    tensor: &[[model::Expr; 3]; 3],
    diagonal: [&ast::Expr; 3],
    span: SpanRange,
    is_diag: bool,
) {
    const NAMES: [&str; 3] = ["I_xx", "I_yy", "I_zz"];
    let mut negative = false;
    for (k, written) in diagonal.iter().enumerate() {
        if tensor[k][k].as_constant().is_some_and(Rational::is_negative) {
            negative = true;
            cx.error_spanned_by(
                written.span,
                format!(
                    "moment of inertia {} of {described} is negative (`{written}`): moments of inertia must be ≥ 0",
                    NAMES[k]
                ),
            );
        }
    }
    if negative {
        return;
    }
    let Some(values) = constant_matrix(tensor) else { return };
    let what = if is_diag {
        format!("inertia `diag({}, {}, {})`", diagonal[0], diagonal[1], diagonal[2])
    } else {
        "inertia tensor".to_owned()
    };
    let Some(sigma) = sigma_of(&values) else {
        cx.error_spanned_by(span, too_large(&what, described));
        return;
    };
    match first_negative_principal_minor(&sigma) {
        Err(()) => cx.error_spanned_by(span, too_large(&what, described)),
        Ok(None) => {}
        Ok(Some((rows, _))) if rows.len() == 1 => {
            let k = rows[0];
            let (a, b) = ((k + 1) % 3, (k + 2) % 3);
            let (a, b) = (a.min(b), a.max(b));
            cx.error_spanned_by(
                span,
                format!(
                    "{what} of {described} violates the triangle inequality: {} ≤ {} + {} must hold \
                     (here {} > {} + {})",
                    NAMES[k], NAMES[a], NAMES[b], values[k][k], values[a][a], values[b][b]
                ),
            );
        }
        Ok(Some((rows, minor))) => cx.error_spanned_by(
            span,
            format!(
                "{what} of {described} is not physically possible: its products of inertia are too \
                 large for its moments (`tr(I)/2·E − I` must be positive semidefinite, but its \
                 principal minor of rows {} is {minor})",
                quoted_rows(&rows)
            ),
        ),
    }
}

/// A literal pseudo-inertia must be positive semidefinite.
///
/// `J = ∫ [r; 1][r; 1]ᵀ dm` (chapter eq. 3.46) is positive semidefinite for every rigid body;
/// the kinetic energy `½ tr(Ṫ J Ṫᵀ)` would otherwise be negative for some motion. Checked when
/// all entries are numbers, through all principal minors, exactly.
fn check_pseudo_inertia_psd(
    cx: &Ctxt,
    described: &str,
    j: &[[model::Expr; 4]; 4],
    span: SpanRange,
) {
    let Some(values) = constant_matrix(j) else { return };
    match first_negative_principal_minor(&values) {
        Err(()) => cx.error_spanned_by(span, too_large("pseudo-inertia", described)),
        Ok(None) => {}
        Ok(Some((rows, minor))) => cx.error_spanned_by(
            span,
            format!(
                "pseudo-inertia of {described} is not positive semidefinite, so no rigid body has it: \
                 its principal minor of rows {} is {minor}, and every principal minor must be ≥ 0",
                quoted_rows(&rows)
            ),
        ),
    }
}

fn too_large(what: &str, described: &str) -> String {
    format!("{what} of {described} has numbers too large to check exactly: use smaller units")
}

fn quoted_rows(rows: &[usize]) -> String {
    let rows: Vec<String> = rows.iter().map(|r| (r + 1).to_string()).collect();
    match rows.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} and {last}", rest.join(", ")),
        _ => rows.join(""),
    }
}

fn constant_matrix<const N: usize>(m: &[[model::Expr; N]; N]) -> Option<Vec<Vec<Rational>>> {
    m.iter().map(|row| row.iter().map(model::Expr::as_constant).collect()).collect()
}

/// `tr(I)/2·E − I`.
fn sigma_of(values: &[Vec<Rational>]) -> Option<Vec<Vec<Rational>>> {
    let trace = values[0][0].checked_add(values[1][1])?.checked_add(values[2][2])?;
    let half = trace.checked_div(Rational::int(2))?;
    let mut sigma = Vec::with_capacity(3);
    for (i, row) in values.iter().enumerate() {
        let mut out = Vec::with_capacity(3);
        for (j, &v) in row.iter().enumerate() {
            let diagonal = if i == j { half } else { Rational::ZERO };
            out.push(diagonal.checked_sub(v)?);
        }
        sigma.push(out);
    }
    Some(sigma)
}

/// The first principal minor (by size, then rows) that is negative, with its rows;
/// `Err` on arithmetic overflow. A symmetric matrix is positive semidefinite exactly when none is.
#[allow(clippy::type_complexity)] // (rows, value) of the failing minor, or overflow
fn first_negative_principal_minor(
    m: &[Vec<Rational>],
) -> Result<Option<(Vec<usize>, Rational)>, ()> {
    let n = m.len();
    for size in 1..=n {
        for mask in 1u32..(1 << n) {
            if mask.count_ones() as usize != size {
                continue;
            }
            let rows: Vec<usize> = (0..n).filter(|i| mask & (1 << i) != 0).collect();
            let sub: Vec<Vec<Rational>> =
                rows.iter().map(|&i| rows.iter().map(|&j| m[i][j]).collect()).collect();
            let det = determinant(&sub).ok_or(())?;
            if det.is_negative() {
                return Ok(Some((rows, det)));
            }
        }
    }
    Ok(None)
}

/// Laplace expansion along the first row; fine for the 4×4 matrices here.
fn determinant(m: &[Vec<Rational>]) -> Option<Rational> {
    match m.len() {
        0 => Some(Rational::ONE),
        1 => Some(m[0][0]),
        n => {
            let mut det = Rational::ZERO;
            for col in 0..n {
                if m[0][col].is_zero() {
                    continue;
                }
                let minor: Vec<Vec<Rational>> = m[1..]
                    .iter()
                    .map(|row| {
                        row.iter().enumerate().filter(|&(j, _)| j != col).map(|(_, &v)| v).collect()
                    })
                    .collect();
                let term = m[0][col].checked_mul(determinant(&minor)?)?;
                det = if col % 2 == 0 { det.checked_add(term)? } else { det.checked_sub(term)? };
            }
            Some(det)
        }
    }
}

/// Every coordinate must appear in some link's frame.
///
/// A coordinate that moves nothing has a zero row and column in the mass matrix, which is then
/// singular and the forward dynamics undefined. Only checked when every frame was parsed, so a
/// coordinate used in a malformed frame is not reported as unused.
fn check_coordinates_used(cx: &Ctxt, coordinates: &[Ident], frame_arguments: &[model::Expr]) {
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
fn order_links(links: Vec<CheckedLink>) -> Option<Vec<Link>> {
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

impl Scope {
    fn resolve(&self, ident: &Ident) -> Option<Name> {
        self.names.get(&ident.to_string()).copied()
    }

    /// Resolves names and checks divisors; reports every unknown name and every bad divisor.
    fn lower(&self, cx: &Ctxt, e: &ast::Expr) -> Option<model::Expr> {
        self.lower_as(cx, e, Value::MayDependOnState)
    }

    fn lower_as(&self, cx: &Ctxt, e: &ast::Expr, value: Value) -> Option<model::Expr> {
        use model::Expr as M;
        let boxed = |e: &ast::Expr| self.lower_as(cx, e, value).map(Box::new);
        match &e.kind {
            ExprKind::Number(value, _) => Some(M::Number(*value)),
            ExprKind::Ident(ident) => match self.resolve(ident) {
                Some(Name::Parameter(i)) => Some(M::Parameter(i)),
                Some(Name::Coordinate(j)) => Some(M::Coordinate(j)),
                Some(Name::Pi) => Some(M::Pi),
                None => {
                    if self.report_unknown {
                        self.report_unknown(cx, ident, value);
                    }
                    None
                }
            },
            ExprKind::Paren(a) => self.lower_as(cx, a, value),
            ExprKind::Neg(a) => Some(M::Neg(boxed(a)?)),
            ExprKind::Binary(op, a, b) => {
                let (la, lb) = (boxed(a), boxed(b));
                if *op == BinOp::Div {
                    self.check_divisor(cx, b, &format!("cannot divide by `{b}`"), "a divisor");
                }
                let (la, lb) = (la?, lb?);
                Some(match op {
                    BinOp::Add => M::Add(la, lb),
                    BinOp::Sub => M::Sub(la, lb),
                    BinOp::Mul => M::Mul(la, lb),
                    BinOp::Div => M::Div(la, lb),
                })
            }
            ExprKind::Pow(a, n) => {
                let la = boxed(a);
                if *n < 0 {
                    let what = format!("cannot raise `{a}` to the negative power {n}");
                    self.check_divisor(cx, a, &what, "the base of a negative power");
                }
                Some(M::Pow(la?, *n))
            }
            ExprKind::Func(Func::Sin, a) => Some(M::Sin(boxed(a)?)),
            ExprKind::Func(Func::Cos, a) => Some(M::Cos(boxed(a)?)),
            ExprKind::Func(Func::Dot, a) => match &a.unparen().kind {
                ExprKind::Ident(ident) => match self.resolve(ident) {
                    Some(Name::Coordinate(j)) => Some(M::Velocity(j)),
                    _ => {
                        cx.error_spanned_by(
                            a.span,
                            format!("`dot({a})` needs a coordinate: `dot(q)` is the rate of coordinate `q`"),
                        );
                        None
                    }
                },
                _ => {
                    cx.error_spanned_by(
                        a.span,
                        format!("`dot({a})` needs a coordinate name, like `dot(theta)`"),
                    );
                    None
                }
            },
            ExprKind::Invalid(_, parts) => {
                for part in parts {
                    self.lower_as(cx, part, value);
                }
                None
            }
        }
    }

    /// [`Scope::lower`] for a value that must not depend on the state (see `constant`).
    fn lower_constant(&self, cx: &Ctxt, e: &ast::Expr) -> Option<model::Expr> {
        self.lower_as(cx, e, Value::Constant)
    }

    /// An unknown name: the closest known names if any, and always how to declare it, as a
    /// field or (where the state may appear) as a coordinate.
    fn report_unknown(&self, cx: &Ctxt, ident: &Ident, value: Value) {
        let constant = value == Value::Constant;
        let known: Vec<&str> = self
            .all
            .iter()
            .map(String::as_str)
            .filter(|n| !constant || !matches!(self.names.get(*n), Some(Name::Coordinate(_))))
            .collect();
        let close = did_you_mean(&ident.to_string(), known.iter().copied());
        let message = match (constant, close) {
            (true, Some(suggestion)) => format!(
                "unknown parameter `{ident}`{suggestion} Otherwise add a field `{ident}: f64` to \
                 the struct (this value is a constant, so it cannot be a coordinate)"
            ),
            (true, None) => format!(
                "unknown parameter `{ident}`: add a field `{ident}: f64` to the struct (this value \
                 is a constant, so it cannot be a coordinate), or use one of {}",
                quoted_list(&known, "or")
            ),
            (false, Some(suggestion)) => format!(
                "unknown parameter or coordinate `{ident}`{suggestion} Otherwise declare it: add \
                 `{ident}` to `coordinates(...)` if it is a generalized coordinate, or a field \
                 `{ident}: f64` if it is a parameter"
            ),
            (false, None) => format!(
                "unknown parameter or coordinate `{ident}`: declare it (add `{ident}` to \
                 `coordinates(...)` if it is a generalized coordinate, or a field `{ident}: f64` if \
                 it is a parameter) or use one of {}",
                quoted_list(&known, "or")
            ),
        };
        cx.error_spanned_by(ident, message);
    }

    /// The right-hand side of `/` and the base of a negative `powi` must be a monomial: a
    /// product or quotient of numbers, parameters, `pi` and their integer powers, and not
    /// literally zero.
    ///
    /// The symbolic engine keeps expressions as polynomials in the coordinates with coefficients
    /// that are rational functions of monomials; dividing by a sum or by anything that depends on
    /// the state would leave that form (and could divide by zero at run time), and a literal zero
    /// is certainly a mistake. A sum of parameters can always become a parameter of its own.
    fn check_divisor(&self, cx: &Ctxt, divisor: &ast::Expr, what: &str, role: &str) {
        let Some(fault) = self.divisor_fault(divisor) else { return };
        let rule = format!("{role} must be a product of numbers, parameters and `pi`");
        let message = match fault {
            DivisorFault::Sum(sum) if std::ptr::eq(sum, divisor.unparen()) => format!(
                "{what}, a sum: {rule}; add a parameter field for `{sum}` and use it instead"
            ),
            DivisorFault::Sum(sum) => format!(
                "{what}, which contains the sum `{sum}`: {rule}; add a parameter field for `{sum}` \
                 and use it instead"
            ),
            DivisorFault::Coordinate(c) => {
                format!("{what}, which depends on the coordinate `{c}`: {rule}")
            }
            DivisorFault::Zero => format!("{what}, which is zero"),
        };
        cx.error_spanned_by(divisor.span, message);
    }

    /// Why `e` cannot be a divisor, looking through everything except the divisors of nested
    /// quotients and the bases of nested negative powers (those get their own check).
    fn divisor_fault<'e>(&self, e: &'e ast::Expr) -> Option<DivisorFault<'e>> {
        match &e.kind {
            ExprKind::Number(value, _) => value.is_zero().then_some(DivisorFault::Zero),
            ExprKind::Ident(ident) => match self.resolve(ident) {
                Some(Name::Coordinate(_)) => Some(DivisorFault::Coordinate(ident)),
                _ => None,
            },
            ExprKind::Paren(a) | ExprKind::Neg(a) => self.divisor_fault(a),
            ExprKind::Binary(BinOp::Add | BinOp::Sub, ..) => Some(DivisorFault::Sum(e)),
            ExprKind::Binary(BinOp::Mul, a, b) => {
                self.divisor_fault(a).or_else(|| self.divisor_fault(b))
            }
            ExprKind::Binary(BinOp::Div, a, _) => self.divisor_fault(a),
            ExprKind::Pow(a, n) if *n > 0 => self.divisor_fault(a),
            ExprKind::Pow(..) | ExprKind::Invalid(..) => None,
            ExprKind::Func(..) => Some(DivisorFault::Sum(e)),
        }
    }

    /// A rotation's angle must be affine in the coordinates: degree at most 1, like
    /// `x / r + alpha`.
    ///
    /// With `θ = a·q + b`, `∂θ/∂q` is constant, so the derivatives of `sin θ` and `cos θ` are
    /// again `sin θ` and `cos θ` times constants: the trigonometric terms of M, C and G stay a
    /// closed family the symbolic engine simplifies exactly (`sin² + cos² = 1`). Translations
    /// carry no trigonometry and may be any polynomial.
    fn check_rotation_affine(&self, cx: &Ctxt, transform: &Ident, angle: &ast::Expr) {
        if let Some(term) = self.nonlinear_term(angle) {
            cx.error_spanned_by(
                term.span,
                format!(
                    "the angle of `{transform}` must be affine in the coordinates, like `x / r + alpha`, \
                     but `{term}` has degree {} in them: a rotation angle may only add coordinates \
                     multiplied by constants",
                    self.degree(term)
                ),
            );
        }
    }

    /// The degree in the coordinates. Divisors and negative-power bases count 0: they may not
    /// contain coordinates, which `check_divisor` reports.
    fn degree(&self, e: &ast::Expr) -> u32 {
        match &e.kind {
            ExprKind::Number(..) | ExprKind::Invalid(..) => 0,
            ExprKind::Func(Func::Dot, _) => 1,
            ExprKind::Func(..) => 2,
            ExprKind::Ident(ident) => {
                u32::from(matches!(self.resolve(ident), Some(Name::Coordinate(_))))
            }
            ExprKind::Paren(a) | ExprKind::Neg(a) | ExprKind::Binary(BinOp::Div, a, _) => {
                self.degree(a)
            }
            ExprKind::Binary(BinOp::Add | BinOp::Sub, a, b) => self.degree(a).max(self.degree(b)),
            ExprKind::Binary(BinOp::Mul, a, b) => self.degree(a).saturating_add(self.degree(b)),
            ExprKind::Pow(a, n) => self.degree(a).saturating_mul(u32::try_from(*n).unwrap_or(0)),
        }
    }

    /// The smallest sub-expression of degree ≥ 2 in the coordinates.
    fn nonlinear_term<'e>(&self, e: &'e ast::Expr) -> Option<&'e ast::Expr> {
        match &e.kind {
            ExprKind::Number(..) | ExprKind::Ident(_) | ExprKind::Invalid(..) => None,
            ExprKind::Func(..) => Some(e),
            ExprKind::Paren(a) | ExprKind::Neg(a) | ExprKind::Binary(BinOp::Div, a, _) => {
                self.nonlinear_term(a)
            }
            ExprKind::Binary(BinOp::Add | BinOp::Sub, a, b) => {
                self.nonlinear_term(a).or_else(|| self.nonlinear_term(b))
            }
            ExprKind::Binary(BinOp::Mul, ..) | ExprKind::Pow(..) => {
                let inner = match &e.kind {
                    ExprKind::Binary(_, a, b) => {
                        self.nonlinear_term(a).or_else(|| self.nonlinear_term(b))
                    }
                    ExprKind::Pow(a, _) => self.nonlinear_term(a),
                    _ => None,
                };
                inner.or_else(|| (self.degree(e) >= 2).then_some(e))
            }
        }
    }

    /// Mass, centre of mass, inertia, pseudo-inertia and gravity must not mention a coordinate.
    ///
    /// They are constants of a link frame (or of the base frame, for gravity): the chapter's
    /// derivation of M, C and G (eq. 3.46–3.59) differentiates only the frames. One error per
    /// expression, at the first coordinate in it.
    fn check_constant(&self, cx: &Ctxt, e: &ast::Expr, what: &str, why: &str) {
        if let Some(ident) = self.first_coordinate(e) {
            cx.error_spanned_by(
                ident,
                format!("{what} must not depend on the coordinate `{ident}`: {why}"),
            );
        }
    }

    fn first_coordinate<'e>(&self, e: &'e ast::Expr) -> Option<&'e Ident> {
        match &e.kind {
            ExprKind::Number(..) | ExprKind::Invalid(..) => None,
            ExprKind::Func(_, a) => self.first_coordinate(a),
            ExprKind::Ident(ident) => {
                matches!(self.resolve(ident), Some(Name::Coordinate(_))).then_some(ident)
            }
            ExprKind::Paren(a) | ExprKind::Neg(a) | ExprKind::Pow(a, _) => self.first_coordinate(a),
            ExprKind::Binary(_, a, b) => {
                self.first_coordinate(a).or_else(|| self.first_coordinate(b))
            }
        }
    }
}

/// What makes an expression unusable as a divisor.
enum DivisorFault<'e> {
    /// A sum or difference (the node itself).
    Sum(&'e ast::Expr),
    /// A coordinate.
    Coordinate(&'e Ident),
    /// A literal zero factor.
    Zero,
}

/// Resolves constraint rows, inputs and independent velocities.
///
/// Rules, and why:
/// - an explicit row has one entry per coordinate, and its `sin`/`cos` arguments are affine in the
///   coordinates (the engine's angles); it may not use `dot(..)`, since A(q) multiplies q̇;
/// - radii, torque and force directions and points are constants (they describe the hardware);
/// - independent velocities are either coordinates (their rates) or linear combinations of
///   `dot(q)` with constant coefficients, so that S(q) follows from A(q) by linear algebra;
///   with a user-given `null_space`, they only name its columns;
/// - velocities without constraints, or constraints without velocities, are errors: the reduced
///   dynamics needs both;
/// - a torque's reaction is on another body than the one it drives.
///
/// What needs the kinematics (a rolling body can spin about its axle, each input does work on
/// some coordinate, as many velocities as n − rank A and a full-rank S) is checked in
/// `dynamics::constraints`, where A(q) and B(q) are built.
fn check_constraints(
    cx: &Ctxt,
    scope: &Scope,
    decl: &ast::ConstraintsDecl,
    links: &[Link],
    n: usize,
) -> Option<Constraints> {
    let link_index = |ident: &Ident| -> Option<usize> {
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
    };
    let constant = |e: &ast::Expr, what: &str| -> Option<model::Expr> {
        scope.check_constant(cx, e, what, "it describes the hardware, not the motion");
        scope.lower_constant(cx, e)
    };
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
                let link = link_index(body);
                let other = to.as_ref().map(&link_index);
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
                let link = link_index(body);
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
    let mut inputs = Vec::new();
    for input in &decl.inputs {
        let link = link_index(&input.body);
        let reaction = input.reaction.as_ref().map(&link_index);
        // A motor's torque acts on its rotor and, reversed, on its stator: a reaction on the
        // driven body itself cancels the torque, so the input would do no work at all.
        if let Some(r) = input.reaction.as_ref().filter(|r| **r == input.body) {
            cx.error_spanned_by(
                r,
                format!(
                    "the reaction of input `{}` is on `{r}`, the body it drives, so the torque \
                     cancels itself: name the body the motor is mounted on (`reaction = chassis`), \
                     or remove `reaction` for a torque from outside the robot",
                    input.name
                ),
            );
            complete = false;
        }
        let vector = input.vector.each_ref().map(|e| constant(e, "an input direction"));
        let point = input
            .point
            .as_ref()
            .map(|p| p.each_ref().map(|e| constant(e, "a point of application")));
        if inputs.iter().any(|i: &Input| i.ident == input.name) {
            cx.error_spanned_by(
                &input.name,
                format!("input `{}` is declared twice: rename one", input.name),
            );
        }
        let [vx, vy, vz] = vector;
        let point = match point {
            Some([a, b, c]) => [a, b, c],
            None => {
                [Some(model::Expr::zero()), Some(model::Expr::zero()), Some(model::Expr::zero())]
            }
        };
        let [px, py, pz] = point;
        match (link, reaction, vx, vy, vz, px, py, pz) {
            (Some(link), reaction, Some(vx), Some(vy), Some(vz), Some(px), Some(py), Some(pz))
                if reaction.is_none_or(|r| r.is_some()) =>
            {
                inputs.push(Input {
                    ident: input.name.clone(),
                    torque: input.torque,
                    vector: [vx, vy, vz],
                    link,
                    reaction: reaction.flatten(),
                    point: [px, py, pz],
                    span: input.span,
                })
            }
            _ => complete = false,
        }
    }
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
    complete.then_some(Constraints { rows, inputs, velocities, null_space, span: decl.first })
}

impl Scope {
    /// `sin`/`cos` arguments must be affine in the coordinates; `dot(q)` only where `allow_dot`;
    /// outside `dot`, a definition of a velocity may not mention coordinates.
    fn check_state_expression(&self, cx: &Ctxt, e: &ast::Expr, allow_dot: bool) {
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

fn contains_func(e: &ast::Expr) -> bool {
    match &e.kind {
        ExprKind::Func(..) => true,
        ExprKind::Paren(a) | ExprKind::Neg(a) | ExprKind::Pow(a, _) => contains_func(a),
        ExprKind::Binary(_, a, b) => contains_func(a) || contains_func(b),
        _ => false,
    }
}
