//! Stage 7: when parsing, checking or deriving failed, every error becomes a `compile_error!`,
//! spanned at the user's tokens, so one build shows every mistake; next to them go stub impls of
//! the traits the derive would have implemented, so that the model's uses elsewhere
//! (`m.mass_matrix(&q)`, `Name::NAME`, `fn f<M: Model<2>>`) add no "no method named
//! `mass_matrix`" or "the trait `Model<2>` is not implemented" to the real errors (thiserror
//! `fallback.rs`, serde's `dummy` impls). The stubs' bodies are never run: a crate with a
//! `compile_error!` does not build.
//!
//! Shape of the output:
//! ```text
//! compile_error!("..."); …
//! #[allow(..)]
//! const _: () = {
//!     #[automatically_derived]
//!     impl ::wip_runtime::Mechanism<2> for Name { const NAME = "Name"; …
//!         fn pseudo_inertias<T>(&self, ..) { unreachable!("…") } … }
//!     impl ::wip_runtime::Model<2> for Name { type Constants<T> = [T; 0]; …
//!         fn mass_matrix_with<T>(..) -> SMatrix<T, 2, 2> { unreachable!("…") } … }
//!     impl ::wip_runtime::Parameters for Name { const PARAMETERS = &["m", …]; … }
//!     impl<const __WIP_NP: usize, const __WIP_NB: usize> ::wip_runtime::Regressor<2, __WIP_NP, __WIP_NB> for Name { … }
//!     impl Actuated / Constrained / ReducedRegressor for Name { … }   (when the model has inputs / constraints)
//! };
//! ```
//! A size the stubs cannot know (the number of base parameters; the number of coordinates when
//! `coordinates(...)` itself is broken) is left as a const generic of the impl, so any use picks
//! its own and type-checks (a use that fixes none, like `Name::COORDINATES` with n unknown, still
//! asks for type annotations); a size the user wrote (`coordinates(...)`, `#[input]`s,
//! `velocities(...)`) is used as written, so a mistake in using the model still shows.

use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote, ToTokens};
use syn::{Data, DeriveInput, Fields};

use crate::attr::ast::ModelDecl;
use crate::model::Model;
use crate::symbol::{CONSTRAINT, INPUT, ROLLING};

/// `compile_error!("...")` for each error, in order.
pub fn expand(errors: Vec<syn::Error>) -> TokenStream {
    errors.iter().map(syn::Error::to_compile_error).collect()
}

/// The sizes of the model as the user wrote them, whatever else failed: what the stubs need.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Shape {
    /// The fields' names, in order: what `Parameters::PARAMETERS` lists.
    pub parameters: Vec<String>,
    /// n, the length of `coordinates(...)` as written; `None` when it is missing or malformed.
    pub coordinates: Option<usize>,
    /// The number of `#[input(...)]` attributes.
    pub inputs: usize,
    /// Whether there is any `#[rolling(...)]` or `#[constraint(...)]`.
    pub constrained: bool,
    /// The length of `velocities(...)`; `None` when missing or malformed.
    pub velocities: Option<usize>,
}

impl Shape {
    /// The shape of a parsed declaration; `decl` is `None` when the input could not be read as a
    /// model at all. Inputs and constraints are counted by attribute, so one that failed to parse
    /// still counts.
    pub fn of_input(input: &DeriveInput, decl: Option<&ModelDecl>) -> Shape {
        let count = |path| input.attrs.iter().filter(|a| a.path() == path).count();
        let parameters = match &input.data {
            Data::Struct(s) => match &s.fields {
                Fields::Named(named) => named
                    .named
                    .iter()
                    .filter_map(|f| f.ident.as_ref().map(ToString::to_string))
                    .collect(),
                _ => Vec::new(),
            },
            _ => Vec::new(),
        };
        Shape {
            parameters,
            coordinates: decl.and_then(|d| d.coordinates.as_ref()).map(Vec::len),
            inputs: count(INPUT),
            constrained: count(ROLLING) + count(CONSTRAINT) > 0,
            velocities: decl.and_then(|d| d.constraints.velocities.as_ref()).map(Vec::len),
        }
    }

    /// The shape of a checked model (whose symbolic stage failed).
    pub fn of_model(model: &Model) -> Shape {
        let c = &model.constraints;
        Shape {
            parameters: model.parameters.iter().map(|p| p.ident.to_string()).collect(),
            coordinates: Some(model.coordinates.len()),
            inputs: model.inputs.len(),
            constrained: !c.rows.is_empty(),
            velocities: (!c.rows.is_empty()).then_some(c.velocities.len()),
        }
    }
}

/// The errors as `compile_error!`s, then stub impls for the struct `input` of shape `shape`.
pub fn expand_with_stubs(
    input: &DeriveInput,
    shape: &Shape,
    errors: Vec<syn::Error>,
) -> TokenStream {
    let mut out = expand(errors);
    out.extend(stubs(input, shape));
    out
}

/// A size of a stub impl: as written, or free (a const generic of the impl).
enum Dim {
    Known(usize),
    Free(syn::Ident),
}

impl ToTokens for Dim {
    fn to_tokens(&self, tokens: &mut TokenStream) {
        match self {
            Dim::Known(n) => Literal::usize_unsuffixed(*n).to_tokens(tokens),
            Dim::Free(ident) => ident.to_tokens(tokens),
        }
    }
}

impl Dim {
    fn new(known: Option<usize>, name: &str) -> Dim {
        match known {
            Some(n) => Dim::Known(n),
            None => Dim::Free(format_ident!("__WIP_{}", name)),
        }
    }

    /// `<.., const __WIP_N: usize, ..>`: the struct's own generics (which the check rejects, but
    /// the stubs must still name to be well formed; lifetimes come first), then the free sizes
    /// among `used`.
    fn generics(used: &[&Dim], own: &syn::Generics) -> TokenStream {
        let consts = used.iter().filter_map(|d| match d {
            Dim::Free(i) => Some(quote!(const #i: usize)),
            Dim::Known(_) => None,
        });
        let own = own.params.iter().map(|p| quote!(#p));
        let all: Vec<TokenStream> = own.chain(consts).collect();
        if all.is_empty() {
            TokenStream::new()
        } else {
            quote!(<#(#all),*>)
        }
    }
}

fn stubs(input: &DeriveInput, shape: &Shape) -> TokenStream {
    let name = &input.ident;
    let (_, ty_generics, where_clause) = input.generics.split_for_impl();
    let message = format!(
        "`#[derive(Model)]` on `{name}` failed (see the errors above): this stub only keeps \
         the model's uses from adding errors of their own, and is never run"
    );
    let stub = quote!(::core::unreachable!(#message));
    let model_name = name.to_string();
    let parameters = &shape.parameters;

    let n = Dim::new(shape.coordinates, "N");
    let na = quote!(::wip_runtime::__private::nalgebra);
    let k = quote!(&<Self as ::wip_runtime::Model<#n>>::Constants<T>);
    let qv = quote!(&#na::SVector<T, #n>);
    let generics = Dim::generics(&[&n], &input.generics);
    let own_generics = Dim::generics(&[], &input.generics);
    let mut out = quote! {
        #[automatically_derived]
        impl #generics ::wip_runtime::Mechanism<#n> for #name #ty_generics #where_clause {
            const NAME: &'static str = #model_name;
            const COORDINATES: [&'static str; #n] = [""; #n];
            const LINKS: &'static [::wip_runtime::LinkSpec] = &[];
            const FRAME_ARGUMENTS: usize = 0;
            fn frame_arguments<T: ::wip_runtime::Scalar>(
                &self,
                __wip_q: #qv,
                __wip_qd: #qv,
                __wip_out: &mut [::wip_runtime::FrameArgument<T, #n>],
            ) { #stub }
            fn pseudo_inertias<T: ::wip_runtime::Scalar>(&self, __wip_out: &mut [#na::Matrix4<T>]) { #stub }
            fn gravity_vector<T: ::wip_runtime::Scalar>(&self) -> #na::Vector3<T> { #stub }
        }

        #[automatically_derived]
        impl #generics ::wip_runtime::Model<#n> for #name #ty_generics #where_clause {
            type Constants<T: ::wip_runtime::Scalar> = [T; 0];
            const EQUATIONS_TEXT: &'static str = "";
            const EQUATIONS_LATEX: &'static str = "";
            fn constants<T: ::wip_runtime::Scalar>(&self) -> [T; 0] { #stub }
            fn mass_matrix_with<T: ::wip_runtime::Scalar>(__wip_k: #k, __wip_q: #qv) -> #na::SMatrix<T, #n, #n> { #stub }
            fn coriolis_matrix_with<T: ::wip_runtime::Scalar>(__wip_k: #k, __wip_q: #qv, __wip_qd: #qv) -> #na::SMatrix<T, #n, #n> { #stub }
            fn coriolis_vector_with<T: ::wip_runtime::Scalar>(__wip_k: #k, __wip_q: #qv, __wip_qd: #qv) -> #na::SVector<T, #n> { #stub }
            fn gravity_with<T: ::wip_runtime::Scalar>(__wip_k: #k, __wip_q: #qv) -> #na::SVector<T, #n> { #stub }
            fn christoffel_with<T: ::wip_runtime::Scalar>(__wip_k: #k, __wip_q: #qv) -> [[[T; #n]; #n]; #n] { #stub }
            fn potential_energy_with<T: ::wip_runtime::Scalar>(__wip_k: #k, __wip_q: #qv) -> T { #stub }
            fn frame_arguments_with<T: ::wip_runtime::Scalar>(
                __wip_k: #k,
                __wip_q: #qv,
                __wip_qd: #qv,
                __wip_out: &mut [::wip_runtime::FrameArgument<T, #n>],
            ) { #stub }
        }

        #[automatically_derived]
        impl #own_generics ::wip_runtime::Parameters for #name #ty_generics #where_clause {
            const PARAMETERS: &'static [&'static str] = &[#(#parameters),*];
            fn parameter(&self, __wip_i: usize) -> f64 { #stub }
            fn set_parameter(&mut self, __wip_i: usize, __wip_value: f64) { #stub }
        }
    };

    // With n free, `Name::NAME` could not tell which `Mechanism<N>` (or `Model<N>`) is meant
    // ("type annotations needed"); inherent constants, which paths find before trait ones, answer
    // it instead. Only the constants whose type has no n.
    if shape.coordinates.is_none() {
        out.extend(quote! {
            #[automatically_derived]
            #[doc(hidden)]
            impl #own_generics #name #ty_generics #where_clause {
                pub const NAME: &'static str = #model_name;
                pub const LINKS: &'static [::wip_runtime::LinkSpec] = &[];
                pub const FRAME_ARGUMENTS: usize = 0;
                pub const EQUATIONS_TEXT: &'static str = "";
                pub const EQUATIONS_LATEX: &'static str = "";
                pub const OPERATION_COUNTS: &'static [(&'static str, [usize; 4])] = &[];
            }
        });
    }

    let np = Dim::new(None, "NP");
    let nb = Dim::new(None, "NB");
    let generics = Dim::generics(&[&n, &np, &nb], &input.generics);
    out.extend(quote! {
        #[automatically_derived]
        impl #generics ::wip_runtime::Regressor<#n, #np, #nb> for #name #ty_generics #where_clause {
            const STANDARD_PARAMETERS: [&'static str; #np] = [""; #np];
            const BASE_PARAMETERS: [&'static str; #nb] = [""; #nb];
            const BASE_FULL_RANK: bool = false;
            fn standard_parameters<T: ::wip_runtime::Scalar>(&self) -> #na::SVector<T, #np> { #stub }
            fn base_parameters<T: ::wip_runtime::Scalar>(&self) -> #na::SVector<T, #nb> { #stub }
            fn regressor_with<T: ::wip_runtime::Scalar>(__wip_k: #k, __wip_q: #qv, __wip_qd: #qv, __wip_qdd: #qv)
                -> #na::SMatrix<T, #n, #np> { #stub }
            fn slotine_li_regressor_with<T: ::wip_runtime::Scalar>(__wip_k: #k, __wip_q: #qv, __wip_qd: #qv, __wip_qd_r: #qv, __wip_qdd_r: #qv)
                -> #na::SMatrix<T, #n, #np> { #stub }
            fn base_regressor_with<T: ::wip_runtime::Scalar>(__wip_k: #k, __wip_q: #qv, __wip_qd: #qv, __wip_qdd: #qv)
                -> #na::SMatrix<T, #n, #nb> { #stub }
        }
    });

    if shape.inputs > 0 || shape.constrained {
        let nu = Dim::Known(shape.inputs);
        let generics = Dim::generics(&[&n], &input.generics);
        out.extend(quote! {
            #[automatically_derived]
            impl #generics ::wip_runtime::Actuated<#n, #nu> for #name #ty_generics #where_clause {
                const INPUTS: [&'static str; #nu] = [""; #nu];
                fn input_matrix_with<T: ::wip_runtime::Scalar>(__wip_k: #k, __wip_q: #qv) -> #na::SMatrix<T, #n, #nu> { #stub }
            }
        });
        if shape.constrained {
            let nv = Dim::new(shape.velocities, "NV");
            // The check insists on n − rank A velocities, so the rows the user means are n − ν.
            let nc = match (shape.coordinates, shape.velocities) {
                (Some(n), Some(v)) if v <= n => Dim::Known(n - v),
                _ => Dim::new(None, "NC"),
            };
            let nuv = quote!(&#na::SVector<T, #nv>);
            let generics = Dim::generics(&[&n, &nv, &nc], &input.generics);
            out.extend(quote! {
                #[automatically_derived]
                impl #generics ::wip_runtime::Constrained<#n, #nv, #nc, #nu> for #name #ty_generics #where_clause {
                    const VELOCITIES: [&'static str; #nv] = [""; #nv];
                    const HOLONOMIC: usize = 0;
                    const NONHOLONOMIC: usize = 0;
                    const CLOSURE_DIMENSION: usize = 0;
                    const CLASSIFICATION: &'static str = "";
                    fn constraint_matrix_with<T: ::wip_runtime::Scalar>(__wip_k: #k, __wip_q: #qv) -> #na::SMatrix<T, #nc, #n> { #stub }
                    fn null_space_basis_with<T: ::wip_runtime::Scalar>(__wip_k: #k, __wip_q: #qv) -> #na::SMatrix<T, #n, #nv> { #stub }
                    fn null_space_basis_rate_with<T: ::wip_runtime::Scalar>(__wip_k: #k, __wip_q: #qv, __wip_qd: #qv) -> #na::SMatrix<T, #n, #nv> { #stub }
                    fn reduced_mass_matrix_with<T: ::wip_runtime::Scalar>(__wip_k: #k, __wip_q: #qv) -> #na::SMatrix<T, #nv, #nv> { #stub }
                    fn reduced_coriolis_matrix_with<T: ::wip_runtime::Scalar>(__wip_k: #k, __wip_q: #qv, __wip_nu: #nuv) -> #na::SMatrix<T, #nv, #nv> { #stub }
                    fn reduced_coriolis_vector_with<T: ::wip_runtime::Scalar>(__wip_k: #k, __wip_q: #qv, __wip_nu: #nuv) -> #na::SVector<T, #nv> { #stub }
                    fn reduced_gravity_with<T: ::wip_runtime::Scalar>(__wip_k: #k, __wip_q: #qv) -> #na::SVector<T, #nv> { #stub }
                    fn reduced_input_matrix_with<T: ::wip_runtime::Scalar>(__wip_k: #k, __wip_q: #qv) -> #na::SMatrix<T, #nv, #nu> { #stub }
                }
            });
            let nr = Dim::new(None, "NR");
            let generics = Dim::generics(&[&n, &nv, &np, &nr], &input.generics);
            out.extend(quote! {
                #[automatically_derived]
                impl #generics ::wip_runtime::ReducedRegressor<#n, #nv, #np, #nr> for #name #ty_generics #where_clause {
                    const REDUCED_BASE_PARAMETERS: [&'static str; #nr] = [""; #nr];
                    const REDUCED_BASE_FULL_RANK: bool = false;
                    fn reduced_base_parameters<T: ::wip_runtime::Scalar>(&self) -> #na::SVector<T, #nr> { #stub }
                    fn reduced_regressor_with<T: ::wip_runtime::Scalar>(__wip_k: #k, __wip_q: #qv, __wip_nu: #nuv, __wip_nud: #nuv)
                        -> #na::SMatrix<T, #nv, #np> { #stub }
                    fn reduced_base_regressor_with<T: ::wip_runtime::Scalar>(__wip_k: #k, __wip_q: #qv, __wip_nu: #nuv, __wip_nud: #nuv)
                        -> #na::SMatrix<T, #nv, #nr> { #stub }
                }
            });
        }
    }

    quote! {
        #[allow(unused_variables, unreachable_code, non_upper_case_globals, clippy::all)]
        const _: () = { #out };
    }
}
