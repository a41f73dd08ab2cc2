//! Stage 5: turning polynomials into straight-line instructions.
//!
//! Two levels. The *parameter level* computes, once per parameter set, every coefficient that
//! depends on parameters only (products of masses and lengths, trigonometric functions of
//! constant angles); these are the model's constants. The *state level* computes one generated
//! function per call: each polynomial is grouped by its state-dependent monomial,
//! `Σ_m K_m · m(q, q̇)`, each coefficient `K_m` is a slot of the constants (or a literal), each
//! `sin`/`cos` pair is computed once with `sin_cos`, and each monomial is built once from a
//! shorter one already computed (its prefix), so shared products are shared.
//!
//! Every map here is used for look-ups only; instructions come out in creation order, so the same
//! model always gives the same program.

use std::collections::{BTreeMap, HashMap};

use crate::sym::{Angle, Atom, AtomId, Mono, Poly, Rational, Sym};

/// A value an instruction reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Operand {
    /// A numeric literal.
    Lit(Rational),
    /// `k[i]`, a slot of the constants.
    Const(usize),
    /// A local computed by an earlier instruction.
    Local(usize),
    /// `q[j]`.
    Q(usize),
    /// `q̇[j]`.
    Qd(usize),
    /// `ν[k]`, an independent velocity of a constrained model.
    Nu(usize),
    /// A struct field, converted to the scalar type (parameter level only).
    Param(usize),
    /// π.
    Pi,
}

/// One term `coeff · factor` of a sum; `factor` is `None` for a bare coefficient.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Term {
    /// `true` to subtract the term.
    pub negative: bool,
    /// The coefficient (a literal or a constant slot); `None` means one.
    pub coeff: Option<Operand>,
    /// The monomial; `None` means one.
    pub factor: Option<Operand>,
}

impl Term {
    /// `+x`.
    pub fn plus(x: Operand) -> Term {
        Term { negative: false, coeff: None, factor: Some(x) }
    }

    /// `+a · b`.
    pub fn product(a: Operand, b: Operand) -> Term {
        Term { negative: false, coeff: Some(a), factor: Some(b) }
    }
}

/// One straight-line instruction; each defines locals that later instructions read.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Instr {
    /// `let dst = a * b;`
    Mul {
        /// Destination local.
        dst: usize,
        /// Left factor.
        a: Operand,
        /// Right factor.
        b: Operand,
    },
    /// `let dst = 1 / a;`
    Recip {
        /// Destination local.
        dst: usize,
        /// Operand.
        a: Operand,
    },
    /// `let (sin, cos) = arg.sin_cos();`
    SinCos {
        /// Local receiving the sine.
        sin: usize,
        /// Local receiving the cosine.
        cos: usize,
        /// The angle.
        arg: Operand,
    },
    /// `let dst = ± c · m ± …;`
    Sum {
        /// Destination local.
        dst: usize,
        /// The terms, at least two (or one with a coefficient).
        terms: Vec<Term>,
    },
}

/// The parameter-only coefficients the state-level programs refer to, by slot.
#[derive(Clone, Debug, Default)]
pub struct ConstTable {
    polys: Vec<Poly>,
    index: HashMap<Poly, usize>,
}

impl ConstTable {
    /// The slot holding `p`, creating it if needed.
    pub fn intern(&mut self, p: Poly) -> usize {
        if let Some(&i) = self.index.get(&p) {
            return i;
        }
        let i = self.polys.len();
        self.polys.push(p.clone());
        self.index.insert(p, i);
        i
    }

    /// The coefficient polynomials, by slot.
    pub fn polys(&self) -> &[Poly] {
        &self.polys
    }

    /// Number of slots.
    pub fn len(&self) -> usize {
        self.polys.len()
    }

    /// `true` when there are no slots.
    pub fn is_empty(&self) -> bool {
        self.polys.is_empty()
    }
}

/// Which quantities a program may read directly.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Level {
    /// Fields and π; produces constants.
    Parameter,
    /// Constants, q and q̇; one per generated function.
    State,
}

/// Builds one straight-line program.
pub struct Scheduler<'a> {
    sym: &'a Sym,
    level: Level,
    consts: &'a mut ConstTable,
    /// The instructions, in order.
    pub instrs: Vec<Instr>,
    atoms: HashMap<AtomId, Operand>,
    recips: HashMap<AtomId, Operand>,
    monos: HashMap<Mono, Operand>,
    locals: usize,
    /// Velocity atoms from this index on are independent velocities ν (reduced dynamics).
    n_coords: usize,
}

/// Counts of arithmetic operations in a program.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OpCount {
    /// Multiplications (a literal ±1 coefficient costs none).
    pub mul: usize,
    /// Additions and subtractions.
    pub add: usize,
    /// Divisions.
    pub div: usize,
    /// `sin_cos` calls (each one sine and one cosine of the same angle).
    pub trig: usize,
}

impl OpCount {
    /// A single figure of merit for choosing between two programs for the same function:
    /// a division costs about four multiplications and a `sin_cos` about twenty on current
    /// CPUs; additions and multiplications count alike.
    pub fn cost(&self) -> usize {
        self.mul + self.add + 4 * self.div + 20 * self.trig
    }
}

impl core::ops::AddAssign for OpCount {
    fn add_assign(&mut self, o: OpCount) {
        self.mul += o.mul;
        self.add += o.add;
        self.div += o.div;
        self.trig += o.trig;
    }
}

impl<'a> Scheduler<'a> {
    /// A new, empty program at `level`.
    pub fn new(sym: &'a Sym, level: Level, consts: &'a mut ConstTable) -> Scheduler<'a> {
        Scheduler {
            sym,
            level,
            consts,
            instrs: Vec::new(),
            atoms: HashMap::new(),
            recips: HashMap::new(),
            monos: HashMap::new(),
            locals: 0,
            n_coords: usize::MAX,
        }
    }

    /// Reads velocity atoms with index ≥ `n` as the independent velocities `ν[j − n]`.
    pub fn with_independent_velocities(mut self, n: usize) -> Self {
        self.n_coords = n;
        self
    }

    /// Number of locals defined so far.
    pub fn local_count(&self) -> usize {
        self.locals
    }

    fn fresh(&mut self) -> usize {
        self.locals += 1;
        self.locals - 1
    }

    /// An operand holding the value of `p`, emitting what it needs.
    pub fn value(&mut self, p: &Poly) -> Operand {
        if let Some(r) = p.as_constant() {
            return Operand::Lit(r);
        }
        let terms = match self.level {
            Level::Parameter => p
                .terms()
                .iter()
                .map(|(m, c)| (Some(m.clone()), Coefficient::Lit(*c)))
                .collect::<Vec<_>>(),
            Level::State => self.group_by_state(p),
        };
        let mut out = Vec::with_capacity(terms.len());
        for (m, coeff) in terms {
            let factor = match m {
                Some(m) if !m.is_empty() => Some(self.mono(&m)),
                _ => None,
            };
            let (negative, coeff) = match coeff {
                Coefficient::Lit(r) if r.abs().is_one() => (r.is_negative(), None),
                Coefficient::Lit(r) => (r.is_negative(), Some(Operand::Lit(r.abs()))),
                Coefficient::Slot { negated, slot } => (negated, Some(Operand::Const(slot))),
            };
            let (coeff, factor) = match (coeff, factor) {
                (None, None) => (Some(Operand::Lit(Rational::ONE)), None),
                other => other,
            };
            out.push(Term { negative, coeff, factor });
        }
        if let [Term { negative: false, coeff, factor }] = out.as_slice() {
            match (coeff, factor) {
                (None, Some(f)) => return *f,
                (Some(c), None) => return *c,
                _ => {}
            }
        }
        let dst = self.fresh();
        self.instrs.push(Instr::Sum { dst, terms: out });
        Operand::Local(dst)
    }

    /// `a · b` as a new local.
    pub fn mul(&mut self, a: Operand, b: Operand) -> Operand {
        let dst = self.fresh();
        self.instrs.push(Instr::Mul { dst, a, b });
        Operand::Local(dst)
    }

    /// `Σ terms`: the single operand itself for one plain term, else a new local.
    pub fn sum(&mut self, terms: Vec<Term>) -> Operand {
        if let [Term { negative: false, coeff: None, factor: Some(x) }] = terms.as_slice() {
            return *x;
        }
        let dst = self.fresh();
        self.instrs.push(Instr::Sum { dst, terms });
        Operand::Local(dst)
    }

    /// Splits each term into a parameter-only part and a state part and groups by the latter;
    /// each group's coefficient becomes a constant slot (sign pulled out) or a literal.
    fn group_by_state(&mut self, p: &Poly) -> Vec<(Option<Mono>, Coefficient)> {
        let mut groups: BTreeMap<Mono, Vec<(Mono, Rational)>> = BTreeMap::new();
        for (m, c) in p.terms() {
            let (params, state): (Mono, Mono) =
                m.iter().partition(|&&(a, _)| self.sym.atom(a).is_parameter_only());
            groups.entry(state).or_default().push((params, *c));
        }
        let mut out = Vec::with_capacity(groups.len());
        for (state, k) in groups {
            let coeff = if let [(pm, c)] = k.as_slice() {
                if pm.is_empty() {
                    Coefficient::Lit(*c)
                } else {
                    self.slot(k)
                }
            } else {
                self.slot(k)
            };
            out.push((Some(state), coeff));
        }
        out
    }

    fn slot(&mut self, terms: Vec<(Mono, Rational)>) -> Coefficient {
        let negative = terms[0].1.is_negative();
        let mut sym_terms = terms;
        if negative {
            for (_, c) in &mut sym_terms {
                *c = Rational::new(-c.numer(), c.denom()).unwrap_or(*c);
            }
        }
        let poly = Poly::from_reduced_terms(sym_terms);
        Coefficient::Slot { negated: negative, slot: self.consts.intern(poly) }
    }

    fn mono(&mut self, m: &Mono) -> Operand {
        if let Some(&op) = self.monos.get(m) {
            return op;
        }
        let op = match m.as_slice() {
            [(a, 1)] => self.atom(*a),
            [(a, -1)] => self.recip(*a),
            _ => {
                let mut prefix = m.clone();
                let (a, e) = *prefix.last().expect("non-empty monomial");
                let factor = if e > 0 { self.atom(a) } else { self.recip(a) };
                let last = prefix.len() - 1;
                let next = if e > 0 { e - 1 } else { e + 1 };
                if next == 0 {
                    prefix.pop();
                } else {
                    prefix[last].1 = next;
                }
                let base = self.mono(&prefix);
                let dst = self.fresh();
                self.instrs.push(Instr::Mul { dst, a: base, b: factor });
                Operand::Local(dst)
            }
        };
        self.monos.insert(m.clone(), op);
        op
    }

    fn recip(&mut self, a: AtomId) -> Operand {
        if let Some(&op) = self.recips.get(&a) {
            return op;
        }
        let base = self.atom(a);
        let dst = self.fresh();
        self.instrs.push(Instr::Recip { dst, a: base });
        self.recips.insert(a, Operand::Local(dst));
        Operand::Local(dst)
    }

    fn atom(&mut self, a: AtomId) -> Operand {
        if let Some(&op) = self.atoms.get(&a) {
            return op;
        }
        let info = self.sym.atom(a);
        let op = match &info.atom {
            Atom::Param(i) => Operand::Param(*i),
            Atom::Pi => Operand::Pi,
            Atom::Coord(j) => Operand::Q(*j),
            Atom::Vel(j) if *j >= self.n_coords => Operand::Nu(*j - self.n_coords),
            Atom::Vel(j) => Operand::Qd(*j),
            Atom::Var(v) => {
                let def = self.sym.vars()[*v as usize].def.clone();
                self.value(&def)
            }
            Atom::Reciprocal(b) => {
                let b = *b;
                let base = self.atom(b);
                let dst = self.fresh();
                self.instrs.push(Instr::Recip { dst, a: base });
                Operand::Local(dst)
            }
            Atom::Sin(angle) | Atom::Cos(angle) => {
                let arg = match angle {
                    Angle::Coordinate { coord, coeff, scale } => {
                        let k = Poly::from_reduced_terms(vec![(scale.clone(), *coeff)]);
                        let k = self.value_of_parameter_poly(&k);
                        if k == Operand::Lit(Rational::ONE) {
                            Operand::Q(*coord)
                        } else {
                            let dst = self.fresh();
                            self.instrs.push(Instr::Mul { dst, a: k, b: Operand::Q(*coord) });
                            Operand::Local(dst)
                        }
                    }
                    Angle::Constant(p) => self.value(p),
                };
                let (sin, cos) = (self.fresh(), self.fresh());
                self.instrs.push(Instr::SinCos { sin, cos, arg });
                let (sin_atom, cos_atom) = match info.atom {
                    Atom::Sin(_) => (a, info.partner.expect("partner")),
                    _ => (info.partner.expect("partner"), a),
                };
                self.atoms.insert(sin_atom, Operand::Local(sin));
                self.atoms.insert(cos_atom, Operand::Local(cos));
                if sin_atom == a {
                    Operand::Local(sin)
                } else {
                    Operand::Local(cos)
                }
            }
        };
        self.atoms.insert(a, op);
        op
    }

    /// A parameter-only polynomial used inside a state-level program (a scale inside an angle):
    /// a constant slot at state level, computed directly at parameter level.
    fn value_of_parameter_poly(&mut self, p: &Poly) -> Operand {
        if let Some(r) = p.as_constant() {
            return Operand::Lit(r);
        }
        match self.level {
            Level::Parameter => self.value(p),
            Level::State => Operand::Const(self.consts.intern(p.clone())),
        }
    }

    /// Operation counts of the instructions emitted so far.
    pub fn op_count(&self) -> OpCount {
        count_ops(&self.instrs)
    }
}

/// Operation counts of a program.
pub fn count_ops(instrs: &[Instr]) -> OpCount {
    let mut n = OpCount::default();
    for i in instrs {
        match i {
            Instr::Mul { .. } => n.mul += 1,
            Instr::Recip { .. } => n.div += 1,
            Instr::SinCos { .. } => n.trig += 1,
            Instr::Sum { terms, .. } => {
                n.add += terms.len().saturating_sub(1);
                n.mul += terms.iter().filter(|t| t.coeff.is_some() && t.factor.is_some()).count();
            }
        }
    }
    n
}

/// A term's coefficient in a state-level program: a literal, or a parameter-only value computed
/// once in the constants program.
enum Coefficient {
    Lit(Rational),
    /// Constant slot `slot`, subtracted when `negated` (slots are interned up to sign).
    Slot {
        negated: bool,
        slot: usize,
    },
}
