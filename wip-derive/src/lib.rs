//! `#[derive(Model)]`: turns a model description into closed-form dynamics.
//!
//! This crate is only the proc-macro entry point; the engine lives in `wip-derive-core` so it can
//! be unit-tested, snapshot-tested and benchmarked as ordinary code. Users depend on `wip-runtime`,
//! which re-exports this derive.

use proc_macro::TokenStream;

/// Derives `wip_runtime::Model` from `#[model(...)]` and `#[body(...)]` attributes.
///
/// See the `wip-runtime` crate documentation for the description language.
#[proc_macro_derive(Model, attributes(model, body, constraint, rolling, input, holonomic))]
pub fn derive_model(input: TokenStream) -> TokenStream {
    let input = syn::parse_macro_input!(input as syn::DeriveInput);
    wip_derive_core::expand(&input).into()
}
