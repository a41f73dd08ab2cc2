//! A model looked at outside the compiler, by tools that report on it without building it (the
//! `wip` command's `check` and `equations --urdf`, `wip-snapshot`, the `expand_time` example):
//! the models of a source file, one expanded together with its plan, and the equations read back
//! from the generated code.

use std::path::Path;

use proc_macro2::{TokenStream, TokenTree};
use syn::{DeriveInput, Item};

/// The structs of a file's text that have a `#[model(...)]` attribute, in file order, as the
/// derive sees them (items at the top level only: a model made by `macro_rules!` or inside a
/// `mod { }` is not found).
///
/// # Errors
///
/// The text does not parse as a Rust file; the error is spanned at the offending tokens.
pub fn models_in_source(source: &str) -> syn::Result<Vec<DeriveInput>> {
    let file = syn::parse_file(source)?;
    file.items
        .into_iter()
        .filter_map(|item| match item {
            Item::Struct(s) if s.attrs.iter().any(|a| a.path().is_ident("model")) => {
                Some(syn::parse2(quote::ToTokens::into_token_stream(s)))
            }
            _ => None,
        })
        .collect()
}

/// What `expand` generates for a model that derives, with the plan it renders (each function's
/// form, program and operation counts); the files the description names (`urdf = ..`,
/// `include = ..`) are looked up in `crate_dir` (`None`: `CARGO_MANIFEST_DIR`).
///
/// # Errors
///
/// Every error of parse and check, or the derivation's error: the messages `expand` turns into
/// `compile_error!`s, with their spans.
pub fn expand_with_plan(
    input: &DeriveInput,
    crate_dir: Option<&Path>,
) -> Result<(TokenStream, crate::plan::Plan), Vec<syn::Error>> {
    let model = match crate_dir {
        Some(dir) => crate::check::from_derive_input_in(input, dir)?,
        None => crate::check::from_derive_input(input)?,
    };
    let derived =
        crate::dynamics::derive(&model).map_err(|e| vec![syn::Error::new(e.span, e.message)])?;
    let plan = crate::plan::plan(&derived);
    let tokens = crate::emit::emit(&model, &derived, &plan);
    Ok((tokens, plan))
}

/// The value of the string constant `name` (`const EQUATIONS_TEXT: &'static str = "…";`,
/// `EQUATIONS_LATEX`, `CLASSIFICATION`) in generated tokens: the same text as the compiled
/// model's constant.
pub fn str_constant(tokens: &TokenStream, name: &str) -> Option<String> {
    let mut trees = tokens.clone().into_iter();
    while let Some(tree) = trees.next() {
        match tree {
            TokenTree::Group(g) => {
                if let Some(text) = str_constant(&g.stream(), name) {
                    return Some(text);
                }
            }
            TokenTree::Ident(i) if i == name => {
                // `: & 'static str = "…"`: the literal after the `=`.
                let mut rest = trees
                    .by_ref()
                    .skip_while(|t| !matches!(t, TokenTree::Punct(p) if p.as_char() == '='));
                rest.next();
                let TokenTree::Literal(lit) = rest.next()? else { return None };
                return syn::parse2::<syn::LitStr>(TokenTree::Literal(lit).into())
                    .ok()
                    .map(|s| s.value());
            }
            _ => {}
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    const PENDULUM: &str = r#"
        use wip_runtime::Model;
        /// Not a model.
        pub struct Other;
        #[derive(Model)]
        #[model(coordinates(alpha), gravity = [0, 0, -g])]
        #[body(name = pendulum, frame = [rot_y(alpha)], mass = m, com = [0, 0, l])]
        pub struct Pendulum { pub m: f64, pub l: f64, pub g: f64 }
    "#;

    #[test]
    fn finds_the_model_structs_and_reads_the_equations_back() {
        let models = models_in_source(PENDULUM).unwrap();
        assert_eq!(models.len(), 1);
        assert_eq!(models[0].ident, "Pendulum");
        let (tokens, plan) = expand_with_plan(&models[0], None).unwrap();
        assert!(plan.get("mass_matrix").is_some());
        let text = str_constant(&tokens, "EQUATIONS_TEXT").unwrap();
        assert!(text.starts_with("Pendulum: q = (alpha)\nM[1][1] = m*l^2"), "{text}");
        assert!(str_constant(&tokens, "EQUATIONS_LATEX").unwrap().contains("\\begin{aligned}"));
        assert_eq!(str_constant(&tokens, "NO_SUCH_CONSTANT"), None);
    }

    #[test]
    fn a_source_that_does_not_parse_is_an_error_with_its_line() {
        let Err(error) = models_in_source("struct A {}\nstruct B {") else {
            panic!("a truncated struct parsed")
        };
        assert_eq!(error.span().start().line, 2);
    }

    #[test]
    fn every_error_of_a_model_is_returned() {
        let input: DeriveInput = syn::parse_quote! {
            #[model(coordinates(alpha))]
            #[body(name = pendulum, frame = [rot_y(beta)], mass = m, com = [0, 0, l])]
            struct Broken { m: f64, l: f64 }
        };
        let errors = expand_with_plan(&input, None).unwrap_err();
        assert!(errors.len() >= 2, "{errors:?}");
    }
}
