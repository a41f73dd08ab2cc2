//! Stage 3: the symbolic engine.
//!
//! Expressions are sparse polynomials with exact [`Rational`] coefficients over *atoms*:
//! parameters (the struct's fields, negative powers allowed so parameters can divide), `π`,
//! coordinates `q_j`, velocities `q̇_j`, `sin`/`cos` of angles, and *shared intermediates*
//! (`Var`s) that stand for a polynomial defined once.
//!
//! Canonical form: terms sorted by monomial, equal monomials merged, no zero coefficients, and
//! `cos²θ` rewritten as `1 − sin²θ` for every angle θ, so `sin² + cos² = 1` is always applied and
//! two equal expressions over the same atoms compare equal. Angles are single coordinates scaled
//! by a parameter monomial (`x / r`) or parameter-only constants; `sin`/`cos` of sums are expanded
//! by the addition formulas when they are created, and multiples of π/2 are evaluated exactly.
//!
//! Intermediates keep structure where full expansion would blow up (the products T_i^0 of a long
//! chain): [`Sym::share`] keeps a small polynomial as it is and replaces a large one by a `Var`.
//! Small models therefore come out fully expanded and simplified, while long chains stay linear
//! in size. Derivatives of a `Var` are `Var`s themselves (chain rule), memoised.
//!
//! Everything is deterministic: atoms and intermediates are numbered in creation order, and
//! hash maps are only used for look-ups, never iterated.

pub mod diff;
pub mod eval;
pub mod print;
pub mod rational;

use std::collections::HashMap;

pub use rational::Rational;

/// Index of an atom in [`Sym::atoms`].
pub type AtomId = u32;

/// A product of atoms with integer exponents, sorted by atom id; exponents are non-zero and only
/// parameters and `π` carry negative ones.
pub type Mono = Vec<(AtomId, i32)>;

/// A polynomial: terms sorted by monomial, no zero coefficients, canonical (see module docs).
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Poly {
    terms: Vec<(Mono, Rational)>,
}

/// An angle whose sine and cosine are atoms.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Angle {
    /// `coeff · scale · q_coord`, with `coeff > 0` and `scale` a parameter-only monomial.
    Coordinate {
        /// Which coordinate.
        coord: usize,
        /// Positive rational factor.
        coeff: Rational,
        /// Parameter monomial factor (may be empty).
        scale: Mono,
    },
    /// A parameter-only angle, normalised so its first coefficient is positive.
    Constant(Poly),
}

/// What an atom stands for.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Atom {
    /// A struct field.
    Param(usize),
    /// π.
    Pi,
    /// A generalized coordinate q_j.
    Coord(usize),
    /// A generalized velocity q̇_j.
    Vel(usize),
    /// sin θ.
    Sin(Angle),
    /// cos θ.
    Cos(Angle),
    /// A shared intermediate, index into [`Sym::vars`].
    Var(u32),
    /// `1 / a` for another atom `a` that depends on the state (an intermediate, usually): the
    /// determinant a configuration-dependent S(q) divides by. It is an atom of its own, with
    /// positive exponents, because the polynomial algebra has no inverse of a sum; its
    /// derivative is `−(1/a)² ∂a` (see `diff`).
    Reciprocal(AtomId),
}

/// Facts about an atom that the algebra needs often.
#[derive(Clone, Debug)]
pub struct AtomInfo {
    /// The atom.
    pub atom: Atom,
    /// Bit j set when the atom depends on q_j.
    pub coord_deps: u64,
    /// Bit j set when the atom depends on q̇_j.
    pub vel_deps: u64,
    /// For `Sin`/`Cos`, the other function of the same angle.
    pub partner: Option<AtomId>,
}

impl AtomInfo {
    /// `true` when the atom depends on neither coordinates nor velocities.
    pub fn is_parameter_only(&self) -> bool {
        self.coord_deps == 0 && self.vel_deps == 0
    }
}

/// A shared intermediate quantity.
#[derive(Clone, Debug)]
pub struct VarDef {
    /// Its definition, in atoms created before it.
    pub def: Poly,
    /// Its atom.
    pub atom: AtomId,
}

/// The symbolic context: atom table, intermediates and memoised derivatives.
#[derive(Debug)]
pub struct Sym {
    atoms: Vec<AtomInfo>,
    index: HashMap<Atom, AtomId>,
    vars: Vec<VarDef>,
    derivatives: HashMap<(AtomId, usize), Poly>,
    var_index: HashMap<Poly, AtomId>,
    /// See [`Limits::inline`].
    inline_limit: usize,
    /// See [`Limits::term_cap`].
    term_cap: usize,
    exceeded: bool,
    overflowed: bool,
}

/// How large expressions may grow: set when a context is made ([`Sym::with_limits`]) or for one
/// stage ([`Sym::scoped`]), never left changed behind a caller's back.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Largest number of terms a shared quantity may have before it becomes a `Var`: 1 keeps
    /// every step of a recursion as its own intermediate (code linear in a chain's length),
    /// `usize::MAX` expands everything (exact cancellation, as the energy model needs).
    pub inline: usize,
    /// Largest number of terms a sum or product may have; beyond it the result is zero and
    /// [`Sym::exceeded`] is set, so a derivation that is only worth doing when small can give up
    /// early instead of growing without bound.
    pub term_cap: usize,
}

impl Default for Sym {
    fn default() -> Self {
        Sym::new()
    }
}

impl Poly {
    /// The zero polynomial.
    pub fn zero() -> Poly {
        Poly { terms: Vec::new() }
    }

    /// A constant.
    pub fn constant(r: Rational) -> Poly {
        if r.is_zero() {
            Poly::zero()
        } else {
            Poly { terms: vec![(Vec::new(), r)] }
        }
    }

    /// The constant one.
    pub fn one() -> Poly {
        Poly::constant(Rational::ONE)
    }

    /// `true` for zero.
    pub fn is_zero(&self) -> bool {
        self.terms.is_empty()
    }

    /// The terms, sorted by monomial.
    pub fn terms(&self) -> &[(Mono, Rational)] {
        &self.terms
    }

    /// The number of terms.
    pub fn len(&self) -> usize {
        self.terms.len()
    }

    /// `true` when there are no terms (same as [`Poly::is_zero`]).
    pub fn is_empty(&self) -> bool {
        self.terms.is_empty()
    }

    /// The value if the polynomial is a number.
    pub fn as_constant(&self) -> Option<Rational> {
        match self.terms.as_slice() {
            [] => Some(Rational::ZERO),
            [(m, c)] if m.is_empty() => Some(*c),
            _ => None,
        }
    }

    /// Builds a polynomial from terms whose monomials are already reduced (taken from canonical
    /// polynomials): sorts and merges them. The scheduler uses it on the parameter parts of one
    /// state monomial's terms, which are distinct, so nothing merges (and nothing can overflow).
    pub fn from_reduced_terms(mut terms: Vec<(Mono, Rational)>) -> Poly {
        terms.sort_unstable_by(|a, b| a.0.cmp(&b.0));
        let mut out: Vec<(Mono, Rational)> = Vec::with_capacity(terms.len());
        for (m, c) in terms {
            match out.last_mut() {
                Some((lm, lc)) if *lm == m => *lc = lc.checked_add(c).unwrap_or(*lc),
                _ => out.push((m, c)),
            }
        }
        out.retain(|(_, c)| !c.is_zero());
        Poly { terms: out }
    }

    /// Builds a polynomial from terms that are already canonical (sorted, merged, reduced).
    fn from_canonical(terms: Vec<(Mono, Rational)>) -> Poly {
        Poly { terms }
    }
}

/// Multiplies two sorted monomials.
pub fn mono_mul(a: &[(AtomId, i32)], b: &[(AtomId, i32)]) -> Mono {
    let mut out = Vec::with_capacity(a.len() + b.len());
    let (mut i, mut j) = (0, 0);
    while i < a.len() && j < b.len() {
        match a[i].0.cmp(&b[j].0) {
            core::cmp::Ordering::Less => {
                out.push(a[i]);
                i += 1;
            }
            core::cmp::Ordering::Greater => {
                out.push(b[j]);
                j += 1;
            }
            core::cmp::Ordering::Equal => {
                let e = a[i].1 + b[j].1;
                if e != 0 {
                    out.push((a[i].0, e));
                }
                i += 1;
                j += 1;
            }
        }
    }
    out.extend_from_slice(&a[i..]);
    out.extend_from_slice(&b[j..]);
    out
}

impl Sym {
    /// An empty context.
    pub fn new() -> Sym {
        Sym {
            atoms: Vec::new(),
            index: HashMap::new(),
            vars: Vec::new(),
            derivatives: HashMap::new(),
            var_index: HashMap::new(),
            inline_limit: 6,
            term_cap: usize::MAX,
            exceeded: false,
            overflowed: false,
        }
    }

    /// An empty context with `limits`.
    pub fn with_limits(limits: Limits) -> Sym {
        let mut s = Sym::new();
        s.inline_limit = limits.inline;
        s.term_cap = limits.term_cap;
        s
    }

    /// The current limits.
    pub fn limits(&self) -> Limits {
        Limits { inline: self.inline_limit, term_cap: self.term_cap }
    }

    /// Runs `stage` under `limits` and restores the caller's afterwards.
    pub fn scoped<R>(&mut self, limits: Limits, stage: impl FnOnce(&mut Sym) -> R) -> R {
        let outer = self.limits();
        self.inline_limit = limits.inline;
        self.term_cap = limits.term_cap;
        let result = stage(self);
        self.inline_limit = outer.inline;
        self.term_cap = outer.term_cap;
        result
    }

    /// All atoms, by id.
    pub fn atoms(&self) -> &[AtomInfo] {
        &self.atoms
    }

    /// The atom with this id.
    pub fn atom(&self, id: AtomId) -> &AtomInfo {
        &self.atoms[id as usize]
    }

    /// All shared intermediates, in creation order.
    pub fn vars(&self) -> &[VarDef] {
        &self.vars
    }

    /// `true` if some rational operation overflowed `i128`; results are then unreliable and
    /// the caller must report an internal error.
    pub fn overflowed(&self) -> bool {
        self.overflowed
    }

    /// `true` if some sum or product would have exceeded the term cap (`Sym::term_cap`).
    pub fn exceeded(&self) -> bool {
        self.exceeded
    }

    /// Forgets that [`Sym::term_cap`] was exceeded.
    pub(crate) fn clear_exceeded(&mut self) {
        self.exceeded = false;
    }

    pub(crate) fn mark_overflow(&mut self) {
        self.overflowed = true;
    }

    /// Forgets an overflow, for a caller that has discarded every result computed since the
    /// flag was last clear (an optional refinement that falls back to a coarser answer).
    pub(crate) fn clear_overflow(&mut self) {
        self.overflowed = false;
    }

    pub(crate) fn memo_derivative(&self, a: AtomId, j: usize) -> Option<Poly> {
        self.derivatives.get(&(a, j)).cloned()
    }

    pub(crate) fn remember_derivative(&mut self, a: AtomId, j: usize, d: Poly) {
        self.derivatives.insert((a, j), d);
    }

    fn intern(&mut self, atom: Atom) -> AtomId {
        if let Some(&id) = self.index.get(&atom) {
            return id;
        }
        let (coord_deps, vel_deps) = match &atom {
            Atom::Param(_) | Atom::Pi => (0, 0),
            Atom::Coord(j) => (1u64 << j, 0),
            Atom::Vel(j) => (0, 1u64 << j),
            Atom::Sin(a) | Atom::Cos(a) => match a {
                Angle::Coordinate { coord, .. } => (1u64 << coord, 0),
                Angle::Constant(_) => (0, 0),
            },
            Atom::Var(v) => self.deps_of(&self.vars[*v as usize].def),
            Atom::Reciprocal(b) => {
                let base = &self.atoms[*b as usize];
                (base.coord_deps, base.vel_deps)
            }
        };
        let id = self.atoms.len() as AtomId;
        self.atoms.push(AtomInfo { atom: atom.clone(), coord_deps, vel_deps, partner: None });
        self.index.insert(atom, id);
        id
    }

    /// Coordinate and velocity dependencies of a polynomial, as bit masks.
    pub fn deps_of(&self, p: &Poly) -> (u64, u64) {
        let (mut c, mut v) = (0, 0);
        for (m, _) in &p.terms {
            for &(a, _) in m {
                c |= self.atoms[a as usize].coord_deps;
                v |= self.atoms[a as usize].vel_deps;
            }
        }
        (c, v)
    }

    /// The polynomial `atom^1`.
    pub fn atom_poly(&self, id: AtomId) -> Poly {
        Poly::from_canonical(vec![(vec![(id, 1)], Rational::ONE)])
    }

    /// The parameter with this index.
    pub fn param(&mut self, i: usize) -> Poly {
        let id = self.intern(Atom::Param(i));
        self.atom_poly(id)
    }

    /// π.
    pub fn pi(&mut self) -> Poly {
        let id = self.intern(Atom::Pi);
        self.atom_poly(id)
    }

    /// The coordinate q_j.
    pub fn coord(&mut self, j: usize) -> Poly {
        let id = self.intern(Atom::Coord(j));
        self.atom_poly(id)
    }

    /// The velocity q̇_j.
    pub fn vel(&mut self, j: usize) -> Poly {
        let id = self.intern(Atom::Vel(j));
        self.atom_poly(id)
    }

    fn rat(&mut self, r: Option<Rational>) -> Rational {
        r.unwrap_or_else(|| {
            self.overflowed = true;
            Rational::ZERO
        })
    }

    /// Sorts, merges, drops zeros and applies `cos² = 1 − sin²`.
    fn normalize(&mut self, raw: Vec<(Mono, Rational)>) -> Poly {
        let mut reduced = Vec::with_capacity(raw.len());
        for (m, c) in raw {
            self.reduce_into(m, c, &mut reduced);
        }
        reduced.sort_unstable_by(|a, b| a.0.cmp(&b.0));
        let mut out: Vec<(Mono, Rational)> = Vec::with_capacity(reduced.len());
        for (m, c) in reduced {
            match out.last_mut() {
                Some((lm, lc)) if *lm == m => {
                    let s = lc.checked_add(c);
                    *lc = self.rat(s);
                }
                _ => out.push((m, c)),
            }
        }
        out.retain(|(_, c)| !c.is_zero());
        Poly::from_canonical(out)
    }

    /// Pushes `c · m` with every `cos^e`, e ≥ 2, rewritten through `cos² = 1 − sin²`.
    fn reduce_into(&mut self, m: Mono, c: Rational, out: &mut Vec<(Mono, Rational)>) {
        if c.is_zero() {
            return;
        }
        let found = m
            .iter()
            .position(|&(a, e)| e >= 2 && matches!(self.atoms[a as usize].atom, Atom::Cos(_)));
        let Some(pos) = found else {
            out.push((m, c));
            return;
        };
        let (cos_id, e) = m[pos];
        let sin_id = self.atoms[cos_id as usize].partner.expect("cos atoms have a sin partner");
        let mut lowered = m.clone();
        if e == 2 {
            lowered.remove(pos);
        } else {
            lowered[pos].1 = e - 2;
        }
        let with_sin = mono_mul(&lowered, &[(sin_id, 2)]);
        self.reduce_into(lowered, c, out);
        let neg = c.checked_neg();
        let neg = self.rat(neg);
        self.reduce_into(with_sin, neg, out);
    }

    /// `a + b`.
    pub fn add(&mut self, a: &Poly, b: &Poly) -> Poly {
        if a.is_zero() {
            return b.clone();
        }
        if b.is_zero() {
            return a.clone();
        }
        if a.len() + b.len() > self.term_cap {
            self.exceeded = true;
            return Poly::zero();
        }
        let mut out = Vec::with_capacity(a.len() + b.len());
        let (mut i, mut j) = (0, 0);
        while i < a.terms.len() && j < b.terms.len() {
            match a.terms[i].0.cmp(&b.terms[j].0) {
                core::cmp::Ordering::Less => {
                    out.push(a.terms[i].clone());
                    i += 1;
                }
                core::cmp::Ordering::Greater => {
                    out.push(b.terms[j].clone());
                    j += 1;
                }
                core::cmp::Ordering::Equal => {
                    let s = a.terms[i].1.checked_add(b.terms[j].1);
                    let s = self.rat(s);
                    if !s.is_zero() {
                        out.push((a.terms[i].0.clone(), s));
                    }
                    i += 1;
                    j += 1;
                }
            }
        }
        out.extend_from_slice(&a.terms[i..]);
        out.extend_from_slice(&b.terms[j..]);
        Poly::from_canonical(out)
    }

    /// `a − b`.
    pub fn sub(&mut self, a: &Poly, b: &Poly) -> Poly {
        let nb = self.neg(b);
        self.add(a, &nb)
    }

    /// `−a`.
    pub fn neg(&mut self, a: &Poly) -> Poly {
        self.scale(a, Rational::int(-1))
    }

    /// `r · a`.
    pub fn scale(&mut self, a: &Poly, r: Rational) -> Poly {
        if r.is_zero() {
            return Poly::zero();
        }
        let mut terms = Vec::with_capacity(a.len());
        for (m, c) in &a.terms {
            let p = c.checked_mul(r);
            terms.push((m.clone(), self.rat(p)));
        }
        Poly::from_canonical(terms)
    }

    /// `a · b`, canonical.
    pub fn mul(&mut self, a: &Poly, b: &Poly) -> Poly {
        if a.is_zero() || b.is_zero() {
            return Poly::zero();
        }
        if a.len().saturating_mul(b.len()) > self.term_cap {
            self.exceeded = true;
            return Poly::zero();
        }
        let mut raw = Vec::with_capacity(a.len() * b.len());
        for (ma, ca) in &a.terms {
            for (mb, cb) in &b.terms {
                let c = ca.checked_mul(*cb);
                let c = self.rat(c);
                raw.push((mono_mul(ma, mb), c));
            }
        }
        if a.len() == 1 && b.len() == 1 && !self.needs_reduction(&raw[0].0) {
            return Poly::from_canonical(raw);
        }
        self.normalize(raw)
    }

    fn needs_reduction(&self, m: &Mono) -> bool {
        m.iter().any(|&(a, e)| e >= 2 && matches!(self.atoms[a as usize].atom, Atom::Cos(_)))
    }

    /// `a · m` for a single monomial with coefficient.
    pub fn mul_term(&mut self, a: &Poly, m: &[(AtomId, i32)], c: Rational) -> Poly {
        let t = Poly::from_canonical(vec![(m.to_vec(), c)]);
        self.mul(a, &t)
    }

    /// `a^n` for `n ≥ 0`; negative powers are only defined for single terms (see
    /// [`Sym::recip`]).
    pub fn pow(&mut self, a: &Poly, n: u32) -> Poly {
        let mut acc = Poly::one();
        for _ in 0..n {
            acc = self.mul(&acc, a);
        }
        acc
    }

    /// `1 / a` when `a` is a single term free of coordinates, velocities, trigonometric
    /// functions and intermediates; `None` otherwise (check rules those out before we get here).
    pub fn recip(&mut self, a: &Poly) -> Option<Poly> {
        let [(m, c)] = a.terms.as_slice() else {
            return None;
        };
        // Any parameter-only atom (a field, π, the sine of a constant angle, a parameter-only
        // intermediate) is a number once per parameter set, and so may be divided by.
        if m.iter().any(|&(id, _)| !self.atoms[id as usize].is_parameter_only()) {
            return None;
        }
        let inv: Mono = m.iter().map(|&(id, e)| (id, -e)).collect();
        let r = c.checked_recip();
        let r = self.rat(r);
        Some(Poly::from_canonical(vec![(inv, r)]))
    }

    /// `1 / a` for any non-zero `a`: [`Sym::recip`] where that applies (a parameter-only
    /// monomial), otherwise a [`Atom::Reciprocal`] of `a` made an intermediate, so every use
    /// divides by the same computed value. `None` for zero.
    pub fn reciprocal(&mut self, a: &Poly) -> Option<Poly> {
        if a.is_zero() {
            return None;
        }
        if let Some(r) = self.recip(a) {
            return Some(r);
        }
        let v = self.make_var(a.clone());
        let [(m, c)] = v.terms.as_slice() else {
            unreachable!("make_var returns a single term");
        };
        let &[(base, 1)] = m.as_slice() else {
            // A single term that is not one atom (make_var keeps only atoms and numbers).
            unreachable!("make_var returns an atom times ±1");
        };
        let negative = c.is_negative();
        let id = self.intern(Atom::Reciprocal(base));
        let r = self.atom_poly(id);
        Some(if negative { self.neg(&r) } else { r })
    }

    /// Keeps a small polynomial as it is, and turns a larger one into a shared intermediate.
    pub fn share(&mut self, p: Poly) -> Poly {
        if p.len() <= self.inline_limit {
            return p;
        }
        self.make_var(p)
    }

    /// Always turns `p` into a shared intermediate (unless it is a single atom or a number).
    ///
    /// Intermediates are hash-consed up to sign: a polynomial equal to an existing intermediate,
    /// or to its negative, reuses it, so the same product met along two paths of the tree (or as
    /// `−(a b)` and `a b`) is defined and computed once.
    pub fn make_var(&mut self, p: Poly) -> Poly {
        if p.len() <= 1 && p.terms.first().is_none_or(|(m, c)| c.is_one() && m.len() <= 1) {
            return p;
        }
        let negative = p.terms[0].1.is_negative();
        let key = if negative { self.neg(&p) } else { p };
        let id = match self.var_index.get(&key) {
            Some(&id) => id,
            None => {
                let v = self.vars.len() as u32;
                self.vars.push(VarDef { def: key.clone(), atom: 0 });
                let id = self.intern(Atom::Var(v));
                self.vars[v as usize].atom = id;
                self.var_index.insert(key, id);
                id
            }
        };
        let var = self.atom_poly(id);
        if negative {
            self.neg(&var)
        } else {
            var
        }
    }

    /// The definition of an intermediate atom, if it is one.
    pub fn var_def(&self, id: AtomId) -> Option<&Poly> {
        match self.atoms[id as usize].atom {
            Atom::Var(v) => Some(&self.vars[v as usize].def),
            _ => None,
        }
    }

    /// `(sin a, cos a)` for an angle `a` affine in the coordinates (check guarantees this).
    /// Returns `None` if `a` is not affine in the coordinates.
    pub fn sin_cos(&mut self, a: &Poly) -> Option<(Poly, Poly)> {
        // Split a = constant part + Σ coordinate terms.
        let mut constant = Vec::new();
        let mut pi_multiple = Rational::ZERO;
        let mut coordinate_terms = Vec::new();
        for (m, c) in &a.terms {
            let coords: Vec<_> = m
                .iter()
                .filter(|&&(id, _)| {
                    self.atoms[id as usize].coord_deps != 0 || self.atoms[id as usize].vel_deps != 0
                })
                .copied()
                .collect();
            match coords.as_slice() {
                [] => {
                    let pi = self.index.get(&Atom::Pi).copied();
                    if pi.is_some_and(|pi| m.as_slice() == [(pi, 1)]) {
                        let s = pi_multiple.checked_add(*c);
                        pi_multiple = self.rat(s);
                    } else {
                        constant.push((m.clone(), *c));
                    }
                }
                [(id, 1)] if matches!(self.atoms[*id as usize].atom, Atom::Coord(_)) => {
                    let Atom::Coord(j) = self.atoms[*id as usize].atom else { unreachable!() };
                    let scale: Mono = m.iter().filter(|&&(x, _)| x != *id).copied().collect();
                    coordinate_terms.push((j, scale, *c));
                }
                _ => return None,
            }
        }
        let (mut s, mut co) = self.sin_cos_constant(pi_multiple, Poly::from_canonical(constant));
        for (coord, scale, c) in coordinate_terms {
            let (ts, tc) = self.trig_atoms(Angle::Coordinate { coord, coeff: c.abs(), scale });
            let ts = if c.is_negative() { self.neg(&ts) } else { ts };
            // sin(x + t) = sin x cos t + cos x sin t; cos(x + t) = cos x cos t − sin x sin t.
            let a1 = self.mul(&s, &tc);
            let a2 = self.mul(&co, &ts);
            let b1 = self.mul(&co, &tc);
            let b2 = self.mul(&s, &ts);
            s = self.add(&a1, &a2);
            co = self.sub(&b1, &b2);
        }
        Some((s, co))
    }

    fn sin_cos_constant(&mut self, pi_multiple: Rational, rest: Poly) -> (Poly, Poly) {
        // Exact values at multiples of π/2; otherwise π stays inside the constant angle.
        let twice = pi_multiple.checked_mul(Rational::int(2));
        let twice = self.rat(twice);
        let (mut s, mut c, rest) = if twice.is_integer() {
            let quarter = twice.numer().rem_euclid(4);
            let (s, c) = [(0, 1), (1, 0), (0, -1), (-1, 0)][quarter as usize];
            (Poly::constant(Rational::int(s)), Poly::constant(Rational::int(c)), rest)
        } else {
            let pi = self.pi();
            let p = self.scale(&pi, pi_multiple);
            let rest = self.add(&rest, &p);
            (Poly::zero(), Poly::one(), rest)
        };
        if !rest.is_zero() {
            let negative = rest.terms[0].1.is_negative();
            let angle = if negative { self.neg(&rest) } else { rest };
            let (ts, tc) = self.trig_atoms(Angle::Constant(angle));
            let ts = if negative { self.neg(&ts) } else { ts };
            let a1 = self.mul(&s, &tc);
            let a2 = self.mul(&c, &ts);
            let b1 = self.mul(&c, &tc);
            let b2 = self.mul(&s, &ts);
            s = self.add(&a1, &a2);
            c = self.sub(&b1, &b2);
        }
        (s, c)
    }

    fn trig_atoms(&mut self, angle: Angle) -> (Poly, Poly) {
        let s = self.intern(Atom::Sin(angle.clone()));
        let c = self.intern(Atom::Cos(angle));
        self.atoms[s as usize].partner = Some(c);
        self.atoms[c as usize].partner = Some(s);
        (self.atom_poly(s), self.atom_poly(c))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn r(n: i128) -> Rational {
        Rational::int(n)
    }

    #[test]
    fn pythagorean_identity_is_applied() {
        let mut s = Sym::new();
        let q = s.coord(0);
        let (sn, cs) = s.sin_cos(&q).unwrap();
        let s2 = s.mul(&sn, &sn);
        let c2 = s.mul(&cs, &cs);
        let sum = s.add(&s2, &c2);
        assert_eq!(sum, Poly::one());
        // cos⁴ − sin⁴ = cos² − sin² = 1 − 2 sin²
        let c4 = s.mul(&c2, &c2);
        let s4 = s.mul(&s2, &s2);
        let lhs = s.sub(&c4, &s4);
        let two_s2 = s.scale(&s2, r(2));
        let rhs = s.sub(&Poly::one(), &two_s2);
        assert_eq!(lhs, rhs);
    }

    #[test]
    fn angle_addition_and_pi_multiples() {
        let mut s = Sym::new();
        let q = s.coord(0);
        let pi = s.pi();
        let half_pi = s.scale(&pi, Rational::new(1, 2).unwrap());
        let shifted = s.add(&q, &half_pi);
        let (sn, cs) = s.sin_cos(&shifted).unwrap();
        let (s0, c0) = s.sin_cos(&q).unwrap();
        assert_eq!(sn, c0, "sin(q + π/2) = cos q");
        let neg_s0 = s.neg(&s0);
        assert_eq!(cs, neg_s0, "cos(q + π/2) = −sin q");
        // sin(−q) = −sin q
        let mq = s.neg(&q);
        let (sm, cm) = s.sin_cos(&mq).unwrap();
        assert_eq!(sm, neg_s0);
        assert_eq!(cm, c0);
    }

    #[test]
    fn nonlinear_angles_are_refused() {
        let mut s = Sym::new();
        let q = s.coord(0);
        let q2 = s.mul(&q, &q);
        assert!(s.sin_cos(&q2).is_none());
    }

    #[test]
    fn reciprocal_of_parameters() {
        let mut s = Sym::new();
        let a = s.param(0);
        let b = s.param(1);
        let ab = s.mul(&a, &b);
        let two_ab = s.scale(&ab, r(2));
        let inv = s.recip(&two_ab).unwrap();
        let one = s.mul(&inv, &two_ab);
        assert_eq!(one, Poly::one());
        let sum = s.add(&a, &b);
        assert!(s.recip(&sum).is_none());
    }

    #[test]
    fn share_keeps_small_and_names_large() {
        let mut s = Sym::with_limits(Limits { inline: 2, term_cap: usize::MAX });
        let a = s.param(0);
        let b = s.param(1);
        let c = s.param(2);
        let ab = s.add(&a, &b);
        assert_eq!(s.share(ab.clone()), ab);
        let abc = s.add(&ab, &c);
        let v = s.share(abc.clone());
        assert_eq!(v.len(), 1);
        assert_eq!(s.vars().len(), 1);
        assert_eq!(s.vars()[0].def, abc);
    }
}
