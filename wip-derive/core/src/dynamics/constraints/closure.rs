//! The involutive closure Δ* of span(S) by Lie brackets (Remark 3.1, eqs. 3.9–3.13), and the
//! holonomic constraints it implies, integrated where they are exact one-forms (eq. 3.14).

use super::{generic_rank, is_parameter_monomial, Field, Holonomic, Samples};
use crate::sym::eval::Env;
use crate::sym::{Poly, Rational, Sym};

/// Why the bracket search for Δ* stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ClosureStop {
    /// No bracket of the generators adds a direction.
    Involutive,
    /// Δ* is the whole tangent space: every constraint is nonholonomic.
    SpansEverything,
    /// This many brackets were computed without settling (the result is a lower bound).
    BracketBudget(usize),
}

impl core::fmt::Display for ClosureStop {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            ClosureStop::Involutive => {
                f.write_str("no bracket adds a direction: the distribution is involutive")
            }
            ClosureStop::SpansEverything => f.write_str("Δ* spans the whole configuration space"),
            ClosureStop::BracketBudget(n) => write!(f, "bracket budget ({n}) reached"),
        }
    }
}

/// Δ*'s generators, its dimension and why the bracket search stopped.
pub(super) struct Closure {
    pub fields: Vec<Field>,
    pub dimension: usize,
    pub stop: ClosureStop,
}

/// Brackets in the chapter's order, [s1, s2], [s1, s3], [s2, s3], …, kept when they raise the
/// generic rank, until Δ* spans the space, no bracket adds a direction, or the budget runs out.
pub(super) fn involutive_closure(
    sym: &mut Sym,
    null_space: &[Vec<Poly>],
    samples: &Samples,
) -> Closure {
    let n = null_space.len();
    let k = null_space.first().map_or(0, Vec::len);
    let mut fields: Vec<Field> = (0..k)
        .map(|c| Field {
            label: format!("s{}", c + 1),
            bracket_of: None,
            components: (0..n).map(|i| null_space[i][c].clone()).collect(),
        })
        .collect();
    let mut dim = generic_rank(
        sym,
        &fields.iter().map(|f| f.components.clone()).collect::<Vec<_>>(),
        samples,
    );
    let mut brackets_computed = 0usize;
    const BRACKET_BUDGET: usize = 64;
    let mut closure_stop = ClosureStop::Involutive;
    let mut next = 1;
    'outer: while next < fields.len() && dim < n {
        for i in 0..next {
            if brackets_computed >= BRACKET_BUDGET {
                closure_stop = ClosureStop::BracketBudget(BRACKET_BUDGET);
                break 'outer;
            }
            brackets_computed += 1;
            let b = bracket(sym, &fields[i].components, &fields[next].components);
            let mut trial: Vec<Vec<Poly>> = fields.iter().map(|f| f.components.clone()).collect();
            trial.push(b.clone());
            let r = generic_rank(sym, &trial, samples);
            if r > dim {
                dim = r;
                let label = format!("s{}", fields.len() + 1);
                fields.push(Field { label, bracket_of: Some((i, next)), components: b });
                if dim == n {
                    closure_stop = ClosureStop::SpansEverything;
                    break 'outer;
                }
            }
        }
        next += 1;
    }
    Closure { fields, dimension: dim, stop: closure_stop }
}

/// Lie bracket `[f, g] = (∂g/∂q) f − (∂f/∂q) g` (chapter eq. 3.10).
fn bracket(sym: &mut Sym, f: &[Poly], g: &[Poly]) -> Vec<Poly> {
    let n = f.len();
    (0..n)
        .map(|a| {
            let mut s = Poly::zero();
            for j in 0..n {
                if !f[j].is_zero() {
                    let d = sym.diff(&g[a], j);
                    let t = sym.mul(&d, &f[j]);
                    s = sym.add(&s, &t);
                }
                if !g[j].is_zero() {
                    let d = sym.diff(&f[a], j);
                    let t = sym.mul(&d, &g[j]);
                    s = sym.sub(&s, &t);
                }
            }
            s
        })
        .collect()
}

/// Finds constant combinations λ of A's rows with λᵀA independent of q and annihilating every
/// generator of Δ*: exact one-forms, which integrate to `Σ_j ω_j q_j = const` (eq. 3.14 for the
/// chapter's platform). λ is found numerically, rounded to a small rational, and then verified
/// symbolically; nothing unverified is reported.
pub(super) fn integrate_holonomic(
    sym: &mut Sym,
    a: &[Vec<Poly>],
    fields: &[Field],
    h: usize,
    samples: &Samples,
) -> Vec<Holonomic> {
    if h != 1 {
        // One exact form is the common case (and the chapter's); several would need a basis of
        // the annihilator, which this search does not attempt.
        return Vec::new();
    }
    let m = a.len();
    let n = a.first().map_or(0, Vec::len);
    let (p, q) = &samples.points[0];
    let env = Env { params: p, q, qd: &[] };
    let extra: Vec<&Field> = fields.iter().filter(|f| f.bracket_of.is_some()).collect();
    // W[i][k] = (A g_k)_i; λ solves λᵀ W = 0.
    let w: Vec<Vec<f64>> = (0..m)
        .map(|i| {
            extra
                .iter()
                .map(|f| {
                    (0..n)
                        .map(|j| sym.eval(&a[i][j], &env) * sym.eval(&f.components[j], &env))
                        .sum()
                })
                .collect()
        })
        .collect();
    // Left null vector of W by trying λ with small integer entries in {−2..2}: enough for the
    // sums and differences of wheel rows that occur in practice.
    let mut candidates: Vec<Vec<i128>> = vec![vec![]];
    for _ in 0..m {
        candidates = candidates
            .into_iter()
            .flat_map(|c| {
                (-2..=2).map(move |x| {
                    let mut d = c.clone();
                    d.push(x);
                    d
                })
            })
            .collect();
    }
    for lambda in candidates {
        if lambda.iter().all(|&x| x == 0)
            || lambda.iter().find(|&&x| x != 0).is_some_and(|&x| x < 0)
        {
            continue;
        }
        let ok = (0..extra.len()).all(|kk| {
            let s: f64 = (0..m).map(|i| lambda[i] as f64 * w[i][kk]).sum();
            s.abs() < 1e-9
        });
        if !ok {
            continue;
        }
        let form: Vec<Poly> = (0..n)
            .map(|j| {
                let mut acc = Poly::zero();
                for i in 0..m {
                    let t = sym.scale(&a[i][j], Rational::int(lambda[i]));
                    acc = sym.add(&acc, &t);
                }
                acc
            })
            .collect();
        let constant = form.iter().all(|p| sym.deps_of(p).0 == 0);
        if !constant || form.iter().all(Poly::is_zero) {
            continue;
        }
        let annihilates = fields.iter().all(|f| {
            let mut acc = Poly::zero();
            for j in 0..n {
                let t = sym.mul(&form[j], &f.components[j]);
                acc = sym.add(&acc, &t);
            }
            acc.is_zero()
        });
        if !annihilates {
            continue;
        }
        let Some(solved_for) = form.iter().position(|p| is_parameter_monomial(sym, p)) else {
            continue;
        };
        let Some(inv) = sym.recip(&form[solved_for]) else { continue };
        let mut solution = Poly::zero();
        for (j, w) in form.iter().enumerate() {
            if j == solved_for || w.is_zero() {
                continue;
            }
            let qj = sym.coord(j);
            let t = sym.mul(w, &inv);
            let t = sym.mul(&t, &qj);
            solution = sym.sub(&solution, &t);
        }
        return vec![Holonomic { form, solved_for, solution }];
    }
    Vec::new()
}
