//! Stage 4: the dynamics, derived symbolically as the chapter defines them.
//!
//! One module per quantity: link kinematics (T_i^0 and ∂T_i^0/∂q_j), pseudo-inertias (3.46),
//! the mass matrix (3.48), Christoffel symbols and C (3.57, 3.60), potential energy and G (3.49,
//! 3.58). Works on a checked [`Model`] only.

// Index loops here spell out the chapter's subscripts (m_jk, c_ijk, R_ab); iterator chains over
// three parallel arrays would hide which index is which.
#![allow(clippy::needless_range_loop)]

pub mod articulated;
pub mod christoffel;
pub mod constraints;
pub mod coriolis;
pub mod gravity;
pub mod inertia;
pub mod inputs;
pub mod kinematics;
pub mod lower;
pub mod mass_matrix;
pub mod recursive;
pub mod regressor;

use crate::dynamics::lower::LowerExpr;
use crate::model::Model;
use crate::sym::{Limits, Poly, Sym};

/// The expanded Lagrangian forms: O(n³) Christoffel symbols, the best code for short chains
/// (sin² + cos² = 1 applies across whole entries), out of reach for long ones.
#[derive(Debug)]
pub struct Lagrangian {
    /// `M(q)`, full n×n (both triangles hold the same polynomial).
    pub mass_matrix: Vec<Vec<Poly>>,
    /// `c[i][j][k] = c_ijk` (eq. 3.57), symmetric in i, j.
    pub christoffel: Vec<Vec<Vec<Poly>>>,
    /// `C[k][j] = Σ_i c_ijk q̇_i` (eq. 3.60).
    pub coriolis_matrix: Vec<Vec<Poly>>,
    /// `(C q̇)_k = Σ_ij c_ijk q̇_i q̇_j`.
    pub coriolis_vector: Vec<Poly>,
}

/// One elementary transform's argument with the derivatives the numerical reference needs.
#[derive(Clone, Debug)]
pub struct FrameArgument {
    /// `a(q)`.
    pub value: Poly,
    /// `∂a/∂q_j`, one per coordinate.
    pub gradient: Vec<Poly>,
    /// `q̇ᵀ ∇²a q̇`.
    pub convective: Poly,
}

/// Everything derived for one model; all polynomials live in `sym`.
#[derive(Debug)]
pub struct Derived {
    /// The symbolic context holding atoms and intermediates.
    pub sym: Sym,
    /// Number of coordinates.
    pub n: usize,
    /// The Lagrangian closed forms (eqs. 3.48, 3.57, 3.60), derived for models of up to
    /// [`LAGRANGIAN_MAX_JOINTS`] joints; larger models use the recursive forms only.
    pub lagrangian: Option<Lagrangian>,
    /// `G_k = ∂P/∂q_k`.
    pub gravity: Vec<Poly>,
    /// `P(q)`.
    pub potential_energy: Poly,
    /// Every elementary transform's argument, links in order.
    pub frame_arguments: Vec<FrameArgument>,
    /// Each link's pseudo-inertia J_i (row-major).
    pub pseudo_inertias: Vec<[[Poly; 4]; 4]>,
    /// The gravity vector.
    pub gravity_vector: [Poly; 3],
    /// B(q), n × number of inputs (rows empty when there are no inputs).
    pub input_matrix: Vec<Vec<Poly>>,
    /// A(q), S(q), the classification and the reduced dynamics, when there are constraints.
    pub constrained: Option<constraints::ConstrainedDynamics>,
    /// The linear-in-parameters form: expanded within [`REGRESSOR_TERM_BUDGET`], or from the
    /// Newton–Euler recursion (see [`REGRESSOR_EXPANDED_M_TERMS`]).
    pub regressor: Option<regressor::Regressor>,
    /// M and C q̇ + G by the symbolic composite-rigid-body and Newton–Euler recursions, every
    /// intermediate shared; the emitter keeps whichever form is cheaper.
    pub recursive: recursive::Recursive,
}

/// Largest regressor (terms over all coefficients) that is emitted; long fully symbolic chains
/// exceed it, and their dynamics are then not offered in linear-in-parameters form.
pub const REGRESSOR_TERM_BUDGET: usize = 20_000;

/// Largest expanded mass matrix (terms over all entries) whose regressor is derived in the
/// expanded Lagrangian form; beyond it (the PUMA 560: 1244 terms) the Newton–Euler form is used.
pub const REGRESSOR_EXPANDED_M_TERMS: usize = 600;

fn internal(what: &str) -> constraints::ConstraintError {
    constraints::ConstraintError {
        span: proc_macro2::Span::call_site(),
        message: format!("internal error in wip-derive: {what}; please report this model"),
    }
}

/// Models with more joints (state-dependent elementary transforms) than this are derived in the
/// recursive forms only: their Lagrangian closed forms (n³ Christoffel symbols, each a sum over
/// the chain) cost more to derive, to compile and to run than the recursions, whose code grows
/// as n².
pub const LAGRANGIAN_MAX_JOINTS: usize = 8;

/// Inline limit of the first attempt: intermediates up to this many terms are expanded, so small
/// models come out fully expanded and simplified (sin² + cos² = 1 applies across every product).
pub const EXPANDED_INLINE_LIMIT: usize = 8;

/// The expanded (Lagrangian) derivation's limits: small quantities inline, no term cap.
const EXPANDED: Limits = Limits { inline: EXPANDED_INLINE_LIMIT, term_cap: usize::MAX };

/// Every step its own intermediate: the recursions' limits, linear in a chain's length.
const STEPWISE: Limits = Limits { inline: 1, term_cap: usize::MAX };

/// If the first attempt's mass matrix (upper triangle) has more terms than this, the model is
/// derived again with every non-trivial intermediate shared (inline limit 1): full expansion of a
/// long spatial chain grows much faster than its structured form.
pub const EXPANSION_TERM_BUDGET: usize = 1500;

/// Derives M, C, G and the rest for a checked model, choosing how much to expand (see
/// [`EXPANSION_TERM_BUDGET`]). Deterministic: the choice depends on term counts only.
///
/// # Errors
/// A constraint problem the user must fix (dependent rows, a bad choice of velocities, a given
/// S(q) that is not a null space), or an internal error (a broken invariant, a rational overflow).
pub fn derive(model: &Model) -> Result<Derived, constraints::ConstraintError> {
    // The probe expands as the Lagrangian derivation would, to measure M's size; joint counting
    // does not depend on the limits.
    let mut probe = Sym::with_limits(EXPANDED);
    let joints = probe_joints(&mut probe, model)?;
    if joints > LAGRANGIAN_MAX_JOINTS {
        return derive_in(model, Sym::with_limits(STEPWISE), false);
    }
    let n = model.coordinates.len();
    let (pseudo_inertias, kin) = inertias_and_kinematics(&mut probe, model)?;
    let m = mass_matrix::mass_matrix(&mut probe, &kin, &pseudo_inertias, n);
    let size: usize = (0..n).map(|j| (j..n).map(|k| m[j][k].len()).sum::<usize>()).sum();
    derive_with(
        model,
        Sym::with_limits(if size > EXPANSION_TERM_BUDGET { STEPWISE } else { EXPANDED }),
    )
}

/// Number of joints: elementary transforms whose argument depends on q.
fn probe_joints(sym: &mut Sym, model: &Model) -> Result<usize, constraints::ConstraintError> {
    let mut joints = 0;
    for link in &model.links {
        for e in &link.frame {
            let a = sym
                .lower_expr(&e.argument)
                .ok_or_else(|| internal("a frame broke a checked invariant"))?;
            if sym.deps_of(&a).0 != 0 {
                joints += 1;
            }
        }
    }
    Ok(joints)
}

/// A link's 4×4 pseudo-inertia, row-major.
pub(crate) type PseudoInertia = [[Poly; 4]; 4];

/// Every link's pseudo-inertia J_i and the kinematics T_i^0, ∂T_i^0/∂q.
fn inertias_and_kinematics(
    sym: &mut Sym,
    model: &Model,
) -> Result<(Vec<PseudoInertia>, kinematics::Kinematics), constraints::ConstraintError> {
    let pseudo_inertias = model
        .links
        .iter()
        .map(|l| inertia::pseudo_inertia(sym, &l.inertia))
        .collect::<Option<Vec<_>>>()
        .ok_or_else(|| internal("an inertia broke a checked invariant"))?;
    let kin = kinematics::Kinematics::build(sym, model)
        .ok_or_else(|| internal("a frame broke a checked invariant"))?;
    Ok((pseudo_inertias, kin))
}

/// As [`derive()`], with a caller-configured symbolic context (e.g. another inline limit).
///
/// # Errors
/// As [`derive()`].
pub fn derive_with(model: &Model, sym: Sym) -> Result<Derived, constraints::ConstraintError> {
    derive_in(model, sym, true)
}

/// As [`derive_with`]; the Lagrangian closed forms only if `lagrangian`.
fn derive_in(
    model: &Model,
    mut sym: Sym,
    lagrangian: bool,
) -> Result<Derived, constraints::ConstraintError> {
    let n = model.coordinates.len();
    let (pseudo_inertias, kin) = inertias_and_kinematics(&mut sym, model)?;
    let lagrangian = lagrangian.then(|| {
        let mass_matrix = mass_matrix::mass_matrix(&mut sym, &kin, &pseudo_inertias, n);
        let christoffel = christoffel::christoffel_symbols(&mut sym, &mass_matrix);
        let coriolis_matrix = christoffel::coriolis_matrix(&mut sym, &christoffel);
        let coriolis_vector = christoffel::coriolis_vector(&mut sym, &christoffel);
        Lagrangian { mass_matrix, christoffel, coriolis_matrix, coriolis_vector }
    });
    let gravity_vector = [
        sym.lower_expr(&model.gravity[0]).ok_or_else(|| internal("gravity broke an invariant"))?,
        sym.lower_expr(&model.gravity[1]).ok_or_else(|| internal("gravity broke an invariant"))?,
        sym.lower_expr(&model.gravity[2]).ok_or_else(|| internal("gravity broke an invariant"))?,
    ];
    let potential_energy =
        gravity::potential_energy(&mut sym, &kin, &pseudo_inertias, &gravity_vector);
    let gravity: Vec<Poly> = (0..n).map(|k| sym.diff(&potential_energy, k)).collect();
    let frame_arguments = kin.frame_arguments(&mut sym, n);
    let input_matrix = inputs::input_matrix(&mut sym, model, &kin)?;
    let constrained = constraints::derive_constraints(
        &mut sym,
        model,
        &kin,
        lagrangian.as_ref().map(|l| (&l.mass_matrix[..], &l.coriolis_matrix[..])),
        &gravity,
        &input_matrix,
    )?;
    // Each recursion step is kept as its own intermediates (inline limit 1): that is what makes
    // the recursion linear in the chain's length instead of expanding into the Lagrangian form.
    let stepwise = Limits { inline: 1, ..sym.limits() };
    let recursive = sym.scoped(stepwise, |sym| {
        recursive::recursive(
            sym,
            model,
            &kin,
            &frame_arguments,
            &pseudo_inertias,
            &gravity_vector,
            n,
        )
    });
    let link_names: Vec<String> = model.links.iter().map(|l| l.name.to_string()).collect();
    // Small models (and every constrained one, which needs the reduced form) get the regressor
    // in the expanded Lagrangian form; the rest, whose expanded Christoffel symbols would be
    // tens of thousands of terms, and those the expanded form turns out too large for, get it
    // from the Newton–Euler recursion.
    let m_terms: usize = lagrangian
        .as_ref()
        .map_or(usize::MAX, |l| l.mass_matrix.iter().flatten().map(Poly::len).sum());
    // A URDF's numbers are symbols to the algebra: products of them never merge into one
    // coefficient, so its expanded regressor is many times the recursion's size (UR5: 18 670
    // multiplications against the recursion's ~2 000); an unconstrained one takes the recursion.
    let numeric = model.parameters.iter().any(|p| p.folded.is_some());
    let expanded = lagrangian.is_some()
        && sym.limits().inline > 1
        && (constrained.is_some() || (m_terms <= REGRESSOR_EXPANDED_M_TERMS && !numeric));
    let mut regressor = if expanded {
        regressor::regressor(
            &mut sym,
            model,
            &kin,
            &link_names,
            &pseudo_inertias,
            &gravity_vector,
            n,
            model.parameters.len(),
            constrained.as_ref(),
            REGRESSOR_TERM_BUDGET,
        )
    } else {
        None
    };
    if regressor.is_none() {
        regressor = regressor::recursive_regressor(
            &mut sym,
            model,
            &kin,
            &frame_arguments,
            &link_names,
            &pseudo_inertias,
            &gravity_vector,
            n,
            lagrangian.is_some(),
        );
    }
    if sym.overflowed() {
        return Err(internal("an exact rational overflowed i128 (very long decimal literals?)"));
    }
    Ok(Derived {
        sym,
        n,
        lagrangian,
        gravity,
        potential_energy,
        frame_arguments,
        pseudo_inertias,
        gravity_vector,
        input_matrix,
        constrained,
        regressor,
        recursive,
    })
}
