//! Stage 5b: one plan per generated function, between the derivation and the tokens.
//!
//! A [`FunctionPlan`] says what a generated function computes (its name and trait), how (the
//! [`Form`] chosen and either a straight-line [`Instr`] program with its [`Output`] layout, or a
//! [`Composition`] of other generated functions) and what it costs per call ([`OpCount`]). This
//! is the only place where candidate derivations are compared and operations counted: every
//! state-level product and sum is an instruction of the program, so the counts are the program's
//! own. `emit` renders plans and decides nothing.
//!
//! Each candidate is scheduled once, on a copy of the constants table; the winner's copy (the
//! table plus the slots the winner added) becomes the table. Constant slots are interned in
//! creation order, so the outcome, like the tokens, depends on the model only.

// Index loops spell out the subscripts (c_ijk, L_ki, M_jk); iterator chains over several
// parallel arrays would hide which index is which.
#![allow(clippy::needless_range_loop)]

use crate::dynamics::regressor::{LinearForm, Regressor};
use crate::dynamics::Derived;
use crate::schedule::{count_ops, ConstTable, Instr, Level, OpCount, Operand, Scheduler, Term};
use crate::sym::{Poly, Sym};

/// Which derivation a generated function's code comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Form {
    /// The expanded Lagrangian closed form (eqs. 3.48, 3.57–3.60, 3.58).
    Lagrangian,
    /// The symbolic composite-rigid-body recursion.
    CompositeRigidBody,
    /// The symbolic Newton–Euler recursion.
    NewtonEuler,

    /// The symbolic Christoffel-consistent recursion of Echeandia and Wensing (2021).
    CoriolisRecursion,
    /// The same recursion's per-node vectors, their products in a loop over the node pairs.
    CoriolisPairLoop,
    /// The same recursion from fewer symbolic per-node vectors, the dense rest in loops over
    /// the nodes, then the pair loop.
    CoriolisNodeLoop,
    /// Composite rigid bodies in ground coordinates, the products in a loop over the pairs.
    CompositeRigidBodyPairLoop,
    /// The same from the nodes' kinematics, the inertias in a loop over the nodes.
    CompositeRigidBodyNodeLoop,
    /// The symbolic articulated-body recursion (Featherstone 2008, §7.3).
    ArticulatedBody,
    /// A reduced function with S(q) substituted into the expanded closed forms.
    Expanded,
    /// Other generated functions combined numerically (`SᵀMS`, `C(q, e_i)`, …).
    Composed,
    /// The only derivation there is (no alternative was compared).
    Direct,
}

impl Form {
    /// How the rendered equations name it.
    pub fn describe(self) -> &'static str {
        match self {
            Form::Lagrangian => "Lagrangian closed form",
            Form::CompositeRigidBody => "composite-rigid-body recursion",
            Form::NewtonEuler => "Newton-Euler recursion",
            Form::CoriolisRecursion => "Christoffel-consistent recursion",
            Form::CoriolisPairLoop => "Christoffel-consistent recursion, pair loop",
            Form::CoriolisNodeLoop => "Christoffel-consistent recursion, node and pair loops",
            Form::CompositeRigidBodyPairLoop => "composite-rigid-body recursion, pair loop",
            Form::CompositeRigidBodyNodeLoop => {
                "composite-rigid-body recursion, node and pair loops"
            }
            Form::ArticulatedBody => "articulated-body recursion",
            Form::Expanded => "expanded closed form",
            Form::Composed => "composed from other generated functions",
            Form::Direct => "closed form",
        }
    }
}

/// The trait a generated function belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Trait {
    /// `wip_runtime::Mechanism`: the kinematic description.
    Mechanism,
    /// `wip_runtime::Model`.
    Model,
    /// `wip_runtime::Actuated`.
    Actuated,
    /// `wip_runtime::Constrained`.
    Constrained,
    /// `wip_runtime::Regressor`.
    Regressor,
    /// `wip_runtime::ReducedRegressor`.
    ReducedRegressor,
}

/// One elementary transform's argument in the program: value, non-zero gradient entries and the
/// convective term.
#[derive(Clone, Debug)]
pub struct FrameOutput {
    /// `a(q)`.
    pub value: Operand,
    /// `(j, ∂a/∂q_j)` for the non-zero entries.
    pub gradient: Vec<(usize, Operand)>,
    /// `q̇ᵀ ∇²a q̇`, if not zero.
    pub convective: Option<Operand>,
}

/// A linear form's coefficients as operands: per row `k` and standard parameter `p`, the
/// operands multiplying each acceleration and velocity, and the rest.
#[derive(Clone, Debug)]
pub struct FormOperands {
    /// `[k][p]`: `(j, coefficient of a_j)`.
    pub m: Vec<Vec<Vec<(usize, Operand)>>>,
    /// `[k][p]`: `(j, coefficient of v_j)`.
    pub c: Vec<Vec<Vec<(usize, Operand)>>>,
    /// `[k][p]`: the rest.
    pub g: Vec<Vec<Option<Operand>>>,
}

impl FormOperands {
    /// Operations of `Y[k][col] = Σ m a + Σ c v + g` over the chosen columns.
    fn assembly_ops(&self, columns: &[usize]) -> OpCount {
        let mut ops = OpCount::default();
        for k in 0..self.g.len() {
            for &p in columns {
                let terms =
                    self.m[k][p].len() + self.c[k][p].len() + usize::from(self.g[k][p].is_some());
                ops.mul += self.m[k][p].len() + self.c[k][p].len();
                ops.add += terms.saturating_sub(1);
            }
        }
        ops
    }
}

/// Which arrays a linear form reads as its accelerations and velocities.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FormInputs {
    /// `(q̈, q̇)`: the regressor Y.
    Acceleration,
    /// `(q̈_r, q̇_r)`: the Slotine–Li regressor Φ.
    Reference,
    /// `(ν̇, ν)`: the reduced regressor Ȳ.
    Independent,
}

/// Where a program's results go.
#[derive(Clone, Debug)]
pub enum Output {
    /// An `rows × cols` matrix with the listed entries, zero elsewhere.
    Matrix { rows: usize, cols: usize, entries: Vec<(usize, usize, Operand)> },
    /// A vector of `len` with the listed entries, zero elsewhere.
    Vector { len: usize, entries: Vec<(usize, Operand)> },
    /// One number.
    Scalar(Operand),
    /// `out[i][j][k]` for the listed `(i, j, k)` with `i ≤ j`, mirrored to `out[j][i][k]`.
    Christoffel { n: usize, entries: Vec<(usize, usize, usize, Operand)> },
    /// The frame arguments, in order.
    FrameArguments(Vec<FrameOutput>),
    /// A regressor `rows × columns.len()`: column `col` is standard parameter `columns[col]`.
    LinearForm { form: FormOperands, columns: Vec<usize>, inputs: FormInputs },
    /// The constants array.
    Constants(Vec<Operand>),
    /// M or C from per-node vectors (see `dynamics::coriolis::CoriolisPairs`): the listed
    /// `(vector, component, node, value)`, zero elsewhere, then `kernel`'s loop over the node
    /// pairs, node j's descendants being `j + 1 .. ends[j]`.
    /// The node kernels' node-frame inertia families (parameters only) are not stored by the
    /// program: with `constant_families: Some(first)` the kernel reads them from the constants,
    /// `kernel.vectors() - kernel.computed_vectors()` families of `6 · stored_nodes(n)` numbers
    /// from slot `first` on, component by component (see `plan::constant_families`).
    PairLoop {
        kernel: PairKernel,
        n: usize,
        entries: Vec<(usize, usize, usize, Operand)>,
        ends: Vec<usize>,
        constant_families: Option<usize>,
    },
    /// Each link's pseudo-inertia (row-major) and the gravity vector.
    Inertias { links: Vec<[Operand; 16]>, gravity: [Operand; 3] },
    /// A parameter vector: each entry `Σ P_p · c`, `(P_p, c)` operands.
    ParameterVector(Vec<Vec<(Operand, Operand)>>),
}

/// The loop that finishes a [`Output::PairLoop`]: a function of `wip_runtime::__private`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PairKernel {
    /// `coriolis_pairs`, of the five vectors `[S, Ṡ, F, I^C S, B^{Cᵀ} S]`.
    Coriolis,
    /// `mass_pairs`, of the two vectors `[S, I^C S]`.
    Mass,
    /// `coriolis_nodes`, of the seven vectors `[S, Ṡ, V, R₀₁, R₂p, Σ, (h, m)]`.
    CoriolisNodes,
    /// `mass_nodes`, of the five vectors `[S, R₀₁, R₂p, Σ, (h, m)]`.
    MassNodes,
}

impl PairKernel {
    /// How many nodes its families are stored for: padded with zeros to a multiple of four (the
    /// `f64` lanes of an AVX2 vector), so that the loops over the nodes and the pair products
    /// run whole vectors, with no node left to a scalar remainder
    /// (`wip_runtime::__private::coriolis_nodes`, `coriolis_pairs`).
    pub fn stored_nodes(self, n: usize) -> usize {
        n.div_ceil(4) * 4
    }

    /// How many vectors each node has.
    pub fn vectors(self) -> usize {
        match self {
            PairKernel::Coriolis => 5,
            PairKernel::CoriolisNodes => 7,
            PairKernel::Mass => 2,
            PairKernel::MassNodes => 5,
        }
    }

    /// How many of them the program computes: all but the node kernels' last two, the
    /// node-frame inertias `Σ` and `(h, m)`, which depend on the parameters only and are read
    /// from the constants (`plan::constant_families`).
    pub fn computed_vectors(self) -> usize {
        match self {
            PairKernel::CoriolisNodes | PairKernel::MassNodes => self.vectors() - 2,
            PairKernel::Coriolis | PairKernel::Mass => self.vectors(),
        }
    }
}

/// A generated function computed from other generated functions of the same model.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Composition {
    /// `c_ijk = C(q, e_i)_kj`: C is linear in q̇.
    ChristoffelFromCoriolis,
    /// `q̈ = M⁻¹ (τ − C q̇ − G)` by `M = Lᵀ D L` (Featherstone's LTDL): `fill[k]` lists the
    /// columns `i < k` of row k of L that can be non-zero, in decreasing order.
    ForwardDynamics { fill: Vec<Vec<usize>> },
    /// `M̄ = Sᵀ M S`.
    ReducedMassMatrix,
    /// `C̄ = Sᵀ (M Ṡ + C S)` at `q̇ = S ν`.
    ReducedCoriolisMatrix,
    /// `C̄ ν = Sᵀ (M Ṡ ν + C q̇)` at `q̇ = S ν`.
    ReducedCoriolisVector,
    /// `Ḡ = Sᵀ G`.
    ReducedGravity,
    /// `C̄ ν + Ḡ = Sᵀ (M Ṡ ν + C q̇ + G)` at `q̇ = S ν`.
    ReducedNonlinearEffects,
    /// `B̄ = Sᵀ B`.
    ReducedInputMatrix,
    /// `Φ = Y(q, 0, q̈_r) + ¼ [Y(q, q̇ + q̇_r, 0) − Y(q, q̇ − q̇_r, 0)]`.
    SlotineLiByPolarisation,
    /// `Y_b`: the listed columns of Y.
    BaseColumns(Vec<usize>),
}

/// A function's body.
#[derive(Clone, Debug)]
pub enum Body {
    /// Straight-line code, then the outputs.
    Program {
        /// The instructions.
        instrs: Vec<Instr>,
        /// Where the results go.
        output: Output,
        /// Velocity atoms from this index on are ν (reduced dynamics).
        independent_from: Option<usize>,
    },
    /// Other generated functions, combined numerically.
    Composed(Composition),
}

/// One generated function.
#[derive(Clone, Debug)]
pub struct FunctionPlan {
    /// Its trait.
    pub owner: Trait,
    /// Its name without the `_with` suffix, as `OPERATION_COUNTS` lists it.
    pub name: &'static str,
    /// The derivation it comes from.
    pub form: Form,
    /// Whether another form was compared with the chosen one.
    pub compared: bool,
    /// The code.
    pub body: Body,
    /// Operations per call.
    pub ops: OpCount,
}

/// Every generated function of a model, in emission order.
#[derive(Debug, Default)]
pub struct Plan {
    /// The functions; `constants` is last.
    pub functions: Vec<FunctionPlan>,
    /// Number of constant slots.
    pub constant_count: usize,
}

impl Plan {
    /// The function named `name`, if planned.
    pub fn get(&self, name: &str) -> Option<&FunctionPlan> {
        self.functions.iter().find(|f| f.name == name)
    }

    /// `(function, counts)` for `OPERATION_COUNTS` and the equations text: every per-call
    /// function, and `constants`, the once-per-parameter-set part.
    pub fn operation_counts(&self) -> Vec<(&'static str, OpCount)> {
        const PARAMETER_LEVEL: [&str; 4] = [
            "pseudo_inertias",
            "standard_parameters",
            "base_parameters",
            "reduced_base_parameters",
        ];
        self.functions
            .iter()
            .filter(|f| !PARAMETER_LEVEL.contains(&f.name))
            .map(|f| (f.name, f.ops))
            .collect()
    }

    /// One line per function: name, form, program length, counts; what the large models'
    /// snapshots show instead of their code.
    pub fn summary(&self) -> String {
        let mut out = format!("constants: {}\n", self.constant_count);
        for f in &self.functions {
            let body = match &f.body {
                Body::Program { instrs, .. } => format!("{} instructions", instrs.len()),
                Body::Composed(c) => format!("composed: {c:?}"),
            };
            let choice = if f.compared { "chosen by cost" } else { "only form" };
            out.push_str(&format!(
                "{} ({:?}): {}, {choice}, {body}; {} mul, {} add, {} div, {} sin_cos\n",
                f.name,
                f.owner,
                f.form.describe(),
                f.ops.mul,
                f.ops.add,
                f.ops.div,
                f.ops.trig
            ));
        }
        out
    }

    fn ops(&self, name: &str) -> OpCount {
        self.get(name).map_or_else(OpCount::default, |f| f.ops)
    }

    fn push(&mut self, f: FunctionPlan) {
        self.functions.push(f);
    }
}

/// What a pair loop's row costs beyond its products, in [`OpCount::cost`]'s units: the vector
/// loop's set-up and its remainder. Calibrated on interleaved A/Bs of the Pinocchio comparison
/// binary (10 rounds, `-C target-cpu=native`): the 10-link chain's C took 1.09–1.14 of the
/// straight-line form's time in the pair loop, the 20- and 30-link chains' 0.81–0.88, the
/// 30-link M 0.84; with 40 per row the plan keeps the straight-line C up to 11 links of such a
/// chain and loops from 12, and loops M from about 25.
const LOOP_OVERHEAD: usize = 40;

/// What each of the node kernels' two loops over the nodes costs beyond its operations: its
/// set-up and its tail. Calibrated on an interleaved A/B of the Pinocchio comparison binary (16
/// rounds, `-C target-cpu=native`) of the first node form of C against the forms chosen before:
/// at figures of merit 2402 against 2408 (the PUMA 560's six nodes) the node loops took 1.07 of
/// the recursion's time, at 2683 against 2874 (the 6-link chain) 0.98, at 4954 against 5972 (10
/// links) 0.90, and 0.57 and 0.50 for the 20- and 30-link chains. With 150 per loop the PUMA 560
/// keeps the recursion; the 6-link chain takes the loops since they also do its inertias'
/// congruences, and they took 0.95 of the recursion's time, then 0.89 of that once the families
/// were padded to whole vectors.
const NODE_LOOP_SETUP: usize = 150;

/// A candidate program: instructions, outputs, counts, and the constants table it leaves.
struct Candidate {
    form: Form,
    instrs: Vec<Instr>,
    output: Output,
    ops: OpCount,
    /// The part of `ops` done in a loop over arrays the compiler vectorises.
    looped: OpCount,
    /// The rows of that loop (one per node), each with its set-up and remainder.
    loop_rows: usize,
    /// Further fixed costs of the loops (their set-up), in [`OpCount::cost`]'s units.
    loop_setup: usize,
    consts: ConstTable,
    independent_from: Option<usize>,
}

impl Candidate {
    /// The figure of merit [`choose`] compares: [`OpCount::cost`], with the operations of a
    /// vectorised loop at half price, for the two `f64` lanes of SSE2, the least an x86-64 or
    /// AArch64 target has, plus [`LOOP_OVERHEAD`] for each of its rows and the node loops' set-up
    /// ([`NODE_LOOP_SETUP`]).
    fn cost(&self) -> usize {
        self.ops.cost() - self.looped.cost()
            + self.looped.cost().div_ceil(2)
            + LOOP_OVERHEAD * self.loop_rows
            + self.loop_setup
    }

    fn into_plan(
        self,
        owner: Trait,
        name: &'static str,
        compared: bool,
    ) -> (FunctionPlan, ConstTable) {
        (
            FunctionPlan {
                owner,
                name,
                form: self.form,
                compared,
                body: Body::Program {
                    instrs: self.instrs,
                    output: self.output,
                    independent_from: self.independent_from,
                },
                ops: self.ops,
            },
            self.consts,
        )
    }
}

/// Schedules a state-level program with `build` on a copy of `consts`.
fn candidate(
    sym: &Sym,
    consts: &ConstTable,
    form: Form,
    independent_from: Option<usize>,
    build: impl FnOnce(&mut Scheduler<'_>) -> Output,
) -> Candidate {
    let mut table = consts.clone();
    let (instrs, output) = {
        let mut s = Scheduler::new(sym, Level::State, &mut table);
        if let Some(n) = independent_from {
            s = s.with_independent_velocities(n);
        }
        let output = build(&mut s);
        (s.instrs, output)
    };
    let ops = count_ops(&instrs);
    Candidate {
        form,
        instrs,
        output,
        ops,
        looped: OpCount::default(),
        loop_rows: 0,
        loop_setup: 0,
        consts: table,
        independent_from,
    }
}

/// Keeps the cheapest candidate (the first among equals), as `name`, and its constants table.
fn choose(
    plan: &mut Plan,
    consts: &mut ConstTable,
    owner: Trait,
    name: &'static str,
    candidates: Vec<Candidate>,
) {
    let compared = candidates.len() > 1;
    let mut best: Option<Candidate> = None;
    for c in candidates {
        if best.as_ref().is_none_or(|b| c.cost() < b.cost()) {
            best = Some(c);
        }
    }
    let Some(best) = best else { return };
    let (f, table) = best.into_plan(owner, name, compared);
    *consts = table;
    plan.push(f);
}

fn matrix(s: &mut Scheduler<'_>, entries: &[Vec<Poly>], cols: usize) -> Output {
    let mut out = Vec::new();
    for (i, row) in entries.iter().enumerate() {
        for (j, p) in row.iter().enumerate() {
            if !p.is_zero() {
                out.push((i, j, s.value(p)));
            }
        }
    }
    Output::Matrix { rows: entries.len(), cols, entries: out }
}

/// The pairs `(j, k)`, `j ≤ k < ends[j]`, a pair loop visits: the n on the diagonal and the
/// others.
fn pair_counts(ends: &[usize]) -> (usize, usize) {
    let off: usize = ends.iter().enumerate().map(|(j, &e)| e - j - 1).sum();
    (ends.len(), off)
}

/// The per-node vectors of a pair form, scheduled into `s`.
fn pair_vectors(
    s: &mut Scheduler<'_>,
    kernel: PairKernel,
    vectors: &[Vec<[Poly; 6]>],
    ends: &[usize],
) -> Output {
    let mut entries = Vec::new();
    for (v, family) in vectors.iter().enumerate() {
        for (node, vector) in family.iter().enumerate() {
            for (c, p) in vector.iter().enumerate() {
                if !p.is_zero() {
                    entries.push((v, c, node, s.value(p)));
                }
            }
        }
    }
    Output::PairLoop {
        kernel,
        n: ends.len(),
        entries,
        ends: ends.to_vec(),
        constant_families: None,
    }
}

/// M or C from per-node kinematics and node-frame inertias (`dynamics::coriolis::CoriolisNodes`,
/// `MassNodes`): the vectors scheduled into the program, the loops over the nodes and the pairs
/// counted as `wip_runtime::__private::coriolis_nodes` and `mass_nodes` are written.
fn node_loop_candidate(
    sym: &Sym,
    consts: &ConstTable,
    kernel: PairKernel,
    vectors: &[Vec<[Poly; 6]>],
    ends: &[usize],
) -> Candidate {
    use crate::dynamics::coriolis::{CORIOLIS_NODE_OPS, MASS_NODE_OPS};
    let form = match kernel {
        PairKernel::MassNodes => Form::CompositeRigidBodyNodeLoop,
        _ => Form::CoriolisNodeLoop,
    };
    let mut c = candidate(sym, consts, form, None, |s| pair_vectors(s, kernel, vectors, ends));
    let (diagonal, off) = pair_counts(ends);
    // Per pair j < k of C three dense six-term dot products (C_jk, and C_kj's two), one on the
    // diagonal; one per pair of M.
    let ((mul, add), per_pair) = match kernel {
        PairKernel::MassNodes => (MASS_NODE_OPS, 1),
        _ => (CORIOLIS_NODE_OPS, 3),
    };
    c.looped = OpCount {
        mul: 6 * diagonal + 6 * per_pair * off + mul * diagonal,
        add: 5 * diagonal + (6 * per_pair - 1) * off + add * diagonal,
        div: 0,
        trig: 0,
    };
    c.loop_rows = diagonal;
    c.loop_setup = 2 * NODE_LOOP_SETUP;
    c.ops += c.looped;
    c
}

/// A symmetric matrix: each entry of the upper triangle computed once, written to both.
fn symmetric(s: &mut Scheduler<'_>, m: &[Vec<Poly>]) -> Output {
    let n = m.len();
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
    Output::Matrix { rows: n, cols: n, entries }
}

/// `Σ_t parts[t]` as a vector, every part in one program.
fn vector_sum(s: &mut Scheduler<'_>, parts: &[&[Poly]]) -> Output {
    let len = parts.first().map_or(0, |p| p.len());
    let mut terms: Vec<Vec<Operand>> = vec![Vec::new(); len];
    for part in parts {
        for (k, p) in part.iter().enumerate() {
            if !p.is_zero() {
                terms[k].push(s.value(p));
            }
        }
    }
    let entries = terms
        .into_iter()
        .enumerate()
        .filter(|(_, t)| !t.is_empty())
        .map(|(k, t)| (k, s.sum(t.into_iter().map(Term::plus).collect())))
        .collect();
    Output::Vector { len, entries }
}

/// The Christoffel symbols `c_ijk`, `i ≤ j`, scheduled into `s`.
fn christoffel_symbols(
    s: &mut Scheduler<'_>,
    c: &[Vec<Vec<Poly>>],
) -> Vec<(usize, usize, usize, Operand)> {
    let n = c.len();
    let mut out = Vec::new();
    for i in 0..n {
        for j in i..n {
            for k in 0..n {
                if !c[i][j][k].is_zero() {
                    out.push((i, j, k, s.value(&c[i][j][k])));
                }
            }
        }
    }
    out
}

/// `(C q̇)_k = Σ_{i≤j} c_ijk w_ij` with `w_ij = (2 − δ_ij) q̇_i q̇_j`, plus `extra[k]`.
fn christoffel_vector(s: &mut Scheduler<'_>, c: &[Vec<Vec<Poly>>], extra: &[Poly]) -> Output {
    let n = c.len();
    let symbols = christoffel_symbols(s, c);
    let mut weights: Vec<Vec<Option<Operand>>> = vec![vec![None; n]; n];
    let mut terms: Vec<Vec<Term>> = vec![Vec::new(); n];
    for &(i, j, k, op) in &symbols {
        let w = match weights[i][j] {
            Some(w) => w,
            None => {
                let w = if i == j {
                    s.mul(Operand::Qd(i), Operand::Qd(i))
                } else {
                    let twice = s.sum(vec![Term::plus(Operand::Qd(i)), Term::plus(Operand::Qd(i))]);
                    s.mul(twice, Operand::Qd(j))
                };
                weights[i][j] = Some(w);
                w
            }
        };
        terms[k].push(Term::product(op, w));
    }
    for (k, p) in extra.iter().enumerate() {
        if !p.is_zero() {
            let v = s.value(p);
            terms[k].push(Term::plus(v));
        }
    }
    let entries = terms
        .into_iter()
        .enumerate()
        .filter(|(_, t)| !t.is_empty())
        .map(|(k, t)| (k, s.sum(t)))
        .collect();
    Output::Vector { len: n, entries }
}

/// `C_kj = Σ_i c_ijk q̇_i` from the symbols.
fn christoffel_matrix(s: &mut Scheduler<'_>, c: &[Vec<Vec<Poly>>]) -> Output {
    let n = c.len();
    let symbols = christoffel_symbols(s, c);
    let mut terms: Vec<Vec<Vec<Term>>> = vec![vec![Vec::new(); n]; n];
    for &(i, j, k, op) in &symbols {
        terms[k][j].push(Term::product(op, Operand::Qd(i)));
        if i != j {
            terms[k][i].push(Term::product(op, Operand::Qd(j)));
        }
    }
    let mut entries = Vec::new();
    for (k, row) in terms.into_iter().enumerate() {
        for (j, t) in row.into_iter().enumerate() {
            if !t.is_empty() {
                entries.push((k, j, s.sum(t)));
            }
        }
    }
    Output::Matrix { rows: n, cols: n, entries }
}

/// Multiplications and additions of a dense `r × inner` by `inner × c` product.
fn dense_product(r: usize, inner: usize, c: usize) -> OpCount {
    OpCount { mul: r * inner * c, add: r * inner.saturating_sub(1) * c, div: 0, trig: 0 }
}

fn sum_ops(parts: &[OpCount]) -> OpCount {
    let mut total = OpCount::default();
    for &p in parts {
        total += p;
    }
    total
}

/// Plans every generated function of a derived model.
pub fn plan(d: &Derived) -> Plan {
    let mut plan = Plan::default();
    let mut consts = ConstTable::default();
    let sym = &d.sym;
    let n = d.n;
    let lag = d.lagrangian.as_ref();
    let rec = &d.recursive;

    // M(q): eq. 3.48 expanded, or composite rigid bodies.
    let mut candidates = Vec::new();
    if let Some(l) = lag {
        candidates.push(candidate(sym, &consts, Form::Lagrangian, None, |s| {
            symmetric(s, &l.mass_matrix)
        }));
    }
    candidates.push(candidate(sym, &consts, Form::CompositeRigidBody, None, |s| {
        symmetric(s, &rec.mass_matrix)
    }));
    if let Some(pairs) = &rec.mass_pairs {
        let mut c = candidate(sym, &consts, Form::CompositeRigidBodyPairLoop, None, |s| {
            pair_vectors(s, PairKernel::Mass, &pairs.vectors, &pairs.ends)
        });
        // One dense six-term dot product per pair j ≤ k.
        let (diagonal, off) = pair_counts(&pairs.ends);
        let pairs = diagonal + off;
        c.looped = OpCount { mul: 6 * pairs, add: 5 * pairs, div: 0, trig: 0 };
        c.loop_rows = diagonal;
        c.ops += c.looped;
        candidates.push(c);
    }
    if let Some(nodes) = &rec.mass_nodes {
        candidates.push(node_loop_candidate(
            sym,
            &consts,
            PairKernel::MassNodes,
            &nodes.vectors,
            &nodes.ends,
        ));
    }
    choose(&mut plan, &mut consts, Trait::Model, "mass_matrix", candidates);

    // C q̇ + G: Christoffel symbols plus ∂P/∂q, or Newton–Euler.
    let mut candidates = Vec::new();
    if let Some(l) = lag {
        candidates.push(candidate(sym, &consts, Form::Lagrangian, None, |s| {
            christoffel_vector(s, &l.christoffel, &d.gravity)
        }));
    }
    candidates.push(candidate(sym, &consts, Form::NewtonEuler, None, |s| {
        vector_sum(s, &[&rec.nonlinear_effects])
    }));
    choose(&mut plan, &mut consts, Trait::Model, "nonlinear_effects", candidates);

    // C(q, q̇): from the Christoffel symbols (eq. 3.60), or the Christoffel-consistent recursion.
    let mut candidates = Vec::new();
    if let Some(l) = lag {
        candidates.push(candidate(sym, &consts, Form::Lagrangian, None, |s| {
            christoffel_matrix(s, &l.christoffel)
        }));
    }
    candidates.push(candidate(sym, &consts, Form::CoriolisRecursion, None, |s| {
        matrix(s, &rec.coriolis_matrix, n)
    }));
    if let Some(pairs) = &rec.coriolis_pairs {
        let mut c = candidate(sym, &consts, Form::CoriolisPairLoop, None, |s| {
            pair_vectors(s, PairKernel::Coriolis, &pairs.vectors, &pairs.ends)
        });
        // Per pair j < k three dense six-term dot products (C_jk, and C_kj's two), one on
        // the diagonal.
        let (diagonal, off) = pair_counts(&pairs.ends);
        c.looped =
            OpCount { mul: 6 * diagonal + 18 * off, add: 5 * diagonal + 17 * off, div: 0, trig: 0 };
        c.loop_rows = diagonal;
        c.ops += c.looped;
        candidates.push(c);
    }
    if let Some(nodes) = &rec.coriolis_nodes {
        candidates.push(node_loop_candidate(
            sym,
            &consts,
            PairKernel::CoriolisNodes,
            &nodes.vectors,
            &nodes.ends,
        ));
    }
    choose(&mut plan, &mut consts, Trait::Model, "coriolis_matrix", candidates);

    // C q̇: the Christoffel symbols weighted, or Newton–Euler without gravity.
    let mut candidates = Vec::new();
    if let Some(l) = lag {
        candidates.push(candidate(sym, &consts, Form::Lagrangian, None, |s| {
            christoffel_vector(s, &l.christoffel, &[])
        }));
    }
    candidates.push(candidate(sym, &consts, Form::NewtonEuler, None, |s| {
        vector_sum(s, &[&rec.coriolis_vector])
    }));
    choose(&mut plan, &mut consts, Trait::Model, "coriolis_vector", candidates);

    // G(q): ∂P/∂q (eq. 3.58), or Newton–Euler at rest.
    let candidates = vec![
        candidate(sym, &consts, Form::Lagrangian, None, |s| vector_sum(s, &[&d.gravity])),
        candidate(sym, &consts, Form::NewtonEuler, None, |s| vector_sum(s, &[&rec.gravity])),
    ];
    choose(&mut plan, &mut consts, Trait::Model, "gravity", candidates);

    // Christoffel symbols: expanded (eq. 3.57), or C(q, e_i) for each i (C is linear in q̇).
    let composed_cost = {
        let c = plan.ops("coriolis_matrix");
        OpCount { mul: c.mul * n, add: c.add * n, div: c.div * n, trig: c.trig * n }
    };
    let expanded = lag.map(|l| {
        candidate(sym, &consts, Form::Lagrangian, None, |s| {
            let entries = christoffel_symbols(s, &l.christoffel);
            Output::Christoffel { n, entries }
        })
    });
    match expanded {
        Some(e) if e.ops.cost() <= composed_cost.cost() => {
            let (f, table) = e.into_plan(Trait::Model, "christoffel", true);
            consts = table;
            plan.push(f);
        }
        e => plan.push(FunctionPlan {
            owner: Trait::Model,
            name: "christoffel",
            form: Form::Composed,
            compared: e.is_some(),
            body: Body::Composed(Composition::ChristoffelFromCoriolis),
            ops: composed_cost,
        }),
    }

    plan_forward_dynamics(&mut plan, &mut consts, d);

    let c = candidate(sym, &consts, Form::Direct, None, |s| {
        Output::Scalar(s.value(&d.potential_energy))
    });
    choose(&mut plan, &mut consts, Trait::Model, "potential_energy", vec![c]);

    let c = candidate(sym, &consts, Form::Direct, None, |s| {
        let items = d
            .frame_arguments
            .iter()
            .map(|fa| FrameOutput {
                value: s.value(&fa.value),
                gradient: fa
                    .gradient
                    .iter()
                    .enumerate()
                    .filter(|(_, g)| !g.is_zero())
                    .map(|(j, g)| (j, s.value(g)))
                    .collect(),
                convective: (!fa.convective.is_zero()).then(|| s.value(&fa.convective)),
            })
            .collect();
        Output::FrameArguments(items)
    });
    choose(&mut plan, &mut consts, Trait::Model, "frame_arguments", vec![c]);

    plan_constrained(&mut plan, &mut consts, d);
    let mut pconsts = ConstTable::default();
    if let Some(r) = &d.regressor {
        plan_regressor(&mut plan, &mut consts, &mut pconsts, d, r);
    }

    // Parameter level: the inertias and gravity vector, then the constants, last, because every
    // state-level program above may have added slots.
    {
        let mut s = Scheduler::new(sym, Level::Parameter, &mut pconsts);
        let links = d
            .pseudo_inertias
            .iter()
            .map(|j| {
                let v: Vec<Operand> = j.iter().flatten().map(|p| s.value(p)).collect();
                <[Operand; 16]>::try_from(v).expect("4 × 4 entries")
            })
            .collect();
        let gravity = [
            s.value(&d.gravity_vector[0]),
            s.value(&d.gravity_vector[1]),
            s.value(&d.gravity_vector[2]),
        ];
        let instrs = std::mem::take(&mut s.instrs);
        let ops = count_ops(&instrs);
        plan.push(FunctionPlan {
            owner: Trait::Mechanism,
            name: "pseudo_inertias",
            form: Form::Direct,
            compared: false,
            body: Body::Program {
                instrs,
                output: Output::Inertias { links, gravity },
                independent_from: None,
            },
            ops,
        });
    }
    let mut s = Scheduler::new(sym, Level::Parameter, &mut pconsts);
    let mut slots: Vec<Operand> = consts.polys().iter().map(|p| s.value(p)).collect();
    let blocks = constant_families(&mut plan, slots.len());
    let copies: Vec<Operand> = blocks
        .into_iter()
        .map(|op| match op {
            Operand::Const(i) => slots[i],
            other => other,
        })
        .collect();
    slots.extend(copies);
    plan.constant_count = slots.len();
    let instrs = std::mem::take(&mut s.instrs);
    let ops = count_ops(&instrs);
    plan.push(FunctionPlan {
        owner: Trait::Model,
        name: "constants",
        form: Form::Direct,
        compared: false,
        body: Body::Program { instrs, output: Output::Constants(slots), independent_from: None },
        ops,
    });
    plan
}

/// Moves the node kernels' node-frame inertia families into the constants: for each node-loop
/// M or C, the block of its families `Σ` and `(h, m)` as the kernel reads them (family by
/// family, component by component, node by node, zero padded to the stored nodes), appended
/// after the table's `first` slots, once for all the functions whose blocks are equal (M's and
/// C's are). Returns the blocks' entries, each a slot of the table or a literal; each function's
/// output records where its block starts.
///
/// The families depend on the parameters only, so `prepare` computes them once; built on every
/// call they were a load and a store per number (`6 · 2 · 32` stores for a 30-link chain, a
/// quarter of its M's program).
fn constant_families(plan: &mut Plan, first: usize) -> Vec<Operand> {
    let zero = Operand::Lit(crate::sym::Rational::ZERO);
    let mut blocks: Vec<Operand> = Vec::new();
    let mut starts: Vec<(Vec<Operand>, usize)> = Vec::new();
    for f in &mut plan.functions {
        let Body::Program {
            output: Output::PairLoop { kernel, n, entries, constant_families, .. },
            ..
        } = &mut f.body
        else {
            continue;
        };
        let computed = kernel.computed_vectors();
        let stored = kernel.stored_nodes(*n);
        let families = kernel.vectors() - computed;
        if families == 0 {
            continue;
        }
        let mut block = vec![zero; families * 6 * stored];
        let mut parameters_only = true;
        for &(v, c, node, op) in entries.iter().filter(|e| e.0 >= computed) {
            parameters_only &= matches!(op, Operand::Const(_) | Operand::Lit(_));
            block[((v - computed) * 6 + c) * stored + node] = op;
        }
        // (The node forms are planned only for parameter-level inertias; a function whose
        // families are not keeps them in its program.)
        if !parameters_only {
            continue;
        }
        let start = match starts.iter().find(|(b, _)| *b == block) {
            Some(&(_, start)) => start,
            None => {
                let start = first + blocks.len();
                blocks.extend(block.iter().copied());
                starts.push((block, start));
                start
            }
        };
        *constant_families = Some(start);
    }
    blocks
}

/// The sparse factorization `M = Lᵀ D L` of the planned M: for each row k the columns of its
/// non-zeros left of the diagonal, fill included, and the operation count of the forward
/// dynamics composed of the planned M, C q̇ + G and the factorization.
///
/// Eliminating coordinate k (from the last to the first) subtracts `M_ik M_kj / M_kk` from every
/// pair `i, j < k` of row k's non-zeros, which may fill entries that were zero; the fill is
/// worked out here on M's pattern, so the emitted factorization touches exactly the entries that
/// can be non-zero. For a kinematic tree numbered parents first, row k's non-zeros are k's
/// ancestors and there is no fill (Featherstone 2008, §6.5): the cost is Σ_k d_k (d_k + 3) / 2
/// multiply-adds for depths d_k, against n³/6 for a dense factorization.
pub fn sparse_factorization(plan: &Plan, n: usize) -> (Vec<Vec<usize>>, OpCount) {
    let mut pattern = vec![vec![false; n]; n];
    match plan.get("mass_matrix") {
        Some(FunctionPlan {
            body: Body::Program { output: Output::Matrix { entries, .. }, .. },
            ..
        }) => {
            for &(i, j, _) in entries {
                pattern[i.max(j)][i.min(j)] = true;
            }
        }
        // The pair loop writes every ancestor pair.
        Some(FunctionPlan {
            body: Body::Program { output: Output::PairLoop { ends, .. }, .. },
            ..
        }) => {
            for (j, &end) in ends.iter().enumerate() {
                for row in &mut pattern[j..end] {
                    row[j] = true;
                }
            }
        }
        _ => {}
    }
    let mut fill: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut ops = sum_ops(&[plan.ops("mass_matrix"), plan.ops("nonlinear_effects")]);
    ops.add += n;
    for k in (0..n).rev() {
        let row: Vec<usize> = (0..k).rev().filter(|&i| pattern[k][i]).collect();
        ops.div += 1;
        ops.mul += row.len();
        for (a, &i) in row.iter().enumerate() {
            for &j in &row[a..] {
                pattern[i][j] = true;
                ops.mul += 1;
                ops.add += 1;
            }
        }
        // The two triangular solves and the diagonal scaling.
        ops.mul += 2 * row.len() + 1;
        ops.add += 2 * row.len();
        fill[k] = row;
    }
    (fill, ops)
}

/// Forward dynamics: the sparse factorization of [`sparse_factorization`] after the planned M
/// and C q̇ + G, or, where the joints are the coordinates, the articulated-body recursion
/// ([`crate::dynamics::articulated`]), O(n) for any tree; the cheaper of the two. The
/// factorization wins for short chains, whose whole M costs less than the recursion's 6×6
/// articulated inertias and reciprocals.
fn plan_forward_dynamics(plan: &mut Plan, consts: &mut ConstTable, d: &Derived) {
    let n = d.n;
    let (fill, ops) = sparse_factorization(plan, n);
    // The factorization's every step reads two entries of M (or of the right-hand side) and
    // writes one, in memory, where a program's values live in registers and locals: counted as
    // three additions a step for the comparison (not in the reported counts). Without it the
    // PUMA 560 and the 6-link chain kept the factorization, which measured 0.31 and 0.54 of
    // Pinocchio's ABA where the recursion measured 0.24 and 0.29 (`scripts/pinocchio/run.sh`).
    let memory = {
        let steps = ops.mul - plan.ops("mass_matrix").mul - plan.ops("nonlinear_effects").mul;
        OpCount { add: 3 * steps, ..OpCount::default() }
    };
    let articulated = d.recursive.forward_dynamics.as_ref().map(|qdd| {
        // τ_j is the velocity atom n + j: read as `ν[j]`, which the emitter binds to τ.
        candidate(&d.sym, consts, Form::ArticulatedBody, Some(n), |s| vector_sum(s, &[qdd]))
    });
    match articulated {
        Some(c) if c.ops.cost() < ops.cost() + memory.cost() => {
            let (f, table) = c.into_plan(Trait::Model, "forward_dynamics", true);
            *consts = table;
            plan.push(f);
        }
        c => plan.push(FunctionPlan {
            owner: Trait::Model,
            name: "forward_dynamics",
            form: Form::Composed,
            compared: c.is_some(),
            body: Body::Composed(Composition::ForwardDynamics { fill }),
            ops,
        }),
    }
}

/// `impl Actuated` and `impl Constrained`: B, A, S, Ṡ and the reduced dynamics, each reduced
/// function the cheaper of its expanded form and the composition of the unreduced ones.
fn plan_constrained(plan: &mut Plan, consts: &mut ConstTable, d: &Derived) {
    let sym = &d.sym;
    let n = d.n;
    let inputs = d.input_matrix.first().map_or(0, Vec::len);
    if inputs == 0 && d.constrained.is_none() {
        return;
    }
    let c = candidate(sym, consts, Form::Direct, None, |s| matrix(s, &d.input_matrix, inputs));
    choose(plan, consts, Trait::Actuated, "input_matrix", vec![c]);
    let Some(c) = &d.constrained else { return };
    let k = c.null_space.first().map_or(0, Vec::len);
    for (name, entries, cols) in [
        ("constraint_matrix", &c.constraint_matrix, n),
        ("null_space_basis", &c.null_space, k),
        ("null_space_basis_rate", &c.null_space_rate, k),
    ] {
        let cand = candidate(sym, consts, Form::Direct, None, |s| matrix(s, entries, cols));
        choose(plan, consts, Trait::Constrained, name, vec![cand]);
    }
    if !c.positions.is_empty() {
        let residual: Vec<Vec<Poly>> =
            c.positions.iter().map(|p| vec![p.residual.clone()]).collect();
        let gradient: Vec<Vec<Poly>> = c.positions.iter().map(|p| p.gradient.clone()).collect();
        for (name, entries, cols) in
            [("position_residual", &residual, 1), ("position_jacobian", &gradient, n)]
        {
            let cand = candidate(sym, consts, Form::Direct, None, |s| matrix(s, entries, cols));
            choose(plan, consts, Trait::Constrained, name, vec![cand]);
        }
    }
    if let Some(det) = &c.singular_where {
        let entries = vec![vec![det.clone()]];
        let cand = candidate(sym, consts, Form::Direct, None, |s| matrix(s, &entries, 1));
        choose(plan, consts, Trait::Constrained, "null_space_determinant", vec![cand]);
    }
    let s_ops = plan.ops("null_space_basis");
    let sd_ops = plan.ops("null_space_basis_rate");
    let m_ops = plan.ops("mass_matrix");
    let sv = dense_product(n, k, 1); // S ν
    let composed = |name: &str| -> OpCount {
        match name {
            "reduced_mass_matrix" => {
                sum_ops(&[s_ops, m_ops, dense_product(n, n, k), dense_product(k, n, k)])
            }
            "reduced_coriolis_matrix" => sum_ops(&[
                s_ops,
                sd_ops,
                m_ops,
                plan.ops("coriolis_matrix"),
                sv,
                dense_product(n, n, k),
                dense_product(n, n, k),
                OpCount { add: n * k, ..OpCount::default() },
                dense_product(k, n, k),
            ]),
            "reduced_coriolis_vector" | "reduced_nonlinear_effects" => sum_ops(&[
                s_ops,
                sd_ops,
                m_ops,
                plan.ops(if name == "reduced_coriolis_vector" {
                    "coriolis_vector"
                } else {
                    "nonlinear_effects"
                }),
                sv,
                sv,
                dense_product(n, n, 1),
                OpCount { add: n, ..OpCount::default() },
                dense_product(k, n, 1),
            ]),
            "reduced_gravity" => sum_ops(&[s_ops, plan.ops("gravity"), dense_product(k, n, 1)]),
            _ => sum_ops(&[s_ops, plan.ops("input_matrix"), dense_product(k, n, inputs)]),
        }
    };
    let reduced_functions = [
        ("reduced_mass_matrix", Composition::ReducedMassMatrix),
        ("reduced_coriolis_matrix", Composition::ReducedCoriolisMatrix),
        ("reduced_coriolis_vector", Composition::ReducedCoriolisVector),
        ("reduced_gravity", Composition::ReducedGravity),
        ("reduced_nonlinear_effects", Composition::ReducedNonlinearEffects),
        ("reduced_input_matrix", Composition::ReducedInputMatrix),
    ];
    let costs: Vec<OpCount> = reduced_functions.iter().map(|(name, _)| composed(name)).collect();
    for ((name, composition), cost) in reduced_functions.into_iter().zip(costs) {
        // The expanded form, where S was substituted into the closed forms.
        let expanded = match &composition {
            Composition::ReducedInputMatrix if inputs > 0 => {
                Some(candidate(sym, consts, Form::Expanded, None, |s| {
                    matrix(s, &c.reduced_input_matrix, inputs)
                }))
            }
            Composition::ReducedInputMatrix => None,
            other => c.reduced.as_ref().map(|r| {
                let reads_nu =
                    !matches!(other, Composition::ReducedMassMatrix | Composition::ReducedGravity);
                candidate(sym, consts, Form::Expanded, reads_nu.then_some(n), |s| match other {
                    Composition::ReducedMassMatrix => matrix(s, &r.mass_matrix, k),
                    Composition::ReducedCoriolisMatrix => matrix(s, &r.coriolis_matrix, k),
                    Composition::ReducedCoriolisVector => vector_sum(s, &[&r.coriolis_vector]),
                    Composition::ReducedGravity => vector_sum(s, &[&r.gravity]),
                    _ => vector_sum(s, &[&r.coriolis_vector, &r.gravity]),
                })
            }),
        };
        match expanded {
            Some(e) if e.ops.cost() <= cost.cost() => {
                let (f, table) = e.into_plan(Trait::Constrained, name, true);
                *consts = table;
                plan.push(f);
            }
            e => plan.push(FunctionPlan {
                owner: Trait::Constrained,
                name,
                form: Form::Composed,
                compared: e.is_some(),
                body: Body::Composed(composition),
                ops: cost,
            }),
        }
    }
}

fn form_operands(s: &mut Scheduler<'_>, f: &LinearForm) -> FormOperands {
    let rows = f.g.len();
    let np = f.g.first().map_or(0, Vec::len);
    let mut ops = FormOperands {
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

/// `(P_p, c)` operands of each parameter combination, at the parameter level.
fn parameter_vector(
    s: &mut Scheduler<'_>,
    r: &Regressor,
    combinations: &[Vec<(usize, Poly)>],
) -> Vec<Vec<(Operand, Operand)>> {
    let mut p_ops: Vec<Option<Operand>> = vec![None; r.standard.len()];
    combinations
        .iter()
        .map(|b| {
            b.iter()
                .map(|(p, c)| {
                    let pop = *p_ops[*p].get_or_insert_with(|| s.value(&r.standard[*p]));
                    (pop, s.value(c))
                })
                .collect()
        })
        .collect()
}

/// `impl Regressor` (and `ReducedRegressor`): Y's program once, Φ and Y_b from it.
fn plan_regressor(
    plan: &mut Plan,
    consts: &mut ConstTable,
    pconsts: &mut ConstTable,
    d: &Derived,
    r: &Regressor,
) {
    let sym = &d.sym;
    let n = d.n;
    let y = &r.full;
    let np = r.standard.len();
    let all: Vec<usize> = (0..np).collect();
    let reps: Vec<usize> = y.base.iter().map(|b| b.columns[0].0).collect();
    match &r.recursive {
        None => {
            let c = candidate(sym, consts, Form::Lagrangian, None, |s| Output::LinearForm {
                form: form_operands(s, y),
                columns: all.clone(),
                inputs: FormInputs::Acceleration,
            });
            let (mut f, table) = c.into_plan(Trait::Regressor, "regressor", false);
            *consts = table;
            let Body::Program { instrs, output: Output::LinearForm { form, .. }, .. } = &f.body
            else {
                unreachable!("a linear form was planned")
            };
            let program_ops = count_ops(instrs);
            f.ops = sum_ops(&[program_ops, form.assembly_ops(&all)]);
            let phi = FunctionPlan {
                name: "slotine_li_regressor",
                body: Body::Program {
                    instrs: instrs.clone(),
                    output: Output::LinearForm {
                        form: form.clone(),
                        columns: all.clone(),
                        inputs: FormInputs::Reference,
                    },
                    independent_from: None,
                },
                ..f.clone()
            };
            let yb = FunctionPlan {
                name: "base_regressor",
                ops: sum_ops(&[program_ops, form.assembly_ops(&reps)]),
                body: Body::Program {
                    instrs: instrs.clone(),
                    output: Output::LinearForm {
                        form: form.clone(),
                        columns: reps.clone(),
                        inputs: FormInputs::Acceleration,
                    },
                    independent_from: None,
                },
                ..f.clone()
            };
            plan.push(f);
            plan.push(phi);
            plan.push(yb);
        }
        Some(columns) => {
            // q̈ is read through the independent-velocity slot.
            let c = candidate(sym, consts, Form::NewtonEuler, Some(n), |s| {
                let mut entries = Vec::new();
                for (p, col) in columns.iter().enumerate() {
                    for (k, e) in col.iter().enumerate() {
                        if !e.is_zero() {
                            entries.push((k, p, s.value(e)));
                        }
                    }
                }
                Output::Matrix { rows: n, cols: np, entries }
            });
            let (f, table) = c.into_plan(Trait::Regressor, "regressor", false);
            *consts = table;
            let y_ops = f.ops;
            plan.push(f);
            plan.push(FunctionPlan {
                owner: Trait::Regressor,
                name: "slotine_li_regressor",
                form: Form::Composed,
                compared: false,
                body: Body::Composed(Composition::SlotineLiByPolarisation),
                ops: sum_ops(&[
                    y_ops,
                    y_ops,
                    y_ops,
                    OpCount { mul: n * np, add: 2 * n * np, ..OpCount::default() },
                ]),
            });
            plan.push(FunctionPlan {
                owner: Trait::Regressor,
                name: "base_regressor",
                form: Form::Composed,
                compared: false,
                body: Body::Composed(Composition::BaseColumns(reps.clone())),
                ops: y_ops,
            });
        }
    }
    let singles: Vec<Vec<(usize, Poly)>> = (0..np).map(|p| vec![(p, Poly::one())]).collect();
    let bases: Vec<Vec<(usize, Poly)>> = y.base.iter().map(|b| b.columns.clone()).collect();
    for (name, combinations) in [("standard_parameters", singles), ("base_parameters", bases)] {
        let mut s = Scheduler::new(sym, Level::Parameter, pconsts);
        let v = parameter_vector(&mut s, r, &combinations);
        let instrs = std::mem::take(&mut s.instrs);
        let ops = count_ops(&instrs);
        plan.push(FunctionPlan {
            owner: Trait::Regressor,
            name,
            form: Form::Direct,
            compared: false,
            body: Body::Program {
                instrs,
                output: Output::ParameterVector(v),
                independent_from: None,
            },
            ops,
        });
    }
    let Some(yr) = &r.reduced else { return };
    let c = candidate(sym, consts, Form::Lagrangian, Some(n), |s| Output::LinearForm {
        form: form_operands(s, yr),
        columns: all.clone(),
        inputs: FormInputs::Independent,
    });
    let (mut f, table) = c.into_plan(Trait::ReducedRegressor, "reduced_regressor", false);
    *consts = table;
    let Body::Program { instrs, output: Output::LinearForm { form, .. }, .. } = &f.body else {
        unreachable!("a linear form was planned")
    };
    let program_ops = count_ops(instrs);
    let reduced_reps: Vec<usize> = yr.base.iter().map(|b| b.columns[0].0).collect();
    f.ops = sum_ops(&[program_ops, form.assembly_ops(&all)]);
    let yrb = FunctionPlan {
        name: "reduced_base_regressor",
        ops: sum_ops(&[program_ops, form.assembly_ops(&reduced_reps)]),
        body: Body::Program {
            instrs: instrs.clone(),
            output: Output::LinearForm {
                form: form.clone(),
                columns: reduced_reps,
                inputs: FormInputs::Independent,
            },
            independent_from: Some(n),
        },
        ..f.clone()
    };
    plan.push(f);
    plan.push(yrb);
    let reduced_bases: Vec<Vec<(usize, Poly)>> =
        yr.base.iter().map(|b| b.columns.clone()).collect();
    let mut s = Scheduler::new(sym, Level::Parameter, pconsts);
    let v = parameter_vector(&mut s, r, &reduced_bases);
    let instrs = std::mem::take(&mut s.instrs);
    let ops = count_ops(&instrs);
    plan.push(FunctionPlan {
        owner: Trait::ReducedRegressor,
        name: "reduced_base_parameters",
        form: Form::Direct,
        compared: false,
        body: Body::Program { instrs, output: Output::ParameterVector(v), independent_from: None },
        ops,
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A plan holding only `mass_matrix`, with the given output.
    fn plan_with_mass_matrix(output: Output) -> Plan {
        let function = FunctionPlan {
            owner: Trait::Model,
            name: "mass_matrix",
            form: Form::CompositeRigidBodyPairLoop,
            compared: true,
            body: Body::Program { instrs: Vec::new(), output, independent_from: None },
            ops: OpCount::default(),
        };
        Plan { functions: vec![function], constant_count: 0 }
    }

    /// The factorization's pattern from a pair-loop M is the ancestor pairs it writes: for the
    /// tree 0 → {1 → 2, 3}, row 2 holds 1 and 0, row 3 holds 0 only (not 1 or 2, which are
    /// not its ancestors and do not fill in), the same as from the explicit entries.
    #[test]
    fn pair_loop_mass_matrix_gives_the_tree_pattern() {
        let pairs = Output::PairLoop {
            kernel: PairKernel::Mass,
            n: 4,
            entries: Vec::new(),
            ends: vec![4, 3, 3, 4],
            constant_families: None,
        };
        let (fill, _) = sparse_factorization(&plan_with_mass_matrix(pairs), 4);
        assert_eq!(fill, vec![vec![], vec![0], vec![1, 0], vec![0]]);
        let one = Operand::Lit(crate::sym::Rational::ONE);
        let mut entries = Vec::new();
        for (j, k) in [(0, 0), (1, 1), (2, 2), (3, 3), (0, 1), (0, 2), (1, 2), (0, 3)] {
            entries.push((j, k, one));
            entries.push((k, j, one));
        }
        let explicit = Output::Matrix { rows: 4, cols: 4, entries };
        let (fill_explicit, _) = sparse_factorization(&plan_with_mass_matrix(explicit), 4);
        assert_eq!(fill, fill_explicit);
    }
}
