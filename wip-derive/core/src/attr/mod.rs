//! Stage 1: the struct and its `#[model]` and `#[body]` attributes → [`ast::ModelDecl`].
//!
//! Every problem is recorded in the [`Ctxt`] and parsing carries on with the next key, attribute
//! or field, so independent mistakes are all reported in one build. Whatever could not be parsed
//! is left out of the declaration (see [`ast`]).

pub mod ast;
mod constraint;
mod coordinate;
mod dh;
mod expr;
mod include;
mod inertia;
mod input;
mod link;
pub mod urdf;

use proc_macro2::TokenStream;
use syn::ext::IdentExt;
use syn::parse::{Parse, ParseStream};
use syn::punctuated::Punctuated;
use syn::{parenthesized, token, Attribute, Data, DeriveInput, Fields, Ident, Meta, Token};

use self::ast::{ExprKind, LinkDecl, ModelDecl, ParameterDecl};
use crate::ctxt::{closest, quoted_list, Ctxt, SpanRange};
use crate::model::ScalarType;
use crate::symbol::{
    Symbol, BASE, CONSTRAINT, COORDINATES, GRAVITY, HOLONOMIC, INCLUDE, INPUT, LINK, MODEL,
    MODEL_KEYS, NULL_SPACE, ROLLING, URDF, VELOCITIES,
};

/// Parses the derive input. `None` when it is not a struct with named fields: then the
/// attributes cannot be interpreted (there are no parameters), so only that error is reported.
pub fn parse(
    cx: &Ctxt,
    input: &DeriveInput,
    crate_dir: Option<&std::path::Path>,
) -> Option<ModelDecl> {
    let ident = &input.ident;
    let fields = match &input.data {
        // `struct S { m: f64, .. }`
        Data::Struct(s) => match &s.fields {
            Fields::Named(named) => named,
            Fields::Unnamed(unnamed) => {
                cx.error_spanned_by(
                    unnamed,
                    format!(
                        "`#[derive(Model)]` needs named fields, one per physical parameter: write \
                         `struct {ident} {{ m: f64, .. }}`"
                    ),
                );
                return None;
            }
            Fields::Unit => {
                cx.error_spanned_by(
                    ident,
                    format!(
                        "`#[derive(Model)]` needs named fields, one per physical parameter: write \
                         `struct {ident} {{ m: f64, .. }}` (or `struct {ident} {{}}` for none)"
                    ),
                );
                return None;
            }
        },
        Data::Enum(e) => {
            cx.error_spanned_by(
                e.enum_token,
                "`#[derive(Model)]` works on a struct whose fields are the physical parameters, not on an enum",
            );
            return None;
        }
        Data::Union(u) => {
            cx.error_spanned_by(
                u.union_token,
                "`#[derive(Model)]` works on a struct whose fields are the physical parameters, not on a union",
            );
            return None;
        }
    };

    if !input.generics.params.is_empty() {
        cx.error_spanned_by(
            &input.generics,
            "`#[derive(Model)]` does not support generic parameters or lifetimes: remove them, \
             parameters are `f64` or `f32` fields and the generated functions are generic over the scalar",
        );
    } else if let Some(where_clause) = &input.generics.where_clause {
        cx.error_spanned_by(
            where_clause,
            "`#[derive(Model)]` does not support a `where` clause: remove it",
        );
    }

    let mut parameters = Vec::with_capacity(fields.named.len());
    for field in &fields.named {
        let Some(field_ident) = &field.ident else { continue };
        for attr in &field.attrs {
            if attr.path() == MODEL || attr.path() == LINK {
                cx.error_spanned_by(
                    attr,
                    format!("`#[{}(...)]` goes on the struct, not on a field", path_name(attr)),
                );
            }
        }
        let ty = scalar_type(&field.ty);
        if ty.is_none() {
            cx.error_spanned_by(
                &field.ty,
                format!(
                    "the type of parameter `{field_ident}` must be `f64` or `f32`: every field is a \
                     physical parameter, a single number"
                ),
            );
        }
        parameters.push(ParameterDecl { ident: field_ident.clone(), ty, folded: None });
    }

    // `#[model]` first: it may name a description to include and a URDF whose links a `#[body]`
    // may change.
    let mut model = ModelAttrs::default();
    for attr in input.attrs.iter().filter(|a| a.path() == MODEL) {
        parse_model_attr(cx, attr, &mut model);
    }
    let mut sources = Vec::new();
    let mut included = match model.include.clone() {
        Some(lit) => include::read(cx, &lit, crate_dir, &mut sources),
        None => Vec::new(),
    };
    let nested = included.iter().filter(|a| a.path() == MODEL).any(|a| {
        a.parse_args_with(Punctuated::<Entry, Token![,]>::parse_terminated)
            .is_ok_and(|entries| entries.iter().any(|e| e.key == INCLUDE))
    });
    if let (true, Some(lit)) = (nested, &model.include) {
        cx.error_spanned_by(
            lit,
            "an included description cannot include another: merge the two files into one",
        );
        included.clear();
    }
    if !included.is_empty() {
        let mut base = ModelAttrs::default();
        for attr in included.iter().filter(|a| a.path() == MODEL) {
            parse_model_attr(cx, attr, &mut base);
        }
        model.inherit(base);
    }
    let urdf = model.urdf.as_ref().and_then(|lit| urdf::read(cx, lit, crate_dir));
    let mut known: Vec<String> = urdf
        .iter()
        .flat_map(|u| u.links.iter().filter_map(|l| l.name.as_ref().map(Ident::to_string)))
        .collect();
    // The included description's own items, then the struct's, which may change them.
    let (mut included_links, mut included_inputs) = (Vec::new(), Vec::new());
    for attr in &included {
        let items = Items {
            links: &mut included_links,
            constraints: &mut model.constraints,
            inputs: &mut included_inputs,
        };
        parse_item(cx, attr, &known, items);
    }
    known.extend(
        included_links.iter().filter_map(|l: &LinkDecl| l.name.as_ref().map(Ident::to_string)),
    );
    let (mut links, mut inputs) = (Vec::new(), Vec::new());
    for attr in &input.attrs {
        let items =
            Items { links: &mut links, constraints: &mut model.constraints, inputs: &mut inputs };
        parse_item(cx, attr, &known, items);
    }
    let inputs = merge_inputs(included_inputs, inputs);
    if !included.is_empty() {
        links = merge_links(cx, included_links, links, None);
    }
    if model.base.is_some() && model.urdf.is_none() {
        if let Some(attr) = model.first {
            cx.error_spanned_by(
                attr,
                "`base = [...]` places a URDF's root link: without `urdf = \"...\"`, give the first \
                 link's `frame = [...]` instead",
            );
        }
    }
    // An include that could not be read has been reported; what it would have given is not.
    let include_failed = model.seen_include && included.is_empty();
    if model.seen_urdf || include_failed {
        // The file gives the coordinates, links and (standard) gravity, or its errors are
        // reported instead.
        model.seen_coordinates = true;
        model.seen_gravity = true;
    }
    let mut coordinates = model.coordinates.take();
    let mut gravity = model.gravity.take();
    let mut limits = Vec::new();
    if let Some(urdf) = urdf {
        sources.push(urdf.path.clone());
        // The base's coordinates (if any) come first, then the joints'.
        let mut all = coordinates.take().unwrap_or_default();
        all.extend(urdf.coordinates);
        coordinates = Some(all);
        model.seen_coordinates = true;
        if gravity.is_none() {
            gravity = Some(standard_gravity(model.urdf.as_ref().expect("read from it")));
        }
        for (ident, value) in urdf.constants {
            parameters.push(ParameterDecl {
                ident,
                ty: Some(ScalarType::F64),
                folded: Some(value),
            });
        }
        links = merge_links(cx, urdf.links, links, model.base.take());
        limits = urdf.limits;
    }

    let span = match &model.first {
        Some(attr) => attr.bracket_token.span.join(),
        None => {
            cx.error_spanned_by(
                ident,
                format!(
                    "`{ident}` is missing `#[model(coordinates(...), gravity = [...])]`: it lists \
                     the generalized coordinates and the gravity vector"
                ),
            );
            ident.span()
        }
    };
    if let Some(attr) = model.first.filter(|_| !model.malformed) {
        if !model.seen_coordinates && !model.keys.suggested(COORDINATES) {
            cx.error_spanned_by(
                attr,
                "`#[model(...)]` needs `coordinates(...)`: list the generalized coordinates, like \
                 `coordinates(x, alpha)`",
            );
        }
        if !model.seen_gravity && !model.keys.suggested(GRAVITY) {
            cx.error_spanned_by(
                attr,
                "`#[model(...)]` needs `gravity = [...]`: write `gravity = [0, 0, -g]` with a \
                 parameter `g`, or `gravity = [0, 0, 0]` for none",
            );
        }
    }
    if links.is_empty() && !model.seen_urdf && !include_failed {
        cx.error_spanned_by(
            ident,
            format!(
                "`{ident}` has no `#[{LINK}(...)]`: add one per rigid link, like \
                 `#[{LINK}(name = cart, frame = [trans_x(x)], mass = m)]`"
            ),
        );
    }

    Some(ModelDecl {
        ident: ident.clone(),
        span,
        parameters,
        coordinates,
        gravity,
        links,
        constraints: model.constraints,
        inputs,
        sources,
        limits,
    })
}

/// Where the items of one description (the struct's, or an included file's) go as they are
/// parsed.
struct Items<'a> {
    links: &'a mut Vec<LinkDecl>,
    constraints: &'a mut ast::ConstraintsDecl,
    inputs: &'a mut Vec<ast::InputDecl>,
}

/// One `#[body]`, `#[constraint]`, `#[rolling]`, `#[holonomic]` or `#[input]` (other attributes
/// are not ours or were parsed already); a `#[body]` naming a link of `known` changes it.
fn parse_item(cx: &Ctxt, attr: &Attribute, known: &[String], items: Items<'_>) {
    let in_known = |name: &Ident| known.iter().any(|l| name == l);
    if attr.path() == LINK {
        items.links.push(link::parse_link(cx, attr, &in_known));
    } else if attr.path() == CONSTRAINT {
        constraint::parse_constraint(cx, attr, items.constraints);
    } else if attr.path() == ROLLING {
        constraint::parse_rolling(cx, attr, items.constraints);
    } else if attr.path() == INPUT {
        input::parse_input(cx, attr, items.inputs);
    } else if attr.path() == HOLONOMIC {
        constraint::parse_holonomic(cx, attr, items.constraints);
    }
}

/// An included description's inputs, each replaced in its place by the struct's input of the
/// same name, then the struct's other inputs: the place is the column of B(q), so a variant that
/// changes an actuator keeps the input order of the model it extends.
fn merge_inputs(
    mut inherited: Vec<ast::InputDecl>,
    written: Vec<ast::InputDecl>,
) -> Vec<ast::InputDecl> {
    let count = inherited.len();
    for input in written {
        match inherited[..count].iter().position(|i| i.name == input.name) {
            Some(k) => inherited[k] = input,
            None => inherited.push(input),
        }
    }
    inherited
}

/// `[0, 0, -9.81]`: URDF has no gravity; ROS, Pinocchio and Drake take standard gravity along −z.
fn standard_gravity(at: &syn::LitStr) -> [ast::Expr; 3] {
    let span = SpanRange::single(at.span());
    let number = |text: &str| ast::Expr {
        kind: ExprKind::Number(
            crate::sym::Rational::parse_decimal(text).expect("a decimal"),
            text.to_owned(),
        ),
        span,
    };
    [number("0"), number("0"), number("-9.81")]
}

/// The URDF's links changed by the `#[body]`s that name them (each key given replaces the
/// file's), then the other `#[body]`s; `base` goes in front of the root's frame.
fn merge_links(
    cx: &Ctxt,
    mut from_file: Vec<LinkDecl>,
    written: Vec<LinkDecl>,
    base: Option<Vec<ast::ElementaryDecl>>,
) -> Vec<LinkDecl> {
    if let (Some(base), Some(root)) = (base, from_file.first_mut()) {
        let mut frame = base;
        frame.extend(root.frame.take().unwrap_or_default());
        root.frame = Some(frame);
    }
    let mut added = Vec::new();
    for link in written {
        let Some(target) = from_file.iter_mut().find(|l| l.name.is_some() && l.name == link.name)
        else {
            added.push(link);
            continue;
        };
        target.span = link.span;
        if link.parent.is_some() {
            target.parent = link.parent;
        }
        if link.frame.is_some() {
            target.frame = link.frame;
        }
        if link.inertia.is_some() {
            target.inertia = link.inertia;
        } else if let Some(replaced) = link.replaced {
            replace_inertia(cx, target, replaced);
        }
    }
    from_file.extend(added);
    from_file
}

/// Each inertial key given replaces the URDF's value.
fn replace_inertia(cx: &Ctxt, target: &mut LinkDecl, replaced: ast::PartialInertia) {
    if let Some(pseudo) = replaced.pseudo {
        target.inertia = Some(ast::InertiaDecl::Pseudo(pseudo));
        return;
    }
    let Some(ast::InertiaDecl::Rigid { mass, com, tensor }) = &mut target.inertia else {
        cx.error_at(target.span, "internal error: a URDF link without its inertia");
        return;
    };
    if let Some(m) = replaced.mass {
        *mass = m;
    }
    if let Some(c) = replaced.com {
        *com = Some(c);
    }
    if let Some(t) = replaced.tensor {
        *tensor = Some(t);
    }
}

/// `f64` or `f32`, written as a plain type name.
fn scalar_type(ty: &syn::Type) -> Option<ScalarType> {
    match ty {
        syn::Type::Path(p) if p.qself.is_none() => {
            if p.path.is_ident("f64") {
                Some(ScalarType::F64)
            } else if p.path.is_ident("f32") {
                Some(ScalarType::F32)
            } else {
                None
            }
        }
        syn::Type::Group(g) => scalar_type(&g.elem),
        _ => None,
    }
}

/// What the `#[model(...)]` attributes said, merged.
#[derive(Default)]
struct ModelAttrs<'a> {
    first: Option<&'a Attribute>,
    keys: Keys,
    /// Some `#[model]` could not be parsed: do not also report its keys missing.
    malformed: bool,
    seen_coordinates: bool,
    seen_gravity: bool,
    coordinates: Option<Vec<Ident>>,
    gravity: Option<[ast::Expr; 3]>,
    constraints: ast::ConstraintsDecl,
    /// `urdf = "robot.urdf"`
    urdf: Option<syn::LitStr>,
    /// `urdf = ..` was written, even if malformed.
    seen_urdf: bool,
    /// `base = [...]`
    base: Option<Vec<ast::ElementaryDecl>>,
    /// `include = "description.rs"`
    include: Option<syn::LitStr>,
    /// `include = ..` was written, even if malformed or unreadable.
    seen_include: bool,
}

impl ModelAttrs<'_> {
    /// Takes what an included description's `#[model]` says and this one does not; its
    /// coordinates and velocities come first, this one's are added after them.
    fn inherit(&mut self, base: ModelAttrs<'_>) {
        self.seen_coordinates |= base.seen_coordinates;
        self.seen_gravity |= base.seen_gravity;
        self.malformed |= base.malformed;
        self.coordinates = match (base.coordinates, self.coordinates.take()) {
            (Some(mut b), Some(own)) => {
                b.extend(own);
                Some(b)
            }
            (b, own) => own.or(b),
        };
        self.gravity = self.gravity.take().or(base.gravity);
        let (mine, theirs) = (&mut self.constraints, base.constraints);
        mine.velocities = match (theirs.velocities, mine.velocities.take()) {
            (Some(mut b), Some(own)) => {
                b.extend(own);
                Some(b)
            }
            (b, own) => own.or(b),
        };
        mine.null_space = mine.null_space.take().or(theirs.null_space);
        if self.urdf.is_none() {
            self.urdf = base.urdf;
            self.seen_urdf |= base.seen_urdf;
        }
        self.base = self.base.take().or(base.base);
    }
}

/// `#[model(coordinates(x, alpha), gravity = [0, 0, -g])]`; several `#[model]`s are merged.
fn parse_model_attr<'a>(cx: &Ctxt, attr: &'a Attribute, model: &mut ModelAttrs<'a>) {
    model.first.get_or_insert(attr);
    let Some(entries) = entries(cx, attr, "#[model(coordinates(x, alpha), gravity = [0, 0, -g])]")
    else {
        model.malformed = true;
        return;
    };
    for entry in entries {
        let Some((key, word)) = model.keys.key_of(cx, &entry, MODEL, MODEL_KEYS) else {
            continue;
        };
        match word {
            // `coordinates(x, alpha, ...)`
            COORDINATES => {
                model.seen_coordinates = true;
                model.coordinates = coordinate::parse_coordinates(cx, &entry);
            }
            // `gravity = [gx, gy, gz]`
            GRAVITY => {
                model.seen_gravity = true;
                if let Some(value) = value_of(cx, &entry, key, "[0, 0, -g]") {
                    model.gravity = expr::parse_vector3(cx, key, value, "[0, 0, -g]");
                }
            }
            // `velocities(v = .., omega = .., ..)` or `velocities(theta_r, theta_l)`
            VELOCITIES => model.constraints.velocities = constraint::parse_velocities(cx, &entry),
            // `null_space = [[..], ..]`
            NULL_SPACE => {
                if let Some(value) = value_of(cx, &entry, key, "[[..], ..]") {
                    model.constraints.null_space = constraint::parse_null_space(cx, key, value);
                }
            }
            // `urdf = "robot.urdf"`
            URDF => match value_of(cx, &entry, key, "\"urdf/robot.urdf\"").inspect(|_| {
                model.seen_urdf = true;
            }) {
                Some(syn::Expr::Lit(syn::ExprLit { lit: syn::Lit::Str(lit), .. })) => {
                    model.urdf = Some(lit.clone());
                }
                Some(other) => cx.error_spanned_by(
                    other,
                    "expected the URDF file's path as a string, relative to the crate's directory, \
                     like `urdf = \"urdf/robot.urdf\"`",
                ),
                None => {}
            },
            // `include = "descriptions/full_wip.rs"`
            INCLUDE => match value_of(cx, &entry, key, "\"descriptions/robot.rs\"").inspect(|_| {
                model.seen_include = true;
            }) {
                Some(syn::Expr::Lit(syn::ExprLit { lit: syn::Lit::Str(lit), .. })) => {
                    model.include = Some(lit.clone());
                }
                Some(other) => cx.error_spanned_by(
                    other,
                    "expected the description file's path as a string, relative to the crate's \
                     directory, like `include = \"descriptions/robot.rs\"`",
                ),
                None => {}
            },
            // `base = [trans_x(x), rot_z(psi)]`
            BASE => {
                if let Some(value) = value_of(cx, &entry, key, "[trans_x(x), rot_z(psi)]") {
                    model.base = link::parse_frame(cx, value);
                }
            }
            _ => cx.error_spanned_by(
                key,
                format!("internal error: key `{key}` accepted but not handled"),
            ),
        }
    }
}

/// One `key = value`, `key(...)` or bare `key` inside an attribute.
///
/// Parsed by hand rather than as `syn::Meta`, which turns `mass = -2.5` into one negative literal
/// whose span covers only the `-`.
pub(crate) struct Entry {
    key: Ident,
    value: EntryValue,
    /// The whole entry.
    span: SpanRange,
}

#[allow(clippy::large_enum_variant)] // one short-lived value per key: boxing buys nothing
pub(crate) enum EntryValue {
    /// `key`
    Bare,
    /// `key = expr`
    Eq(syn::Expr),
    /// `key(tokens)`
    List(TokenStream),
}

impl Parse for Entry {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let key = Ident::parse_any(input)?;
        let key_span = SpanRange::single(key.span());
        if input.peek(Token![=]) {
            input.parse::<Token![=]>()?;
            let value: syn::Expr = input.parse()?;
            let span = key_span.to(SpanRange::of(&value));
            Ok(Entry { key, value: EntryValue::Eq(value), span })
        } else if input.peek(token::Paren) {
            let content;
            let paren = parenthesized!(content in input);
            let tokens: TokenStream = content.parse()?;
            let span = key_span.to(SpanRange::single(paren.span.close()));
            Ok(Entry { key, value: EntryValue::List(tokens), span })
        } else {
            Ok(Entry { key, value: EntryValue::Bare, span: key_span })
        }
    }
}

/// The comma-separated entries of `#[attr(...)]`, or `None` (with the error recorded) when the
/// attribute is not such a list; `usage` is the attribute's shape, shown then.
fn entries(cx: &Ctxt, attr: &Attribute, usage: &str) -> Option<Vec<Entry>> {
    match &attr.meta {
        Meta::List(list) => {
            match list.parse_args_with(Punctuated::<Entry, Token![,]>::parse_terminated) {
                Ok(entries) => Some(entries.into_iter().collect()),
                Err(error) => {
                    cx.syn_error(error);
                    None
                }
            }
        }
        _ => {
            cx.error_spanned_by(attr, format!("expected `{usage}`"));
            None
        }
    }
}

/// The keys met so far in one attribute (for `#[model]`, in all of them), and the keys offered
/// as "did you mean" for unknown ones: a key that was suggested is not reported missing too.
#[derive(Default)]
pub(crate) struct Keys {
    seen: Vec<Ident>,
    suggested: Vec<String>,
}

impl Keys {
    /// The key of one entry if it is one of `allowed` and not given before; otherwise records why
    /// not.
    fn key_of<'e>(
        &mut self,
        cx: &Ctxt,
        entry: &'e Entry,
        attr: Symbol,
        allowed: &[Symbol],
    ) -> Option<(&'e Ident, Symbol)> {
        let key = &entry.key;
        let Some(word) = allowed.iter().copied().find(|w| key == w) else {
            let close = closest(&key.to_string(), allowed.iter().map(|w| w.0));
            let message = if close.is_empty() {
                format!(
                    "unknown key `{key}` in `#[{attr}(...)]`: expected {}",
                    quoted_list(&names(allowed), "or")
                )
            } else {
                format!(
                    "unknown key `{key}` in `#[{attr}(...)]`, did you mean {}?",
                    quoted_list(&close, "or")
                )
            };
            self.suggested.extend(close.into_iter().map(str::to_owned));
            cx.error_spanned_by(key, message);
            return None;
        };
        if self.seen.iter().any(|k| k == key) {
            cx.error_spanned_by(
                key,
                format!("`{key}` is given twice in `#[{attr}(...)]`: remove one"),
            );
            return None;
        }
        self.seen.push(key.clone());
        Some((key, word))
    }

    /// `true` if `word` was given.
    fn seen(&self, word: Symbol) -> bool {
        self.seen.iter().any(|k| k == word)
    }

    /// `true` if `word` was offered for an unknown key.
    fn suggested(&self, word: Symbol) -> bool {
        self.suggested.iter().any(|k| k == word.0)
    }
}

/// The value of `key = value`; records an error (showing `key = example`) for any other form.
fn value_of<'e>(cx: &Ctxt, entry: &'e Entry, key: &Ident, example: &str) -> Option<&'e syn::Expr> {
    match &entry.value {
        EntryValue::Eq(value) => Some(value),
        _ => {
            cx.error_spanned_by(entry.span, format!("expected `{key} = {example}`"));
            None
        }
    }
}

/// The span of the whole `#[attr(...)]`, kept in declarations for errors about it as a whole.
fn attr_span(attr: &Attribute) -> proc_macro2::Span {
    attr.bracket_token.span.join()
}

/// The name in `key = name`; records an error (showing `key = example`) for anything else.
fn ident_value(cx: &Ctxt, key: &Ident, value: &syn::Expr, example: &str) -> Option<Ident> {
    match value {
        syn::Expr::Path(p) if p.qself.is_none() && p.path.get_ident().is_some() => {
            p.path.get_ident().cloned()
        }
        _ => {
            cx.error_spanned_by(value, format!("expected a name, like `{key} = {example}`"));
            None
        }
    }
}

fn names(words: &[Symbol]) -> Vec<&'static str> {
    words.iter().map(|w| w.0).collect()
}

fn path_name(attr: &Attribute) -> String {
    expr::path_text(attr.path())
}
