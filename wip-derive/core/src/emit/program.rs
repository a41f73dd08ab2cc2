//! Straight-line programs and their outputs as tokens.
//!
//! A short program is one `let` per instruction:
//! ```text
//! let (__wip_0, __wip_1) = sin_cos(__wip_q[1]);   // from 8 angles: let ([s…], [c…]) = sin_cos_all([…]);
//! let __wip_2 = __wip_k[3] * __wip_1; …
//! ```
//! Every `let` opens a lexical scope nested in the previous one, and LLVM's debug-info emitter
//! recurses once per scope (llvm/llvm-project#92724: rustc overflows its stack on functions of a
//! few thousand `let`s in a debug build). A long program is therefore written by dependency
//! level, each level's instructions bound together by one tuple `let`, at most
//! [`BINDINGS_PER_LET`] at a time, so the nesting depth is the program's depth, not its length:
//! ```text
//! let (__wip_0, __wip_1, (__wip_2, __wip_3)) = (__wip_k[0] * __wip_q[0], …, sin_cos(__wip_q[2]));
//! ```

use std::cell::RefCell;

use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

use crate::model::{Model, ScalarType};
use crate::plan::{FormInputs, FormOperands, Output, PairKernel};
use crate::schedule::{Instr, Operand, Term};
use crate::sym::Rational;

use super::segments::{worth_splitting, Store, Stores};

/// Programs longer than this are written by dependency level.
pub const GROUPED_FROM: usize = 1000;

/// The fewest sines and cosines of inputs computed by one `sin_cos_all`. In an interleaved A/B
/// of the Pinocchio comparison binaries (12 rounds × 15 batches, `-C target-cpu=native`) the
/// batch took 0.67–0.78 of G's time for the 10- to 30-link chains and 0.81 of the 10-link M's,
/// and the functions of the PUMA 560 and the 6-link chain (five or six angles) 0.94–1.20: there
/// the loop's remainder and the wait for the whole batch cost what the lanes save, and the
/// inlined calls overlap with the first products.
pub const BATCHED_ANGLES: usize = 8;

/// Most bindings in one tuple `let`.
pub const BINDINGS_PER_LET: usize = 64;

/// An unsuffixed integer literal, so indices read `3` rather than `3usize`.
pub fn u(i: usize) -> Literal {
    Literal::usize_unsuffixed(i)
}

/// The name of local `i`.
pub(super) fn local(i: usize) -> proc_macro2::Ident {
    format_ident!("__wip_{}", i)
}

fn lit_f64(r: Rational) -> TokenStream {
    let x = r.to_f64();
    let l = Literal::f64_unsuffixed(x);
    quote!(::wip_runtime::__private::lit::<T>(#l))
}

/// Renders operands, instructions and outputs for one model.
pub struct Render<'m> {
    /// The model (for field loads).
    pub model: &'m Model,
    /// The segments of split programs (see [`super::segments`]), each a module of its own, in
    /// the order rendered; they go into the module [`Render::segment_module`] names.
    pub segments: RefCell<Vec<TokenStream>>,
}

impl<'m> Render<'m> {
    /// A renderer for `model`, with no segments yet.
    pub fn new(model: &'m Model) -> Render<'m> {
        Render { model, segments: RefCell::new(Vec::new()) }
    }
}

impl Render<'_> {
    /// One operand.
    pub fn operand(&self, op: Operand) -> TokenStream {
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

    /// The right-hand side of one instruction.
    fn value(&self, i: &Instr) -> TokenStream {
        match i {
            Instr::Mul { a, b, .. } => {
                let (a, b) = (self.operand(*a), self.operand(*b));
                quote!(#a * #b)
            }
            Instr::Recip { a, .. } => {
                let a = self.operand(*a);
                quote!(::wip_runtime::__private::nalgebra::one::<T>() / #a)
            }
            Instr::SinCos { arg, .. } => {
                let a = self.operand(*arg);
                quote!(::wip_runtime::__private::sin_cos::<T>(#a))
            }
            Instr::Sum { terms, .. } => {
                // A positive term first, so the sum reads naturally; after it, each product is
                // added by `mul_add` (one fused instruction where the target has FMA, the same
                // `acc + c * f` as before otherwise), each bare value by `+` or `-`, left to
                // right as before.
                let first = terms.iter().position(|t| !t.negative).unwrap_or(0);
                let order = std::iter::once(first).chain((0..terms.len()).filter(|&k| k != first));
                let mut acc = TokenStream::new();
                for (n, k) in order.enumerate() {
                    let t = &terms[k];
                    acc = match (n, t.negative, t.coeff, t.factor) {
                        (0, negative, ..) => {
                            let x = self.term(t);
                            if negative {
                                quote!(-#x)
                            } else {
                                x
                            }
                        }
                        (_, negative, Some(c), Some(f)) => {
                            let (c, f) = (self.operand(c), self.operand(f));
                            let c = if negative { quote!(-#c) } else { c };
                            quote!(::wip_runtime::__private::mul_add(#c, #f, #acc))
                        }
                        (_, false, ..) => {
                            let x = self.term(t);
                            quote!(#acc + #x)
                        }
                        (_, true, ..) => {
                            let x = self.term(t);
                            quote!(#acc - #x)
                        }
                    };
                }
                acc
            }
        }
    }

    /// The pattern an instruction binds.
    fn pattern(i: &Instr) -> TokenStream {
        match i {
            Instr::Mul { dst, .. } | Instr::Recip { dst, .. } | Instr::Sum { dst, .. } => {
                let d = local(*dst);
                quote!(#d)
            }
            Instr::SinCos { sin, cos, .. } => {
                let (s, c) = (local(*sin), local(*cos));
                quote!((#s, #c))
            }
        }
    }

    /// A program as statements (see the module docs for the two layouts). Where it takes the
    /// sines and cosines of [`BATCHED_ANGLES`] or more of its inputs (joint angles, constant
    /// angles), they come first, from one `sin_cos_all` call: a loop the compiler vectorises,
    /// where one inlined `sin_cos` each is a chain of some 45 dependent operations per angle.
    pub fn instrs(&self, instrs: &[Instr]) -> TokenStream {
        let of_inputs =
            |i: &Instr| matches!(i, Instr::SinCos { arg, .. } if !matches!(arg, Operand::Local(_)));
        let angles: Vec<&Instr> = instrs.iter().filter(|i| of_inputs(i)).collect();
        if angles.len() < BATCHED_ANGLES {
            return self.statements(instrs);
        }
        let (mut sines, mut cosines, mut args) = (Vec::new(), Vec::new(), Vec::new());
        for i in &angles {
            if let Instr::SinCos { sin, cos, arg } = i {
                sines.push(local(*sin));
                cosines.push(local(*cos));
                args.push(self.operand(*arg));
            }
        }
        let rest: Vec<Instr> = instrs.iter().filter(|i| !of_inputs(i)).cloned().collect();
        let mut out = quote! {
            let ([#(#sines),*], [#(#cosines),*]) =
                ::wip_runtime::__private::sin_cos_all::<T, _>([#(#args),*]);
        };
        out.extend(self.statements(&rest));
        out
    }

    fn statements(&self, instrs: &[Instr]) -> TokenStream {
        if instrs.len() <= GROUPED_FROM {
            // In the order of creation or by dependency level, whichever keeps fewer values live
            // (`live_span`): the compiler keeps close to the order it is given, and every value
            // live past the sixteen registers is a store and a load. A Newton–Euler recursion
            // creates each joint's quantities as the recursion reaches them and keeps them live
            // until the backward pass reads them; by level, the 10-link chain's C q̇ + G keeps
            // 63 values live on average instead of 83, and took 0.69 of its time (C q̇ 0.71;
            // `scripts/pinocchio/ab.sh`, 24 rounds, unchanged functions 0.96-1.08).
            let in_order: Vec<usize> = (0..instrs.len()).collect();
            let by_level: Vec<usize> = levels(instrs).into_iter().flatten().collect();
            let order = if live_span(instrs, &by_level) < live_span(instrs, &in_order) {
                by_level
            } else {
                in_order
            };
            let mut out = TokenStream::new();
            for i in order.into_iter().map(|k| &instrs[k]) {
                let (p, v) = (Self::pattern(i), self.value(i));
                out.extend(quote!(let #p = #v;));
            }
            return out;
        }
        let mut out = TokenStream::new();
        for level in levels(instrs) {
            for chunk in level.chunks(BINDINGS_PER_LET) {
                let pats = chunk.iter().map(|&i| Self::pattern(&instrs[i]));
                let vals = chunk.iter().map(|&i| self.value(&instrs[i]));
                out.extend(quote!(let (#(#pats,)*) = (#(#vals,)*);));
            }
        }
        out
    }

    /// The outputs of a parameter-level program that reads no field, only numbers (folded
    /// parameters, literals and π), computed now in f64 in the program's own order of
    /// operations; `None` when it reads a field or anything of the state.
    pub fn folded_values(&self, instrs: &[Instr], outputs: &[Operand]) -> Option<Vec<f64>> {
        let mut locals: Vec<f64> = Vec::new();
        let read = |op: Operand, locals: &[f64]| -> Option<f64> {
            match op {
                Operand::Lit(r) => Some(r.to_f64()),
                Operand::Param(i) => self.model.parameters[i].folded,
                Operand::Pi => Some(core::f64::consts::PI),
                Operand::Local(i) => locals.get(i).copied().filter(|v| !v.is_nan()),
                Operand::Const(_) | Operand::Q(_) | Operand::Qd(_) | Operand::Nu(_) => None,
            }
        };
        let set = |locals: &mut Vec<f64>, i: usize, v: f64| {
            if locals.len() <= i {
                locals.resize(i + 1, f64::NAN);
            }
            locals[i] = v;
        };
        for instr in instrs {
            match instr {
                Instr::Mul { dst, a, b } => {
                    let v = read(*a, &locals)? * read(*b, &locals)?;
                    set(&mut locals, *dst, v);
                }
                Instr::Recip { dst, a } => {
                    let v = 1.0 / read(*a, &locals)?;
                    set(&mut locals, *dst, v);
                }
                Instr::SinCos { sin, cos, arg } => {
                    let (s, c) = read(*arg, &locals)?.sin_cos();
                    set(&mut locals, *sin, s);
                    set(&mut locals, *cos, c);
                }
                Instr::Sum { dst, terms } => {
                    let mut total = 0.0;
                    for t in terms {
                        let c = match t.coeff {
                            Some(c) => read(c, &locals)?,
                            None => 1.0,
                        };
                        let f = match t.factor {
                            Some(f) => read(f, &locals)?,
                            None => 1.0,
                        };
                        total += if t.negative { -c * f } else { c * f };
                    }
                    set(&mut locals, *dst, total);
                }
            }
        }
        outputs.iter().map(|&op| read(op, &locals)).collect()
    }

    /// `let __wip_pN = <field>;` for the fields a parameter-level program reads.
    pub fn field_loads(&self, instrs: &[Instr], outputs: &[Operand]) -> TokenStream {
        let mut used = vec![false; self.model.parameters.len()];
        let mut mark = |op: &Operand| {
            if let Operand::Param(i) = op {
                used[*i] = true;
            }
        };
        for i in instrs {
            for op in reads(i) {
                mark(&op);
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
            let value = match (p.folded, p.ty) {
                (Some(v), _) => {
                    let v = proc_macro2::Literal::f64_suffixed(v);
                    quote!(#v)
                }
                (None, ScalarType::F64) => quote!(self.#field),
                (None, ScalarType::F32) => quote!(::core::convert::Into::<f64>::into(self.#field)),
            };
            out.extend(quote!(let #id = ::wip_runtime::__private::lit::<T>(#value);));
        }
        out
    }

    /// A program and its output as a function body.
    pub fn body(&self, instrs: &[Instr], output: &Output) -> TokenStream {
        if let Output::PairLoop { kernel, n, ends, constant_families, .. } = output {
            let parents = parents_of(ends).into_iter().map(u);
            let stored = kernel.stored_nodes(*n);
            let (n, ends) = (u(*n), ends.iter().map(|&e| u(e)));
            let parents = quote!(&{
                const __WIP_PARENTS: [usize; #n] = [#(#parents),*];
                __WIP_PARENTS
            });
            let ends = quote!(&{
                const __WIP_ENDS: [usize; #n] = [#(#ends),*];
                __WIP_ENDS
            });
            let private = quote!(::wip_runtime::__private);
            // The kernel reads the families where the stores wrote them: moved into a binding
            // of their own first, they were copied (11 kB at 30 nodes) whenever the program was
            // split into segments. The node kernels' node-frame inertias come from the
            // constants where the plan put them there, else from the program's last families.
            let call = match kernel {
                PairKernel::Coriolis => quote!(#private::coriolis_pairs(&__wip_out, #ends)),
                PairKernel::Mass => quote!(#private::mass_pairs(&__wip_out, #ends)),
                PairKernel::CoriolisNodes | PairKernel::MassNodes => {
                    let name = if *kernel == PairKernel::CoriolisNodes {
                        quote!(coriolis_nodes)
                    } else {
                        quote!(mass_nodes)
                    };
                    match constant_families {
                        Some(start) => {
                            let start = u(*start);
                            quote!(#private::#name(
                                &__wip_out,
                                #private::constant_families(__wip_k, #start),
                                #ends,
                                #parents,
                            ))
                        }
                        None => {
                            let (v, c) = (kernel.vectors(), kernel.computed_vectors());
                            let (p, l, v, c) = (u(stored), u(v - c), u(v), u(c));
                            quote!({
                                let (__wip_v, __wip_l) =
                                    #private::split_families::<T, #p, #v, #c, #l>(&__wip_out);
                                #private::#name(__wip_v, __wip_l, #ends, #parents)
                            })
                        }
                    }
                }
            };
            return self.stored(instrs, output, call);
        }
        self.stored(instrs, output, quote!(__wip_out))
    }

    /// An unsplit program's node families as one array expression after its code, every entry
    /// the operand stored there or zero: written in place, where a zero-initialised array filled
    /// by stores costs a `memset` of the whole (7.7 kB for a 30-link chain's M) before them.
    fn families_literal(
        &self,
        code: TokenStream,
        ty: &TokenStream,
        output: &Output,
        tail: TokenStream,
    ) -> TokenStream {
        let Output::PairLoop { kernel, n, entries, constant_families, .. } = output else {
            unreachable!("families of a pair loop")
        };
        let families = stored_families(*kernel, *constant_families);
        let mut table = vec![vec![vec![None; kernel.stored_nodes(*n)]; 6]; families];
        for &(v, c, node, op) in entries.iter().filter(|e| e.0 < families) {
            table[v][c][node] = Some(op);
        }
        let families = table.iter().map(|family| {
            let components = family.iter().map(|component| {
                let nodes = component.iter().map(|x| match x {
                    Some(op) => self.operand(*op),
                    None => quote!(__wip_zero),
                });
                quote!([#(#nodes),*])
            });
            quote!([#(#components),*])
        });
        quote! {
            #code
            let __wip_zero = ::wip_runtime::__private::nalgebra::zero::<T>();
            let __wip_out: #ty = [#(#families),*];
            #tail
        }
    }

    /// The program, its output assembled into `__wip_out`, and `tail` as the block's value.
    fn stored(&self, instrs: &[Instr], output: &Output, tail: TokenStream) -> TokenStream {
        if let Some(stores) = self.stores(output) {
            if worth_splitting(instrs, &stores) {
                return self.split(instrs, &stores, tail);
            }
            let code = self.instrs(instrs);
            if let Output::PairLoop { .. } = output {
                return self.families_literal(code, &stores.ty, output, tail);
            }
            let init = &stores.init;
            let items = stores.items.iter().map(|s| &s.tokens);
            return quote! {
                #code
                let mut __wip_out = #init;
                #(#items)*
                #tail
            };
        }
        let code = self.instrs(instrs);
        let tail = match output {
            Output::Matrix { .. }
            | Output::Vector { .. }
            | Output::Christoffel { .. }
            | Output::LinearForm { .. }
            | Output::PairLoop { .. } => unreachable!("assembled by stores"),
            Output::Scalar(op) => self.operand(*op),
            Output::FrameArguments(items) => {
                let n = u(self.model.coordinates.len());
                let mut assign = TokenStream::new();
                for (e, item) in items.iter().enumerate() {
                    let e = u(e);
                    let v = self.operand(item.value);
                    assign.extend(quote!(__wip_out[#e].value = #v;));
                    assign.extend(quote!(__wip_out[#e].gradient = ::wip_runtime::__private::nalgebra::SVector::<T, #n>::zeros();));
                    for &(j, g) in &item.gradient {
                        let (g, j) = (self.operand(g), u(j));
                        assign.extend(quote!(__wip_out[#e].gradient[#j] = #g;));
                    }
                    let c = match item.convective {
                        Some(c) => self.operand(c),
                        None => quote!(::wip_runtime::__private::nalgebra::zero::<T>()),
                    };
                    assign.extend(quote!(__wip_out[#e].convective = #c;));
                }
                assign
            }
            Output::Constants(slots) => {
                // Numbers only (a URDF's): the compiler need not fold thousands of them.
                if let Some(values) = self.folded_values(instrs, slots) {
                    let values = values.into_iter().map(|v| {
                        let v = proc_macro2::Literal::f64_suffixed(v);
                        quote!(::wip_runtime::__private::lit::<T>(#v))
                    });
                    return quote! { [#(#values),*] };
                }
                let loads = self.field_loads(instrs, slots);
                let values = slots.iter().map(|&op| self.operand(op));
                return quote! { #loads #code [#(#values),*] };
            }
            Output::Inertias { .. } => {
                unreachable!("pseudo-inertias are rendered by `inertias`")
            }
            Output::ParameterVector(entries) => {
                let all: Vec<Operand> =
                    entries.iter().flatten().flat_map(|&(a, b)| [a, b]).collect();
                let loads = self.field_loads(instrs, &all);
                let values = entries.iter().map(|terms| {
                    let parts = terms.iter().map(|&(p, c)| match c {
                        Operand::Lit(one) if one == Rational::ONE => self.operand(p),
                        _ => {
                            let (p, c) = (self.operand(p), self.operand(c));
                            quote!(#p * #c)
                        }
                    });
                    quote!(#(#parts)+*)
                });
                let len = u(entries.len());
                return quote! {
                    #loads
                    #code
                    ::wip_runtime::__private::nalgebra::SVector::<T, #len>::from_column_slice(&[#(#values),*])
                };
            }
        };
        quote! { #code #tail }
    }

    /// The bodies of `pseudo_inertias` and `gravity_vector`, which share one parameter-level
    /// program; each keeps what it needs and the compiler drops the rest.
    pub fn inertias(&self, instrs: &[Instr], output: &Output) -> (TokenStream, TokenStream) {
        let Output::Inertias { links, gravity } = output else {
            unreachable!("an inertias output")
        };
        let code = self.instrs(instrs);
        let mut all: Vec<Operand> = links.iter().flatten().copied().collect();
        all.extend(gravity.iter().copied());
        let loads = self.field_loads(instrs, &all);
        let assign = links.iter().enumerate().map(|(i, e)| {
            let e = e.iter().map(|&op| self.operand(op));
            let i = u(i);
            quote!(__wip_out[#i] = ::wip_runtime::__private::nalgebra::Matrix4::<T>::new(#(#e),*);)
        });
        let gv = gravity.iter().map(|&op| self.operand(op));
        (
            quote! { #loads #code #(#assign)* },
            quote! { #loads #code ::wip_runtime::__private::nalgebra::Vector3::<T>::new(#(#gv),*) },
        )
    }

    /// The outputs assembled statement by statement into a `__wip_out` of a known type
    /// (matrices, vectors, the Christoffel symbols, the regressors); `None` for the others.
    pub fn stores(&self, output: &Output) -> Option<Stores> {
        let nalgebra = quote!(::wip_runtime::__private::nalgebra);
        let store = |tokens: TokenStream, op: Operand| Store::new(tokens, vec![op], Vec::new(), 1);
        let stores = match output {
            Output::Matrix { rows, cols, entries } => {
                let (r, c) = (u(*rows), u(*cols));
                let items = entries.iter().map(|&(row, col, op)| {
                    let (v, row, col) = (self.operand(op), u(row), u(col));
                    store(quote!(__wip_out[(#row, #col)] = #v;), op)
                });
                Stores {
                    ty: quote!(#nalgebra::SMatrix<T, #r, #c>),
                    init: quote!(#nalgebra::SMatrix::<T, #r, #c>::zeros()),
                    items: items.collect(),
                }
            }
            Output::PairLoop { kernel, n, entries, constant_families, .. } => {
                let families = stored_families(*kernel, *constant_families);
                let (n, vectors) = (u(kernel.stored_nodes(*n)), u(families));
                let items = entries.iter().filter(|e| e.0 < families).map(|&(v, c, node, op)| {
                    let (x, v, c, node) = (self.operand(op), u(v), u(c), u(node));
                    store(quote!(__wip_out[#v][#c][#node] = #x;), op)
                });
                Stores {
                    ty: quote!([[[T; #n]; 6]; #vectors]),
                    init: quote!([[[#nalgebra::zero::<T>(); #n]; 6]; #vectors]),
                    items: items.collect(),
                }
            }
            Output::Vector { len, entries } => {
                let r = u(*len);
                let items = entries.iter().map(|&(k, op)| {
                    let (v, k) = (self.operand(op), u(k));
                    store(quote!(__wip_out[#k] = #v;), op)
                });
                Stores {
                    ty: quote!(#nalgebra::SVector<T, #r>),
                    init: quote!(#nalgebra::SVector::<T, #r>::zeros()),
                    items: items.collect(),
                }
            }
            Output::Christoffel { n, entries } => {
                let nn = u(*n);
                let items = entries.iter().map(|&(i, j, k, op)| {
                    let v = self.operand(op);
                    let (li, lj, lk) = (u(i), u(j), u(k));
                    let mut tokens = quote!(__wip_out[#li][#lj][#lk] = #v;);
                    if i != j {
                        tokens.extend(quote!(__wip_out[#lj][#li][#lk] = #v;));
                    }
                    store(tokens, op)
                });
                Stores {
                    ty: quote!([[[T; #nn]; #nn]; #nn]),
                    init: quote!([[[#nalgebra::zero::<T>(); #nn]; #nn]; #nn]),
                    items: items.collect(),
                }
            }
            Output::LinearForm { form, columns, inputs } => {
                self.linear_form(form, columns, *inputs)
            }
            Output::Scalar(_)
            | Output::FrameArguments(_)
            | Output::Constants(_)
            | Output::Inertias { .. }
            | Output::ParameterVector(_) => return None,
        };
        Some(stores)
    }

    /// `__wip_out[(k, col)] = Σ m·a[j] + Σ c·v[j] + g; …`.
    fn linear_form(&self, ops: &FormOperands, columns: &[usize], inputs: FormInputs) -> Stores {
        let (acc, vel, acc_name, vel_name) = match inputs {
            FormInputs::Acceleration => {
                (quote!(__wip_qdd), quote!(__wip_qd), "__wip_qdd", "__wip_qd")
            }
            FormInputs::Reference => {
                (quote!(__wip_qdd_r), quote!(__wip_qd_r), "__wip_qdd_r", "__wip_qd_r")
            }
            FormInputs::Independent => {
                (quote!(__wip_nud), quote!(__wip_nu), "__wip_nud", "__wip_nu")
            }
        };
        let rows = ops.g.len();
        let mut items = Vec::new();
        for k in 0..rows {
            for (col, &p) in columns.iter().enumerate() {
                let mut terms = Vec::new();
                let mut read = Vec::new();
                let mut inputs = Vec::new();
                for &(j, op) in &ops.m[k][p] {
                    let (v, j) = (self.operand(op), u(j));
                    terms.push(quote!(#v * #acc[#j]));
                    read.push(op);
                    inputs.push(acc_name);
                }
                for &(j, op) in &ops.c[k][p] {
                    let (v, j) = (self.operand(op), u(j));
                    terms.push(quote!(#v * #vel[#j]));
                    read.push(op);
                    inputs.push(vel_name);
                }
                if let Some(op) = ops.g[k][p] {
                    terms.push(self.operand(op));
                    read.push(op);
                }
                if terms.is_empty() {
                    continue;
                }
                let (kl, cl) = (u(k), u(col));
                let tokens = quote!(__wip_out[(#kl, #cl)] = #(#terms)+*;);
                items.push(Store::new(tokens, read, inputs, terms.len()));
            }
        }
        let (rl, cols) = (u(rows), u(columns.len()));
        let nalgebra = quote!(::wip_runtime::__private::nalgebra);
        Stores {
            ty: quote!(#nalgebra::SMatrix<T, #rl, #cols>),
            init: quote!(#nalgebra::SMatrix::<T, #rl, #cols>::zeros()),
            items,
        }
    }
}

/// The operands an instruction reads.
pub(super) fn reads(i: &Instr) -> Vec<Operand> {
    match i {
        Instr::Mul { a, b, .. } => vec![*a, *b],
        Instr::Recip { a, .. } | Instr::SinCos { arg: a, .. } => vec![*a],
        Instr::Sum { terms, .. } => {
            terms.iter().flat_map(|t| t.coeff.into_iter().chain(t.factor)).collect()
        }
    }
}

/// The locals an instruction defines.
pub(super) fn defined(i: &Instr) -> Vec<usize> {
    match i {
        Instr::Mul { dst, .. } | Instr::Recip { dst, .. } | Instr::Sum { dst, .. } => vec![*dst],
        Instr::SinCos { sin, cos, .. } => vec![*sin, *cos],
    }
}

/// Instruction indices by dependency level (an instruction's level is one more than the highest
/// level of the locals it reads; a local the program does not define, a segment's load, is there
/// from the start), each level in program order.
fn levels(instrs: &[Instr]) -> Vec<Vec<usize>> {
    let mut level_of_local: Vec<Option<usize>> = Vec::new();
    let mut out: Vec<Vec<usize>> = Vec::new();
    for (index, i) in instrs.iter().enumerate() {
        let level = reads(i)
            .iter()
            .filter_map(|op| match op {
                Operand::Local(l) => level_of_local.get(*l).copied().flatten().map(|v| v + 1),
                _ => None,
            })
            .max()
            .unwrap_or(0);
        for d in defined(i) {
            if level_of_local.len() <= d {
                level_of_local.resize(d + 1, None);
            }
            level_of_local[d] = Some(level);
        }
        if out.len() <= level {
            out.resize(level + 1, Vec::new());
        }
        out[level].push(index);
    }
    out
}

/// How long the locals a program defines stay live when its instructions run in `order`: the sum
/// over them of the instructions from each one's definition to its last reader (to the end for
/// one no instruction reads, an output).
fn live_span(instrs: &[Instr], order: &[usize]) -> usize {
    let size = instrs.iter().flat_map(defined).max().map_or(0, |l| l + 1);
    let (mut defined_at, mut last_read) = (vec![None; size], vec![None; size]);
    for (at, &k) in order.iter().enumerate() {
        for d in defined(&instrs[k]) {
            defined_at[d] = Some(at);
        }
    }
    for (at, &k) in order.iter().enumerate() {
        for op in reads(&instrs[k]) {
            if let Operand::Local(l) = op {
                if l < size && defined_at[l].is_some() {
                    last_read[l] = Some(at);
                }
            }
        }
    }
    defined_at
        .iter()
        .zip(&last_read)
        .filter_map(|(d, r)| d.map(|d| r.unwrap_or(order.len()).saturating_sub(d)))
        .sum()
}

/// How many of a pair loop's families its program stores: all, or the computed ones where the
/// node-frame inertias come from the constants.
fn stored_families(kernel: PairKernel, constant_families: Option<usize>) -> usize {
    match constant_families {
        Some(_) => kernel.computed_vectors(),
        None => kernel.vectors(),
    }
}

/// Each node's parent in a tree numbered depth first whose node j's descendants are
/// `j + 1 .. ends[j]`: the nearest j before k whose run holds k, or k itself at a root.
fn parents_of(ends: &[usize]) -> Vec<usize> {
    (0..ends.len()).map(|k| (0..k).rev().find(|&j| ends[j] > k).unwrap_or(k)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `x1 = (q0 k0) k1`, `x3 = (q1 k0) k1`, `x4 = x1 + x3`: two chains and their sum.
    fn two_chains() -> Vec<Instr> {
        let (q, k, x) = (Operand::Q, Operand::Const, Operand::Local);
        vec![
            Instr::Mul { dst: 0, a: q(0), b: k(0) },
            Instr::Mul { dst: 1, a: x(0), b: k(1) },
            Instr::Mul { dst: 2, a: q(1), b: k(0) },
            Instr::Mul { dst: 3, a: x(2), b: k(1) },
            Instr::Sum { dst: 4, terms: vec![Term::plus(x(1)), Term::plus(x(3))] },
        ]
    }

    /// The live spans counted by hand: in order x0 lives 1 instruction, x1 3, x2 1, x3 1 and the
    /// output x4 1 (to the end); by level (both chains' first products first) 2, 2, 2, 1, 1.
    #[test]
    fn live_spans_of_the_two_orders() {
        let instrs = two_chains();
        let by_level: Vec<usize> = levels(&instrs).into_iter().flatten().collect();
        assert_eq!(by_level, [0, 2, 1, 3, 4]);
        assert_eq!(live_span(&instrs, &[0, 1, 2, 3, 4]), 7);
        assert_eq!(live_span(&instrs, &by_level), 8);
    }

    /// Three values read together only after an unrelated chain: in order all three stay live
    /// across the chain, by level their sum is taken before it and only the sum stays.
    #[test]
    fn level_order_takes_a_sum_of_early_values_early() {
        let (q, k, x) = (Operand::Q, Operand::Const, Operand::Local);
        let sum = |dst: usize, of: &[usize]| Instr::Sum {
            dst,
            terms: of.iter().map(|&l| Term::plus(x(l))).collect(),
        };
        // x0, x1, x2 = q0 k0, q1 k0, q2 k0; the chain x3 = q3 k1, x4 = x3 k1, x5 = x4 k1;
        // x6 = x0 + x1 + x2; the output x7 = x6 + x5.
        let instrs = vec![
            Instr::Mul { dst: 0, a: q(0), b: k(0) },
            Instr::Mul { dst: 1, a: q(1), b: k(0) },
            Instr::Mul { dst: 2, a: q(2), b: k(0) },
            Instr::Mul { dst: 3, a: q(3), b: k(1) },
            Instr::Mul { dst: 4, a: x(3), b: k(1) },
            Instr::Mul { dst: 5, a: x(4), b: k(1) },
            sum(6, &[0, 1, 2]),
            sum(7, &[6, 5]),
        ];
        let by_level: Vec<usize> = levels(&instrs).into_iter().flatten().collect();
        assert_eq!(by_level, [0, 1, 2, 3, 4, 6, 5, 7]);
        // In order: x0 6, x1 5, x2 4, x3 1, x4 1, x5 2, x6 1, x7 1 (to the end).
        assert_eq!(live_span(&instrs, &[0, 1, 2, 3, 4, 5, 6, 7]), 21);
        // By level: x0 5, x1 4, x2 3, x3 1, x4 2, x6 2, x5 1, x7 1.
        assert_eq!(live_span(&instrs, &by_level), 19);
    }
}
