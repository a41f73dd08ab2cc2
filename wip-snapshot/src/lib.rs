//! Snapshot-testing your own model: the code `#[derive(Model)]` generates for it, pretty-printed,
//! ready for `insta::assert_snapshot!`, or, for a model whose code is too long to review, its plan
//! (each generated function's form, program length and operation counts) and its equations.
//!
//! ```
//! // In a test of your crate (`insta` and `wip-snapshot` as dev-dependencies):
//! let source = r#"
//!     #[derive(Model)]
//!     #[model(coordinates(alpha), gravity = [0, 0, -g])]
//!     #[body(name = pendulum, frame = [rot_y(alpha)], mass = m, com = [0, 0, l])]
//!     pub struct Pendulum { pub m: f64, pub l: f64, pub g: f64 }
//! "#;
//! let code = wip_snapshot::expand_source(source, None).unwrap();
//! assert!(code.contains("impl ::wip_runtime::Model<1> for Pendulum"));
//! // insta::assert_snapshot!(code);
//!
//! // Large models: the plan and the equations (a digest past 16 000 bytes) instead of the code.
//! let plan = wip_snapshot::Snapshot::plan().of_source(source, Some("Pendulum")).unwrap();
//! assert!(plan.starts_with("--- plan ---\nconstants: "));
//! assert!(plan.contains("--- equations ---\nPendulum: q = (alpha)\nM[1][1] = m*l^2"));
//! ```
//!
//! The source is a file's text (`include_str!("../src/pendulum.rs")`): the model is found in it by
//! name, or as its only struct with a `#[model(...)]` attribute. A model made by `macro_rules!`
//! is not in any file as written; give its struct as the macro produces it, to
//! [`expand_tokens`] (tokens) or [`expand_source`] (text, e.g. from a `stringify!` of the same
//! tokens that the macro also emits; see this crate's tests).
//!
//! A snapshot shows change, not correctness: keep a numerical test next to each one.

use proc_macro2::TokenStream;
use syn::DeriveInput;

/// Expands the model `name` (or the only `#[model]` struct) of `source`: the generated code,
/// pretty-printed.
///
/// # Errors
///
/// The source does not parse, has no such model (or several, with `name` `None`), the model has
/// errors (their messages), or the generated code does not parse.
pub fn expand_source(source: &str, name: Option<&str>) -> Result<String, String> {
    Snapshot::code().of_source(source, name)
}

/// Expands a model given as the tokens of its struct, attributes included (for models made by
/// `macro_rules!`): the generated code, pretty-printed.
///
/// # Errors
///
/// As [`expand_source`].
pub fn expand_tokens(tokens: TokenStream) -> Result<String, String> {
    Snapshot::code().of_tokens(tokens)
}

/// What a snapshot shows.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Snapshot {
    /// Where the files a description names (`urdf = ..`, `include = ..`) are looked up: the
    /// model's crate directory (`None`: `CARGO_MANIFEST_DIR`, the crate running the snapshot).
    crate_dir: Option<std::path::PathBuf>,
    /// Generated code up to this many bytes; past it (or always, with 0), the plan.
    max_code_bytes: usize,
    /// Equations up to this many bytes are shown; longer ones as their size and a digest.
    max_equation_bytes: usize,
}

/// Equations longer than this (a spatial 6-link chain's entries run to thousands of characters
/// each) are shown as their size and a digest.
pub const EQUATIONS_SHOWN: usize = 16_000;

impl Snapshot {
    /// The generated code, pretty-printed, however long.
    pub fn code() -> Snapshot {
        Snapshot {
            crate_dir: None,
            max_code_bytes: usize::MAX,
            max_equation_bytes: EQUATIONS_SHOWN,
        }
    }

    /// The plan and the equations only: for models whose code runs to tens of kilobytes and more.
    /// Any change to the chosen forms, their costs or the derived equations still shows.
    pub fn plan() -> Snapshot {
        Snapshot { crate_dir: None, max_code_bytes: 0, max_equation_bytes: EQUATIONS_SHOWN }
    }

    /// The code if its pretty-printed text has at most `bytes` bytes, the plan otherwise.
    pub fn max_code_bytes(self, bytes: usize) -> Snapshot {
        Snapshot { max_code_bytes: bytes, ..self }
    }

    /// Files a description names (`urdf = ..`, `include = ..`) are looked up in `dir`, the
    /// directory of the crate the model belongs to.
    pub fn in_crate(self, dir: impl Into<std::path::PathBuf>) -> Snapshot {
        Snapshot { crate_dir: Some(dir.into()), ..self }
    }

    /// Equations up to `bytes` bytes are shown in a plan snapshot, longer ones as a digest.
    pub fn max_equation_bytes(self, bytes: usize) -> Snapshot {
        Snapshot { max_equation_bytes: bytes, ..self }
    }

    /// The snapshot of the model `name` (or the only `#[model]` struct) of a file's text.
    ///
    /// # Errors
    ///
    /// As [`expand_source`].
    pub fn of_source(&self, source: &str, name: Option<&str>) -> Result<String, String> {
        self.of_input(&find_model(source, name)?)
    }

    /// The snapshot of a model given as its struct's tokens.
    ///
    /// # Errors
    ///
    /// As [`expand_source`].
    pub fn of_tokens(&self, tokens: TokenStream) -> Result<String, String> {
        let input: DeriveInput = syn::parse2(tokens)
            .map_err(|e| format!("the tokens are not a struct with attributes: {e}"))?;
        self.of_input(&input)
    }

    /// The snapshot of a parsed model.
    ///
    /// # Errors
    ///
    /// The model has errors, or the generated code does not parse.
    pub fn of_input(&self, input: &DeriveInput) -> Result<String, String> {
        let (tokens, plan) =
            wip_derive_core::inspect::expand_with_plan(input, self.crate_dir.as_deref()).map_err(
                |errors| {
                    let messages: Vec<String> = errors.iter().map(ToString::to_string).collect();
                    format!("`{}` has errors:\n{}", input.ident, messages.join("\n"))
                },
            )?;
        if self.max_code_bytes > 0 {
            let code = pretty(tokens.clone())?;
            if code.len() <= self.max_code_bytes {
                return Ok(code);
            }
        }
        let equations = wip_derive_core::inspect::str_constant(&tokens, "EQUATIONS_TEXT")
            .ok_or_else(|| {
                "internal error: the generated code has no `EQUATIONS_TEXT`; please report this \
                 model"
                    .to_owned()
            })?;
        Ok(plan_snapshot(&plan.summary(), &equations, self.max_equation_bytes))
    }
}

/// The model `name`, or the only struct with `#[model(...)]`, of a file's text.
fn find_model(source: &str, name: Option<&str>) -> Result<DeriveInput, String> {
    let mut models = wip_derive_core::inspect::models_in_source(source)
        .map_err(|e| format!("the source does not parse: {e}"))?;
    let names = |models: &[DeriveInput]| -> String {
        let names: Vec<String> = models.iter().map(|s| format!("`{}`", s.ident)).collect();
        names.join(", ")
    };
    let found = match name {
        Some(name) => match models.iter().position(|s| s.ident == name) {
            Some(i) => models.swap_remove(i),
            None if models.is_empty() => {
                return Err(format!(
                    "no struct with `#[model(...)]` in the source, so no model `{name}`; a model \
                     made by `macro_rules!` is not in the source as written: pass its struct to \
                     `expand_tokens`"
                ))
            }
            None => {
                return Err(format!(
                    "no model `{name}` in the source; its models are {}",
                    names(&models)
                ))
            }
        },
        None => match models.len() {
            1 => models.remove(0),
            0 => {
                return Err("no struct with `#[model(...)]` in the source; a model made by \
                            `macro_rules!` is not in the source as written: pass its struct to \
                            `expand_tokens`"
                    .to_owned())
            }
            _ => {
                return Err(format!(
                    "several models in the source ({}): name the one to expand",
                    names(&models)
                ))
            }
        },
    };
    Ok(found)
}

/// Generated tokens as pretty-printed items.
fn pretty(tokens: TokenStream) -> Result<String, String> {
    let file: syn::File = syn::parse2(tokens)
        .map_err(|e| format!("internal error: the generated code does not parse: {e}"))?;
    Ok(prettyplease::unparse(&file))
}

/// The plan summary and the equations (as their size and a digest past `shown` bytes).
fn plan_snapshot(summary: &str, equations: &str, shown: usize) -> String {
    let text = if equations.len() <= shown {
        equations.to_string()
    } else {
        // FNV-1a, 64 bit: stable across platforms and Rust versions, unlike `DefaultHasher`.
        let digest = equations.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
            (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
        });
        format!(
            "{} lines, {} bytes; fnv1a64 {digest:016x}",
            equations.lines().count(),
            equations.len()
        )
    };
    format!("--- plan ---\n{summary}\n--- equations ---\n{text}\n")
}
