//! Stage 6: tokens. One emitter per generated function; all of them share the constants table,
//! which is emitted last as `constants()`.
//!
//! Shape of the output:
//! ```text
//! const _: () = {
//!     #[automatically_derived]
//!     impl ::wip_runtime::Model<N> for Name {
//!         type Constants<T: Scalar> = [T; K];
//!         const NAME / COORDINATES / LINKS / FRAME_ARGUMENTS / EQUATIONS_TEXT / EQUATIONS_LATEX
//!         fn constants<T>(&self) -> [T; K] { let __wip_p0 = <field>; …; [k0, k1, …] }
//!         fn mass_matrix_with<T>(__wip_k, __wip_q) -> SMatrix<T, N, N> {
//!             let (__wip_0, __wip_1) = sin_cos(__wip_q[1]); let __wip_2 = __wip_k[3] * __wip_1; …
//!             let mut __wip_out = zeros(); __wip_out[(0, 1)] = __wip_2; __wip_out[(1, 0)] = __wip_2; …
//!         }
//!         …
//!     }
//! };
//! ```

use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote, quote_spanned};

use crate::dynamics::regressor::{BaseParameter, LinearForm, Regressor};
use crate::dynamics::Derived;
use crate::model::{ElementaryKind, Model, ScalarType};
use crate::schedule::{ConstTable, Instr, Level, OpCount, Operand, Scheduler, Term};
use crate::sym::print::Names;
use crate::sym::{Poly, Rational};

/// Which derivation a generated function's code comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Form {
    /// The expanded Lagrangian closed form (eqs. 3.48, 3.57–3.60, 3.58).
    Lagrangian,
    /// The symbolic composite-rigid-body recursion.
    CompositeRigidBody,
    /// The symbolic Newton–Euler recursion.
    NewtonEuler,
}

impl Form {
    /// How the rendered equations name it.
    pub fn describe(self) -> &'static str {
        match self {
            Form::Lagrangian => "Lagrangian closed form",
            Form::CompositeRigidBody => "composite-rigid-body recursion",
            Form::NewtonEuler => "Newton-Euler recursion",
        }
    }
}

/// Operation counts per generated function, reported in the rendered equations.
#[derive(Clone, Debug, Default)]
pub struct Report {
    /// `(function, counts)` in emission order.
    pub functions: Vec<(&'static str, OpCount)>,
    /// For the functions with two candidate derivations, the one emitted (the cheaper).
    pub forms: Vec<(&'static str, Form)>,
    /// Number of constant slots.
    pub constants: usize,
}

/// An unsuffixed integer literal, so indices read `3` rather than `3usize`.
fn u(i: usize) -> Literal {
    Literal::usize_unsuffixed(i)
}

fn local(i: usize) -> proc_macro2::Ident {
    format_ident!("__wip_{}", i)
}

fn lit_f64(r: Rational) -> TokenStream {
    let x = r.to_f64();
    let l = Literal::f64_unsuffixed(x);
    quote!(::wip_runtime::__private::lit::<T>(#l))
}

struct Ctx<'m> {
    model: &'m Model,
}

impl Ctx<'_> {
    fn operand(&self, op: Operand) -> TokenStream {
        match op {
            Operand::Lit(r) => lit_f64(r),
            Operand::Const(i) => {
                let i = u(i);
                quote!(__wip_k[#i])
            }
            Operand::Local(i) => {
                let id = local(i);
                quote!(#id)
            }
            Operand::Q(j) => {
                let j = u(j);
                quote!(__wip_q[#j])
            }
            Operand::Qd(j) => {
                let j = u(j);
                quote!(__wip_qd[#j])
            }
            Operand::Nu(j) => {
                let j = u(j);
                quote!(__wip_nu[#j])
            }
            Operand::Param(i) => {
                let id = format_ident!("__wip_p{}", i);
                quote!(#id)
            }
            Operand::Pi => quote!(<T as ::wip_runtime::__private::nalgebra::RealField>::pi()),
        }
    }

    fn term(&self, t: &Term) -> TokenStream {
        match (t.coeff, t.factor) {
            (Some(c), Some(f)) => {
                let (c, f) = (self.operand(c), self.operand(f));
                quote!(#c * #f)
            }
            (Some(x), None) | (None, Some(x)) => self.operand(x),
            (None, None) => lit_f64(Rational::ONE),
        }
    }

    fn instrs(&self, instrs: &[Instr]) -> TokenStream {
        let mut out = TokenStream::new();
        for i in instrs {
            out.extend(match i {
                Instr::Mul { dst, a, b } => {
                    let (d, a, b) = (local(*dst), self.operand(*a), self.operand(*b));
                    quote!(let #d = #a * #b;)
                }
                Instr::Recip { dst, a } => {
                    let (d, a) = (local(*dst), self.operand(*a));
                    quote!(let #d = ::wip_runtime::__private::nalgebra::one::<T>() / #a;)
                }
                Instr::SinCos { sin, cos, arg } => {
                    let (s, c, a) = (local(*sin), local(*cos), self.operand(*arg));
                    quote!(let (#s, #c) = <T as ::wip_runtime::__private::nalgebra::ComplexField>::sin_cos(#a);)
                }
                Instr::Sum { dst, terms } => {
                    let d = local(*dst);
                    let mut e = TokenStream::new();
                    // Put a positive term first so the sum reads naturally.
                    let first = terms.iter().position(|t| !t.negative).unwrap_or(0);
                    let order = std::iter::once(first).chain((0..terms.len()).filter(|&k| k != first));
                    for (n, k) in order.enumerate() {
                        let t = &terms[k];
                        let x = self.term(t);
                        e.extend(match (n, t.negative) {
                            (0, false) => quote!(#x),
                            (0, true) => quote!(-#x),
                            (_, false) => quote!(+ #x),
                            (_, true) => quote!(- #x),
                        });
                    }
                    quote!(let #d = #e;)
                }
            });
        }
        out
    }

    fn field_loads(&self, instrs: &[Instr], outputs: &[Operand]) -> TokenStream {
        let mut used = vec![false; self.model.parameters.len()];
        let mut mark = |op: &Operand| {
            if let Operand::Param(i) = op {
                used[*i] = true;
            }
        };
        for i in instrs {
            match i {
                Instr::Mul { a, b, .. } => {
                    mark(a);
                    mark(b);
                }
                Instr::Recip { a, .. } | Instr::SinCos { arg: a, .. } => mark(a),
                Instr::Sum { terms, .. } => {
                    for t in terms {
                        t.coeff.iter().chain(t.factor.iter()).for_each(&mut mark);
                    }
                }
            }
        }
        outputs.iter().for_each(mark);
        let mut out = TokenStream::new();
        for (i, p) in self.model.parameters.iter().enumerate() {
            if !used[i] {
                continue;
            }
            let id = format_ident!("__wip_p{}", i);
            let field = &p.ident;
            let value = match p.ty {
                ScalarType::F64 => quote!(self.#field),
                ScalarType::F32 => quote!(::core::convert::Into::<f64>::into(self.#field)),
            };
            out.extend(quote!(let #id = ::wip_runtime::__private::lit::<T>(#value);));
        }
        out
    }
}

fn matrix_assignments(ctx: &Ctx<'_>, entries: &[(usize, usize, Operand)]) -> TokenStream {
    let mut out = TokenStream::new();
    for &(r, c, op) in entries {
        let v = ctx.operand(op);
        let (r, c) = (u(r), u(c));
        out.extend(quote!(__wip_out[(#r, #c)] = #v;));
    }
    out
}

/// The body of a function returning an `R × C` matrix of polynomials: straight-line code, then
/// the non-zero entries assigned into a zero matrix.
fn matrix_body(
    ctx: &Ctx<'_>,
    sym: &crate::sym::Sym,
    consts: &mut ConstTable,
    entries: &[Vec<Poly>],
    cols: usize,
    nu_from: Option<usize>,
) -> (TokenStream, OpCount) {
    let rows = entries.len();
    let mut s = Scheduler::new(sym, Level::State, consts);
    if let Some(n) = nu_from {
        s = s.with_independent_velocities(n);
    }
    let mut assigned = Vec::new();
    for (i, row) in entries.iter().enumerate() {
        for (j, p) in row.iter().enumerate() {
            if !p.is_zero() {
                assigned.push((i, j, s.value(p)));
            }
        }
    }
    let ops = s.op_count();
    let code = ctx.instrs(&s.instrs);
    let assign = matrix_assignments(ctx, &assigned);
    let (r, c) = (u(rows), u(cols));
    (
        quote! {
            #code
            let mut __wip_out = ::wip_runtime::__private::nalgebra::SMatrix::<T, #r, #c>::zeros();
            #assign
            __wip_out
        },
        ops,
    )
}

/// The body of a function returning `Σ_t parts[t]` as a vector: every part scheduled into one
/// program, so their sines, cosines and monomials are computed once.
fn vector_sum_body(
    ctx: &Ctx<'_>,
    sym: &crate::sym::Sym,
    consts: &mut ConstTable,
    parts: &[&[Poly]],
    nu_from: Option<usize>,
) -> (TokenStream, OpCount) {
    let rows = parts.first().map_or(0, |p| p.len());
    let mut s = Scheduler::new(sym, Level::State, consts);
    if let Some(n) = nu_from {
        s = s.with_independent_velocities(n);
    }
    let mut sums: Vec<Vec<TokenStream>> = vec![Vec::new(); rows];
    for part in parts {
        for (k, p) in part.iter().enumerate() {
            if !p.is_zero() {
                let v = ctx.operand(s.value(p));
                sums[k].push(v);
            }
        }
    }
    let mut ops = s.op_count();
    let code = ctx.instrs(&s.instrs);
    let mut assign = TokenStream::new();
    for (k, terms) in sums.iter().enumerate() {
        if terms.is_empty() {
            continue;
        }
        ops.add += terms.len() - 1;
        let k = u(k);
        assign.extend(quote!(__wip_out[#k] = #(#terms)+*;));
    }
    let r = u(rows);
    (
        quote! {
            #code
            let mut __wip_out = ::wip_runtime::__private::nalgebra::SVector::<T, #r>::zeros();
            #assign
            __wip_out
        },
        ops,
    )
}

fn column(v: &[Poly]) -> Vec<Vec<Poly>> {
    v.iter().map(|p| vec![p.clone()]).collect()
}

/// `impl Actuated` (when there are inputs) and `impl Constrained` (when there are constraints).
fn emit_constrained(
    ctx: &Ctx<'_>,
    model: &Model,
    d: &Derived,
    consts: &mut ConstTable,
    report: &mut Report,
) -> (TokenStream, String) {
    let n = d.n;
    let name = &model.ident;
    let sym = &d.sym;
    let nu_count = model.constraints.inputs.len();
    let mut out = TokenStream::new();
    let mut text = String::new();
    let has_inputs = nu_count > 0;
    let has_constraints = d.constrained.is_some();
    if !has_inputs && !has_constraints {
        return (out, text);
    }
    let (nn, nul) = (u(n), u(nu_count));
    let input_names: Vec<String> =
        model.constraints.inputs.iter().map(|i| i.ident.to_string()).collect();
    let (b_body, ops) = matrix_body(ctx, sym, consts, &d.input_matrix, nu_count, None);
    report.functions.push(("input_matrix", ops));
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
        return (out, text);
    };
    let k = c.null_space.first().map_or(0, Vec::len);
    let m = c.constraint_matrix.len();
    let (kl, ml) = (u(k), u(m));
    let vel_names: Vec<String> =
        model.constraints.velocities.iter().map(|v| v.ident.to_string()).collect();
    let mut f =
        |label: &'static str, entries: &[Vec<Poly>], cols: usize, nu: bool, report: &mut Report| {
            let (body, ops) = matrix_body(ctx, sym, consts, entries, cols, nu.then_some(n));
            report.functions.push((label, ops));
            body
        };
    let a_body = f("constraint_matrix", &c.constraint_matrix, n, false, report);
    let s_body = f("null_space_basis", &c.null_space, k, false, report);
    let sd_body = f("null_space_basis_rate", &c.null_space_rate, k, false, report);
    let mb_body = f("reduced_mass_matrix", &c.reduced_mass_matrix, k, false, report);
    let cb_body = f("reduced_coriolis_matrix", &c.reduced_coriolis_matrix, k, true, report);
    let cv_body =
        f("reduced_coriolis_vector", &column(&c.reduced_coriolis_vector), 1, true, report);
    let gb_body = f("reduced_gravity", &column(&c.reduced_gravity), 1, false, report);
    let bb_body = f("reduced_input_matrix", &c.reduced_input_matrix, nu_count, false, report);
    let (nb_body, ops) = vector_sum_body(
        ctx,
        sym,
        consts,
        &[&c.reduced_coriolis_vector, &c.reduced_gravity],
        Some(n),
    );
    report.functions.push(("reduced_nonlinear_effects", ops));
    text = classification_text(model, d, c);
    let (hol, nonhol, dim) = (u(c.holonomic), u(c.nonholonomic), u(c.closure_dimension));
    let classification = text.clone();
    let k_ty = quote!(&<Self as ::wip_runtime::Model<#nn>>::Constants<T>);
    let qv = quote!(&::wip_runtime::__private::nalgebra::SVector<T, #nn>);
    let nuv = quote!(&::wip_runtime::__private::nalgebra::SVector<T, #kl>);
    let mat =
        |r: &Literal, c: &Literal| quote!(::wip_runtime::__private::nalgebra::SMatrix<T, #r, #c>);
    let (t_a, t_s, t_m, t_b) = (mat(&ml, &nn), mat(&nn, &kl), mat(&kl, &kl), mat(&kl, &nul));
    let t_v = quote!(::wip_runtime::__private::nalgebra::SVector<T, #kl>);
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
            fn reduced_coriolis_vector_with<T: ::wip_runtime::Scalar>(__wip_k: #k_ty, __wip_q: #qv, __wip_nu: #nuv) -> #t_v {
                let __wip_m: ::wip_runtime::__private::nalgebra::SMatrix<T, #kl, 1> = { #cv_body };
                __wip_m.column(0).into_owned()
            }
            fn reduced_gravity_with<T: ::wip_runtime::Scalar>(__wip_k: #k_ty, __wip_q: #qv) -> #t_v {
                let __wip_m: ::wip_runtime::__private::nalgebra::SMatrix<T, #kl, 1> = { #gb_body };
                __wip_m.column(0).into_owned()
            }
            fn reduced_nonlinear_effects_with<T: ::wip_runtime::Scalar>(__wip_k: #k_ty, __wip_q: #qv, __wip_nu: #nuv) -> #t_v { #nb_body }
            fn reduced_input_matrix_with<T: ::wip_runtime::Scalar>(__wip_k: #k_ty, __wip_q: #qv) -> #t_b { #bb_body }
        }
    });
    (out, text)
}

/// One linear form's coefficients scheduled into a state-level program: per row `k` and
/// standard parameter `p`, the operands multiplying each acceleration and velocity, and the rest.
struct FormOps {
    m: Vec<Vec<Vec<(usize, Operand)>>>,
    c: Vec<Vec<Vec<(usize, Operand)>>>,
    g: Vec<Vec<Option<Operand>>>,
}

fn schedule_form(s: &mut Scheduler<'_>, f: &LinearForm) -> FormOps {
    let rows = f.g.len();
    let np = f.g.first().map_or(0, Vec::len);
    let mut ops = FormOps {
        m: vec![vec![Vec::new(); np]; rows],
        c: vec![vec![Vec::new(); np]; rows],
        g: vec![vec![None; np]; rows],
    };
    for k in 0..rows {
        for p in 0..np {
            for j in 0..f.m[k].len() {
                if !f.m[k][j][p].is_zero() {
                    ops.m[k][p].push((j, s.value(&f.m[k][j][p])));
                }
                if !f.c[k][j][p].is_zero() {
                    ops.c[k][p].push((j, s.value(&f.c[k][j][p])));
                }
            }
            if !f.g[k][p].is_zero() {
                ops.g[k][p] = Some(s.value(&f.g[k][p]));
            }
        }
    }
    ops
}

/// `{ <program>; let mut __wip_out = zeros(); __wip_out[(k, col)] = Σ m·acc[j] + Σ c·vel[j] + g;
/// …; __wip_out }` for the standard parameters `columns`, in that order.
fn form_body(
    ctx: &Ctx<'_>,
    code: &TokenStream,
    ops: &FormOps,
    (acc, vel): (TokenStream, TokenStream),
    columns: &[usize],
) -> TokenStream {
    let rows = ops.g.len();
    let mut assign = TokenStream::new();
    for k in 0..rows {
        for (col, &p) in columns.iter().enumerate() {
            let mut terms = Vec::new();
            for &(j, op) in &ops.m[k][p] {
                let (v, j) = (ctx.operand(op), u(j));
                terms.push(quote!(#v * #acc[#j]));
            }
            for &(j, op) in &ops.c[k][p] {
                let (v, j) = (ctx.operand(op), u(j));
                terms.push(quote!(#v * #vel[#j]));
            }
            if let Some(op) = ops.g[k][p] {
                terms.push(ctx.operand(op));
            }
            if terms.is_empty() {
                continue;
            }
            let (kl, cl) = (u(k), u(col));
            assign.extend(quote!(__wip_out[(#kl, #cl)] = #(#terms)+*;));
        }
    }
    let (rl, cols) = (u(rows), u(columns.len()));
    quote! {
        #code
        let mut __wip_out = ::wip_runtime::__private::nalgebra::SMatrix::<T, #rl, #cols>::zeros();
        #assign
        __wip_out
    }
}

/// `{ let __wip_p0 = self.<field>; …; <program>; SVector::from_column_slice(&[Σ P_i c_i, …]) }`
/// for parameter combinations (a standard parameter is the combination `[(p, 1)]`), with each
/// combination as text, `link.m + (l1)*fore.m`.
fn parameter_vector(
    ctx: &Ctx<'_>,
    sym: &crate::sym::Sym,
    pconsts: &mut ConstTable,
    r: &Regressor,
    names: &Names<'_>,
    combinations: &[BaseParameter],
) -> (TokenStream, Vec<String>) {
    let mut ps = Scheduler::new(sym, Level::Parameter, pconsts);
    let mut p_ops: Vec<Option<Operand>> = vec![None; r.standard.len()];
    let mut scheduled = Vec::with_capacity(combinations.len());
    let mut texts = Vec::with_capacity(combinations.len());
    for b in combinations {
        let mut terms = Vec::new();
        let mut text = Vec::new();
        for (p, c) in &b.columns {
            let pop = *p_ops[*p].get_or_insert_with(|| ps.value(&r.standard[*p]));
            terms.push((pop, ps.value(c)));
            let ct = sym.to_text(c, names);
            text.push(if ct == "1" {
                r.names[*p].clone()
            } else {
                format!("({ct})*{}", r.names[*p])
            });
        }
        scheduled.push(terms);
        texts.push(text.join(" + "));
    }
    let code = ctx.instrs(&ps.instrs);
    let all: Vec<Operand> = scheduled.iter().flatten().flat_map(|&(a, b)| [a, b]).collect();
    let loads = ctx.field_loads(&ps.instrs, &all);
    let values = scheduled.iter().map(|terms| {
        let parts = terms.iter().map(|&(p, c)| match c {
            Operand::Lit(one) if one == Rational::ONE => ctx.operand(p),
            _ => {
                let (p, c) = (ctx.operand(p), ctx.operand(c));
                quote!(#p * #c)
            }
        });
        quote!(#(#parts)+*)
    });
    let len = u(combinations.len());
    let body = quote! {
        #loads
        #code
        ::wip_runtime::__private::nalgebra::SVector::<T, #len>::from_column_slice(&[#(#values),*])
    };
    (body, texts)
}

/// The regrouping of one linear form in words, for the equations text.
fn regrouping_text(
    title: &str,
    (sym, names): (&crate::sym::Sym, &Names<'_>),
    r: &Regressor,
    f: &LinearForm,
    base_names: &[String],
) -> String {
    let mut t = format!(
        "{title}: {} x {} standard, {} base; {}\n",
        f.g.len(),
        r.standard.len(),
        f.base.len(),
        if f.full_rank() {
            "full column rank at the random samples".to_string()
        } else {
            let cols: Vec<&str> = f.dependent.iter().map(|&p| r.names[p].as_str()).collect();
            format!(
                "NOT of full column rank at the random samples: the column(s) of {} depend on \
                 earlier ones with coefficients that could not be expressed exactly, so they \
                 are kept as they are",
                cols.join(", ")
            )
        }
    );
    if !f.unidentifiable.is_empty() {
        let zero: Vec<&str> = f.unidentifiable.iter().map(|&p| r.names[p].as_str()).collect();
        t.push_str(&format!("  unidentifiable (zero column): {}\n", zero.join(", ")));
    }
    for (i, b) in base_names.iter().enumerate() {
        t.push_str(&format!("  b{} = {b}\n", i + 1));
    }
    // A rule divided by a parameter sum names it as an intermediate; say what it is.
    let coefficients: Vec<&Poly> =
        f.base.iter().flat_map(|b| b.columns.iter().map(|(_, k)| k)).collect();
    for v in used_intermediates(sym, &coefficients) {
        t.push_str(&format!("  where v{v} = {}\n", sym.to_text(&sym.vars()[v].def, names)));
    }
    t
}

/// `impl Regressor`: Y, Φ, the base regressor, and P and the base parameters from the fields;
/// for constrained models also `impl ReducedRegressor`: Ȳ = SᵀY, the reduced base regressor and
/// its base parameters. Returns the impls and the regrouping rules in words.
fn emit_regressor(
    ctx: &Ctx<'_>,
    model: &Model,
    d: &Derived,
    consts: &mut ConstTable,
    pconsts: &mut ConstTable,
    report: &mut Report,
) -> (TokenStream, String) {
    let Some(r) = &d.regressor else { return (TokenStream::new(), String::new()) };
    let y = &r.full;
    let n = d.n;
    let np = r.standard.len();
    let nb = y.base.len();
    let name = &model.ident;
    let sym = &d.sym;
    let (nn, npl, nbl) = (u(n), u(np), u(nb));
    let all: Vec<usize> = (0..np).collect();
    let reps: Vec<usize> = y.base.iter().map(|b| b.columns[0].0).collect();
    let (y_body, phi_body, yb_body) = match &r.recursive {
        None => {
            let mut s = Scheduler::new(sym, Level::State, consts);
            let ops = schedule_form(&mut s, y);
            report.functions.push(("regressor", s.op_count()));
            let code = ctx.instrs(&s.instrs);
            let qdd = (quote!(__wip_qdd), quote!(__wip_qd));
            (
                form_body(ctx, &code, &ops, qdd.clone(), &all),
                form_body(ctx, &code, &ops, (quote!(__wip_qdd_r), quote!(__wip_qd_r)), &all),
                form_body(ctx, &code, &ops, qdd, &reps),
            )
        }
        Some(columns) => recursive_regressor_bodies(ctx, d, consts, report, columns, &reps),
    };
    let params: Vec<String> = model.parameters.iter().map(|p| p.ident.to_string()).collect();
    let coords: Vec<String> = model.coordinates.iter().map(|c| c.ident.to_string()).collect();
    let names = Names { params: &params, coords: &coords };
    let singles: Vec<BaseParameter> =
        (0..np).map(|p| BaseParameter { columns: vec![(p, Poly::one())] }).collect();
    let (p_body, _) = parameter_vector(ctx, sym, pconsts, r, &names, &singles);
    let (b_body, base_names) = parameter_vector(ctx, sym, pconsts, r, &names, &y.base);
    let mut text = regrouping_text("base parameters of Y", (sym, &names), r, y, &base_names);
    let std_names = &r.names;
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
    let Some(yr) = &r.reduced else { return (out, text) };
    let nv = yr.g.len();
    let nr = yr.base.len();
    let (nvl, nrl) = (u(nv), u(nr));
    let mut s = Scheduler::new(sym, Level::State, consts).with_independent_velocities(n);
    let ops = schedule_form(&mut s, yr);
    report.functions.push(("reduced_regressor", s.op_count()));
    let code = ctx.instrs(&s.instrs);
    let reduced_reps: Vec<usize> = yr.base.iter().map(|b| b.columns[0].0).collect();
    let nud = (quote!(__wip_nud), quote!(__wip_nu));
    let yr_body = form_body(ctx, &code, &ops, nud.clone(), &all);
    let yrb_body = form_body(ctx, &code, &ops, nud, &reduced_reps);
    let (rb_body, reduced_names) = parameter_vector(ctx, sym, pconsts, r, &names, &yr.base);
    text.push_str(&regrouping_text(
        "base parameters of the reduced regressor S^T Y",
        (sym, &names),
        r,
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
    (out, text)
}

/// Y, Φ and Y_b from the Newton–Euler regressor's columns. Y is one program with q̈ read as the
/// independent velocities' slot. Φ = M q̈_r + C(q, q̇) q̇_r + G needs the Christoffel C, which
/// the recursion does not form; but `C(q, u) u` is the quadratic form `Σ c_ijk u_i u_j` with
/// `c_ijk` symmetric in i, j, so `C(q, q̇) q̇_r` is its polarisation, `¼ [h(q̇ + q̇_r) −
/// h(q̇ − q̇_r)]`, and `Φ = Y(q, 0, q̈_r) + ¼ [Y(q, q̇ + q̇_r, 0) − Y(q, q̇ − q̇_r, 0)]` (G cancels in
/// the difference). Y_b is Y's base columns.
fn recursive_regressor_bodies(
    ctx: &Ctx<'_>,
    d: &Derived,
    consts: &mut ConstTable,
    report: &mut Report,
    columns: &[Vec<Poly>],
    reps: &[usize],
) -> (TokenStream, TokenStream, TokenStream) {
    let n = d.n;
    let np = columns.len();
    let mut s = Scheduler::new(&d.sym, Level::State, consts).with_independent_velocities(n);
    let mut entries = Vec::new();
    for (p, col) in columns.iter().enumerate() {
        for (k, e) in col.iter().enumerate() {
            if !e.is_zero() {
                entries.push((k, p, s.value(e)));
            }
        }
    }
    report.functions.push(("regressor", s.op_count()));
    let code = ctx.instrs(&s.instrs);
    let assign = matrix_assignments(ctx, &entries);
    let (nn, npl, nbl) = (u(n), u(np), u(reps.len()));
    let y = quote! {
        // q̈ is read through the independent-velocity slot of the shared program layout.
        let __wip_nu = __wip_qdd;
        #code
        let mut __wip_out = ::wip_runtime::__private::nalgebra::SMatrix::<T, #nn, #npl>::zeros();
        #assign
        __wip_out
    };
    let regressor = quote!(<Self as ::wip_runtime::Regressor<#nn, #npl, #nbl>>::regressor_with);
    let phi = quote! {
        let __wip_zero = ::wip_runtime::__private::nalgebra::SVector::<T, #nn>::zeros();
        let __wip_plus = __wip_qd + __wip_qd_r;
        let __wip_minus = __wip_qd - __wip_qd_r;
        #regressor(__wip_k, __wip_q, &__wip_zero, __wip_qdd_r)
            + (#regressor(__wip_k, __wip_q, &__wip_plus, &__wip_zero)
                - #regressor(__wip_k, __wip_q, &__wip_minus, &__wip_zero))
                * ::wip_runtime::__private::lit::<T>(0.25)
    };
    let picks = reps.iter().enumerate().map(|(i, &p)| {
        let (i, p) = (u(i), u(p));
        quote!(__wip_out.set_column(#i, &__wip_y.column(#p));)
    });
    let yb = quote! {
        let __wip_y = #regressor(__wip_k, __wip_q, __wip_qd, __wip_qdd);
        let mut __wip_out = ::wip_runtime::__private::nalgebra::SMatrix::<T, #nn, #nbl>::zeros();
        #(#picks)*
        __wip_out
    };
    (y, phi, yb)
}

/// The constraint classification in words (Remark 3.1).
fn classification_text(
    model: &Model,
    d: &Derived,
    c: &crate::dynamics::constraints::ConstrainedDynamics,
) -> String {
    let params: Vec<String> = model.parameters.iter().map(|p| p.ident.to_string()).collect();
    let coords: Vec<String> = model.coordinates.iter().map(|c| c.ident.to_string()).collect();
    let names = Names { params: &params, coords: &coords };
    let sym = &d.sym;
    let n = d.n;
    let vec_text =
        |v: &[Poly]| v.iter().map(|p| sym.to_text(p, &names)).collect::<Vec<_>>().join(", ");
    let mut t = String::new();
    t.push_str(&format!("A(q), {} x {n}:\n", c.constraint_matrix.len()));
    for row in &c.constraint_matrix {
        t.push_str(&format!("  [{}]\n", vec_text(row)));
    }
    t.push_str("distribution Δ = span(columns of S):\n");
    for f in &c.fields {
        let how = match f.bracket_of {
            None => "column of S".to_string(),
            Some((i, j)) => format!("[{}, {}]", c.fields[i].label, c.fields[j].label),
        };
        t.push_str(&format!("  {} = {how} = ({})\n", f.label, vec_text(&f.components)));
    }
    t.push_str(&format!(
        "dim Δ* = {} of {n} ({}): {} holonomic, {} nonholonomic constraint(s)\n",
        c.closure_dimension, c.closure_stop, c.holonomic, c.nonholonomic
    ));
    for h in &c.integrated {
        t.push_str(&format!(
            "holonomic: ({}) · dq = 0 integrates to {} = {} (choosing the constant zero)\n",
            vec_text(&h.form),
            coords[h.solved_for],
            sym.to_text(&h.solution, &names)
        ));
    }
    if c.holonomic > c.integrated.len() {
        t.push_str("holonomic constraint(s) not integrated in closed form\n");
    }
    t
}

/// `M(q)` from `m` (full, symmetric): each symmetric entry computed once.
fn mass_matrix_program(
    ctx: &Ctx<'_>,
    sym: &crate::sym::Sym,
    consts: &mut ConstTable,
    m: &[Vec<Poly>],
) -> (TokenStream, OpCount) {
    let n = m.len();
    let nn = u(n);
    let mut s = Scheduler::new(sym, Level::State, consts);
    let mut entries = Vec::new();
    for (j, row) in m.iter().enumerate() {
        for (k, p) in row.iter().enumerate().skip(j) {
            if p.is_zero() {
                continue;
            }
            let op = s.value(p);
            entries.push((j, k, op));
            if j != k {
                entries.push((k, j, op));
            }
        }
    }
    let ops = s.op_count();
    let code = ctx.instrs(&s.instrs);
    let assign = matrix_assignments(ctx, &entries);
    (
        quote! {
            #code
            let mut __wip_out = ::wip_runtime::__private::nalgebra::SMatrix::<T, #nn, #nn>::zeros();
            #assign
            __wip_out
        },
        ops,
    )
}

/// What a velocity-product program computes.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Program {
    /// `C q̇` from the Christoffel symbols.
    Coriolis,
    /// `C q̇ + G` from the Christoffel symbols and the gravity polynomials.
    Christoffel,
    /// `C q̇ + G` from the Newton–Euler recursion.
    NewtonEuler,
}

/// `C(q, q̇) q̇` (+ `G(q)`) in one program: from the Newton–Euler recursion (a plain vector
/// program), or from the Christoffel symbols weighted by `(2 − δ_ij) q̇_i q̇_j` (plus the gravity polynomials, sharing
/// what the two have in common).
fn nonlinear_effects_program(
    ctx: &Ctx<'_>,
    sym: &crate::sym::Sym,
    consts: &mut ConstTable,
    d: &Derived,
    program: Program,
) -> (TokenStream, OpCount) {
    if program == Program::NewtonEuler {
        return vector_sum_body(ctx, sym, consts, &[&d.recursive.nonlinear_effects], None);
    }
    let n = d.n;
    let nn = u(n);
    let mut s = Scheduler::new(sym, Level::State, consts);
    let mut sums: Vec<Vec<TokenStream>> = vec![Vec::new(); n];
    let mut extra = OpCount::default();
    let mut weights = TokenStream::new();
    let symbols = schedule_christoffel(&mut s, d);
    let mut have = vec![vec![false; n]; n];
    for &(i, j, k, op) in &symbols {
        let w = format_ident!("__wip_w{}_{}", i, j);
        if !have[i][j] {
            have[i][j] = true;
            let (li, lj) = (u(i), u(j));
            weights.extend(if i == j {
                quote!(let #w = __wip_qd[#li] * __wip_qd[#li];)
            } else {
                quote!(let #w = (__wip_qd[#li] + __wip_qd[#li]) * __wip_qd[#lj];)
            });
            extra.mul += 1;
            extra.add += usize::from(i != j);
        }
        let v = ctx.operand(op);
        sums[k].push(quote!(#v * #w));
        extra.mul += 1;
    }
    if program == Program::Christoffel {
        for (k, p) in d.gravity.iter().enumerate() {
            if !p.is_zero() {
                let v = ctx.operand(s.value(p));
                sums[k].push(v);
            }
        }
    }
    let mut ops = s.op_count();
    ops += extra;
    let code = ctx.instrs(&s.instrs);
    let mut assign = TokenStream::new();
    for (k, terms) in sums.iter().enumerate() {
        if terms.is_empty() {
            continue;
        }
        ops.add += terms.len() - 1;
        let k = u(k);
        assign.extend(quote!(__wip_out[#k] = #(#terms)+*;));
    }
    (
        quote! {
            #code
            #weights
            let mut __wip_out = ::wip_runtime::__private::nalgebra::SVector::<T, #nn>::zeros();
            #assign
            __wip_out
        },
        ops,
    )
}

/// Schedules the Christoffel symbols c_ijk (i ≤ j) into `s`, returning their operands.
fn schedule_christoffel(s: &mut Scheduler<'_>, d: &Derived) -> Vec<(usize, usize, usize, Operand)> {
    let n = d.n;
    let mut out = Vec::new();
    for i in 0..n {
        for j in i..n {
            for k in 0..n {
                let c = &d.christoffel[i][j][k];
                if !c.is_zero() {
                    out.push((i, j, k, s.value(c)));
                }
            }
        }
    }
    out
}

/// Emits the whole impl for a checked and derived model.
pub fn emit(model: &Model, d: &Derived) -> (TokenStream, Report) {
    let ctx = Ctx { model };
    let n = d.n;
    let nn = u(n);
    let name = &model.ident;
    let span = model.span;
    let mut consts = ConstTable::default();
    let mut report = Report::default();
    let sym = &d.sym;

    // mass_matrix_with: the cheaper of the Lagrangian (eq. 3.48) and composite-rigid-body forms.
    let mass_body = {
        let lagrangian = mass_matrix_program(&ctx, sym, &mut consts.clone(), &d.mass_matrix).1;
        let recursive =
            mass_matrix_program(&ctx, sym, &mut consts.clone(), &d.recursive.mass_matrix).1;
        let (m, form) = if recursive.cost() < lagrangian.cost() {
            (&d.recursive.mass_matrix, Form::CompositeRigidBody)
        } else {
            (&d.mass_matrix, Form::Lagrangian)
        };
        let (code, ops) = mass_matrix_program(&ctx, sym, &mut consts, m);
        report.functions.push(("mass_matrix", ops));
        report.forms.push(("mass_matrix", form));
        code
    };

    // nonlinear_effects_with: C q̇ + G, the cheaper of the Christoffel form plus ∂P/∂q and the
    // Newton–Euler recursion.
    let nonlinear_body = {
        let lagrangian =
            nonlinear_effects_program(&ctx, sym, &mut consts.clone(), d, Program::Christoffel).1;
        let recursive =
            nonlinear_effects_program(&ctx, sym, &mut consts.clone(), d, Program::NewtonEuler).1;
        let newton_euler = recursive.cost() < lagrangian.cost();
        let program = if newton_euler { Program::NewtonEuler } else { Program::Christoffel };
        let (code, ops) = nonlinear_effects_program(&ctx, sym, &mut consts, d, program);
        report.functions.push(("nonlinear_effects", ops));
        report.forms.push((
            "nonlinear_effects",
            if newton_euler { Form::NewtonEuler } else { Form::Lagrangian },
        ));
        code
    };

    // christoffel_with
    let christoffel_body = {
        let mut s = Scheduler::new(sym, Level::State, &mut consts);
        let symbols = schedule_christoffel(&mut s, d);
        report.functions.push(("christoffel", s.op_count()));
        let code = ctx.instrs(&s.instrs);
        let mut assign = TokenStream::new();
        for &(i, j, k, op) in &symbols {
            let v = ctx.operand(op);
            let (li, lj, lk) = (u(i), u(j), u(k));
            assign.extend(quote!(__wip_out[#li][#lj][#lk] = #v;));
            if i != j {
                assign.extend(quote!(__wip_out[#lj][#li][#lk] = #v;));
            }
        }
        quote! {
            #code
            let mut __wip_out = [[[::wip_runtime::__private::nalgebra::zero::<T>(); #nn]; #nn]; #nn];
            #assign
            __wip_out
        }
    };

    // coriolis_matrix_with: C_kj = Σ_i c_ijk q̇_i from the symbols, combined numerically.
    let coriolis_matrix_body = {
        let mut s = Scheduler::new(sym, Level::State, &mut consts);
        let symbols = schedule_christoffel(&mut s, d);
        let mut ops = s.op_count();
        let code = ctx.instrs(&s.instrs);
        let mut sums: Vec<Vec<Vec<TokenStream>>> = vec![vec![Vec::new(); n]; n];
        for &(i, j, k, op) in &symbols {
            let v = ctx.operand(op);
            let (li, lj) = (u(i), u(j));
            sums[k][j].push(quote!(#v * __wip_qd[#li]));
            if i != j {
                sums[k][i].push(quote!(#v * __wip_qd[#lj]));
            }
        }
        let mut assign = TokenStream::new();
        for (k, row) in sums.iter().enumerate() {
            for (j, terms) in row.iter().enumerate() {
                if terms.is_empty() {
                    continue;
                }
                ops.mul += terms.len();
                ops.add += terms.len() - 1;
                let (j, k) = (u(j), u(k));
                assign.extend(quote!(__wip_out[(#k, #j)] = #(#terms)+*;));
            }
        }
        report.functions.push(("coriolis_matrix", ops));
        quote! {
            #code
            let mut __wip_out = ::wip_runtime::__private::nalgebra::SMatrix::<T, #nn, #nn>::zeros();
            #assign
            __wip_out
        }
    };

    // coriolis_vector_with: (C q̇)_k = Σ_{i≤j} c_ijk w_ij with w_ij = (2 − δ_ij) q̇_i q̇_j.
    let coriolis_vector_body = {
        let (code, ops) = nonlinear_effects_program(&ctx, sym, &mut consts, d, Program::Coriolis);
        report.functions.push(("coriolis_vector", ops));
        code
    };

    // gravity_with
    let gravity_body = {
        let (code, ops) = vector_sum_body(&ctx, sym, &mut consts, &[&d.gravity], None);
        report.functions.push(("gravity", ops));
        code
    };

    // potential_energy_with
    let potential_body = {
        let mut s = Scheduler::new(sym, Level::State, &mut consts);
        let op = s.value(&d.potential_energy);
        report.functions.push(("potential_energy", s.op_count()));
        let code = ctx.instrs(&s.instrs);
        let v = ctx.operand(op);
        quote! { #code #v }
    };

    // frame_arguments_with
    let frame_body = {
        let mut s = Scheduler::new(sym, Level::State, &mut consts);
        let mut items = Vec::new();
        for fa in &d.frame_arguments {
            let value = s.value(&fa.value);
            let grads: Vec<_> = fa
                .gradient
                .iter()
                .enumerate()
                .filter(|(_, g)| !g.is_zero())
                .map(|(j, g)| (j, s.value(g)))
                .collect();
            let conv = (!fa.convective.is_zero()).then(|| s.value(&fa.convective));
            items.push((value, grads, conv));
        }
        let code = ctx.instrs(&s.instrs);
        let mut assign = TokenStream::new();
        for (e, (value, grads, conv)) in items.iter().enumerate() {
            let e = u(e);
            let v = ctx.operand(*value);
            assign.extend(quote!(__wip_out[#e].value = #v;));
            assign.extend(quote!(__wip_out[#e].gradient = ::wip_runtime::__private::nalgebra::SVector::<T, #nn>::zeros();));
            for &(j, g) in grads {
                let g = ctx.operand(g);
                let j = u(j);
                assign.extend(quote!(__wip_out[#e].gradient[#j] = #g;));
            }
            let c = match conv {
                Some(c) => ctx.operand(*c),
                None => quote!(::wip_runtime::__private::nalgebra::zero::<T>()),
            };
            assign.extend(quote!(__wip_out[#e].convective = #c;));
        }
        quote! { #code #assign }
    };

    let (constrained_impls, classification) =
        emit_constrained(&ctx, model, d, &mut consts, &mut report);
    let mut regressor_pconsts = ConstTable::default();
    let (regressor_impl, regrouping) =
        emit_regressor(&ctx, model, d, &mut consts, &mut regressor_pconsts, &mut report);

    // constants(): every coefficient slot, computed from the fields.
    let mut pconsts = ConstTable::default();
    let (constants_body, k_len) = {
        let mut s = Scheduler::new(sym, Level::Parameter, &mut pconsts);
        let slots: Vec<Operand> = consts.polys().iter().map(|p| s.value(p)).collect();
        report.constants = slots.len();
        report.functions.push(("constants", s.op_count()));
        let code = ctx.instrs(&s.instrs);
        let loads = ctx.field_loads(&s.instrs, &slots);
        let values = slots.iter().map(|&op| ctx.operand(op));
        (quote! { #loads #code [#(#values),*] }, slots.len())
    };

    // pseudo_inertias and gravity_vector: parameter-level, read the fields directly.
    let (inertia_body, gravity_vector_body) = {
        let mut s = Scheduler::new(sym, Level::Parameter, &mut pconsts);
        let mut links = Vec::new();
        for j in &d.pseudo_inertias {
            let entries: Vec<Operand> = j.iter().flatten().map(|p| s.value(p)).collect();
            links.push(entries);
        }
        let g: Vec<Operand> = d.gravity_vector.iter().map(|p| s.value(p)).collect();
        let code = ctx.instrs(&s.instrs);
        let mut all: Vec<Operand> = links.iter().flatten().copied().collect();
        all.extend(g.iter().copied());
        let loads = ctx.field_loads(&s.instrs, &all);
        let assign = links.iter().enumerate().map(|(i, e)| {
            let e = e.iter().map(|&op| ctx.operand(op));
            let i = u(i);
            quote!(__wip_out[#i] = ::wip_runtime::__private::nalgebra::Matrix4::<T>::new(#(#e),*);)
        });
        let gv = g.iter().map(|&op| ctx.operand(op));
        // The two functions share one parameter-level program; each keeps what it needs and the
        // compiler drops the rest.
        (
            quote! { #loads #code #(#assign)* },
            quote! { #loads #code ::wip_runtime::__private::nalgebra::Vector3::<T>::new(#(#gv),*) },
        )
    };

    let parameters_impl = emit_parameters(model);
    let coords: Vec<String> = model.coordinates.iter().map(|c| c.ident.to_string()).collect();
    let links = link_specs(model);
    let frame_count_lit = u(d.frame_arguments.len());
    let k_len_lit = u(k_len);
    let (mut text, latex) = equations(model, d, &report);
    if !classification.is_empty() {
        text.push_str("constraints:\n");
        text.push_str(&classification);
    }
    text.push_str(&regrouping);
    let model_name = name.to_string();
    let op_counts: Vec<TokenStream> = report
        .functions
        .iter()
        .map(|(f, c)| {
            let (m, a, dv, t) = (u(c.mul), u(c.add), u(c.div), u(c.trig));
            quote!((#f, [#m, #a, #dv, #t]))
        })
        .collect();

    let tokens = quote_spanned! {span=>
        #[allow(unused_variables, unused_parens, clippy::all)]
        const _: () = {
            #[automatically_derived]
            impl ::wip_runtime::Model<#nn> for #name {
                type Constants<T: ::wip_runtime::Scalar> = [T; #k_len_lit];
                const NAME: &'static str = #model_name;
                const COORDINATES: [&'static str; #nn] = [#(#coords),*];
                const LINKS: &'static [::wip_runtime::LinkSpec] = &[#links];
                const FRAME_ARGUMENTS: usize = #frame_count_lit;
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
            #constrained_impls
            #parameters_impl
            #regressor_impl
        };
    };
    (tokens, report)
}

/// `impl Parameters`: the fields by index.
fn emit_parameters(model: &Model) -> TokenStream {
    let name = &model.ident;
    let names: Vec<String> = model.parameters.iter().map(|p| p.ident.to_string()).collect();
    let get = model.parameters.iter().enumerate().map(|(i, p)| {
        let (i, f) = (u(i), &p.ident);
        match p.ty {
            ScalarType::F64 => quote!(#i => self.#f,),
            ScalarType::F32 => quote!(#i => ::core::convert::Into::<f64>::into(self.#f),),
        }
    });
    let set = model.parameters.iter().enumerate().map(|(i, p)| {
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

/// The derived equations as text and LaTeX.
fn equations(model: &Model, d: &Derived, report: &Report) -> (String, String) {
    let params: Vec<String> = model.parameters.iter().map(|p| p.ident.to_string()).collect();
    let coords: Vec<String> = model.coordinates.iter().map(|c| c.ident.to_string()).collect();
    let names = Names { params: &params, coords: &coords };
    let sym = &d.sym;
    let mut text = String::new();
    let mut latex = String::new();
    let n = d.n;
    text.push_str(&format!("{}: q = ({})\n", model.ident, coords.join(", ")));
    latex.push_str(&format!(
        "% {}: q = ({})\n\\begin{{aligned}}\n",
        model.ident,
        coords.join(", ")
    ));
    let mut line = |label_t: String, label_l: String, p: &Poly| {
        text.push_str(&format!("{label_t} = {}\n", sym.to_text(p, &names)));
        latex.push_str(&format!("{label_l} &= {} \\\\\n", sym.to_latex(p, &names)));
    };
    for j in 0..n {
        for k in j..n {
            line(
                format!("M[{}][{}]", j + 1, k + 1),
                format!("M_{{{}{}}}", j + 1, k + 1),
                &d.mass_matrix[j][k],
            );
        }
    }
    for k in 0..n {
        line(
            format!("(C qd)[{}]", k + 1),
            format!("(C\\dot q)_{{{}}}", k + 1),
            &d.coriolis_vector[k],
        );
    }
    for k in 0..n {
        line(format!("G[{}]", k + 1), format!("G_{{{}}}", k + 1), &d.gravity[k]);
    }
    line("P".into(), "P".into(), &d.potential_energy);
    // Only the intermediates these equations use: the recursive forms' own intermediates live in
    // the same context but are not part of the closed forms printed here.
    let mut printed: Vec<&Poly> = Vec::new();
    for j in 0..n {
        printed.extend(&d.mass_matrix[j][j..]);
    }
    printed.extend(&d.coriolis_vector);
    printed.extend(&d.gravity);
    printed.push(&d.potential_energy);
    for i in used_intermediates(sym, &printed) {
        line(format!("v{i}"), format!("v_{{{i}}}"), &sym.vars()[i].def);
    }
    latex.push_str("\\end{aligned}\n");
    text.push_str(&format!("constants: {}\n", report.constants));
    for (f, c) in &report.functions {
        let form = match report.forms.iter().find(|(g, _)| g == f) {
            Some((_, form)) => format!(" ({})", form.describe()),
            None => String::new(),
        };
        text.push_str(&format!(
            "{f}{form}: {} mul, {} add, {} div, {} sin_cos\n",
            c.mul, c.add, c.div, c.trig
        ));
    }
    (text, latex)
}

/// Indices of the intermediates `polys` depend on, directly or through other intermediates, in
/// definition order.
fn used_intermediates(sym: &crate::sym::Sym, polys: &[&Poly]) -> Vec<usize> {
    let mut used = vec![false; sym.vars().len()];
    let mut stack: Vec<&Poly> = polys.to_vec();
    while let Some(p) = stack.pop() {
        for (m, _) in p.terms() {
            for &(a, _) in m.iter() {
                if let crate::sym::Atom::Var(v) = sym.atom(a).atom {
                    if !used[v as usize] {
                        used[v as usize] = true;
                        stack.push(&sym.vars()[v as usize].def);
                    }
                }
            }
        }
    }
    (0..used.len()).filter(|&i| used[i]).collect()
}
