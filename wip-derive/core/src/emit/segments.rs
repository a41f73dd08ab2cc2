//! Long straight-line programs split into functions of bounded length.
//!
//! rustc's MIR analyses (borrow checking, and the optimisations that run while a generic
//! function's MIR is encoded into the crate's metadata) keep one bit set over the locals per
//! basic block, and in generic code every `*`, `+` and index is a call that ends a block: their
//! cost grows as the square of a function's length. A 30-link chain's regressor (40 000
//! instructions) took rustc to 3.7 GB in a crate that only declares the model, with no LLVM work
//! at all. So a program past [`SPLIT_FROM`] is cut, in program order, into segments of about
//! [`SEGMENT`] instructions and output stores, each an `#[inline(never)]` function in a module of
//! its own inside `__wip_segments_<Model>`, a module the derive puts beside the model's impls:
//! ```text
//! // in the function:
//! let mut __wip_t = [zero; L];          // the values that cross a segment boundary
//! let mut __wip_out = zeros();
//! __wip_segments_Chain30::__wip_segment_0::segment(__wip_k, __wip_q, &mut __wip_t, &mut __wip_out); …
//! __wip_out
//! // beside the impls:
//! mod __wip_segments_Chain30 {
//!     pub(crate) mod __wip_segment_0 {
//!         #[inline(never)]
//!         pub(crate) fn segment<T, A0: Index<usize, Output = T>, …>(__wip_k: &A0, __wip_q: &A1,
//!             __wip_t: &mut [T; L], __wip_out: &mut SMatrix<T, R, C>) {
//!             let (__wip_7, …) = (__wip_t[0], …);   // values from earlier segments
//!             …                                     // the segment's instructions and output stores
//!             __wip_t[3] = __wip_12; …              // values later segments read
//!         }
//!     }
//! }
//! ```
//! Each segment takes only the inputs it reads, as generic indexable references, so a segment
//! indexes `k`, `q` and q̇ with the same types (and checks) as the function around it. Slots of
//! `__wip_t` are reused once the last segment that reads a value has loaded it, so `L` is the
//! most values live across one boundary, not the number of values that ever cross one.
//! `#[inline(never)]` keeps LLVM from rebuilding the long function the split took apart.
//!
//! A module per segment, at module level, because rustc assigns a generic function's instances
//! to the codegen unit of the module that defines it, and a module inside a function or a
//! `const _` block does not count: nested in the functions that call them, every segment of a
//! model went into one codegen unit and LLVM optimised them one after the other. Apart, they
//! spread over the crate's units and LLVM's threads: the 30-link chain's release build (every
//! generated function used) took 89 s nested and 61 s apart on this 2-core machine.

use std::collections::BTreeSet;

use proc_macro2::TokenStream;
use quote::{format_ident, quote};

use super::program::{defined, local, reads, u, Render, BINDINGS_PER_LET};
use crate::schedule::{Instr, Operand};

/// Programs (instructions plus output terms) heavier than this are split.
pub const SPLIT_FROM: usize = 3000;

/// The weight of one segment: instructions, plus the terms of the output stores it holds.
pub const SEGMENT: usize = 4000;

/// One statement writing into `__wip_out`.
pub struct Store {
    /// The statement(s).
    pub tokens: TokenStream,
    /// The locals it reads.
    pub locals: Vec<usize>,
    /// The inputs it reads by name (`__wip_qdd`, …), beyond those of its operands.
    pub inputs: Vec<&'static str>,
    /// Its weight (terms).
    pub weight: usize,
}

impl Store {
    /// A statement reading the operands `ops` (their locals and inputs follow from them) and the
    /// inputs `named` beyond them, of weight `weight`.
    pub fn new(
        tokens: TokenStream,
        ops: Vec<Operand>,
        mut named: Vec<&'static str>,
        weight: usize,
    ) -> Store {
        named.extend(ops.iter().copied().filter_map(input_of));
        Store { tokens, locals: locals_of(ops), inputs: named, weight }
    }
}

/// An output assembled by statements into a `__wip_out` of a known type.
pub struct Stores {
    /// The type of `__wip_out`.
    pub ty: TokenStream,
    /// Its initial (zero) value.
    pub init: TokenStream,
    /// The statements, in order.
    pub items: Vec<Store>,
}

impl Stores {
    /// The total weight of the stores.
    pub fn weight(&self) -> usize {
        self.items.iter().map(|s| s.weight).sum()
    }
}

/// The input an operand reads, by the name of the generated function's parameter.
pub fn input_of(op: Operand) -> Option<&'static str> {
    match op {
        Operand::Const(_) => Some("__wip_k"),
        Operand::Q(_) => Some("__wip_q"),
        Operand::Qd(_) => Some("__wip_qd"),
        Operand::Nu(_) => Some("__wip_nu"),
        Operand::Lit(_) | Operand::Local(_) | Operand::Param(_) | Operand::Pi => None,
    }
}

/// The locals an operand list reads.
pub fn locals_of(ops: impl IntoIterator<Item = Operand>) -> Vec<usize> {
    ops.into_iter()
        .filter_map(|op| match op {
            Operand::Local(l) => Some(l),
            _ => None,
        })
        .collect()
}

/// Whether a program and its stores should be split: heavy enough, and reading no field (the
/// parameter-level programs bind fields to locals the segments could not see).
pub fn worth_splitting(instrs: &[Instr], stores: &Stores) -> bool {
    instrs.len() + stores.weight() > SPLIT_FROM
        && !instrs.iter().flat_map(reads).any(|op| matches!(op, Operand::Param(_)))
}

/// One item of the split program.
#[derive(Clone, Copy)]
enum Item {
    Instr(usize),
    Store(usize),
}

/// A segment: its items, and the slots it loads from and saves to.
struct Segment {
    items: Vec<Item>,
    loads: Vec<(usize, usize)>,
    saves: Vec<(usize, usize)>,
    inputs: BTreeSet<&'static str>,
}

/// The program, cut into segments with the slots of the values crossing their boundaries; and
/// the number of slots.
fn cut(instrs: &[Instr], stores: &Stores) -> (Vec<Segment>, usize) {
    let items = (0..instrs.len()).map(Item::Instr).chain((0..stores.items.len()).map(Item::Store));
    let mut segments: Vec<Segment> = Vec::new();
    let mut weight = SEGMENT;
    for item in items {
        let w = match item {
            Item::Instr(_) => 1,
            Item::Store(s) => stores.items[s].weight,
        };
        if weight + w > SEGMENT && weight > 0 {
            segments.push(Segment {
                items: Vec::new(),
                loads: Vec::new(),
                saves: Vec::new(),
                inputs: BTreeSet::new(),
            });
            weight = 0;
        }
        weight += w;
        if let Some(s) = segments.last_mut() {
            s.items.push(item);
        }
    }

    // Where each local is defined, and the last segment that reads it.
    let n_locals = instrs.iter().flat_map(defined).max().map_or(0, |m| m + 1);
    let mut home = vec![usize::MAX; n_locals];
    let mut last_read = vec![None::<usize>; n_locals];
    let mut read_in: Vec<Vec<usize>> = vec![Vec::new(); segments.len()];
    for (s, seg) in segments.iter_mut().enumerate() {
        for &item in &seg.items {
            let (locals, inputs): (Vec<usize>, Vec<&'static str>) = match item {
                Item::Instr(i) => {
                    for d in defined(&instrs[i]) {
                        home[d] = s;
                    }
                    let ops = reads(&instrs[i]);
                    (locals_of(ops.iter().copied()), ops.into_iter().filter_map(input_of).collect())
                }
                Item::Store(k) => (stores.items[k].locals.clone(), stores.items[k].inputs.clone()),
            };
            seg.inputs.extend(inputs);
            for l in locals {
                if home[l] != s {
                    read_in[s].push(l);
                    last_read[l] = Some(last_read[l].map_or(s, |r: usize| r.max(s)));
                }
            }
        }
        read_in[s].sort_unstable();
        read_in[s].dedup();
    }

    // Slots: a value's slot is free again once its last reader has loaded it (loads come
    // before saves in a segment).
    let mut slot_of = vec![usize::MAX; n_locals];
    let mut free: BTreeSet<usize> = BTreeSet::new();
    let mut slots = 0;
    let mut crossing_from: Vec<Vec<usize>> = vec![Vec::new(); segments.len()];
    for l in 0..n_locals {
        if last_read[l].is_some() {
            crossing_from[home[l]].push(l);
        }
    }
    for s in 0..segments.len() {
        segments[s].loads = read_in[s].iter().map(|&l| (l, slot_of[l])).collect();
        for &l in &read_in[s] {
            if last_read[l] == Some(s) {
                free.insert(slot_of[l]);
            }
        }
        for &l in &crossing_from[s] {
            let slot = free.pop_first().unwrap_or_else(|| {
                slots += 1;
                slots - 1
            });
            slot_of[l] = slot;
            segments[s].saves.push((l, slot));
        }
    }
    (segments, slots)
}

impl Render<'_> {
    /// The module, beside the model's impls, that holds its segments: `__wip_segments_<Model>`
    /// (one per model, so two models of one module do not collide).
    pub fn segment_module(&self) -> proc_macro2::Ident {
        format_ident!("__wip_segments_{}", self.model.ident)
    }

    /// A split program with its stores: the statements that declare `__wip_out`, fill it by
    /// calling each segment, and end with `tail` as the block's value (`__wip_out` itself, or
    /// an expression that reads it).
    pub fn split(&self, instrs: &[Instr], stores: &Stores, tail: TokenStream) -> TokenStream {
        let (segments, slots) = cut(instrs, stores);
        let slots = u(slots);
        let (ty, init) = (&stores.ty, &stores.init);
        let mut out = quote! {
            let mut __wip_t = [::wip_runtime::__private::nalgebra::zero::<T>(); #slots];
            let mut __wip_out: #ty = #init;
        };
        let module = self.segment_module();
        for seg in &segments {
            let name = format_ident!("__wip_segment_{}", self.segments.borrow().len());
            let names: Vec<_> = seg.inputs.iter().map(|n| format_ident!("{}", n)).collect();
            let generics: Vec<_> =
                (0..names.len()).map(|i| format_ident!("__WipIn{}", i)).collect();
            let mut body = TokenStream::new();
            for chunk in seg.loads.chunks(BINDINGS_PER_LET) {
                let pats = chunk.iter().map(|&(l, _)| local(l));
                let vals = chunk.iter().map(|&(_, slot)| {
                    let slot = u(slot);
                    quote!(__wip_t[#slot])
                });
                body.extend(quote!(let (#(#pats,)*) = (#(#vals,)*);));
            }
            let own: Vec<Instr> = seg
                .items
                .iter()
                .filter_map(|&item| match item {
                    Item::Instr(i) => Some(instrs[i].clone()),
                    Item::Store(_) => None,
                })
                .collect();
            body.extend(self.instrs(&own));
            for &item in &seg.items {
                if let Item::Store(k) = item {
                    body.extend(stores.items[k].tokens.clone());
                }
            }
            for &(l, slot) in &seg.saves {
                let (l, slot) = (local(l), u(slot));
                body.extend(quote!(__wip_t[#slot] = #l;));
            }
            self.segments.borrow_mut().push(quote! {
                pub(crate) mod #name {
                    #[inline(never)]
                    pub(crate) fn segment<
                        T: ::wip_runtime::Scalar,
                        #(#generics: ?::core::marker::Sized + ::core::ops::Index<usize, Output = T>,)*
                    >(
                        #(#names: &#generics,)*
                        __wip_t: &mut [T; #slots],
                        __wip_out: &mut #ty,
                    ) {
                        #body
                    }
                }
            });
            out.extend(quote! {
                #module::#name::segment(#(#names,)* &mut __wip_t, &mut __wip_out);
            });
        }
        out.extend(tail);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::schedule::Term;

    /// A chain `x_0 = q_0 · k_0`, `x_i = x_{i−1} · k_i + x_0` of `n` instructions, its last value
    /// stored.
    fn chain(n: usize) -> (Vec<Instr>, Stores) {
        let mut instrs = vec![Instr::Mul { dst: 0, a: Operand::Q(0), b: Operand::Const(0) }];
        for i in 1..n {
            instrs.push(Instr::Sum {
                dst: i,
                terms: vec![
                    Term::product(Operand::Const(i), Operand::Local(i - 1)),
                    Term::plus(Operand::Local(0)),
                ],
            });
        }
        let stores = Stores {
            ty: quote!(T),
            init: quote!(zero()),
            items: vec![Store {
                tokens: quote!(*__wip_out = __wip_x;),
                locals: vec![n - 1],
                inputs: vec!["__wip_qdd"],
                weight: 1,
            }],
        };
        (instrs, stores)
    }

    #[test]
    fn segments_are_bounded_and_slots_reused() {
        let n = 3 * SEGMENT + 10;
        let (instrs, stores) = chain(n);
        assert!(worth_splitting(&instrs, &stores));
        let (segments, slots) = cut(&instrs, &stores);
        assert_eq!(segments.len(), 4);
        assert!(segments.iter().all(|s| s.items.len() <= SEGMENT));
        // x_0 crosses every boundary; the chain's value crosses each one once, and its slot is
        // free again in the segment that loads it: two slots, not one per boundary.
        assert_eq!(slots, 2);
        for (s, seg) in segments.iter().enumerate().skip(1) {
            let loaded: Vec<usize> = seg.loads.iter().map(|&(l, _)| l).collect();
            assert_eq!(loaded, vec![0, s * SEGMENT - 1], "segment {s}");
        }
        assert_eq!(segments[0].saves, vec![(0, 0), (SEGMENT - 1, 1)]);
        assert_eq!(segments[1].saves, vec![(2 * SEGMENT - 1, 1)]);
        // Inputs: q and k in the first, k alone after it, and the store's own input in the last.
        assert_eq!(segments[0].inputs, BTreeSet::from(["__wip_k", "__wip_q"]));
        assert_eq!(segments[1].inputs, BTreeSet::from(["__wip_k"]));
        assert_eq!(segments[3].inputs, BTreeSet::from(["__wip_k", "__wip_qdd"]));
    }

    #[test]
    fn short_programs_and_field_reads_stay_whole() {
        let (instrs, stores) = chain(SPLIT_FROM - 1);
        assert!(!worth_splitting(&instrs, &stores));
        let (mut instrs, stores) = chain(SPLIT_FROM + 1);
        instrs.push(Instr::Mul { dst: SPLIT_FROM + 1, a: Operand::Param(0), b: Operand::Local(0) });
        assert!(!worth_splitting(&instrs, &stores));
    }
}
