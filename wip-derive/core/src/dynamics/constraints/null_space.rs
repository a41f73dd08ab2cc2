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
    /// The blocks S was solved by, when it was ([`Blocks`]): Ṡ is solved by them too.
    pub blocks: Option<Blocks>,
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
            let vel_names: Vec<String> =
                cons.velocities.iter().map(|v| v.ident.to_string()).collect();
            let undetermined = || ConstraintError {
                span: cons.velocities[0].ident.span(),
                message: format!(
                    "the velocities ({}) do not determine q̇ together with the constraints: \
                     det [A; H] = 0, so some combination of them is already fixed by A(q) q̇ = 0; \
                     choose rates the constraints leave free",
                    vel_names.join(", ")
                ),
            };
            // A determinant that depends on the configuration (a closed loop, a leg whose
            // height another leg must match) makes S(q) a rational function: 1/det becomes an
            // atom of its own, computed once per call, and S(q) is singular where det vanishes
            // (the pose where the chosen velocities stop determining q̇; reported as
            // `NULL_SPACE_SINGULAR` and by the runtime's checked calls). When ν selects
            // coordinates the blocks give det [A; H] = ± Π det_b without expanding the whole
            // determinant, and S (and Ṡ) block by block.
            if let Some(layout) = Layout::of(sym, rows, &h) {
                if layout.blocks.iter().any(|b| b.det.is_zero()) {
                    return Err(undetermined());
                }
                let configuration_dependent =
                    layout.blocks.iter().any(|b| !is_parameter_monomial(sym, &b.det));
                // (A determinant without a reciprocal leaves it to the whole adjugate.)
                if let Some(blocks) =
                    configuration_dependent.then(|| layout.share(sym, rows)).flatten()
                {
                    let basis = blocks.solve(
                        sym,
                        rows,
                        &blocks.selection(n),
                        &vec![vec![Poly::zero(); k]; mrows],
                    );
                    let det = blocks.determinant(sym);
                    return Ok(NullSpace {
                        basis,
                        velocity_map: Some(h),
                        singular_where: Some(det),
                        blocks: Some(blocks),
                    });
                }
            }
            let mut full = rows.to_vec();
            full.extend(h.iter().cloned());
            let all = (1u64 << n) - 1;
            let mut minors = Minors { k: &full, memo: HashMap::new() };
            let det = minors.det(sym, all, all);
            if det.is_zero() {
                return Err(undetermined());
            }
            // The adjugate: S = adj([A; H]) / det.
            let inv_det = sym.reciprocal(&det).ok_or_else(|| internal("zero determinant"))?;
            if !is_parameter_monomial(sym, &det) {
                singular_where = Some(det.clone());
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
    Ok(NullSpace { basis, velocity_map, singular_where, blocks: None })
}

/// One diagonal block of [A; H] after pairing: the rows it solves for the rates of `cols`, and
/// its determinant expanded, for the tests of zero and of a parameter monomial.
struct BlockLayout {
    rows: Vec<usize>,
    cols: Vec<usize>,
    det: Poly,
}

/// [A; H] as blocks, when ν selects coordinates (each row of H a single 1) and the dependent
/// columns of A(q) can be ordered into blocks, each solved from the blocks before it: the
/// structure and each block's determinant, before anything is shared (the caller may find every
/// det_b a parameter monomial and take the adjugate instead).
struct Layout {
    /// `(j, κ)`: ν_κ is q̇_j.
    selected: Vec<(usize, usize)>,
    /// In dependency order: each block needs only the rates of the blocks before it.
    blocks: Vec<BlockLayout>,
    /// The sign of the row and column permutations that make [A; H] block-triangular.
    negative: bool,
}

impl Layout {
    /// `None` when ν is not a selection or the dependent columns have no structurally
    /// non-singular pairing with the rows (the whole adjugate then decides).
    fn of(sym: &mut Sym, rows: &[Vec<Poly>], h: &[Vec<Poly>]) -> Option<Layout> {
        let n = rows.first().map_or(0, Vec::len);
        let mut known = vec![false; n];
        let mut selected = Vec::with_capacity(h.len());
        for (kappa, row) in h.iter().enumerate() {
            let mut ones = row.iter().enumerate().filter(|(_, e)| !e.is_zero());
            let (j, e) = ones.next()?;
            if ones.next().is_some() || *e != Poly::one() || known[j] {
                return None;
            }
            known[j] = true;
            selected.push((j, kappa));
        }
        let dependent: Vec<usize> = (0..n).filter(|&j| !known[j]).collect();
        if dependent.len() != rows.len() {
            return None;
        }
        let pairing = pair_rows_with_columns(rows, &dependent)?;
        let mut blocks = Vec::new();
        // [A; H] with rows (H's, then each block's) and the columns paired with them is block
        // lower-triangular, its diagonal blocks H's identity and each A_bb.
        let mut row_order: Vec<usize> = (rows.len()..n).collect();
        let mut col_order: Vec<usize> = selected.iter().map(|&(j, _)| j).collect();
        for block in blocks_in_dependency_order(rows, &dependent, &pairing) {
            let cols: Vec<usize> = block.iter().map(|&r| dependent[pairing[r]]).collect();
            let square = square(rows, &block, &cols);
            let all = (1u64 << block.len()) - 1;
            // Expanded, so that a determinant zero only by a trigonometric identity shows.
            let det = Minors { k: &square, memo: HashMap::new() }.det(sym, all, all);
            row_order.extend(&block);
            col_order.extend(&cols);
            blocks.push(BlockLayout { rows: block, cols, det });
        }
        let negative = odd_permutation(&row_order) != odd_permutation(&col_order);
        Some(Layout { selected, blocks, negative })
    }

    /// Each block's entries, cofactors and 1/det_b as shared intermediates; `None` if a
    /// determinant has no reciprocal (the caller has ruled out zero).
    fn share(self, sym: &mut Sym, rows: &[Vec<Poly>]) -> Option<Blocks> {
        let mut blocks = Vec::with_capacity(self.blocks.len());
        for BlockLayout { rows: block, cols, .. } in self.blocks {
            let all = (1u64 << block.len()) - 1;
            // The solve multiplies entries, not their expansions: each entry of more than one
            // term an intermediate, so a cofactor of a 4 × 4 block is a handful of products
            // instead of the expansion of products of sums.
            let entries: Vec<Vec<Poly>> = square(rows, &block, &cols)
                .into_iter()
                .map(|row| {
                    row.into_iter().map(|e| if e.len() > 1 { sym.make_var(e) } else { e }).collect()
                })
                .collect();
            let mut minors = Minors { k: &entries, memo: HashMap::new() };
            let product = minors.det(sym, all, all);
            let inv_det = sym.reciprocal(&product)?;
            let adjugate = (0..block.len())
                .map(|i| {
                    (0..block.len())
                        .map(|r| {
                            let minor = minors.det(sym, all & !(1 << r), all & !(1 << i));
                            let minor = if (i + r) % 2 == 1 { sym.neg(&minor) } else { minor };
                            if minor.len() > 1 {
                                sym.make_var(minor)
                            } else {
                                minor
                            }
                        })
                        .collect()
                })
                .collect();
            blocks.push(Block { rows: block, cols, adjugate, product, inv_det });
        }
        Some(Blocks { selected: self.selected, blocks, negative: self.negative })
    }
}

/// The square block of `rows` at `block` × `cols`.
fn square(rows: &[Vec<Poly>], block: &[usize], cols: &[usize]) -> Vec<Vec<Poly>> {
    block.iter().map(|&r| cols.iter().map(|&c| rows[r][c].clone()).collect()).collect()
}

/// One diagonal block of [A; H], ready to solve with.
pub(super) struct Block {
    rows: Vec<usize>,
    cols: Vec<usize>,
    /// `adjugate[i][r] = (−1)^{i+r} det(A_bb without row r, column i)`.
    adjugate: Vec<Vec<Poly>>,
    /// det A_bb over the shared entries, as the code computes it.
    product: Poly,
    inv_det: Poly,
}

/// [A; H] solved block by block ([`Layout`], its pieces shared).
///
/// The adjugate of the whole [A; H] divides every entry by the full determinant and multiplies
/// it by a cofactor that carries every other block's determinant as a factor, which the
/// polynomial arithmetic cannot cancel: for a robot with a loop per leg (four-bar legs, eight
/// dependent rates) the cofactors, and Ṡ, their derivatives, grow past what expands in minutes.
/// Solving each block (a loop, a wheel's contact, a rolling row) with its own small adjugate
/// and 1/det_b keeps each entry the size of its own block's solution.
pub(super) struct Blocks {
    /// `(j, κ)`: ν_κ is q̇_j.
    selected: Vec<(usize, usize)>,
    /// In dependency order: each block needs only the rates of the blocks before it.
    blocks: Vec<Block>,
    /// The sign of the row and column permutations that make [A; H] block-triangular.
    negative: bool,
}

impl Blocks {
    /// The n × k matrix that is 1 where ν_κ is q̇_j and 0 elsewhere.
    fn selection(&self, n: usize) -> Vec<Vec<Poly>> {
        let mut s = vec![vec![Poly::zero(); self.selected.len()]; n];
        for &(j, kappa) in &self.selected {
            s[j][kappa] = Poly::one();
        }
        s
    }

    /// X with `A X = forcing` and the selected rows of X as `given`: block after block,
    /// `X_b = A_bb⁻¹ (forcing_b − Σ_{c ∉ b} A_bc X_c)`, every entry a shared intermediate so
    /// the blocks after it refer to it instead of multiplying its expansion out.
    fn solve(
        &self,
        sym: &mut Sym,
        rows: &[Vec<Poly>],
        given: &[Vec<Poly>],
        forcing: &[Vec<Poly>],
    ) -> Vec<Vec<Poly>> {
        let n = given.len();
        let k = self.selected.len();
        let mut x = given.to_vec();
        for block in &self.blocks {
            let mut rhs = vec![vec![Poly::zero(); k]; block.rows.len()];
            for (b, &r) in block.rows.iter().enumerate() {
                for kappa in 0..k {
                    rhs[b][kappa] = forcing[r][kappa].clone();
                }
                for c in (0..n).filter(|c| !block.cols.contains(c)) {
                    if rows[r][c].is_zero() {
                        continue;
                    }
                    for kappa in 0..k {
                        if x[c][kappa].is_zero() {
                            continue;
                        }
                        let t = sym.mul(&rows[r][c], &x[c][kappa]);
                        rhs[b][kappa] = sym.sub(&rhs[b][kappa], &t);
                    }
                }
                // Multiplied by every cofactor of the block's column: computed once.
                for e in &mut rhs[b] {
                    if e.len() > 1 {
                        *e = sym.make_var(std::mem::take(e));
                    }
                }
            }
            for (i, &col) in block.cols.iter().enumerate() {
                for kappa in 0..k {
                    let mut acc = Poly::zero();
                    for (r, rhs_r) in rhs.iter().enumerate() {
                        if rhs_r[kappa].is_zero() || block.adjugate[i][r].is_zero() {
                            continue;
                        }
                        let t = sym.mul(&block.adjugate[i][r], &rhs_r[kappa]);
                        acc = sym.add(&acc, &t);
                    }
                    let rate = sym.mul(&acc, &block.inv_det);
                    x[col][kappa] = sym.share(rate);
                }
            }
        }
        x
    }

    /// det [A; H] = ± Π det_b, each factor shared.
    fn determinant(&self, sym: &mut Sym) -> Poly {
        let mut det = Poly::one();
        for block in &self.blocks {
            let factor = sym.share(block.product.clone());
            det = sym.mul(&det, &factor);
        }
        if self.negative {
            sym.neg(&det)
        } else {
            det
        }
    }

    /// Ṡ from the derivative of A S = 0 and H S = I: ∂S/∂q_j solves A X = −(∂A/∂q_j) S with the
    /// selected rows of X zero, by the same blocks (their adjugates and 1/det_b), and
    /// Ṡ = Σ_j (∂S/∂q_j) q̇_j; so Ṡ is the size of S times the few terms of ∂A/∂q_j instead of
    /// the derivative of every quotient in S. Each ∂S/∂q_j is free of rates, so the rates stay
    /// outside the shared intermediates, where the reduced forms substitute q̇ = S ν.
    fn rate(&self, sym: &mut Sym, rows: &[Vec<Poly>], basis: &[Vec<Poly>]) -> Vec<Vec<Poly>> {
        let n = basis.len();
        let k = self.selected.len();
        let mut rate = vec![vec![Poly::zero(); k]; n];
        for j in 0..n {
            let mut forcing = vec![vec![Poly::zero(); k]; rows.len()];
            let mut any = false;
            for (r, row) in rows.iter().enumerate() {
                for (c, a) in row.iter().enumerate() {
                    let d = sym.diff(a, j);
                    if d.is_zero() {
                        continue;
                    }
                    for kappa in 0..k {
                        if basis[c][kappa].is_zero() {
                            continue;
                        }
                        let t = sym.mul(&d, &basis[c][kappa]);
                        forcing[r][kappa] = sym.sub(&forcing[r][kappa], &t);
                        any = true;
                    }
                }
            }
            if !any {
                continue;
            }
            let partial = self.solve(sym, rows, &vec![vec![Poly::zero(); k]; n], &forcing);
            let v = sym.vel(j);
            for (i, row) in partial.iter().enumerate() {
                for (kappa, e) in row.iter().enumerate() {
                    if e.is_zero() {
                        continue;
                    }
                    let t = sym.mul(e, &v);
                    rate[i][kappa] = sym.add(&rate[i][kappa], &t);
                }
            }
        }
        rate
    }
}

/// Whether the permutation `p` (of 0..p.len()) is odd (counted by its inversions).
fn odd_permutation(p: &[usize]) -> bool {
    let mut odd = false;
    for i in 0..p.len() {
        for j in i + 1..p.len() {
            if p[i] > p[j] {
                odd = !odd;
            }
        }
    }
    odd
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

/// Ṡ: by the blocks S was solved by, or Σ_j ∂S/∂q_j q̇_j (velocity atoms q̇_j).
pub(super) fn rate(sym: &mut Sym, rows: &[Vec<Poly>], null_space: &NullSpace) -> Vec<Vec<Poly>> {
    if let Some(blocks) = &null_space.blocks {
        return blocks.rate(sym, rows, &null_space.basis);
    }
    let null_space = &null_space.basis;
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
