//! The linear-in-parameters form (chapter Property 3.13 and Remark 3.14):
//! `M q̈ + C q̇ + G = Y(q, q̇, q̈) P` and `M q̈_r + C q̇_r + G = Φ(q, q̇, q̇_r, q̈_r) P`, with P the
//! standard inertial parameters of every link, the base parameters, and for constrained models
//! the reduced form `M̄ ν̇ + C̄ ν + Ḡ = Ȳ(q, ν, ν̇) P` with `Ȳ = Sᵀ Y(q, Sν, Sν̇ + Ṡν)`.
//!
//! The dynamics are linear in each link's pseudo-inertia J_i (eqs. 3.48 and 3.49 are), and J_i is
//! linear in the link's ten standard parameters `(m, m c_x, m c_y, m c_z, I_xx, I_yy, I_zz, I_xy,
//! I_xz, I_yz)`, with I the inertia tensor about the link frame's origin (usual sign convention).
//! So the derivation is run once more with J_i built from fresh symbols for those parameters, and
//! Y's columns are the symbols' coefficients.
//!
//! Base parameters: Y's columns are functions of the state whose coefficients are functions of
//! the fields, and a set of base parameters is a basis of their span over the fields' rational
//! functions. [`group`] eliminates exactly, column by column in the order of P: each column is
//! reduced against the earlier independent ones; what is left either vanishes (the column is the
//! combination recorded alongside, and its parameter is regrouped into theirs, `P_b + c P_p`) or
//! is a new independent column. Keeping the earliest independent columns is the classical choice
//! (a child's parameters are regrouped into its parent's; Khalil & Dombre, "Modeling,
//! Identification and Control of Robots", 2002, §12.5). Every coefficient is then exact by
//! construction, with no numerical guess to verify. Pivots that are parameter sums are handled
//! fraction-free, and a rule whose divisor is a sum divides by it as a once-per-parameter-set
//! constant. Two different state monomials are taken as independent functions, which misses
//! identities such as `sin 2q = 2 sin q cos q` (and any identity hidden inside a shared
//! intermediate): that leaves a column in the base set that is in fact dependent; the numerical
//! rank check at seeded random states and fields finds it, and it is reported and
//! `BASE_FULL_RANK` is false, rather than a regrouping emitted that might be wrong.
//!
//! Models too large for the expanded form get Y from the Newton–Euler recursion and their base
//! parameters from the energy model ([`recursive_regressor`]).

use std::collections::BTreeMap;

use super::constraints::{substitute_velocities, ConstrainedDynamics};
use super::kinematics::Kinematics;
use super::{christoffel, gravity, mass_matrix, recursive, FrameArgument, PseudoInertia};
use crate::dynamics::lower::LowerExpr;
use crate::model::Model;
use crate::sym::eval::Env;
use crate::sym::{Angle, Atom, Limits, Mono, Poly, Rational, Sym};

/// Names of the ten standard parameters of a link, in order.
pub const STANDARD: [&str; 10] =
    ["m", "mc_x", "mc_y", "mc_z", "I_xx", "I_yy", "I_zz", "I_xy", "I_xz", "I_yz"];

/// One base parameter: `Σ coefficient · P_index`; its regressor column is that of `columns[0]`.
#[derive(Clone, Debug)]
pub struct BaseParameter {
    /// `(standard parameter index, parameter-only coefficient)`; the first has coefficient 1.
    pub columns: Vec<(usize, Poly)>,
}

/// A regressor in pieces with its base parameters: `Y[k][p] = Σ_j m[k][j][p] a_j + Σ_j c[k][j][p]
/// v_j + g[k][p]`, where `c` may still hold the velocities (it is linear in them). For Y, `a = q̈`
/// and `v = q̇`; for the reduced Ȳ, `a = ν̇` and `v = ν`.
#[derive(Debug)]
pub struct LinearForm {
    /// Coefficients of the accelerations: `[k][j][p]`.
    pub m: Vec<Vec<Vec<Poly>>>,
    /// Coefficients of the velocities: `[k][j][p]`.
    pub c: Vec<Vec<Vec<Poly>>>,
    /// The rest (gravity): `[k][p]`.
    pub g: Vec<Vec<Poly>>,
    /// The base parameters, in the order of their columns.
    pub base: Vec<BaseParameter>,
    /// Indices of the standard parameters whose columns are zero.
    pub unidentifiable: Vec<usize>,
    /// Base columns that the numerical check found dependent on earlier base columns: their
    /// dependency could not be expressed exactly (see the module docs). Empty when complete.
    pub dependent: Vec<usize>,
}

impl LinearForm {
    /// Whether the base columns had full column rank at the random samples.
    pub fn full_rank(&self) -> bool {
        self.dependent.is_empty()
    }
}

/// The linear-in-parameters form of a model.
#[derive(Debug)]
pub struct Regressor {
    /// Standard parameter names, `link.m`, `link.mc_x`, …
    pub names: Vec<String>,
    /// The standard parameters as functions of the fields.
    pub standard: Vec<Poly>,
    /// Y(q, q̇, q̈), `c` holding q̇ (C(q, q̇) is linear in it), and its base parameters.
    pub full: LinearForm,
    /// Ȳ(q, ν, ν̇) = Sᵀ Y(q, Sν, Sν̇ + Ṡν) and its base parameters, for constrained models; `c`
    /// holds ν (velocity atoms `n + κ`).
    pub reduced: Option<LinearForm>,
    /// For models too large for the expanded form: Y's columns `[p][k]` from the Newton–Euler
    /// recursion, q̈ as the velocity atoms `n + j`; `full` then holds only the base parameters.
    pub recursive: Option<Vec<Vec<Poly>>>,
}

/// Splits `p`, linear in the atoms `ids` (parameter atoms), into their coefficients.
fn coefficients(sym: &mut Sym, p: &Poly, ids: &[u32]) -> Vec<Poly> {
    let mut out = vec![Poly::zero(); ids.len()];
    for (m, c) in p.terms() {
        let Some(pos) = m.iter().position(|(a, _)| ids.contains(a)) else { continue };
        let Some(k) = ids.iter().position(|a| *a == m[pos].0) else { continue };
        let mut rest = m.clone();
        rest.remove(pos);
        let t = sym.mul_term(&Poly::one(), &rest, *c);
        out[k] = sym.add(&out[k], &t);
    }
    out
}

/// Builds the regressor; `None` when it would exceed `budget` terms (long symbolic chains).
#[allow(clippy::too_many_arguments)] // each is a distinct product of the derivation so far
pub fn regressor(
    sym: &mut Sym,
    model: &Model,
    kin: &Kinematics,
    links: &[String],
    j_fields: &[[[Poly; 4]; 4]],
    gravity_vector: &[Poly; 3],
    n: usize,
    n_fields: usize,
    constrained: Option<&ConstrainedDynamics>,
    budget: usize,
) -> Option<Regressor> {
    let nl = j_fields.len();
    let np = 10 * nl;
    // Fresh symbols P, as parameter atoms beyond the fields.
    let atoms: Vec<Poly> = (0..np).map(|i| sym.param(n_fields + i)).collect();
    let ids: Vec<u32> = atoms.iter().map(|p| p.terms()[0].0[0].0).collect();
    let j_sym: Vec<PseudoInertia> =
        (0..nl).map(|l| standard_pseudo_inertia(sym, &atoms[10 * l..10 * l + 10])).collect();
    let m = mass_matrix::mass_matrix(sym, kin, &j_sym, n);
    let ch = christoffel::christoffel_symbols(sym, &m);
    let c = christoffel::coriolis_matrix(sym, &ch);
    let pe = gravity::potential_energy(sym, kin, &j_sym, gravity_vector);
    let g: Vec<Poly> = (0..n).map(|k| sym.diff(&pe, k)).collect();
    let mut size = 0usize;
    let split = |sym: &mut Sym, p: &Poly, size: &mut usize| {
        let c = coefficients(sym, p, &ids);
        *size += c.iter().map(Poly::len).sum::<usize>();
        c
    };
    let ym: Vec<Vec<Vec<Poly>>> =
        m.iter().map(|row| row.iter().map(|e| split(sym, e, &mut size)).collect()).collect();
    let yc: Vec<Vec<Vec<Poly>>> =
        c.iter().map(|row| row.iter().map(|e| split(sym, e, &mut size)).collect()).collect();
    let yg: Vec<Vec<Poly>> = g.iter().map(|e| split(sym, e, &mut size)).collect();
    if size > budget {
        return None;
    }
    let (names, standard) = standard_parameters(sym, j_fields, links);
    // The energy model gives the same regrouping exactly (see [`recursive_regressor`]) and, being
    // derived without shared intermediates, misses none; Y's own elimination is the fallback.
    let known = constrained.is_none().then(|| {
        let mut esym = Sym::with_limits(ENERGY_LIMITS);
        energy_base(&mut esym, sym, model, nl, n)
    });
    let full = linear_form_with(sym, ym, yc, yg, n, 0, n_fields, known.flatten());
    let reduced = constrained.map(|cd| {
        let (m, c, g) = reduce(sym, &full, cd, n);
        linear_form(sym, m, c, g, n, n, n_fields)
    });
    Some(Regressor { names, standard, full, reduced, recursive: None })
}

/// `J(π)` for a link's ten standard parameters `p` (symbols or numbers): `Σ = tr(I)/2 E − I`
/// with I the inertia tensor about the origin, `h = m c`, `J = [Σ h; hᵀ m]`.
fn standard_pseudo_inertia(sym: &mut Sym, p: &[Poly]) -> PseudoInertia {
    let half = Rational::new(1, 2).expect("one half is a rational");
    let tensor = [[&p[4], &p[7], &p[8]], [&p[7], &p[5], &p[9]], [&p[8], &p[9], &p[6]]];
    let tr = {
        let s = sym.add(&p[4], &p[5]);
        let s = sym.add(&s, &p[6]);
        sym.scale(&s, half)
    };
    let mut j: PseudoInertia = Default::default();
    for a in 0..3 {
        for b in 0..3 {
            let mut e = sym.neg(tensor[a][b]);
            if a == b {
                e = sym.add(&e, &tr);
            }
            j[a][b] = e;
        }
        j[a][3] = p[1 + a].clone();
        j[3][a] = p[1 + a].clone();
    }
    j[3][3] = p[0].clone();
    j
}

/// `J` of standard parameter `i` at one and the other nine at zero.
fn unit_pseudo_inertia(sym: &mut Sym, i: usize) -> PseudoInertia {
    let p: Vec<Poly> = (0..10).map(|k| if k == i { Poly::one() } else { Poly::zero() }).collect();
    standard_pseudo_inertia(sym, &p)
}

/// The standard parameters' names and values from the fields: m = J33, m c = J[0..3][3],
/// I = tr(Σ) E − Σ.
fn standard_parameters(
    sym: &mut Sym,
    j_fields: &[PseudoInertia],
    links: &[String],
) -> (Vec<String>, Vec<Poly>) {
    let mut standard = Vec::with_capacity(10 * j_fields.len());
    let mut names = Vec::with_capacity(10 * j_fields.len());
    for (l, j) in j_fields.iter().enumerate() {
        let tr = {
            let s = sym.add(&j[0][0], &j[1][1]);
            sym.add(&s, &j[2][2])
        };
        let ixx = sym.sub(&tr, &j[0][0]);
        let iyy = sym.sub(&tr, &j[1][1]);
        let izz = sym.sub(&tr, &j[2][2]);
        let ixy = sym.neg(&j[0][1]);
        let ixz = sym.neg(&j[0][2]);
        let iyz = sym.neg(&j[1][2]);
        standard.extend([
            j[3][3].clone(),
            j[0][3].clone(),
            j[1][3].clone(),
            j[2][3].clone(),
            ixx,
            iyy,
            izz,
            ixy,
            ixz,
            iyz,
        ]);
        names.extend(STANDARD.iter().map(|s| format!("{}.{s}", links[l])));
    }
    (names, standard)
}

/// The regressor of a model too large for the expanded form: Y's columns by the symbolic
/// Newton–Euler recursion (every intermediate shared, [`recursive::regressor_columns`]), and the
/// base parameters from the energy model instead of Y. The total energy is linear in P too,
/// `K + P = Σ_p h_p(q, q̇) P_p`, and by the power balance `q̇ᵀ Y_p = d/dt h_p`, so a combination
/// of Y's columns vanishes exactly when the same combination of the h_p is a constant
/// (Gautier & Khalil, "Direct calculation of minimum set of inertial parameters of serial
/// robots", IEEE Trans. Robotics and Automation 6(3), 1990). The h_p need no Christoffel symbols,
/// so they are small enough to derive fully expanded (in a context of their own, with no shared
/// intermediates, so that the polynomials are canonical), where [`group`] eliminates them exactly; the coefficients, parameter-only, are carried over into `sym`. The
/// numerical rank check runs on the recursive Y itself.
#[allow(clippy::too_many_arguments)] // each is a distinct product of the derivation so far
pub fn recursive_regressor(
    sym: &mut Sym,
    model: &Model,
    kin: &Kinematics,
    frame_arguments: &[FrameArgument],
    links: &[String],
    j_fields: &[PseudoInertia],
    gravity_vector: &[Poly; 3],
    n: usize,
    expand_energy: bool,
) -> Option<Regressor> {
    let n_fields = model.parameters.len();
    let units: Vec<Vec<PseudoInertia>> = (0..j_fields.len())
        .map(|_| (0..10).map(|i| unit_pseudo_inertia(sym, i)).collect())
        .collect();
    let stepwise = Limits { inline: 1, ..sym.limits() };
    let columns = sym.scoped(stepwise, |sym| {
        recursive::regressor_columns(sym, model, kin, frame_arguments, &units, gravity_vector, n)
    });

    // The energy model, expanded without any shared intermediate: inside one, sin² + cos² = 1
    // could not cancel against the terms outside it, and an energy that does not depend on a
    // joint would still seem to.
    let mut esym = Sym::with_limits(ENERGY_LIMITS);
    let energy =
        if expand_energy { energy_base(&mut esym, sym, model, j_fields.len(), n) } else { None };
    let (base, unidentifiable) = match energy {
        Some(found) => found,
        // Too large to expand (long trees about arbitrary axes, and every model past the
        // Lagrangian forms' size, whose energies would be larger still): the recursive columns
        // themselves, eliminated as they are; what their shared intermediates hide, the
        // numerical check reports.
        None => group(sym, &columns),
    };
    let (names, standard) = standard_parameters(sym, j_fields, links);
    let reps: Vec<usize> = base.iter().map(|b| b.columns[0].0).collect();
    let rows = sample_recursive(sym, &columns, &reps, n, n_fields);
    let dependent = dependent_columns(&rows, reps.len()).into_iter().map(|i| reps[i]).collect();
    let full = LinearForm {
        m: Vec::new(),
        c: Vec::new(),
        g: vec![Vec::new(); n],
        base,
        unidentifiable,
        dependent,
    };
    Some(Regressor { names, standard, full, reduced: None, recursive: Some(columns) })
}

/// Largest polynomial the expanded energy model may build (see [`Sym::term_cap`]).
const ENERGY_TERM_CAP: usize = 20_000;

/// The energy model's limits: everything expanded (no shared intermediate), so sin² + cos² = 1
/// cancels everywhere, and capped at [`ENERGY_TERM_CAP`].
const ENERGY_LIMITS: Limits = Limits { inline: usize::MAX, term_cap: ENERGY_TERM_CAP };

/// The base parameters (coefficients carried into `sym`) and the zero columns from the links'
/// energies, derived expanded in `esym`; `None` when they exceed its term cap.
fn energy_base(
    esym: &mut Sym,
    sym: &mut Sym,
    model: &Model,
    nl: usize,
    n: usize,
) -> Option<(Vec<BaseParameter>, Vec<usize>)> {
    let ekin = Kinematics::build(esym, model)?;
    // Long chains about arbitrary axes expand past the cap already in their transforms.
    if esym.exceeded() {
        return None;
    }
    let mut eg: [Poly; 3] = Default::default();
    for (g, e) in eg.iter_mut().zip(&model.gravity) {
        *g = esym.lower_expr(e)?;
    }
    let zero: Vec<PseudoInertia> = vec![Default::default(); nl];
    let half = Rational::new(1, 2)?;
    let mut energies = Vec::with_capacity(10 * nl);
    for l in 0..nl {
        for i in 0..10 {
            let mut js = zero.clone();
            js[l] = unit_pseudo_inertia(esym, i);
            let m = mass_matrix::mass_matrix(esym, &ekin, &js, n);
            let mut h = gravity::potential_energy(esym, &ekin, &js, &eg);
            for (j, row) in m.iter().enumerate() {
                for (k, e) in row.iter().enumerate() {
                    if e.is_zero() {
                        continue;
                    }
                    let (vj, vk) = (esym.vel(j), esym.vel(k));
                    let t = esym.mul(e, &vj);
                    let t = esym.mul(&t, &vk);
                    let t = esym.scale(&t, half);
                    h = esym.add(&h, &t);
                }
            }
            // Modulo constants: a constant energy contributes nothing to the equations.
            let state: Vec<_> = h
                .terms()
                .iter()
                .filter(|(m, _)| m.iter().any(|&(a, _)| !esym.atom(a).is_parameter_only()))
                .cloned()
                .collect();
            energies.push(vec![Poly::from_reduced_terms(state)]);
            if esym.exceeded() || esym.overflowed() {
                return None;
            }
        }
    }
    let (ebase, unidentifiable) = group(esym, &energies);
    if esym.exceeded() || esym.overflowed() {
        return None;
    }
    let mut base = Vec::with_capacity(ebase.len());
    for b in &ebase {
        let mut cols = Vec::with_capacity(b.columns.len());
        for (p, k) in &b.columns {
            cols.push((*p, transfer(esym, sym, k)?));
        }
        base.push(BaseParameter { columns: cols });
    }
    Some((base, unidentifiable))
}

/// A parameter-only polynomial of `from` rebuilt in `to` (intermediates expanded).
fn transfer(from: &Sym, to: &mut Sym, p: &Poly) -> Option<Poly> {
    let mut acc = Poly::zero();
    for (m, c) in p.terms() {
        let mut term = Poly::constant(*c);
        for &(a, e) in m {
            let x = match &from.atom(a).atom {
                Atom::Param(i) => to.param(*i),
                Atom::Pi => to.pi(),
                Atom::Sin(Angle::Constant(q)) => {
                    let q = transfer(from, to, q)?;
                    to.sin_cos(&q)?.0
                }
                Atom::Cos(Angle::Constant(q)) => {
                    let q = transfer(from, to, q)?;
                    to.sin_cos(&q)?.1
                }
                Atom::Var(v) => transfer(from, to, &from.vars()[*v as usize].def)?,
                _ => return None,
            };
            let x = to.pow(&x, e.unsigned_abs());
            let x = if e < 0 { parameter_reciprocal(to, &x)? } else { x };
            term = to.mul(&term, &x);
        }
        acc = to.add(&acc, &term);
    }
    Some(acc)
}

/// The recursive Y's columns `cols` at seeded random states (q̈ as velocity atoms `n + j`) with
/// the fields at seeded random values in [0.5, 1.5]: one row per equation and sample.
fn sample_recursive(
    sym: &Sym,
    columns: &[Vec<Poly>],
    cols: &[usize],
    n: usize,
    n_fields: usize,
) -> Vec<Vec<f64>> {
    let mut next = uniform_sampler();
    let params: Vec<f64> = (0..n_fields).map(|_| 0.5 + next()).collect();
    let mut rows = Vec::new();
    for _ in 0..(3 * cols.len() / n.max(1) + 4) {
        let q: Vec<f64> = (0..n).map(|_| -2.0 + 4.0 * next()).collect();
        let qd: Vec<f64> = (0..2 * n).map(|_| -2.0 + 4.0 * next()).collect();
        let env = Env { params: &params, q: &q, qd: &qd };
        // One evaluation per sample: the rows share the recursion's intermediates.
        let values =
            sym.eval_many((0..n).flat_map(|k| cols.iter().map(move |&p| &columns[p][k])), &env);
        rows.extend(values.chunks(cols.len().max(1)).map(<[f64]>::to_vec));
    }
    rows
}

/// Groups the columns of `Y = Σ m a + Σ c v + g` into base parameters and checks the result
/// numerically; `vel_offset` is the index of the first velocity atom among `v` (0 for q̇, n for
/// ν).
fn linear_form(
    sym: &mut Sym,
    m: Vec<Vec<Vec<Poly>>>,
    c: Vec<Vec<Vec<Poly>>>,
    g: Vec<Vec<Poly>>,
    n: usize,
    vel_offset: usize,
    n_fields: usize,
) -> LinearForm {
    linear_form_with(sym, m, c, g, n, vel_offset, n_fields, None)
}

/// As [`linear_form`], with the base parameters already found (from the energy model).
#[allow(clippy::too_many_arguments)] // the pieces of a linear form and where they came from
fn linear_form_with(
    sym: &mut Sym,
    m: Vec<Vec<Vec<Poly>>>,
    c: Vec<Vec<Vec<Poly>>>,
    g: Vec<Vec<Poly>>,
    n: usize,
    vel_offset: usize,
    n_fields: usize,
    known: Option<(Vec<BaseParameter>, Vec<usize>)>,
) -> LinearForm {
    let np = g.first().map_or(0, Vec::len);
    // Column signatures: the accelerations and velocities are free, so each coefficient is an
    // entry of its own.
    let cols: Vec<Vec<Poly>> = (0..np)
        .map(|p| {
            let mut v = Vec::new();
            for k in 0..g.len() {
                for j in 0..m[k].len() {
                    v.push(m[k][j][p].clone());
                    v.push(c[k][j][p].clone());
                }
                v.push(g[k][p].clone());
            }
            v
        })
        .collect();
    let (base, unidentifiable) = match known {
        Some(found) => found,
        None => group(sym, &cols),
    };
    let mut form = LinearForm { m, c, g, base, unidentifiable, dependent: Vec::new() };
    let reps: Vec<usize> = form.base.iter().map(|b| b.columns[0].0).collect();
    let rows = sample_columns(sym, &form, &reps, n, vel_offset, n_fields);
    form.dependent = dependent_columns(&rows, reps.len()).into_iter().map(|i| reps[i]).collect();
    form
}

/// A linear form's `(m, c, g)`.
type Pieces = (Vec<Vec<Vec<Poly>>>, Vec<Vec<Vec<Poly>>>, Vec<Vec<Poly>>);

/// Ȳ's pieces from Y's, parameter by parameter: with `q̇ = Sν`, `q̈ = Sν̇ + Ṡν`,
/// `Sᵀ(m_p q̈ + c_p(q̇) q̇ + g_p) = (Sᵀ m_p S) ν̇ + Sᵀ(m_p Ṡ + c_p(Sν) S) ν + Sᵀ g_p`, the same
/// algebra as M̄, C̄ and Ḡ (chapter eqs. 3.7 and 3.8).
fn reduce(sym: &mut Sym, y: &LinearForm, cd: &ConstrainedDynamics, n: usize) -> Pieces {
    let s = &cd.null_space;
    let k = s.first().map_or(0, Vec::len);
    let np = y.g.first().map_or(0, Vec::len);
    let nu: Vec<Poly> = (0..k).map(|kappa| sym.vel(n + kappa)).collect();
    let qd_of_nu: Vec<Poly> = (0..n)
        .map(|i| {
            let mut acc = Poly::zero();
            for kappa in 0..k {
                let t = sym.mul(&s[i][kappa], &nu[kappa]);
                acc = sym.add(&acc, &t);
            }
            acc
        })
        .collect();
    let sdot: Vec<Vec<Poly>> = cd
        .null_space_rate
        .iter()
        .map(|r| r.iter().map(|p| substitute_velocities(sym, p, n, &qd_of_nu)).collect())
        .collect();
    // Σ_a Σ_b S[a][i] x[a][b] w[b][l]
    let sandwich = |sym: &mut Sym, x: &dyn Fn(usize, usize) -> Poly, w: &[Vec<Poly>]| {
        let mut out = vec![vec![Poly::zero(); k]; k];
        for a in 0..n {
            for b in 0..n {
                let e = x(a, b);
                if e.is_zero() {
                    continue;
                }
                for i in 0..k {
                    if s[a][i].is_zero() {
                        continue;
                    }
                    let si = sym.mul(&s[a][i], &e);
                    for l in 0..k {
                        if !w[b][l].is_zero() {
                            let t = sym.mul(&si, &w[b][l]);
                            out[i][l] = sym.add(&out[i][l], &t);
                        }
                    }
                }
            }
        }
        out
    };
    let mut m = vec![vec![vec![Poly::zero(); np]; k]; k];
    let mut c = vec![vec![vec![Poly::zero(); np]; k]; k];
    let mut g = vec![vec![Poly::zero(); np]; k];
    for p in 0..np {
        let mp = |a: usize, b: usize| y.m[a][b][p].clone();
        let ms = sandwich(sym, &mp, s);
        let msd = sandwich(sym, &mp, &sdot);
        let cp: Vec<Vec<Poly>> = (0..n)
            .map(|a| {
                (0..n).map(|b| substitute_velocities(sym, &y.c[a][b][p], n, &qd_of_nu)).collect()
            })
            .collect();
        let cs = sandwich(sym, &|a, b| cp[a][b].clone(), s);
        for i in 0..k {
            for l in 0..k {
                m[i][l][p] = ms[i][l].clone();
                c[i][l][p] = sym.add(&msd[i][l], &cs[i][l]);
            }
            for a in 0..n {
                if !s[a][i].is_zero() && !y.g[a][p].is_zero() {
                    let t = sym.mul(&s[a][i], &y.g[a][p]);
                    g[i][p] = sym.add(&g[i][p], &t);
                }
            }
        }
    }
    (m, c, g)
}

/// A column in coordinates over the state: `(entry, state monomial) → parameter-only coefficient`.
type Coordinates = BTreeMap<(usize, Mono), Poly>;

fn state_coordinates(sym: &mut Sym, col: &[Poly]) -> Coordinates {
    let mut v = Coordinates::new();
    for (r, e) in col.iter().enumerate() {
        for (m, c) in e.terms() {
            let (param, state): (Mono, Mono) =
                m.iter().partition(|&&(a, _)| sym.atom(a).is_parameter_only());
            let t = Poly::from_reduced_terms(vec![(param, *c)]);
            let slot = v.entry((r, state)).or_default();
            *slot = sym.add(slot, &t);
        }
    }
    v.retain(|_, p| !p.is_zero());
    v
}

/// `v ← v − f · w`.
fn sub_scaled<K: Ord + Clone>(
    sym: &mut Sym,
    v: &mut BTreeMap<K, Poly>,
    f: &Poly,
    w: &BTreeMap<K, Poly>,
) {
    for (key, x) in w {
        let t = sym.mul(f, x);
        let slot = v.entry(key.clone()).or_default();
        *slot = sym.sub(slot, &t);
    }
    v.retain(|_, p| !p.is_zero());
}

/// `v ← f · v`.
fn scale_all<K: Ord>(sym: &mut Sym, v: &mut BTreeMap<K, Poly>, f: &Poly) {
    for x in v.values_mut() {
        *x = sym.mul(f, x);
    }
}

/// An independent column, reduced: `vector[key] = scale` (one when the pivot was a monomial and
/// the column was normalised by it; otherwise the parameter-only sum it could not be divided by),
/// and `vector` is `Σ combination_i column_i`.
struct Pivot {
    key: (usize, Mono),
    vector: Coordinates,
    combination: BTreeMap<usize, Poly>,
    scale: Poly,
}

/// `v ← s · v` unless `s` is one.
fn scale_unless_one<K: Ord>(sym: &mut Sym, v: &mut BTreeMap<K, Poly>, s: &Poly) {
    if s.as_constant().is_some_and(|c| c.is_one()) {
        return;
    }
    scale_all(sym, v, s);
}

/// `1 / p` for a parameter-only `p`: a monomial inverts directly; a sum becomes a shared
/// intermediate first (computed once per parameter set, like every other constant).
fn parameter_reciprocal(sym: &mut Sym, p: &Poly) -> Option<Poly> {
    if let Some(r) = sym.recip(p) {
        return Some(r);
    }
    let v = sym.make_var(p.clone());
    sym.recip(&v)
}

/// Exact elimination over the columns in order (see the module docs): the base parameters, in
/// the order of their columns, and the zero columns. A column is normalised by a monomial pivot
/// when it has one; a column whose reduced coordinates are all sums is first retried after the
/// others (a later column may span the same direction with a monomial pivot, `column_a = (r^2 +
/// d^2/4) column_b` regroups a into b, which keeps the rules free of divisions), and then
/// becomes a fraction-free pivot: later columns are reduced as `scale · v − v[key] · pivot`, and
/// a column found dependent divides its combination by its own (parameter-only, non-zero)
/// coefficient. A rational overflow leaves every non-zero column a base parameter of its own
/// (correct, not minimal; the numerical check then reports it) and the context as it was.
pub fn group(sym: &mut Sym, cols: &[Vec<Poly>]) -> (Vec<BaseParameter>, Vec<usize>) {
    // Fraction-free steps multiply whole columns by sums, which can grow without bound; past a
    // cap they are abandoned for the elimination without them.
    let (outer, exceeded) = (sym.limits(), sym.exceeded());
    let capped = Limits { term_cap: outer.term_cap.min(FRACTION_FREE_TERM_CAP), ..outer };
    let steps = Steps::FractionFree { abandon_past_cap: !exceeded };
    if let Some(found) = sym.scoped(capped, |sym| group_with(sym, cols, steps)) {
        return found;
    }
    sym.clear_exceeded();
    // Without fraction-free steps the elimination is never abandoned; were it, every non-zero
    // column its own base parameter (the zero ones unidentifiable) is correct, if not minimal.
    group_with(sym, cols, Steps::Plain).unwrap_or_else(|| {
        let (zero, base): (Vec<usize>, Vec<usize>) =
            (0..cols.len()).partition(|&p| cols[p].iter().all(Poly::is_zero));
        let base = base.into_iter().map(|p| BaseParameter { columns: vec![(p, Poly::one())] });
        (base.collect(), zero)
    })
}

/// How [`group_with`] treats a column whose reduced coordinates are all sums.
#[derive(Clone, Copy)]
enum Steps {
    /// It becomes a fraction-free pivot; with `abandon_past_cap`, the elimination stops (returns
    /// `None`) as soon as a step has grown past the term cap, since the caller then starts again
    /// without them and finishing first would only waste the time (the off-axis URDF arm spent
    /// 1.0 of its 2.3 s expansion there).
    FractionFree { abandon_past_cap: bool },
    /// It becomes a base parameter of its own.
    Plain,
}

/// Largest polynomial a fraction-free elimination step may build.
const FRACTION_FREE_TERM_CAP: usize = 4_000;

/// See [`group`]; `None` when [`Steps::FractionFree`] abandons.
fn group_with(
    sym: &mut Sym,
    cols: &[Vec<Poly>],
    steps: Steps,
) -> Option<(Vec<BaseParameter>, Vec<usize>)> {
    let fraction_free = matches!(steps, Steps::FractionFree { .. });
    let abandon = matches!(steps, Steps::FractionFree { abandon_past_cap: true });
    let overflowed = sym.overflowed();
    let mut pivots: Vec<Pivot> = Vec::new();
    let mut base: Vec<BaseParameter> = Vec::new();
    let mut unidentifiable = Vec::new();
    let mut queue: std::collections::VecDeque<(usize, bool)> =
        (0..cols.len()).map(|p| (p, false)).collect();
    while let Some((p, retried)) = queue.pop_front() {
        if abandon && sym.exceeded() {
            return None;
        }
        let mut v = state_coordinates(sym, &cols[p]);
        if v.is_empty() {
            unidentifiable.push(p);
            continue;
        }
        let mut combination = BTreeMap::from([(p, Poly::one())]);
        for piv in &pivots {
            if let Some(f) = v.get(&piv.key).cloned() {
                scale_unless_one(sym, &mut v, &piv.scale);
                scale_unless_one(sym, &mut combination, &piv.scale);
                sub_scaled(sym, &mut v, &f, &piv.vector);
                sub_scaled(sym, &mut combination, &f, &piv.combination);
            }
        }
        if v.is_empty() {
            // Σ combination_i column_i = 0, so column_p = −Σ_{i≠p} (combination_i /
            // combination_p) column_i and P_p regroups into each P_i with that coefficient (the
            // pivots' combinations only hold base columns).
            let own = combination.get(&p).cloned().unwrap_or_else(Poly::one);
            let Some(inv) = parameter_reciprocal(sym, &own) else {
                base.push(BaseParameter { columns: vec![(p, Poly::one())] });
                continue;
            };
            for (i, k) in &combination {
                if *i == p {
                    continue;
                }
                let k = sym.neg(k);
                let k = sym.mul(&k, &inv);
                if let Some(b) = base.iter_mut().find(|b| b.columns[0].0 == *i) {
                    b.columns.push((p, k));
                }
            }
            continue;
        }
        let unit = v.iter().find_map(|(key, x)| sym.recip(x).map(|inv| (key.clone(), inv)));
        match unit {
            Some((key, inv)) => {
                scale_all(sym, &mut v, &inv);
                scale_all(sym, &mut combination, &inv);
                pivots.push(Pivot { key, vector: v, combination, scale: Poly::one() });
            }
            None if !retried => {
                queue.push_back((p, true));
                continue;
            }
            None if !fraction_free => {}
            None => {
                // The shortest sum as the pivot keeps the fraction-free products small.
                let (key, x) = v
                    .iter()
                    .min_by_key(|(_, x)| x.len())
                    .map(|(k, x)| (k.clone(), x.clone()))
                    .expect("v is not empty");
                pivots.push(Pivot { key, vector: v, combination, scale: x });
            }
        }
        base.push(BaseParameter { columns: vec![(p, Poly::one())] });
    }
    if !overflowed && sym.overflowed() {
        sym.clear_overflow();
        let base = (0..cols.len())
            .filter(|p| !unidentifiable.contains(p))
            .map(|p| BaseParameter { columns: vec![(p, Poly::one())] })
            .collect();
        return Some((base, unidentifiable));
    }
    base.sort_by_key(|b| b.columns[0].0);
    for b in &mut base {
        b.columns[1..].sort_by_key(|(p, _)| *p);
    }
    unidentifiable.sort_unstable();
    Some((base, unidentifiable))
}

/// Columns `cols` of `Y = Σ m a + Σ c v + g` (the form's pieces; its base is not used) stacked over seeded random states, with the fields
/// at seeded random values in [0.5, 1.5]: one row per equation and sample.
fn sample_columns(
    sym: &Sym,
    form: &LinearForm,
    cols: &[usize],
    n: usize,
    vel_offset: usize,
    n_fields: usize,
) -> Vec<Vec<f64>> {
    let (m, c, g) = (&form.m, &form.c, &form.g);
    let mut next = uniform_sampler();
    let params: Vec<f64> = (0..n_fields).map(|_| 0.5 + next()).collect();
    let rows_per_sample = g.len().max(1);
    let nv = m.first().map_or(0, Vec::len);
    let mut rows: Vec<Vec<f64>> = Vec::new();
    for _ in 0..(3 * cols.len() / rows_per_sample + 4) {
        let q: Vec<f64> = (0..n).map(|_| -2.0 + 4.0 * next()).collect();
        let mut qd = vec![0.0; vel_offset];
        qd.extend((0..nv).map(|_| -2.0 + 4.0 * next()));
        let acc: Vec<f64> = (0..nv).map(|_| -2.0 + 4.0 * next()).collect();
        let env = Env { params: &params, q: &q, qd: &qd };
        for k in 0..g.len() {
            rows.push(
                cols.iter()
                    .map(|&p| {
                        let mut v = sym.eval(&g[k][p], &env);
                        for j in 0..nv {
                            v += sym.eval(&m[k][j][p], &env) * acc[j]
                                + sym.eval(&c[k][j][p], &env) * qd[vel_offset + j];
                        }
                        v
                    })
                    .collect(),
            );
        }
    }
    rows
}

/// The seeded stream, uniform in [0, 1), that the numerical checks sample with: the workspace's
/// one generator (`wip-rng`) from a fixed seed, so the same columns are found dependent on every
/// build and the generated code does not change from one build to the next.
fn uniform_sampler() -> impl FnMut() -> f64 {
    let mut rng = wip_rng::Rng::new(0x9e37_79b9_7f4a_7c15);
    move || rng.unit()
}

/// Columns (indices into each row) that lie in the span of the columns before them, by
/// Gram–Schmidt in column order, orthogonalising twice: dependent when what is left is below
/// 1e-9 of the column's norm, far above rounding (1e-15 per operation, a few hundred rows) and
/// far below the residual of a genuinely independent column at fields and states of order one.
fn dependent_columns(rows: &[Vec<f64>], ncols: usize) -> Vec<usize> {
    let mut basis: Vec<Vec<f64>> = Vec::new();
    let mut dependent = Vec::new();
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
    for j in 0..ncols {
        let mut v: Vec<f64> = rows.iter().map(|r| r[j]).collect();
        let norm0 = dot(&v, &v).sqrt();
        for _ in 0..2 {
            for b in &basis {
                let f = dot(b, &v);
                v.iter_mut().zip(b).for_each(|(x, y)| *x -= f * y);
            }
        }
        let norm = dot(&v, &v).sqrt();
        if !norm.is_finite() || norm <= 1e-9 * norm0 {
            dependent.push(j);
            continue;
        }
        basis.push(v.into_iter().map(|x| x / norm).collect());
    }
    dependent
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `(a, b)` parameters and `sin q0`, `cos q0`.
    fn atoms(sym: &mut Sym) -> [Poly; 4] {
        let (a, b) = (sym.param(0), sym.param(1));
        let q = sym.coord(0);
        let (s, c) = sym.sin_cos(&q).expect("a coordinate is an angle");
        [a, b, s, c]
    }

    fn text(sym: &Sym, p: &Poly) -> String {
        let params = ["a".to_string(), "b".to_string()];
        let coords = ["q".to_string()];
        sym.to_text(p, &crate::sym::print::Names { params: &params, coords: &coords, values: &[] })
    }

    /// One row `Y = [columns]` with no acceleration or velocity terms.
    fn form(sym: &mut Sym, columns: Vec<Poly>) -> LinearForm {
        linear_form(sym, vec![vec![]], vec![vec![]], vec![columns], 1, 0, 2)
    }

    #[test]
    fn polynomial_coefficients_are_regrouped_exactly() {
        // column 2 = (a + b) · column 0 + a² · column 1, column 3 = 0.
        let mut sym = Sym::new();
        let [a, b, s, c] = atoms(&mut sym);
        let ab = sym.add(&a, &b);
        let t1 = sym.mul(&ab, &s);
        let a2 = sym.mul(&a, &a);
        let t2 = sym.mul(&a2, &c);
        let col2 = sym.add(&t1, &t2);
        let f = form(&mut sym, vec![s.clone(), c.clone(), col2, Poly::zero()]);
        assert_eq!(f.unidentifiable, vec![3]);
        assert_eq!(f.base.len(), 2);
        let rules: Vec<Vec<(usize, String)>> = f
            .base
            .iter()
            .map(|b| b.columns.iter().map(|(p, k)| (*p, text(&sym, k))).collect())
            .collect();
        assert_eq!(
            rules,
            vec![
                vec![(0, "1".to_string()), (2, "a + b".to_string())],
                vec![(1, "1".to_string()), (2, "a^2".to_string())]
            ]
        );
        assert!(f.full_rank());
    }

    #[test]
    fn a_column_with_only_sums_is_regrouped_into_a_later_one() {
        // column 0 = (a + b) sin q has nothing to divide by; column 1 = sin q has, so column 0
        // regroups into it with the sum as coefficient.
        let mut sym = Sym::new();
        let [a, b, s, _] = atoms(&mut sym);
        let ab = sym.add(&a, &b);
        let col0 = sym.mul(&ab, &s);
        let f = form(&mut sym, vec![col0, s.clone()]);
        assert_eq!(f.base.len(), 1);
        let rule: Vec<(usize, String)> =
            f.base[0].columns.iter().map(|(p, k)| (*p, text(&sym, k))).collect();
        assert_eq!(rule, vec![(1, "1".to_string()), (0, "a + b".to_string())]);
        assert!(f.full_rank());
    }

    #[test]
    fn a_dependency_with_a_sum_as_divisor_is_regrouped_fraction_free() {
        // column 1 = column 0 / (a + b): neither column has a monomial coordinate, so column 0
        // becomes a fraction-free pivot and column 1 regroups into it with coefficient
        // 1 / (a + b), held as (a + b) / v with v = (a + b)² a once-per-parameter-set constant.
        let mut sym = Sym::new();
        let [a, b, s, c] = atoms(&mut sym);
        let ab = sym.add(&a, &b);
        let ab2 = sym.mul(&ab, &ab);
        let col0 = sym.mul(&ab2, &s);
        let col1 = sym.mul(&ab, &s);
        let f = form(&mut sym, vec![col0, col1, c]);
        assert_eq!(f.base.len(), 2);
        assert!(f.full_rank());
        let rule = &f.base[0].columns;
        assert_eq!(rule.iter().map(|(p, _)| *p).collect::<Vec<_>>(), vec![0, 1]);
        let env = Env { params: &[0.3, 0.9], q: &[0.4], qd: &[] };
        let k = sym.eval(&rule[1].1, &env);
        assert!((k - 1.0 / 1.2).abs() < 1e-14, "coefficient {k}, want 1/(a + b)");
    }

    #[test]
    fn identities_between_state_monomials_are_caught_numerically() {
        // sin(2q) and 2 sin q cos q are different atoms but the same function.
        let mut sym = Sym::new();
        let [_, _, s, c] = atoms(&mut sym);
        let q = sym.coord(0);
        let q2 = sym.scale(&q, Rational::int(2));
        let (s2, _) = sym.sin_cos(&q2).expect("an angle");
        let sc = sym.mul(&s, &c);
        let sc2 = sym.scale(&sc, Rational::int(2));
        let f = form(&mut sym, vec![s2, sc2]);
        assert_eq!(f.base.len(), 2);
        assert_eq!(f.dependent, vec![1]);
    }

    #[test]
    fn numerical_dependence_threshold() {
        let rows: Vec<Vec<f64>> =
            (0..8).map(|i| vec![1.0, i as f64, 2.0 + 3.0 * i as f64, (i * i) as f64]).collect();
        assert_eq!(dependent_columns(&rows, 4), vec![2]);
    }
}
