//! Stage 6: tokens. Renders a [`Plan`]: one impl per trait, each function's body the plan's
//! program (see [`program`]) or its composition of other generated functions. Nothing here
//! chooses a form or counts an operation.
//!
//! Shape of the output:
//! ```text
//! const _: () = {
//!     #[automatically_derived]
//!     impl ::wip_runtime::Mechanism<N> for Name {
//!         const NAME / COORDINATES / LINKS / FRAME_ARGUMENTS / JOINT_LIMITS
//!         fn frame_arguments<T>(&self, __wip_q, __wip_qd, __wip_out) { <Model>::frame_arguments_with(&self.constants(), …) }
//!         fn pseudo_inertias<T>(&self, __wip_out) { … }  fn gravity_vector<T>(&self) -> Vector3<T> { … }
//!     }
//!     #[automatically_derived]
//!     impl ::wip_runtime::Model<N> for Name {
//!         type Constants<T: Scalar> = [T; K];
//!         const EQUATIONS_TEXT / EQUATIONS_LATEX / OPERATION_COUNTS
//!         fn constants<T>(&self) -> [T; K] { let __wip_p0 = <field>; …; [k0, k1, …] }
//!         fn mass_matrix_with<T>(__wip_k, __wip_q) -> SMatrix<T, N, N> {
//!             let (__wip_0, __wip_1) = sin_cos(__wip_q[1]);   // from 8 angles: let ([s…], [c…]) = sin_cos_all([…]);
//!             let __wip_2 = __wip_k[3] * __wip_1; …
//!             let mut __wip_out = zeros(); __wip_out[(0, 1)] = __wip_2; __wip_out[(1, 0)] = __wip_2; …
//!         }
//!         …
//!     }
//!     impl Actuated / Constrained / Parameters / Regressor / ReducedRegressor for Name { … }
//! };
//! // Only where a program is long enough to be split (see `segments`):
//! mod __wip_segments_Name { pub(crate) mod __wip_segment_0 { pub(crate) fn segment<T, …>(…) { … } } … }
//! ```

// Index loops spell out the subscripts (L_ki, M_jk); iterator chains over several parallel
// arrays would hide which index is which.
#![allow(clippy::needless_range_loop)]

pub mod program;
pub mod segments;
pub mod text;

use proc_macro2::TokenStream;
use quote::{quote, quote_spanned};

use crate::dynamics::Derived;
use crate::model::{ElementaryKind, Model, Parameter, ScalarType};
use crate::plan::{Body, Composition, FunctionPlan, Plan};
use crate::sym::print::Names;
use program::{u, Render};

/// Emits the whole impl for a checked and derived model, from its plan.
pub fn emit(model: &Model, d: &Derived, plan: &Plan) -> TokenStream {
    let r = Render::new(model);
    let n = d.n;
    let nn = u(n);
    let name = &model.ident;
    let span = model.span;
    let k_len_lit = u(plan.constant_count);
    let body = |f: &str| -> TokenStream { render_function(&r, d, plan, f) };
    let mass_body = body("mass_matrix");
    let nonlinear_body = body("nonlinear_effects");
    let coriolis_matrix_body = body("coriolis_matrix");
    let coriolis_vector_body = body("coriolis_vector");
    let gravity_body = body("gravity");
    let christoffel_body = body("christoffel");
    let forward_body = match plan.get("forward_dynamics") {
        // The articulated-body program reads τ_j as its independent inputs `ν[j]`.
        Some(FunctionPlan { body: Body::Program { .. }, .. }) => {
            let b = body("forward_dynamics");
            quote!(let __wip_nu = __wip_tau; #b)
        }
        _ => body("forward_dynamics"),
    };
    let potential_body = body("potential_energy");
    let frame_body = body("frame_arguments");
    let constants_body = body("constants");
    let (inertia_body, gravity_vector_body) = match plan.get("pseudo_inertias") {
        Some(FunctionPlan { body: Body::Program { instrs, output, .. }, .. }) => {
            r.inertias(instrs, output)
        }
        _ => (internal_error("pseudo_inertias"), internal_error("gravity_vector")),
    };

    let (constrained_impls, classification) = emit_constrained(&r, model, d, plan);
    let (regressor_impl, regrouping) = emit_regressor(&r, model, d, plan);
    let parameters_impl = emit_parameters(model);
    let coords: Vec<String> = model.coordinates.iter().map(|c| c.ident.to_string()).collect();
    let links = link_specs(model);
    let frame_count_lit = u(d.frame_arguments.len());
    let (mut text, latex) = text::equations(model, d, plan);
    if !classification.is_empty() {
        text.push_str("constraints:\n");
        text.push_str(&classification);
    }
    text.push_str(&regrouping);
    let model_name = name.to_string();
    let op_counts: Vec<TokenStream> = plan
        .operation_counts()
        .iter()
        .map(|(f, c)| {
            let (m, a, dv, t) = (u(c.mul), u(c.add), u(c.div), u(c.trig));
            quote!((#f, [#m, #a, #dv, #t]))
        })
        .collect();

    let limits = model.limits.iter().map(|l| {
        let c = u(l.coordinate);
        let f = |v: f64| -> TokenStream {
            if v == f64::INFINITY {
                quote!(f64::INFINITY)
            } else if v == f64::NEG_INFINITY {
                quote!(f64::NEG_INFINITY)
            } else {
                let v = proc_macro2::Literal::f64_suffixed(v);
                quote!(#v)
            }
        };
        let (lo, hi, e, v) = (f(l.lower), f(l.upper), f(l.effort), f(l.velocity));
        quote!(::wip_runtime::JointLimit { coordinate: #c, lower: #lo, upper: #hi, effort: #e, velocity: #v })
    });
    let limits = if model.limits.is_empty() {
        TokenStream::new()
    } else {
        quote!(const JOINT_LIMITS: &'static [::wip_runtime::JointLimit] = &[#(#limits),*];)
    };
    // Editing a source file (a URDF) rebuilds the crate: the compiler tracks included files.
    let sources = model.sources.iter().map(|path| {
        if std::path::Path::new(path).is_absolute() {
            quote!(
                const _: &[u8] = include_bytes!(#path);
            )
        } else {
            quote!(
                const _: &[u8] = include_bytes!(concat!(env!("CARGO_MANIFEST_DIR"), "/", #path));
            )
        }
    });

    let impls = quote_spanned! {span=>
        #[allow(unused_variables, unused_parens, clippy::all)]
        const _: () = {
            #(#sources)*
            #[automatically_derived]
            impl ::wip_runtime::Mechanism<#nn> for #name {
                const NAME: &'static str = #model_name;
                const COORDINATES: [&'static str; #nn] = [#(#coords),*];
                const LINKS: &'static [::wip_runtime::LinkSpec] = &[#links];
                const FRAME_ARGUMENTS: usize = #frame_count_lit;
                #limits

                fn frame_arguments<T: ::wip_runtime::Scalar>(
                    &self,
                    __wip_q: &::wip_runtime::__private::nalgebra::SVector<T, #nn>,
                    __wip_qd: &::wip_runtime::__private::nalgebra::SVector<T, #nn>,
                    __wip_out: &mut [::wip_runtime::FrameArgument<T, #nn>],
                ) {
                    <Self as ::wip_runtime::Model<#nn>>::frame_arguments_with(
                        &<Self as ::wip_runtime::Model<#nn>>::constants(self),
                        __wip_q,
                        __wip_qd,
                        __wip_out,
                    )
                }

                fn pseudo_inertias<T: ::wip_runtime::Scalar>(
                    &self,
                    __wip_out: &mut [::wip_runtime::__private::nalgebra::Matrix4<T>],
                ) {
                    #inertia_body
                }

                fn gravity_vector<T: ::wip_runtime::Scalar>(&self) -> ::wip_runtime::__private::nalgebra::Vector3<T> {
                    #gravity_vector_body
                }
            }
            #[automatically_derived]
            impl ::wip_runtime::Model<#nn> for #name {
                type Constants<T: ::wip_runtime::Scalar> = [T; #k_len_lit];
                const EQUATIONS_TEXT: &'static str = #text;
                const EQUATIONS_LATEX: &'static str = #latex;
                const OPERATION_COUNTS: &'static [(&'static str, [usize; 4])] = &[#(#op_counts),*];

                fn constants<T: ::wip_runtime::Scalar>(&self) -> [T; #k_len_lit] {
                    #constants_body
                }

                fn mass_matrix_with<T: ::wip_runtime::Scalar>(
                    __wip_k: &[T; #k_len_lit],
                    __wip_q: &::wip_runtime::__private::nalgebra::SVector<T, #nn>,
                ) -> ::wip_runtime::__private::nalgebra::SMatrix<T, #nn, #nn> {
                    #mass_body
                }

                fn nonlinear_effects_with<T: ::wip_runtime::Scalar>(
                    __wip_k: &[T; #k_len_lit],
                    __wip_q: &::wip_runtime::__private::nalgebra::SVector<T, #nn>,
                    __wip_qd: &::wip_runtime::__private::nalgebra::SVector<T, #nn>,
                ) -> ::wip_runtime::__private::nalgebra::SVector<T, #nn> {
                    #nonlinear_body
                }

                fn coriolis_matrix_with<T: ::wip_runtime::Scalar>(
                    __wip_k: &[T; #k_len_lit],
                    __wip_q: &::wip_runtime::__private::nalgebra::SVector<T, #nn>,
                    __wip_qd: &::wip_runtime::__private::nalgebra::SVector<T, #nn>,
                ) -> ::wip_runtime::__private::nalgebra::SMatrix<T, #nn, #nn> {
                    #coriolis_matrix_body
                }

                fn coriolis_vector_with<T: ::wip_runtime::Scalar>(
                    __wip_k: &[T; #k_len_lit],
                    __wip_q: &::wip_runtime::__private::nalgebra::SVector<T, #nn>,
                    __wip_qd: &::wip_runtime::__private::nalgebra::SVector<T, #nn>,
                ) -> ::wip_runtime::__private::nalgebra::SVector<T, #nn> {
                    #coriolis_vector_body
                }

                fn gravity_with<T: ::wip_runtime::Scalar>(
                    __wip_k: &[T; #k_len_lit],
                    __wip_q: &::wip_runtime::__private::nalgebra::SVector<T, #nn>,
                ) -> ::wip_runtime::__private::nalgebra::SVector<T, #nn> {
                    #gravity_body
                }

                fn forward_dynamics_with<T: ::wip_runtime::Scalar>(
                    __wip_k: &[T; #k_len_lit],
                    __wip_q: &::wip_runtime::__private::nalgebra::SVector<T, #nn>,
                    __wip_qd: &::wip_runtime::__private::nalgebra::SVector<T, #nn>,
                    __wip_tau: &::wip_runtime::__private::nalgebra::SVector<T, #nn>,
                ) -> ::wip_runtime::__private::nalgebra::SVector<T, #nn> {
                    #forward_body
                }

                fn christoffel_with<T: ::wip_runtime::Scalar>(
                    __wip_k: &[T; #k_len_lit],
                    __wip_q: &::wip_runtime::__private::nalgebra::SVector<T, #nn>,
                ) -> [[[T; #nn]; #nn]; #nn] {
                    #christoffel_body
                }

                fn potential_energy_with<T: ::wip_runtime::Scalar>(
                    __wip_k: &[T; #k_len_lit],
                    __wip_q: &::wip_runtime::__private::nalgebra::SVector<T, #nn>,
                ) -> T {
                    #potential_body
                }

                fn frame_arguments_with<T: ::wip_runtime::Scalar>(
                    __wip_k: &[T; #k_len_lit],
                    __wip_q: &::wip_runtime::__private::nalgebra::SVector<T, #nn>,
                    __wip_qd: &::wip_runtime::__private::nalgebra::SVector<T, #nn>,
                    __wip_out: &mut [::wip_runtime::FrameArgument<T, #nn>],
                ) {
                    #frame_body
                }
            }
            #constrained_impls
            #parameters_impl
            #regressor_impl
        };
    };
    let segments = r.segments.take();
    if segments.is_empty() {
        return impls;
    }
    let module = r.segment_module();
    quote! {
        #impls
        // The segments of the long programs, each in a module of its own at module level: rustc
        // places a generic function's instances in the codegen unit of the module that defines
        // it (modules nested in a function or a `const _` block do not count), so these spread
        // over the crate's codegen units and LLVM compiles them in parallel. Nested in the
        // functions that call them, all of a model went into one unit.
        #[doc(hidden)]
        #[allow(non_snake_case, unused_variables, unused_parens, clippy::all)]
        mod #module {
            #(#segments)*
        }
    }
}

/// A broken invariant in the generated code, reported at compile time rather than a panic.
fn internal_error(what: &str) -> TokenStream {
    let message =
        format!("internal error in wip-derive: no plan for `{what}`; please report this model");
    quote!(::core::compile_error!(#message))
}

/// The body of the planned function `name`.
fn render_function(r: &Render<'_>, d: &Derived, plan: &Plan, name: &str) -> TokenStream {
    match plan.get(name) {
        Some(FunctionPlan { body: Body::Program { instrs, output, .. }, .. }) => {
            r.body(instrs, output)
        }
        Some(FunctionPlan { body: Body::Composed(c), .. }) => composition(d, c),
        None => internal_error(name),
    }
}

/// Tokens of a composition. Inside the impls `Self` implements every trait involved.
fn composition(d: &Derived, c: &Composition) -> TokenStream {
    let n = d.n;
    let nn = u(n);
    let model = quote!(<Self as ::wip_runtime::Model<#nn>>);
    let (k, m, nu) = match &d.constrained {
        Some(c) => (
            c.null_space.first().map_or(0, Vec::len),
            c.constraint_matrix.len(),
            d.input_matrix.first().map_or(0, Vec::len),
        ),
        None => (0, 0, d.input_matrix.first().map_or(0, Vec::len)),
    };
    let (kl, ml, nul) = (u(k), u(m), u(nu));
    let constrained = quote!(<Self as ::wip_runtime::Constrained<#nn, #kl, #ml, #nul>>);
    let s = quote!(let __wip_s = #constrained::null_space_basis_with(__wip_k, __wip_q););
    let qd = quote!(let __wip_qd = __wip_s * __wip_nu;);
    let sd = quote!(let __wip_sd = #constrained::null_space_basis_rate_with(__wip_k, __wip_q, &__wip_qd););
    let mm = quote!(let __wip_m = #model::mass_matrix_with(__wip_k, __wip_q););
    match c {
        Composition::ChristoffelFromCoriolis => quote! {
            let mut __wip_out = [[[::wip_runtime::__private::nalgebra::zero::<T>(); #nn]; #nn]; #nn];
            for __wip_i in 0..#nn {
                let mut __wip_e = ::wip_runtime::__private::nalgebra::SVector::<T, #nn>::zeros();
                __wip_e[__wip_i] = ::wip_runtime::__private::nalgebra::one::<T>();
                let __wip_c = #model::coriolis_matrix_with(__wip_k, __wip_q, &__wip_e);
                for __wip_j in 0..#nn {
                    for __wip_l in 0..#nn {
                        __wip_out[__wip_i][__wip_j][__wip_l] = __wip_c[(__wip_l, __wip_j)];
                    }
                }
            }
            __wip_out
        },
        // `M = Lᵀ D L` in place in `__wip_a` (L below the diagonal), `__wip_d` = D⁻¹, then the
        // two triangular solves on `__wip_x`; every index constant. Each step is a block of its
        // own (`{ let t = …; a[(i, j)] = t; }`: the value is read before the entry is borrowed
        // for writing), so the lexical scopes are siblings, not nested (see `program`).
        Composition::ForwardDynamics { fill } => {
            let mut factor = TokenStream::new();
            for k in (0..n).rev() {
                let kl = u(k);
                for &i in &fill[k] {
                    let il = u(i);
                    factor.extend(
                        quote!({ let __wip_t = __wip_a[(#kl, #il)]; __wip_r[#il] = __wip_t; }),
                    );
                }
                factor.extend(quote!({ let __wip_t = ::wip_runtime::__private::nalgebra::one::<T>() / __wip_a[(#kl, #kl)]; __wip_d[#kl] = __wip_t; }));
                for &i in &fill[k] {
                    let il = u(i);
                    factor.extend(quote!({ let __wip_t = __wip_r[#il] * __wip_d[#kl]; __wip_a[(#kl, #il)] = __wip_t; }));
                }
                for (a, &i) in fill[k].iter().enumerate() {
                    for &j in &fill[k][a..] {
                        let (il, jl) = (u(i), u(j));
                        factor.extend(quote! {
                            { let __wip_t = __wip_a[(#il, #jl)] - __wip_a[(#kl, #il)] * __wip_r[#jl]; __wip_a[(#il, #jl)] = __wip_t; }
                        });
                    }
                }
            }
            let mut solve = TokenStream::new();
            for i in (0..n).rev() {
                let il = u(i);
                for &j in &fill[i] {
                    let jl = u(j);
                    solve.extend(quote!({ let __wip_t = __wip_x[#jl] - __wip_a[(#il, #jl)] * __wip_x[#il]; __wip_x[#jl] = __wip_t; }));
                }
            }
            for i in 0..n {
                let il = u(i);
                solve.extend(
                    quote!({ let __wip_t = __wip_x[#il] * __wip_d[#il]; __wip_x[#il] = __wip_t; }),
                );
            }
            for i in 0..n {
                let il = u(i);
                for &j in &fill[i] {
                    let jl = u(j);
                    solve.extend(quote!({ let __wip_t = __wip_x[#il] - __wip_a[(#il, #jl)] * __wip_x[#jl]; __wip_x[#il] = __wip_t; }));
                }
            }
            quote! {
                let mut __wip_x = __wip_tau - #model::nonlinear_effects_with(__wip_k, __wip_q, __wip_qd);
                let mut __wip_a = #model::mass_matrix_with(__wip_k, __wip_q);
                let mut __wip_r = ::wip_runtime::__private::nalgebra::SVector::<T, #nn>::zeros();
                let mut __wip_d = ::wip_runtime::__private::nalgebra::SVector::<T, #nn>::zeros();
                #factor
                #solve
                __wip_x
            }
        }
        Composition::ReducedMassMatrix => {
            quote! { #s #mm __wip_s.transpose() * (__wip_m * __wip_s) }
        }
        Composition::ReducedCoriolisMatrix => quote! {
            #s #qd #sd #mm
            let __wip_c = #model::coriolis_matrix_with(__wip_k, __wip_q, &__wip_qd);
            __wip_s.transpose() * (__wip_m * __wip_sd + __wip_c * __wip_s)
        },
        Composition::ReducedCoriolisVector => quote! {
            #s #qd #sd #mm
            let __wip_h = #model::coriolis_vector_with(__wip_k, __wip_q, &__wip_qd);
            __wip_s.transpose() * (__wip_m * (__wip_sd * __wip_nu) + __wip_h)
        },
        Composition::ReducedNonlinearEffects => quote! {
            #s #qd #sd #mm
            let __wip_h = #model::nonlinear_effects_with(__wip_k, __wip_q, &__wip_qd);
            __wip_s.transpose() * (__wip_m * (__wip_sd * __wip_nu) + __wip_h)
        },
        Composition::ReducedGravity => quote! {
            #s __wip_s.transpose() * #model::gravity_with(__wip_k, __wip_q)
        },
        Composition::ReducedInputMatrix => quote! {
            #s __wip_s.transpose() * <Self as ::wip_runtime::Actuated<#nn, #nul>>::input_matrix_with(__wip_k, __wip_q)
        },
        Composition::SlotineLiByPolarisation | Composition::BaseColumns(_) => {
            let np = d.regressor.as_ref().map_or(0, |r| r.standard.len());
            let nb = d.regressor.as_ref().map_or(0, |r| r.full.base.len());
            let (npl, nbl) = (u(np), u(nb));
            let regressor =
                quote!(<Self as ::wip_runtime::Regressor<#nn, #npl, #nbl>>::regressor_with);
            match c {
                // C(q, u) u is the quadratic form Σ c_ijk u_i u_j with c_ijk symmetric in i, j, so
                // C(q, q̇) q̇_r is its polarisation, ¼ [h(q̇ + q̇_r) − h(q̇ − q̇_r)], and G cancels.
                Composition::SlotineLiByPolarisation => quote! {
                    let __wip_zero = ::wip_runtime::__private::nalgebra::SVector::<T, #nn>::zeros();
                    let __wip_plus = __wip_qd + __wip_qd_r;
                    let __wip_minus = __wip_qd - __wip_qd_r;
                    #regressor(__wip_k, __wip_q, &__wip_zero, __wip_qdd_r)
                        + (#regressor(__wip_k, __wip_q, &__wip_plus, &__wip_zero)
                            - #regressor(__wip_k, __wip_q, &__wip_minus, &__wip_zero))
                            * ::wip_runtime::__private::lit::<T>(0.25)
                },
                // A loop over a table of the columns, not one statement per column: spelled
                // out, a 30-link chain's 290 column copies made LLVM's SROA split the two
                // matrices into their 17 400 entries, 150 s of a 200 s release build.
                Composition::BaseColumns(reps) => {
                    let picks = reps.iter().map(|&p| u(p));
                    quote! {
                        const __WIP_COLUMNS: [usize; #nbl] = [#(#picks),*];
                        let __wip_y = #regressor(__wip_k, __wip_q, __wip_qd, __wip_qdd);
                        let mut __wip_out = ::wip_runtime::__private::nalgebra::SMatrix::<T, #nn, #nbl>::zeros();
                        for (__wip_i, &__wip_p) in __WIP_COLUMNS.iter().enumerate() {
                            __wip_out.set_column(__wip_i, &__wip_y.column(__wip_p));
                        }
                        __wip_out
                    }
                }
                _ => unreachable!("matched above"),
            }
        }
    }
}

/// `impl Actuated` (when there are inputs) and `impl Constrained` (when there are constraints),
/// and the classification in words.
fn emit_constrained(
    r: &Render<'_>,
    model: &Model,
    d: &Derived,
    plan: &Plan,
) -> (TokenStream, String) {
    let n = d.n;
    let name = &model.ident;
    let nu_count = model.inputs.len();
    let mut out = TokenStream::new();
    if plan.get("input_matrix").is_none() {
        return (out, String::new());
    }
    let body = |f: &str| render_function(r, d, plan, f);
    let (nn, nul) = (u(n), u(nu_count));
    let input_names: Vec<String> = model.inputs.iter().map(|i| i.ident.to_string()).collect();
    let b_body = body("input_matrix");
    out.extend(quote! {
        #[automatically_derived]
        impl ::wip_runtime::Actuated<#nn, #nul> for #name {
            const INPUTS: [&'static str; #nul] = [#(#input_names),*];
            fn input_matrix_with<T: ::wip_runtime::Scalar>(
                __wip_k: &<Self as ::wip_runtime::Model<#nn>>::Constants<T>,
                __wip_q: &::wip_runtime::__private::nalgebra::SVector<T, #nn>,
            ) -> ::wip_runtime::__private::nalgebra::SMatrix<T, #nn, #nul> {
                #b_body
            }
        }
    });
    let Some(c) = &d.constrained else {
        return (out, String::new());
    };
    let k = c.null_space.first().map_or(0, Vec::len);
    let m = c.constraint_matrix.len();
    let (kl, ml) = (u(k), u(m));
    let vel_names: Vec<String> =
        model.constraints.velocities.iter().map(|v| v.ident.to_string()).collect();
    let a_body = body("constraint_matrix");
    let s_body = body("null_space_basis");
    let sd_body = body("null_space_basis_rate");
    let mb_body = body("reduced_mass_matrix");
    let cb_body = body("reduced_coriolis_matrix");
    let cv_body = body("reduced_coriolis_vector");
    let gb_body = body("reduced_gravity");
    let nb_body = body("reduced_nonlinear_effects");
    let bb_body = body("reduced_input_matrix");
    let text = text::classification_text(model, d, c);
    let (hol, nonhol, dim) = (u(c.holonomic), u(c.nonholonomic), u(c.closure_dimension));
    let classification = text.clone();
    let k_ty = quote!(&<Self as ::wip_runtime::Model<#nn>>::Constants<T>);
    let qv = quote!(&::wip_runtime::__private::nalgebra::SVector<T, #nn>);
    let nuv = quote!(&::wip_runtime::__private::nalgebra::SVector<T, #kl>);
    let mat = |r: &proc_macro2::Literal, c: &proc_macro2::Literal| quote!(::wip_runtime::__private::nalgebra::SMatrix<T, #r, #c>);
    let (t_a, t_s, t_m, t_b) = (mat(&ml, &nn), mat(&nn, &kl), mat(&kl, &kl), mat(&kl, &nul));
    let t_v = quote!(::wip_runtime::__private::nalgebra::SVector<T, #kl>);
    // Position-level constraints and the determinant S(q) divides by, where the model has them
    // (the trait's defaults say "none" otherwise). Sized at run time: a model's count of them is
    // not one of the trait's const parameters.
    let mut extra = TokenStream::new();
    if !c.positions.is_empty() {
        let h = u(c.positions.len());
        let descriptions: Vec<&str> = c.positions.iter().map(|p| p.description.as_str()).collect();
        let phi_body = body("position_residual");
        let jac_body = body("position_jacobian");
        let (t_phi, t_jac) = (mat(&h, &u(1)), mat(&h, &nn));
        extra.extend(quote! {
            const POSITION_CONSTRAINTS: &'static [&'static str] = &[#(#descriptions),*];
            fn position_residual_with<T: ::wip_runtime::Scalar>(__wip_k: #k_ty, __wip_q: #qv) -> ::wip_runtime::__private::nalgebra::DVector<T> {
                let __wip_phi: #t_phi = { #phi_body };
                ::wip_runtime::__private::nalgebra::DVector::from_column_slice(__wip_phi.as_slice())
            }
            fn position_jacobian_with<T: ::wip_runtime::Scalar>(__wip_k: #k_ty, __wip_q: #qv) -> ::wip_runtime::__private::nalgebra::DMatrix<T> {
                let __wip_j: #t_jac = { #jac_body };
                ::wip_runtime::__private::nalgebra::DMatrix::from_column_slice(#h, #nn, __wip_j.as_slice())
            }
        });
    }
    if let Some(det) = &c.singular_where {
        let det_body = body("null_space_determinant");
        let det_text = text::determinant_text(model, d, det);
        let t_det = mat(&u(1), &u(1));
        extra.extend(quote! {
            const NULL_SPACE_SINGULAR: ::core::option::Option<&'static str> = ::core::option::Option::Some(#det_text);
            fn null_space_determinant_with<T: ::wip_runtime::Scalar>(__wip_k: #k_ty, __wip_q: #qv) -> T {
                let __wip_det: #t_det = { #det_body };
                __wip_det[0]
            }
        });
    }
    out.extend(quote! {
        #[automatically_derived]
        impl ::wip_runtime::Constrained<#nn, #kl, #ml, #nul> for #name {
            const VELOCITIES: [&'static str; #kl] = [#(#vel_names),*];
            const HOLONOMIC: usize = #hol;
            const NONHOLONOMIC: usize = #nonhol;
            const CLOSURE_DIMENSION: usize = #dim;
            const CLASSIFICATION: &'static str = #classification;
            fn constraint_matrix_with<T: ::wip_runtime::Scalar>(__wip_k: #k_ty, __wip_q: #qv) -> #t_a { #a_body }
            fn null_space_basis_with<T: ::wip_runtime::Scalar>(__wip_k: #k_ty, __wip_q: #qv) -> #t_s { #s_body }
            fn null_space_basis_rate_with<T: ::wip_runtime::Scalar>(__wip_k: #k_ty, __wip_q: #qv, __wip_qd: #qv) -> #t_s { #sd_body }
            fn reduced_mass_matrix_with<T: ::wip_runtime::Scalar>(__wip_k: #k_ty, __wip_q: #qv) -> #t_m { #mb_body }
            fn reduced_coriolis_matrix_with<T: ::wip_runtime::Scalar>(__wip_k: #k_ty, __wip_q: #qv, __wip_nu: #nuv) -> #t_m { #cb_body }
            fn reduced_coriolis_vector_with<T: ::wip_runtime::Scalar>(__wip_k: #k_ty, __wip_q: #qv, __wip_nu: #nuv) -> #t_v { #cv_body }
            fn reduced_gravity_with<T: ::wip_runtime::Scalar>(__wip_k: #k_ty, __wip_q: #qv) -> #t_v { #gb_body }
            fn reduced_nonlinear_effects_with<T: ::wip_runtime::Scalar>(__wip_k: #k_ty, __wip_q: #qv, __wip_nu: #nuv) -> #t_v { #nb_body }
            fn reduced_input_matrix_with<T: ::wip_runtime::Scalar>(__wip_k: #k_ty, __wip_q: #qv) -> #t_b { #bb_body }
            #extra
        }
    });
    (out, text)
}

/// `impl Regressor` and, for constrained models with the reduced form, `impl ReducedRegressor`;
/// and the regrouping rules in words.
fn emit_regressor(
    r: &Render<'_>,
    model: &Model,
    d: &Derived,
    plan: &Plan,
) -> (TokenStream, String) {
    let Some(reg) = &d.regressor else { return (TokenStream::new(), String::new()) };
    let y = &reg.full;
    let n = d.n;
    let np = reg.standard.len();
    let nb = y.base.len();
    let name = &model.ident;
    let sym = &d.sym;
    let (nn, npl, nbl) = (u(n), u(np), u(nb));
    let body = |f: &str| render_function(r, d, plan, f);
    // The expanded form's programs read q̈ or ν̇ under their own names; the recursive one reads
    // q̈ through the independent-velocity slot of the shared program layout.
    let y_body = match reg.recursive {
        Some(_) => {
            let b = body("regressor");
            quote! { let __wip_nu = __wip_qdd; #b }
        }
        None => body("regressor"),
    };
    let phi_body = body("slotine_li_regressor");
    let yb_body = body("base_regressor");
    let p_body = body("standard_parameters");
    let b_body = body("base_parameters");
    let params: Vec<String> = model.parameters.iter().map(Parameter::display_name).collect();
    let values: Vec<Option<f64>> = model.parameters.iter().map(|p| p.folded).collect();
    let coords: Vec<String> = model.coordinates.iter().map(|c| c.ident.to_string()).collect();
    let names = Names { params: &params, coords: &coords, values: &values };
    let base_names = text::combination_names(sym, &names, reg, &y.base);
    let mut regrouping =
        text::regrouping_text("base parameters of Y", (sym, &names), reg, y, &base_names);
    let std_names = &reg.names;
    let full_rank = y.full_rank();
    let k_ty = quote!(&<Self as ::wip_runtime::Model<#nn>>::Constants<T>);
    let qv = quote!(&::wip_runtime::__private::nalgebra::SVector<T, #nn>);
    let mut out = quote! {
        #[automatically_derived]
        impl ::wip_runtime::Regressor<#nn, #npl, #nbl> for #name {
            const STANDARD_PARAMETERS: [&'static str; #npl] = [#(#std_names),*];
            const BASE_PARAMETERS: [&'static str; #nbl] = [#(#base_names),*];
            const BASE_FULL_RANK: bool = #full_rank;
            fn standard_parameters<T: ::wip_runtime::Scalar>(&self) -> ::wip_runtime::__private::nalgebra::SVector<T, #npl> {
                #p_body
            }
            fn base_parameters<T: ::wip_runtime::Scalar>(&self) -> ::wip_runtime::__private::nalgebra::SVector<T, #nbl> {
                #b_body
            }
            fn regressor_with<T: ::wip_runtime::Scalar>(__wip_k: #k_ty, __wip_q: #qv, __wip_qd: #qv, __wip_qdd: #qv)
                -> ::wip_runtime::__private::nalgebra::SMatrix<T, #nn, #npl> { #y_body }
            fn slotine_li_regressor_with<T: ::wip_runtime::Scalar>(__wip_k: #k_ty, __wip_q: #qv, __wip_qd: #qv, __wip_qd_r: #qv, __wip_qdd_r: #qv)
                -> ::wip_runtime::__private::nalgebra::SMatrix<T, #nn, #npl> { #phi_body }
            fn base_regressor_with<T: ::wip_runtime::Scalar>(__wip_k: #k_ty, __wip_q: #qv, __wip_qd: #qv, __wip_qdd: #qv)
                -> ::wip_runtime::__private::nalgebra::SMatrix<T, #nn, #nbl> { #yb_body }
        }
    };
    let Some(yr) = &reg.reduced else { return (out, regrouping) };
    if plan.get("reduced_regressor").is_none() {
        return (out, regrouping);
    }
    let nv = yr.g.len();
    let nr = yr.base.len();
    let (nvl, nrl) = (u(nv), u(nr));
    let yr_body = body("reduced_regressor");
    let yrb_body = body("reduced_base_regressor");
    let rb_body = body("reduced_base_parameters");
    let reduced_names = text::combination_names(sym, &names, reg, &yr.base);
    regrouping.push_str(&text::regrouping_text(
        "base parameters of the reduced regressor S^T Y",
        (sym, &names),
        reg,
        yr,
        &reduced_names,
    ));
    let reduced_full_rank = yr.full_rank();
    let nuv = quote!(&::wip_runtime::__private::nalgebra::SVector<T, #nvl>);
    out.extend(quote! {
        #[automatically_derived]
        impl ::wip_runtime::ReducedRegressor<#nn, #nvl, #npl, #nrl> for #name {
            const REDUCED_BASE_PARAMETERS: [&'static str; #nrl] = [#(#reduced_names),*];
            const REDUCED_BASE_FULL_RANK: bool = #reduced_full_rank;
            fn reduced_base_parameters<T: ::wip_runtime::Scalar>(&self) -> ::wip_runtime::__private::nalgebra::SVector<T, #nrl> {
                #rb_body
            }
            fn reduced_regressor_with<T: ::wip_runtime::Scalar>(__wip_k: #k_ty, __wip_q: #qv, __wip_nu: #nuv, __wip_nud: #nuv)
                -> ::wip_runtime::__private::nalgebra::SMatrix<T, #nvl, #npl> { #yr_body }
            fn reduced_base_regressor_with<T: ::wip_runtime::Scalar>(__wip_k: #k_ty, __wip_q: #qv, __wip_nu: #nuv, __wip_nud: #nuv)
                -> ::wip_runtime::__private::nalgebra::SMatrix<T, #nvl, #nrl> { #yrb_body }
        }
    });
    (out, regrouping)
}

/// `impl Parameters`: the fields by index.
fn emit_parameters(model: &Model) -> TokenStream {
    let name = &model.ident;
    // Only the fields: a URDF's folded numbers are not parameters one can set.
    let fields: Vec<&Parameter> = model.parameters.iter().filter(|p| p.folded.is_none()).collect();
    let names: Vec<String> = fields.iter().map(|p| p.display_name()).collect();
    let get = fields.iter().enumerate().map(|(i, p)| {
        let (i, f) = (u(i), &p.ident);
        match p.ty {
            ScalarType::F64 => quote!(#i => self.#f,),
            ScalarType::F32 => quote!(#i => ::core::convert::Into::<f64>::into(self.#f),),
        }
    });
    let set = fields.iter().enumerate().map(|(i, p)| {
        let (i, f) = (u(i), &p.ident);
        match p.ty {
            ScalarType::F64 => quote!(#i => self.#f = __wip_value,),
            // Narrowing is the documented behaviour of `set_parameter` for `f32` fields.
            ScalarType::F32 => quote!(#i => self.#f = __wip_value as f32,),
        }
    });
    quote! {
        #[automatically_derived]
        impl ::wip_runtime::Parameters for #name {
            const PARAMETERS: &'static [&'static str] = &[#(#names),*];
            fn parameter(&self, __wip_i: usize) -> f64 {
                match __wip_i {
                    #(#get)*
                    _ => ::core::panic!("parameter index out of range"),
                }
            }
            fn set_parameter(&mut self, __wip_i: usize, __wip_value: f64) {
                match __wip_i {
                    #(#set)*
                    _ => ::core::panic!("parameter index out of range"),
                }
            }
        }
    }
}

fn link_specs(model: &Model) -> TokenStream {
    let mut arg = 0usize;
    let mut out = TokenStream::new();
    for link in &model.links {
        let name = link.name.to_string();
        let parent = match link.parent {
            Some(p) => {
                let p = u(p);
                quote!(::core::option::Option::Some(#p))
            }
            None => quote!(::core::option::Option::None),
        };
        let frame = link.frame.iter().map(|e| {
            let kind = match e.kind {
                ElementaryKind::Rotation => quote!(::wip_runtime::ElementaryKind::Rotation),
                ElementaryKind::Translation => quote!(::wip_runtime::ElementaryKind::Translation),
            };
            let axis = e.axis;
            let a = arg;
            arg += 1;
            let (axis, a) = (u(axis), u(a));
            quote!(::wip_runtime::Elementary { kind: #kind, axis: #axis, argument: #a })
        });
        let frame: Vec<_> = frame.collect();
        out.extend(quote!(::wip_runtime::LinkSpec { name: #name, parent: #parent, frame: &[#(#frame),*] },));
    }
    out
}
