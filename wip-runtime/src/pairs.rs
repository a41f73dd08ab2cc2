//! The O(n²) part of the generated Christoffel-consistent C(q, q̇) and of M(q) in their pair
//! forms: the products of per-node vectors the generated code has computed (O(n) of them,
//! symbolically specialised), in a loop the compiler vectorises. `wip-derive` documents the vectors
//! (`dynamics::coriolis::CoriolisPairs`, after Echeandia and Wensing 2021).

use nalgebra::SMatrix;

use super::__private::mul_add;
use crate::Scalar;

/// `acc + Σ_c x_c ys_c[i]`, the terms added in order.
#[inline(always)]
fn add_dot<T: Scalar>(mut acc: T, x: &[T; 6], ys: &[&[T]; 6], i: usize) -> T {
    for c in 0..6 {
        acc = mul_add(x[c], ys[c][i], acc);
    }
    acc
}

/// `Σ_c x_c ys_c[i]`, from the first product on.
#[inline(always)]
fn dot<T: Scalar>(x: &[T; 6], ys: &[&[T]; 6], i: usize) -> T {
    let mut acc = x[0] * ys[0][i];
    for c in 1..6 {
        acc = mul_add(x[c], ys[c][i], acc);
    }
    acc
}

/// Node `j`'s vector of the family `v` (stored component by component).
#[inline(always)]
fn node<T: Scalar, const N: usize>(v: &[[T; N]; 6], j: usize) -> [T; 6] {
    core::array::from_fn(|c| v[c][j])
}

/// `C` from the node vectors `v = [S, Ṡ, F, I^C S, B^{Cᵀ} S]` (each `v[f][component][node]`,
/// ground coordinates) of a tree whose node j's descendants are `j + 1 .. ends[j]`:
/// `C_jk = S_jᵀ F_k` for `j ≤ k < ends[j]`, `C_kj = (I^C S)_kᵀ Ṡ_j + (B^{Cᵀ} S)_kᵀ S_j` for
/// `j < k < ends[j]`, zero for pairs where neither node descends from the other.
///
/// The vectors are stored component by component, so for a fixed j the products over k read
/// consecutive numbers; each product adds its six terms in order through
/// [`mul_add`](super::__private::mul_add), fused where the generated sums are.
pub fn coriolis_pairs<T: Scalar, const N: usize>(
    v: &[[[T; N]; 6]; 5],
    ends: &[usize; N],
) -> SMatrix<T, N, N> {
    let [s, sd, f, a, b] = v;
    let mut out = SMatrix::<T, N, N>::zeros();
    let mut row = [nalgebra::zero::<T>(); N];
    for j in 0..N {
        // The generated table always has j < ends[j] <= N; clamping keeps a bad one in bounds.
        let end = ends[j].clamp(j + 1, N);
        let (sj, sdj) = (node(s, j), node(sd, j));

        // Row j over the subtree: C_jk = S_j · F_k.
        let fk: [&[T]; 6] = core::array::from_fn(|c| &f[c][j..end]);
        let row = &mut row[..end - j];
        for (i, r) in row.iter_mut().enumerate() {
            *r = dot(&sj, &fk, i);
        }
        for (i, &r) in row.iter().enumerate() {
            out[(j, j + i)] = r;
        }

        // Column j below the diagonal: C_kj = (I^C S)_k · Ṡ_j + (B^{Cᵀ} S)_k · S_j.
        let ak: [&[T]; 6] = core::array::from_fn(|c| &a[c][j + 1..end]);
        let bk: [&[T]; 6] = core::array::from_fn(|c| &b[c][j + 1..end]);
        // Column-major: column j is entries j N .. (j + 1) N.
        let column = &mut out.as_mut_slice()[j * N + j + 1..j * N + end];
        for (i, o) in column.iter_mut().enumerate() {
            *o = add_dot(dot(&sdj, &ak, i), &sj, &bk, i);
        }
    }
    out
}

/// `M` from the node vectors `v = [S, I^C S]` (as for [`coriolis_pairs`]):
/// `M_jk = M_kj = S_jᵀ (I^C S)_k` for `j ≤ k < ends[j]`, zero for pairs where neither node
/// descends from the other.
pub fn mass_pairs<T: Scalar, const N: usize>(
    v: &[[[T; N]; 6]; 2],
    ends: &[usize; N],
) -> SMatrix<T, N, N> {
    let [s, a] = v;
    let mut out = SMatrix::<T, N, N>::zeros();
    for j in 0..N {
        let end = ends[j].clamp(j + 1, N);
        let sj = node(s, j);
        let ak: [&[T]; 6] = core::array::from_fn(|c| &a[c][j..end]);
        // Column j from the diagonal down (consecutive in memory), then mirrored into row j.
        let column = &mut out.as_mut_slice()[j * N + j..j * N + end];
        for (i, o) in column.iter_mut().enumerate() {
            *o = dot(&sj, &ak, i);
        }
        for k in j + 1..end {
            out[(j, k)] = out[(k, j)];
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A tree of 5 nodes, numbered depth first: 0 → {1 → 2, 3 → 4}. Its pairs are the
    /// ancestor-descendant ones; (1, 3), (2, 3), (2, 4), (1, 4) are not and stay zero. Each
    /// entry checked against the dot products written out.
    #[test]
    fn entries_are_the_dot_products_of_ancestor_pairs() {
        const N: usize = 5;
        let ends = [5, 3, 3, 5, 5];
        let mut v = [[[0.0f64; N]; 6]; 5];
        for (f, family) in v.iter_mut().enumerate() {
            for (c, comp) in family.iter_mut().enumerate() {
                for (k, x) in comp.iter_mut().enumerate() {
                    *x = ((f * 37 + c * 11 + k * 5) % 17) as f64 / 7.0 - 1.0;
                }
            }
        }
        let dot = |x: usize, i: usize, y: usize, j: usize| -> f64 {
            (0..6).map(|c| v[x][c][i] * v[y][c][j]).sum()
        };
        let ancestor = |j: usize, k: usize| j <= k && k < ends[j];
        let c = coriolis_pairs(&v, &ends);
        for j in 0..N {
            for k in 0..N {
                let expected = if ancestor(j, k) {
                    dot(0, j, 2, k)
                } else if ancestor(k, j) {
                    dot(3, j, 1, k) + dot(4, j, 0, k)
                } else {
                    0.0
                };
                assert!(
                    (c[(j, k)] - expected).abs() <= 1e-14,
                    "C[{j}][{k}] = {} against {expected}",
                    c[(j, k)]
                );
            }
        }
        // Not every entry is trivially zero: the non-ancestor pairs are the only zeros.
        assert_eq!(c.iter().filter(|x| **x == 0.0).count(), 8);

        let m = mass_pairs(&[v[0], v[3]], &ends);
        for j in 0..N {
            for k in 0..N {
                let expected = if ancestor(j, k) {
                    dot(0, j, 3, k)
                } else if ancestor(k, j) {
                    dot(0, k, 3, j)
                } else {
                    0.0
                };
                assert!((m[(j, k)] - expected).abs() <= 1e-14, "M[{j}][{k}]");
            }
        }
        assert_eq!(m.iter().filter(|x| **x == 0.0).count(), 8);
    }
}
