//! S(q): the user's, checked (A S = 0, full column rank), or solved from [A; H] q̇ = [0; ν] by
//! the adjugate (eqs. 3.6–3.8), dividing by det [A; H], which may depend on the configuration;
//! and Ṡ = Σ_j ∂S/∂q_j q̇_j.

use std::collections::HashMap;

use proc_macro2::Span;

use super::{
    generic_rank, internal, is_parameter_monomial, mat_mul, transpose, ConstraintError, Samples,
};
use crate::dynamics::lower::LowerExpr;
use crate::model::Model;
use crate::sym::print::Names;
use crate::sym::{Atom, Poly, Sym};

/// S(q), H (the rows defining ν, when derived) and det [A; H] when it depends on q.
pub(super) struct NullSpace {
    pub basis: Vec<Vec<Poly>>,
    pub velocity_map: Option<Vec<Vec<Poly>>>,
    pub singular_where: Option<Poly>,
}

/// Determinants of square minors of `k`, by Laplace expansion along the first remaining row,
/// memoised on (rows, columns) bit masks.
struct Minors<'a> {
    k: &'a [Vec<Poly>],
    memo: HashMap<(u64, u64), Poly>,
}

impl Minors<'_> {
    fn det(&mut self, sym: &mut Sym, rows: u64, cols: u64) -> Poly {
        if rows == 0 {
            return Poly::one();
        }
        if let Some(p) = self.memo.get(&(rows, cols)) {
            return p.clone();
        }
        let r = rows.trailing_zeros() as usize;
        let rest = rows & !(1 << r);
        let mut acc = Poly::zero();
        let mut sign = true;
        for c in 0..64 {
            if cols & (1 << c) == 0 {
                continue;
            }
            let e = &self.k[r][c];
            if !e.is_zero() {
                let e = e.clone();
                let minor = self.det(sym, rest, cols & !(1 << c));
                let t = sym.mul(&e, &minor);
                acc = if sign { sym.add(&acc, &t) } else { sym.sub(&acc, &t) };
            }
            sign = !sign;
        }
        self.memo.insert((rows, cols), acc.clone());
        acc
    }
}

/// S(q) for the constraint rows `rows` (m × n) and the model's `velocities(...)` or
/// `null_space`.
pub(super) fn solve(
    sym: &mut Sym,
    model: &Model,
    rows: &[Vec<Poly>],
    samples: &Samples,
    names: &Names<'_>,
) -> Result<NullSpace, ConstraintError> {
    let cons = &model.constraints;
    let n = model.coordinates.len();
    let mrows = rows.len();
    let k = n - mrows;
    let mut singular_where = None;
    let (basis, velocity_map) = match &cons.null_space {
        Some(user) => {
            let s: Vec<Vec<Poly>> = user
                .iter()
                .map(|r| r.iter().map(|e| sym.lower_expr(e)).collect::<Option<Vec<_>>>())
                .collect::<Option<Vec<_>>>()
                .ok_or_else(|| internal("null_space broke an invariant"))?;
            let as_ = mat_mul(sym, rows, &s);
            for (i, r) in as_.iter().enumerate() {
                for (j, e) in r.iter().enumerate() {
                    if !e.is_zero() {
                        return Err(ConstraintError {
                            span: cons.span.unwrap_or_else(Span::call_site),
                            message: format!(
                                "the given `null_space` is not in the null space of A(q): (A S)[{}][{}] = {} ≠ 0; \
                                 fix column {} of S (each column s must satisfy A(q) s = 0)",
                                i + 1,
                                j + 1,
                                sym.to_text(e, names),
                                j + 1
                            ),
                        });
                    }
                }
            }
            let cols = transpose(&s);
            if generic_rank(sym, &cols, samples) < k {
                return Err(ConstraintError {
                    span: cons.span.unwrap_or_else(Span::call_site),
                    message:
                        "the columns of the given `null_space` are linearly dependent: S(q) must \
                              have full column rank; replace a column that is a combination of the \
                              others by a motion the constraints allow that they do not cover"
                            .into(),
                });
            }
            (s, None)
        }
        None => {
            let mut h = Vec::with_capacity(k);
            for v in &cons.velocities {
                let def =
                    v.definition.as_ref().ok_or_else(|| internal("velocity without definition"))?;
                let p =
                    sym.lower_expr(def).ok_or_else(|| internal("velocity broke an invariant"))?;
                let mut row = vec![Poly::zero(); n];
                for (mono, c) in p.terms() {
                    let vels: Vec<_> = mono
                        .iter()
                        .filter(|&&(a, _)| matches!(sym.atom(a).atom, Atom::Vel(_)))
                        .copied()
                        .collect();
                    let [(a, 1)] = vels.as_slice() else {
                        return Err(ConstraintError {
                            span: v.ident.span(),
                            message: format!(
                                "`{}` must be linear in the rates `dot(q)`, a sum of constant × `dot(q)` terms",
                                v.ident
                            ),
                        });
                    };
                    let Atom::Vel(j) = sym.atom(*a).atom else { unreachable!() };
                    let rest: Vec<_> = mono.iter().filter(|&&(b, _)| b != *a).copied().collect();
                    let t = sym.mul_term(&Poly::one(), &rest, *c);
                    row[j] = sym.add(&row[j], &t);
                }
                h.push(row);
            }
            let mut full = rows.to_vec();
            full.extend(h.iter().cloned());
            let all = (1u64 << n) - 1;
            let mut minors = Minors { k: &full, memo: HashMap::new() };
            let det = minors.det(sym, all, all);
            let vel_names: Vec<String> =
                cons.velocities.iter().map(|v| v.ident.to_string()).collect();
            if det.is_zero() {
                return Err(ConstraintError {
                    span: cons.velocities[0].ident.span(),
                    message: format!(
                        "the velocities ({}) do not determine q̇ together with the constraints: \
                         det [A; H] = 0, so some combination of them is already fixed by A(q) q̇ = 0; \
                         choose rates the constraints leave free",
                        vel_names.join(", ")
                    ),
                });
            }
            // A determinant that depends on the configuration (a closed loop, a leg whose
            // height another leg must match) makes S(q) = adj([A; H]) / det a rational function:
            // 1/det becomes an atom of its own, computed once per call, and S(q) is singular
            // where det vanishes (the pose where the chosen velocities stop determining q̇;
            // reported as `NULL_SPACE_SINGULAR` and by the runtime's checked calls).
            let inv_det = sym.reciprocal(&det).ok_or_else(|| internal("zero determinant"))?;
            if !is_parameter_monomial(sym, &det) {
                singular_where = Some(det.clone());
            }
            if singular_where.is_some() {
                if let Some(s) = solve_by_blocks(sym, rows, &h) {
                    return Ok(NullSpace { basis: s, velocity_map: Some(h), singular_where });
                }
            }
            // S_{i,κ} = adj([A;H])_{i, m+κ} / det = (−1)^{i+m+κ} det(minor without row m+κ, col i) / det
            let mut s = vec![vec![Poly::zero(); k]; n];
            for kappa in 0..k {
                let row = mrows + kappa;
                for i in 0..n {
                    let minor = minors.det(sym, all & !(1 << row), all & !(1 << i));
                    let mut e = sym.mul(&minor, &inv_det);
                    if (i + row) % 2 == 1 {
                        e = sym.neg(&e);
                    }
                    s[i][kappa] = e;
                }
            }
            (s, Some(h))
        }
    };
    Ok(NullSpace { basis, velocity_map, singular_where })
}

/// S(q) block by block, when ν selects coordinates (each row of H a single 1) and the
/// dependent columns of A(q) can be ordered into blocks, each solved from the blocks before it.
///
/// The adjugate of the whole [A; H] divides every entry by the full determinant and multiplies
/// it by a cofactor that carries every other block's determinant as a factor, which the
/// polynomial arithmetic cannot cancel: for a robot with a loop per leg (four-bar legs, eight
/// dependent rates) the cofactors, and Ṡ, their derivatives, grow past what expands in minutes.
/// Solving each block (a loop, a wheel's contact, a rolling row) with its own small adjugate
/// and 1/det_b keeps each entry the size of its own block's solution. `None` when ν is not a
/// selection or the dependent columns have no structurally non-singular pairing with the rows
/// (the adjugate then decides).
fn solve_by_blocks(sym: &mut Sym, rows: &[Vec<Poly>], h: &[Vec<Poly>]) -> Option<Vec<Vec<Poly>>> {
    let n = rows.first().map_or(0, Vec::len);
    let k = h.len();
    let mut s = vec![vec![Poly::zero(); k]; n];
    let mut known = vec![false; n];
    for (kappa, row) in h.iter().enumerate() {
        let mut ones = row.iter().enumerate().filter(|(_, e)| !e.is_zero());
        let (j, e) = ones.next()?;
        if ones.next().is_some() || *e != Poly::one() || known[j] {
            return None;
        }
        s[j][kappa] = Poly::one();
        known[j] = true;
    }
    let dependent: Vec<usize> = (0..n).filter(|&j| !known[j]).collect();
    let m = rows.len();
    if dependent.len() != m {
        return None;
    }
    let pairing = pair_rows_with_columns(rows, &dependent)?;
    for block in blocks_in_dependency_order(rows, &dependent, &pairing) {
        // The block's rows A_bb q̇_b = −Σ_{c outside} A_bc q̇_c, every q̇_c already in terms of ν.
        let cols: Vec<usize> = block.iter().map(|&r| dependent[pairing[r]]).collect();
        let mut rhs = vec![vec![Poly::zero(); k]; block.len()];
        for (b, &r) in block.iter().enumerate() {
            for c in (0..n).filter(|c| !cols.contains(c)) {
                if rows[r][c].is_zero() {
                    continue;
                }
                for kappa in 0..k {
                    if s[c][kappa].is_zero() {
                        continue;
                    }
                    let t = sym.mul(&rows[r][c], &s[c][kappa]);
                    rhs[b][kappa] = sym.sub(&rhs[b][kappa], &t);
                }
            }
        }
        let square: Vec<Vec<Poly>> =
            block.iter().map(|&r| cols.iter().map(|&c| rows[r][c].clone()).collect()).collect();
        let all = (1u64 << block.len()) - 1;
        let mut minors = Minors { k: &square, memo: HashMap::new() };
        let det = minors.det(sym, all, all);
        let inv_det = sym.reciprocal(&det)?;
        // q̇_b = adj(A_bb) rhs / det_b, adj(A_bb)_{i,r} = (−1)^{i+r} det(without row r, col i).
        for (i, &col) in cols.iter().enumerate() {
            for kappa in 0..k {
                let mut acc = Poly::zero();
                for (r, rhs_r) in rhs.iter().enumerate() {
                    if rhs_r[kappa].is_zero() {
                        continue;
                    }
                    let cofactor = minors.det(sym, all & !(1 << r), all & !(1 << i));
                    let t = sym.mul(&cofactor, &rhs_r[kappa]);
                    acc = if (i + r) % 2 == 0 { sym.add(&acc, &t) } else { sym.sub(&acc, &t) };
                }
                // Shared, so the blocks after this one (and Ṡ, by the chain rule on the
                // intermediate) refer to the rate instead of multiplying its expansion out.
                let rate = sym.mul(&acc, &inv_det);
                s[col][kappa] = sym.share(rate);
            }
        }
    }
    Some(s)
}

/// A perfect pairing of the rows with the dependent columns through structurally non-zero
/// entries (augmenting paths); `pairing[row]` is an index into `dependent`.
fn pair_rows_with_columns(rows: &[Vec<Poly>], dependent: &[usize]) -> Option<Vec<usize>> {
    let m = rows.len();
    let mut row_of_col: Vec<Option<usize>> = vec![None; dependent.len()];
    fn augment(
        r: usize,
        rows: &[Vec<Poly>],
        dependent: &[usize],
        seen: &mut [bool],
        row_of_col: &mut [Option<usize>],
    ) -> bool {
        for (c, &col) in dependent.iter().enumerate() {
            if rows[r][col].is_zero() || seen[c] {
                continue;
            }
            seen[c] = true;
            let free = match row_of_col[c] {
                None => true,
                Some(other) => augment(other, rows, dependent, seen, row_of_col),
            };
            if free {
                row_of_col[c] = Some(r);
                return true;
            }
        }
        false
    }
    for r in 0..m {
        let mut seen = vec![false; dependent.len()];
        if !augment(r, rows, dependent, &mut seen, &mut row_of_col) {
            return None;
        }
    }
    let mut pairing = vec![0; m];
    for (c, r) in row_of_col.iter().enumerate() {
        pairing[(*r)?] = c;
    }
    Some(pairing)
}

/// The rows grouped into the strongly connected blocks of "row r needs the rate row r' solves"
/// (Tarjan), each block after every block it needs.
fn blocks_in_dependency_order(
    rows: &[Vec<Poly>],
    dependent: &[usize],
    pairing: &[usize],
) -> Vec<Vec<usize>> {
    let m = rows.len();
    let needs: Vec<Vec<usize>> = (0..m)
        .map(|r| (0..m).filter(|&o| o != r && !rows[r][dependent[pairing[o]]].is_zero()).collect())
        .collect();
    struct Tarjan<'a> {
        needs: &'a [Vec<usize>],
        index: Vec<Option<usize>>,
        low: Vec<usize>,
        on_stack: Vec<bool>,
        stack: Vec<usize>,
        next: usize,
        blocks: Vec<Vec<usize>>,
    }
    impl Tarjan<'_> {
        fn visit(&mut self, v: usize) {
            self.index[v] = Some(self.next);
            self.low[v] = self.next;
            self.next += 1;
            self.stack.push(v);
            self.on_stack[v] = true;
            for i in 0..self.needs[v].len() {
                let w = self.needs[v][i];
                match self.index[w] {
                    None => {
                        self.visit(w);
                        self.low[v] = self.low[v].min(self.low[w]);
                    }
                    Some(iw) if self.on_stack[w] => self.low[v] = self.low[v].min(iw),
                    Some(_) => {}
                }
            }
            if Some(self.low[v]) == self.index[v] {
                let mut block = Vec::new();
                while let Some(w) = self.stack.pop() {
                    self.on_stack[w] = false;
                    block.push(w);
                    if w == v {
                        break;
                    }
                }
                block.sort_unstable();
                self.blocks.push(block);
            }
        }
    }
    let mut t = Tarjan {
        needs: &needs,
        index: vec![None; m],
        low: vec![0; m],
        on_stack: vec![false; m],
        stack: Vec::new(),
        next: 0,
        blocks: Vec::new(),
    };
    for v in 0..m {
        if t.index[v].is_none() {
            t.visit(v);
        }
    }
    t.blocks
}

/// Ṡ = Σ_j ∂S/∂q_j q̇_j, velocity atoms q̇_j.
pub(super) fn rate(sym: &mut Sym, null_space: &[Vec<Poly>]) -> Vec<Vec<Poly>> {
    let n = null_space.len();
    let k = null_space.first().map_or(0, Vec::len);
    let mut null_space_rate = vec![vec![Poly::zero(); k]; n];
    for i in 0..n {
        for kappa in 0..k {
            let mut acc = Poly::zero();
            for j in 0..n {
                let d = sym.diff(&null_space[i][kappa], j);
                if d.is_zero() {
                    continue;
                }
                let v = sym.vel(j);
                let t = sym.mul(&d, &v);
                acc = sym.add(&acc, &t);
            }
            null_space_rate[i][kappa] = acc;
        }
    }
    null_space_rate
}
