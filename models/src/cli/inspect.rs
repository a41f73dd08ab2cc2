//! `wip equations --urdf FILE` and `wip check FILE`: the engine behind `#[derive(Model)]`, run at
//! run time on a URDF file or a Rust source, so that a robot's equations and the cost of its
//! generated code are seen without writing a crate and compiling it.
//!
//! A URDF becomes the input the derive would get from
//! `#[model(urdf = "<absolute path>", coordinates(..), base = [..], gravity = [..])] struct
//! <Name> {}`, `<Name>` the robot's name in UpperCamelCase; a Rust source gives its top-level
//! structs with a `#[model(...)]` attribute, as `wip-snapshot` finds them. Nothing is written:
//! both commands only print.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use proc_macro2::{Span, TokenStream};
use quote::quote;
use syn::parse::Parser;
use syn::punctuated::Punctuated;
use syn::{DeriveInput, Expr, Ident, LitStr, Token};
use wip_derive_core::inspect::{expand_with_plan, models_in_source, str_constant};
use wip_derive_core::plan::{Body, Plan};

use super::error::CliError;

/// What the derive's `#[model(...)]` takes besides the file, for a URDF: each as written inside
/// the attribute.
#[derive(Clone, Debug, Default, clap::Args)]
pub struct UrdfOptions {
    /// With a URDF: the root link's frame in the world, elementary transforms as `base = [...]`
    /// writes them (default: fixed to the world), e.g. "trans_x(x), trans_y(y), rot_z(psi)".
    #[arg(long, value_name = "TRANSFORMS", allow_hyphen_values = true)]
    pub base: Option<String>,
    /// With a URDF: the base's coordinates, before the joints' (those `--base` names), e.g.
    /// "x, y, psi".
    #[arg(long, value_name = "NAMES")]
    pub coordinates: Option<String>,
    /// With a URDF: the gravity vector, m/s² (default "0, 0, -9.81").
    #[arg(long, value_name = "GX, GY, GZ", allow_hyphen_values = true)]
    pub gravity: Option<String>,
}

impl UrdfOptions {
    /// The options given, as they are spelt on the command line.
    fn given(&self) -> Vec<&'static str> {
        let mut given = Vec::new();
        for (name, value) in [
            ("--base", &self.base),
            ("--coordinates", &self.coordinates),
            ("--gravity", &self.gravity),
        ] {
            if value.is_some() {
                given.push(name);
            }
        }
        given
    }

    /// Refuses these options where there is no URDF for them to apply to.
    ///
    /// # Errors
    /// [`CliError::Input`]: "`--base` only applies to `target`".
    pub fn refuse(&self, target: &str) -> Result<(), CliError> {
        match self.given().as_slice() {
            [] => Ok(()),
            [one] => Err(CliError::input(format!("{one} only applies to {target}"))),
            given => Err(CliError::input(format!("{} only apply to {target}", given.join(", ")))),
        }
    }
}

/// A file's models, ready for the engine.
pub struct Source {
    /// The path as given on the command line, as messages name it.
    pub shown: String,
    /// What the file is.
    pub kind: Kind,
    /// The models, as the derive sees them.
    pub inputs: Vec<DeriveInput>,
    /// Where the files a description names (`urdf = ..`, `include = ..`) are looked up, as the
    /// compiler's `CARGO_MANIFEST_DIR`.
    pub crate_dir: PathBuf,
}

/// What kind of file a [`Source`] came from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A URDF file: the engine's messages name it, by its absolute path (replaced by
    /// [`Source::shown`] in what is printed).
    Urdf {
        /// The absolute path the input names.
        absolute: String,
    },
    /// A Rust source file: the engine's messages are spanned in it.
    Rust,
}

/// A model that derives: what the engine generated, how long it took, and its plan.
pub struct Expansion {
    /// The struct's name.
    pub name: String,
    /// The generated code.
    pub tokens: TokenStream,
    /// One entry per generated function.
    pub plan: Plan,
    /// The engine's time for parse, check, derivation, plan and emission.
    pub time: Duration,
}

/// Reads `path` for `wip check`: a Rust source by its `.rs` extension, a URDF otherwise.
///
/// # Errors
/// [`CliError::Input`] when the file cannot be read, is neither a URDF nor a Rust source, or has
/// no model; [`CliError::Failed`] when a Rust source does not parse (a derive failure, with the
/// line).
pub fn read_any(path: &Path, options: &UrdfOptions) -> Result<Source, CliError> {
    let shown = path.display().to_string();
    let text = read(path)?;
    if path.extension().is_some_and(|e| e == "rs") {
        options.refuse("a URDF; a Rust source gives its own in `#[model(...)]`")?;
        return read_rust(path, shown, &text);
    }
    read_urdf_text(path, shown, &text, options)
}

/// Reads `path` for `wip equations --urdf`: a URDF file.
///
/// # Errors
/// [`CliError::Input`] when the file cannot be read, is not a URDF, or an option does not parse.
pub fn read_urdf(path: &Path, options: &UrdfOptions) -> Result<Source, CliError> {
    let shown = path.display().to_string();
    let text = read(path)?;
    if path.extension().is_some_and(|e| e == "rs") {
        return Err(CliError::input(format!(
            "--urdf {shown}: a Rust source, not a URDF; `wip check {shown}` derives its models"
        )));
    }
    read_urdf_text(path, shown, &text, options)
}

/// The largest file `check` and `equations --urdf` read, bytes: a URDF of a hundred links, with
/// its meshes in files of their own, has a few hundred kilobytes (and `/dev/zero` never ends).
pub const MAX_FILE: u64 = 8 << 20;

/// Reads at most [`MAX_FILE`] bytes of `path` as UTF-8; a longer file is an error.
fn read(path: &Path) -> Result<String, CliError> {
    use std::io::Read as _;
    let shown = path.display();
    let mut text = String::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(MAX_FILE + 1).read_to_string(&mut text))
        .map_err(|e| CliError::input(format!("cannot read {shown}: {e}")))?;
    if text.len() as u64 > MAX_FILE {
        return Err(CliError::input(format!(
            "cannot read {shown}: longer than {MAX_FILE} bytes, more than a robot description has"
        )));
    }
    Ok(text)
}

/// A Rust source's models. The files a model names (`urdf = ".."`, `include = ".."`) are relative
/// to its crate's directory: that of the nearest `Cargo.toml` above the file (the file's own
/// directory if there is none).
fn read_rust(path: &Path, shown: String, text: &str) -> Result<Source, CliError> {
    let inputs = models_in_source(text).map_err(|e| {
        CliError::failed(format!("{shown} does not parse:\n  {}", located(&shown, &e)))
    })?;
    if inputs.is_empty() {
        return Err(CliError::input(format!(
            "no struct with `#[model(...)]` in {shown}: check takes a URDF file, or a Rust \
             source with `#[derive(Model)]` structs at its top level"
        )));
    }
    let absolute = absolute(path, &shown)?;
    let dir = absolute.parent().unwrap_or(Path::new("/"));
    let crate_dir = dir.ancestors().find(|d| d.join("Cargo.toml").is_file()).unwrap_or(dir);
    Ok(Source { shown, kind: Kind::Rust, inputs, crate_dir: crate_dir.to_owned() })
}

fn absolute(path: &Path, shown: &str) -> Result<PathBuf, CliError> {
    std::fs::canonicalize(path).map_err(|e| CliError::input(format!("cannot read {shown}: {e}")))
}

/// A URDF's model: the root element must be `<robot>`; a file that is not XML is a URDF with
/// errors (reported by the engine, with their lines) only when named `*.urdf` or `*.xml`.
fn read_urdf_text(
    path: &Path,
    shown: String,
    text: &str,
    options: &UrdfOptions,
) -> Result<Source, CliError> {
    let robot = match roxmltree::Document::parse(text) {
        Ok(document) => {
            let root = document.root_element();
            if root.tag_name().name() != "robot" {
                return Err(CliError::input(format!(
                    "{shown} is not a URDF: its root element is `<{}>`, not `<robot>`",
                    root.tag_name().name()
                )));
            }
            root.attribute("name").map(str::to_owned)
        }
        Err(_) if path.extension().is_some_and(|x| x == "urdf" || x == "xml") => None,
        Err(e) => {
            return Err(CliError::input(format!(
                "{shown} is neither a URDF (it is not XML: {e}) nor a Rust source (`*.rs`)"
            )))
        }
    };
    let full = absolute(path, &shown)?;
    let crate_dir = full.parent().unwrap_or(Path::new("/")).to_owned();
    let Some(absolute) = full.to_str().map(str::to_owned) else {
        return Err(CliError::input(format!(
            "{shown}: the engine takes the path as a string, and this one is not UTF-8"
        )));
    };
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned());
    let ident = type_name(robot.as_deref().or(stem.as_deref()).unwrap_or(""));
    let input = urdf_input(&absolute, &ident, options)?;
    Ok(Source { shown, kind: Kind::Urdf { absolute }, inputs: vec![input], crate_dir })
}

/// `#[model(urdf = "<path>", ...)] struct <ident> {}`.
// pub for the tests in models/tests/suite/cli_inspect.rs
#[doc(hidden)]
pub fn urdf_input(
    path: &str,
    ident: &Ident,
    options: &UrdfOptions,
) -> Result<DeriveInput, CliError> {
    let urdf = LitStr::new(path, Span::call_site());
    let mut entries = vec![quote!(urdf = #urdf)];
    if let Some(text) = &options.coordinates {
        let names = list::<Ident>("--coordinates", text, "x, y, psi")?;
        entries.push(quote!(coordinates(#names)));
    }
    if let Some(text) = &options.base {
        let transforms = list::<Expr>("--base", text, "trans_x(x), trans_y(y), rot_z(psi)")?;
        entries.push(quote!(base = [#transforms]));
    }
    if let Some(text) = &options.gravity {
        let components = list::<Expr>("--gravity", text, "0, 0, -9.81")?;
        entries.push(quote!(gravity = [#components]));
    }
    syn::parse2(quote!(#[model(#(#entries),*)] struct #ident {})).map_err(|e| {
        CliError::failed(format!("internal error: the model's input does not parse: {e}"))
    })
}

/// `text` as a comma-separated list of `T`s (Rust syntax, as inside the attribute).
fn list<T: syn::parse::Parse>(
    option: &str,
    text: &str,
    example: &str,
) -> Result<Punctuated<T, Token![,]>, CliError> {
    Punctuated::<T, Token![,]>::parse_terminated.parse_str(text).map_err(|e| {
        CliError::input(format!(
            "{option} `{text}`: {e}; write a comma-separated list as inside `#[model(...)]`, \
             like {option} \"{example}\""
        ))
    })
}

/// A robot's name as a Rust type name: its alphanumeric runs, each capitalised
/// (`ur5_robot` → `Ur5Robot`), after `Robot` when that would start with a digit, be empty or be a
/// keyword.
pub fn type_name(robot: &str) -> Ident {
    let mut name = String::new();
    for part in robot.split(|c: char| !c.is_ascii_alphanumeric()).filter(|p| !p.is_empty()) {
        let mut chars = part.chars();
        if let Some(first) = chars.next() {
            name.push(first.to_ascii_uppercase());
            name.push_str(chars.as_str());
        }
    }
    match syn::parse_str::<Ident>(&name) {
        Ok(ident) if !name.starts_with(|c: char| c.is_ascii_digit()) => ident,
        _ => Ident::new(&format!("Robot{name}"), Span::call_site()),
    }
}

/// Runs the engine on each of `source`'s models: the expansions, and every error message of the
/// models that do not derive, each with its `file:line:column` where the engine gives one.
pub fn expand_all(source: &Source) -> (Vec<Expansion>, Vec<String>) {
    let mut expansions = Vec::new();
    let mut errors = Vec::new();
    for input in &source.inputs {
        let start = Instant::now();
        match expand_with_plan(input, Some(&source.crate_dir)) {
            Ok((tokens, plan)) => expansions.push(Expansion {
                name: input.ident.to_string(),
                tokens,
                plan,
                time: start.elapsed(),
            }),
            Err(list) => {
                let messages: Vec<String> = list
                    .iter()
                    .flatten()
                    .map(|e| match &source.kind {
                        Kind::Urdf { absolute } => e.to_string().replace(absolute, &source.shown),
                        Kind::Rust => located(&source.shown, &e),
                    })
                    .collect();
                errors.push(format!(
                    "`{}` does not derive ({} error{}):\n  {}",
                    input.ident,
                    messages.len(),
                    if messages.len() == 1 { "" } else { "s" },
                    messages.join("\n  ")
                ));
            }
        }
    }
    (expansions, errors)
}

/// `file:line:column: message` for an error spanned in a parsed source; `file: message` for one
/// at the call site (outside the run-time parser the compiler's spans are not, the call site is
/// an empty span at 1:0).
fn located(file: &str, error: &syn::Error) -> String {
    let (start, end) = (error.span().start(), error.span().end());
    if start == end && (start.line, start.column) == (1, 0) {
        format!("{file}: {error}")
    } else {
        format!("{file}:{}:{}: {error}", start.line, start.column + 1)
    }
}

/// `wip equations --urdf`'s text: the robot and `EQUATIONS_TEXT` (which ends with the operations
/// per call of each generated function), or `EQUATIONS_LATEX` (`latex`: `Some(document)`) with
/// the plan (per generated function the form, the program's length and the operations) as
/// comments.
///
/// # Errors
/// [`CliError::Input`] with every message when the file does not derive.
pub fn equations(source: &Source, latex: Option<bool>) -> Result<String, CliError> {
    let (expansions, errors) = expand_all(source);
    let Some(e) = expansions.first() else {
        return Err(CliError::input(format!("{}: {}", source.shown, errors.join("\n"))));
    };
    let constant = |name: &str| {
        str_constant(&e.tokens, name).ok_or_else(|| {
            CliError::failed(format!(
                "internal error: the generated code has no `{name}`; please report this file"
            ))
        })
    };
    Ok(match latex {
        None => format!("{} ({})\n\n{}", source.shown, e.name, constant("EQUATIONS_TEXT")?),
        Some(document) => {
            let derived = format!(
                "{}\nplan (per generated function: form, instructions, operations per call):\n{}",
                constant("EQUATIONS_LATEX")?,
                e.plan.summary()
            );
            let render = if document { super::latex::document } else { super::latex::fragment };
            render("--urdf", &source.shown, &e.name, &derived)
        }
    })
}

/// `wip check`'s report of one model that derives: its coordinates, the engine's time, the size
/// of the generated code, and per function the form, the program's length and the operations.
pub fn report(file: &str, e: &Expansion) -> String {
    let bytes = e.tokens.to_string().len();
    let coordinates = str_constant(&e.tokens, "EQUATIONS_TEXT")
        .and_then(|t| t.lines().next().and_then(|l| l.split_once(": ")).map(|(_, q)| q.to_owned()))
        .unwrap_or_default();
    let mut out = format!("{file}: `{}` derives; {coordinates}\n", e.name);
    let _ = writeln!(
        out,
        "  expansion {:.1} ms; generated code {bytes} bytes of tokens; {} constants",
        e.time.as_secs_f64() * 1e3,
        e.plan.constant_count
    );
    let width = e.plan.functions.iter().map(|f| f.name.len()).max().unwrap_or(0).max(8);
    let _ = writeln!(
        out,
        "  {:<width$}  {:<50} {:>12} {:>8} {:>8} {:>6} {:>7}",
        "function", "form", "instructions", "mul", "add", "div", "sin_cos"
    );
    for f in &e.plan.functions {
        let form = format!(
            "{} ({})",
            f.form.describe(),
            if f.compared { "chosen by cost" } else { "only form" }
        );
        let instructions = match &f.body {
            Body::Program { instrs, .. } => instrs.len().to_string(),
            Body::Composed(_) => "composed".to_owned(),
        };
        let _ = writeln!(
            out,
            "  {:<width$}  {form:<50} {instructions:>12} {:>8} {:>8} {:>6} {:>7}",
            f.name, f.ops.mul, f.ops.add, f.ops.div, f.ops.trig
        );
    }
    out
}
