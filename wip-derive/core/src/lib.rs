//! The engine behind `#[derive(Model)]`: a pipeline with one module per stage.
//!
//! parse (`attr`) → check (`check`) → symbolic derivation (`sym`, `dynamics`) → schedule
//! (`schedule`) → plan (`plan`: one entry per generated function, the chosen form and its cost)
//! → emit (`emit`: renders the plan); `fallback` turns errors into `compile_error!`s, next to
//! stub impls that keep the model's uses from adding errors of their own. `inspect` serves
//! tools that look at a model without compiling it.

pub mod attr;
pub mod check;
pub mod ctxt;
pub mod dynamics;
pub mod emit;
pub mod fallback;
pub mod inspect;
pub mod model;
pub mod plan;
pub mod schedule;
pub mod sym;
pub mod symbol;

/// Expands `#[derive(Model)]` on `input`.
pub fn expand(input: &syn::DeriveInput) -> proc_macro2::TokenStream {
    match check::check_derive_input(input) {
        Ok(model) => expand_model(&model),
        Err((errors, shape)) => fallback::expand_with_stubs(input, &shape, errors),
    }
}

/// Stages 3 to 6 on a checked model: derive symbolically, schedule and emit the impl.
pub fn expand_model(model: &model::Model) -> proc_macro2::TokenStream {
    match dynamics::derive(model) {
        Ok(derived) => {
            let plan = plan::plan(&derived);
            emit::emit(model, &derived, &plan)
        }
        Err(e) => {
            // The model checked, so it is a struct without generics: its name is all the stubs
            // need besides the shape.
            let ident = &model.ident;
            let input: syn::DeriveInput = syn::parse_quote!(struct #ident {});
            let error = syn::Error::new(e.span, e.message);
            fallback::expand_with_stubs(&input, &fallback::Shape::of_model(model), vec![error])
        }
    }
}
