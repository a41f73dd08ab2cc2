//! The O(n²) part of the generated Christoffel-consistent C(q, q̇) and of M(q) in their pair
//! forms: the products of per-node vectors the generated code has computed (O(n) of them,
//! symbolically specialised), in loops the compiler vectorises; and, for the node forms, the
//! dense per-node arithmetic before them (ground inertias, their rates, momenta, subtree sums) in
//! loops over the nodes. `wip-derive` documents the vectors (`dynamics::coriolis::CoriolisPairs`,
//! `CoriolisNodes`, `MassNodes`, after Echeandia and Wensing 2021).

use nalgebra::SMatrix;

use super::__private::mul_add;
use crate::Scalar;

/// The rows a pair product computes at a time: the `f64` lanes of an AVX2 vector. Families are
/// stored for a multiple of this many nodes (zero padding), so every product runs whole chunks:
/// a chunk's four rows are independent sums, where a row left to a scalar remainder is a chain
/// of six dependent fused multiply-adds (at 30 nodes the remainders took three quarters of the
/// pair products' time).
const LANES: usize = 4;

/// Rows `r0 .. r0 + 4` of component `c` of a family.
#[inline(always)]
fn rows<T: Scalar, const P: usize>(ys: &Family<T, P>, c: usize, r0: usize) -> [T; LANES] {
    // One bounds check for the four rows, so that they load as one vector; the callers' chunks
    // lie within the padded families, so the check never fails (and the compiler drops it).
    *ys[c][r0..].first_chunk::<LANES>().expect("a chunk within the padded families")
}

/// Rows `r0 .. r0 + 4` of `Σ_c x_c ys_c[row]`, each row's terms added in order from the first
/// product on.
#[inline(always)]
fn dot_chunk<T: Scalar, const P: usize>(x: &[T; 6], ys: &Family<T, P>, r0: usize) -> [T; LANES] {
    let y = rows(ys, 0, r0);
    let mut acc: [T; LANES] = core::array::from_fn(|l| x[0] * y[l]);
    for (c, &xc) in x.iter().enumerate().skip(1) {
        let y = rows(ys, c, r0);
        for l in 0..LANES {
            acc[l] = mul_add(xc, y[l], acc[l]);
        }
    }
    acc
}

/// [`dot_chunk`] added to `acc`, the terms in order.
#[inline(always)]
fn add_dot_chunk<T: Scalar, const P: usize>(
    mut acc: [T; LANES],
    x: &[T; 6],
    ys: &Family<T, P>,
    r0: usize,
) -> [T; LANES] {
    for (c, &xc) in x.iter().enumerate() {
        let y = rows(ys, c, r0);
        for l in 0..LANES {
            acc[l] = mul_add(xc, y[l], acc[l]);
        }
    }
    acc
}

/// Node `j`'s vector of the family `v` (stored component by component).
#[inline(always)]
fn node<T: Scalar, const N: usize>(v: &[[T; N]; 6], j: usize) -> [T; 6] {
    core::array::from_fn(|c| v[c][j])
}

/// One column's pair products, chunk by chunk of [`LANES`] rows from `r0`.
trait PairColumn<T> {
    /// The products of the rows `j ≤ k` (column k's ancestors among them).
    fn ancestor(&self, r0: usize) -> [T; LANES];
    /// The products of the rows `j > k` (column k's descendants among them).
    fn descendant(&self, r0: usize) -> [T; LANES];
}

/// Marks one iteration of a loop over chunks, so that the compiler does not vectorise the loop
/// itself: a chunk is already one vector, and LLVM, seeing a loop of at most `N / 4` iterations
/// on a target with masked vector instructions (AVX-512), folds it into 8 chunks at a time with
/// masked gathers and scatters (the 30-link M took 4.7 µs instead of 1.2 on an AMD Zen 5, 86 % of
/// it in those). An opaque no-op with side effects is a call the loop vectoriser cannot widen,
/// and it costs a store and nothing else; the four lanes of the chunk stay one vector.
#[inline(always)]
fn one_chunk() {
    core::hint::black_box(0u8);
}

/// Writes a chunk of four rows from `r0` into a column of `N` rows (the rows past `N`, padding,
/// dropped).
#[inline(always)]
fn write_chunk<T: Scalar, const N: usize>(column: &mut [T], r0: usize, values: [T; LANES]) {
    if r0 + LANES <= N {
        column[r0..r0 + LANES].copy_from_slice(&values);
    } else {
        for (o, x) in column[r0..].iter_mut().zip(values) {
            *o = x;
        }
    }
}

/// Column k's rows `0 .. 4 · (k / 4)`, the whole chunks before the one holding row k, from
/// `products` of each chunk's first row.
#[inline(always)]
fn ancestor_chunks<T: Scalar>(column: &mut [T], k: usize, products: impl Fn(usize) -> [T; LANES]) {
    for chunk in 0..k / LANES {
        one_chunk();
        let r0 = chunk * LANES;
        column[r0..r0 + LANES].copy_from_slice(&products(r0));
    }
}

/// Zeroes column k's rows before k that are not k's ancestors (their runs end at or before k),
/// if any are: `least_end`, the least end of the rows up to k, exceeds k when all are.
#[inline(always)]
fn zero_unrelated<T: Scalar>(column: &mut [T], k: usize, least_end: usize, ends: &[usize]) {
    if least_end <= k {
        for (j, o) in column[..k].iter_mut().enumerate() {
            if ends[j] <= k {
                *o = nalgebra::zero::<T>();
            }
        }
    }
}

/// The pair products of a tree whose node j's descendants are `j + 1 .. ends[j]`, column by
/// column (the result is column-major): column k's rows `j ≤ k` are `ancestor`, kept where j
/// is an ancestor of k; its rows `k < j < ends[k]` are `descendant`; every other entry is zero.
///
/// Each column runs whole chunks of [`LANES`] rows over the families' padded nodes: the chunk
/// holding row k computes both products, writes the descendants' and then the ancestors' over
/// its rows up to k, and the rows past the last descendant are zeroed after. The rows before k are computed without asking which of
/// them are k's ancestors: in a chain (and along any unbranched path from a root) all are, and
/// where a column has rows that are not (the subtrees of earlier siblings of k's ancestors,
/// the earlier roots) they are zeroed after the column is written.
#[inline(always)]
fn pair_columns<T: Scalar, const N: usize, const P: usize, C: PairColumn<T>>(
    ends: &[usize; N],
    column_of: impl Fn(usize) -> C,
) -> SMatrix<T, N, N> {
    const { assert!(P >= N && P.is_multiple_of(LANES), "the families hold whole chunks of nodes") };
    let zero = nalgebra::zero::<T>();
    let mut out = SMatrix::<T, N, N>::zeros();
    // The least end of the rows up to k: k's rows before it are all its ancestors iff it
    // exceeds k.
    let mut least_end = N;
    for k in 0..N {
        least_end = least_end.min(ends[k]);
        let end = ends[k].clamp(k + 1, N);
        let products = column_of(k);
        let column = &mut out.as_mut_slice()[k * N..(k + 1) * N];
        let last = k / LANES;
        ancestor_chunks(column, k, |r0| products.ancestor(r0));
        // The chunk holding row k: its rows up to k from the ancestors' products, the rest
        // from the descendants'.
        let r0 = last * LANES;
        // (Written twice rather than blended lane by lane, which the compiler did in scalars.)
        let (up, down) = (products.ancestor(r0), products.descendant(r0));
        write_chunk::<T, N>(column, r0, down);
        for (o, x) in column[r0..=k].iter_mut().zip(up) {
            *o = x;
        }
        // The descendants' chunks, whole; then the rows past the last descendant in the last
        // of them (and in the chunk of row k) back to zero.
        let chunks = end.div_ceil(LANES).min(P / LANES);
        // (The whole chunks in a loop, the one the column's end cuts after it: a loop that
        // may write part of a chunk is compiled for half vectors.)
        let whole = chunks.min(N / LANES);
        for chunk in last + 1..whole {
            one_chunk();
            let r0 = chunk * LANES;
            column[r0..r0 + LANES].copy_from_slice(&products.descendant(r0));
        }
        if whole < chunks && last < whole {
            write_chunk::<T, N>(column, whole * LANES, products.descendant(whole * LANES));
        }
        for o in &mut column[end..(chunks.max(last + 1) * LANES).min(N)] {
            *o = zero;
        }
        zero_unrelated(column, k, least_end, ends);
    }
    out
}

/// `C` from the node vectors `v = [S, Ṡ, F, I^C S, B^{Cᵀ} S]` (each `v[f][component][node]`,
/// ground coordinates, stored for `P ≥ N` nodes, `P` a multiple of four, the rest zero padding)
/// of a tree whose node j's descendants are `j + 1 .. ends[j]`:
/// `C_jk = S_jᵀ F_k` for `j ≤ k < ends[j]`, `C_kj = (I^C S)_kᵀ Ṡ_j + (B^{Cᵀ} S)_kᵀ S_j` for
/// `j < k < ends[j]`, zero for pairs where neither node descends from the other.
///
/// The result is written column by column (it is column-major), each column k in chunks of four
/// rows: the rows j ≤ k (`C_jk = S_jᵀ F_k`, zero where j is not an ancestor of k) and the rows
/// of k's descendants `k + 1 .. ends[k]`. The vectors are stored component by component, so
/// every chunk reads and writes consecutive numbers and vectorises, with no strided stores and
/// no mirror; each product adds its six terms in order through
/// [`mul_add`](super::__private::mul_add), fused where the generated sums are.
pub fn coriolis_pairs<T: Scalar, const N: usize, const P: usize>(
    v: &[[[T; P]; 6]; 5],
    ends: &[usize; N],
) -> SMatrix<T, N, N> {
    let [s, sd, f, a, b] = v;
    pairs_of::<T, N, P>(s, sd, f, a, b, ends)
}

/// Node `k`'s six numbers of a family stored component by component.
type Family<T, const N: usize> = [[T; N]; 6];

/// The `F` families stored in the constants `k` from slot `start` on, family by family,
/// component by component (the node kernels' node-frame inertias, which depend on the
/// parameters only). The generated code's `start` lies within `k`, so the conversion is checked
/// once and folded; a block that did not fit would panic, never read past the constants.
#[inline(always)]
pub fn constant_families<T, const K: usize, const P: usize, const F: usize>(
    k: &[T; K],
    start: usize,
) -> &[Family<T, P>; F] {
    let (rows, _) = k[start..start + F * 6 * P].as_chunks::<P>();
    let (families, _) = rows.as_chunks::<6>();
    families.first_chunk::<F>().expect("the families' block within the constants")
}

/// The first `C` and the last `L` of `V = C + L` families, as two arrays.
#[inline(always)]
pub fn split_families<T, const P: usize, const V: usize, const C: usize, const L: usize>(
    v: &[Family<T, P>; V],
) -> (&[Family<T, P>; C], &[Family<T, P>; L]) {
    const { assert!(C + L == V, "the families split in two") };
    let (computed, rest) = v.split_first_chunk::<C>().expect("C of the V families");
    (computed, rest.first_chunk::<L>().expect("L of the V families"))
}

/// [`coriolis_pairs`] of the families one by one.
#[inline(always)]
fn pairs_of<T: Scalar, const N: usize, const P: usize>(
    s: &Family<T, P>,
    sd: &Family<T, P>,
    f: &Family<T, P>,
    a: &Family<T, P>,
    b: &Family<T, P>,
    ends: &[usize; N],
) -> SMatrix<T, N, N> {
    /// Column k of C.
    struct Column<'a, T, const P: usize> {
        /// `F_k`, `Ṡ_k`, `S_k`.
        f: [T; 6],
        sd: [T; 6],
        s: [T; 6],
        /// The families the rows read: `S`, `I^C S`, `B^{Cᵀ} S`.
        rows: [&'a Family<T, P>; 3],
    }
    impl<T: Scalar, const P: usize> PairColumn<T> for Column<'_, T, P> {
        /// `C_jk = S_j · F_k`.
        #[inline(always)]
        fn ancestor(&self, r0: usize) -> [T; LANES] {
            dot_chunk(&self.f, self.rows[0], r0)
        }
        /// `C_jk = (I^C S)_j · Ṡ_k + (B^{Cᵀ} S)_j · S_k`.
        #[inline(always)]
        fn descendant(&self, r0: usize) -> [T; LANES] {
            add_dot_chunk(dot_chunk(&self.sd, self.rows[1], r0), &self.s, self.rows[2], r0)
        }
    }
    pair_columns::<T, N, P, _>(ends, |k| Column {
        f: node(f, k),
        sd: node(sd, k),
        s: node(s, k),
        rows: [s, a, b],
    })
}

/// `a × b`.
#[inline(always)]
fn cross<T: Scalar>(a: [T; 3], b: [T; 3]) -> [T; 3] {
    [
        mul_add(a[1], b[2], -(a[2] * b[1])),
        mul_add(a[2], b[0], -(a[0] * b[2])),
        mul_add(a[0], b[1], -(a[1] * b[0])),
    ]
}

/// `Ī x` for the symmetric `Ī` stored as `[xx, yy, zz, xy, xz, yz]`.
#[inline(always)]
fn symmetric_apply<T: Scalar>(i: &[T; 6], x: [T; 3]) -> [T; 3] {
    [
        mul_add(i[0], x[0], mul_add(i[3], x[1], i[4] * x[2])),
        mul_add(i[3], x[0], mul_add(i[1], x[1], i[5] * x[2])),
        mul_add(i[4], x[0], mul_add(i[5], x[1], i[2] * x[2])),
    ]
}

/// The rotational inertia about the origin, `Ī = tr(Σ) 1 − Σ`, of the second moments
/// `Σ = ∫ r rᵀ dm` (the pseudo-inertia's upper-left block) stored as `[xx, yy, zz, xy, xz, yz]`.
#[inline(always)]
fn rotational<T: Scalar>(sigma: &[T; 6]) -> [T; 6] {
    let trace = sigma[0] + sigma[1] + sigma[2];
    [trace - sigma[0], trace - sigma[1], trace - sigma[2], -sigma[3], -sigma[4], -sigma[5]]
}

/// `I [ω; v] = [Ī ω + h × v; m v − h × ω]` for the spatial inertia of rotational inertia `Ī`,
/// first moment `h` and mass `m` (`m = 0` for a pseudo-inertia's rate).
#[inline(always)]
fn inertia_apply<T: Scalar>(rot: &[T; 6], h: [T; 3], m: Option<T>, x: [T; 6]) -> [T; 6] {
    let (w, v) = ([x[0], x[1], x[2]], [x[3], x[4], x[5]]);
    let iw = symmetric_apply(rot, w);
    let hv = cross(h, v);
    let hw = cross(h, w);
    let mv = |k: usize| match m {
        Some(m) => mul_add(m, v[k], -hw[k]),
        None => -hw[k],
    };
    [iw[0] + hv[0], iw[1] + hv[1], iw[2] + hv[2], mv(0), mv(1), mv(2)]
}

/// The ground pseudo-inertias `T J Tᵀ` of the nodes' bodies from their node-frame ones and the
/// node frames' ground poses `T = [R p; 0 1]`: `h_g = R h + m p` and
/// `Σ_g = R Σ Rᵀ + p (R h)ᵀ + h_g pᵀ` (symmetric: `p gᵀ + g pᵀ + m p pᵀ` with `g = R h`).
/// `pose = [(R_00, R_01, R_02, R_10, R_11, R_12), (R_20, R_21, R_22, p_x, p_y, p_z)]`, `local`
/// and the result as in [`coriolis_nodes`], written into the families `out[0..6]` (`Σ`) and
/// `out[6..10]` (`h`, `m`) of the caller's storage for its sums.
#[inline(always)]
fn ground_inertias<T: Scalar, const P: usize, const F: usize>(
    pose: [&Family<T, P>; 2],
    local: [&Family<T, P>; 2],
    out: &mut [[T; P]; F],
) {
    const { assert!(F >= 10, "room for the second moments, the first moment and the mass") };
    let [a, b] = pose;
    let [sigma, moment] = local;
    for k in 0..P {
        let r =
            [[a[0][k], a[1][k], a[2][k]], [a[3][k], a[4][k], a[5][k]], [b[0][k], b[1][k], b[2][k]]];
        let p = [b[3][k], b[4][k], b[5][k]];
        let sg: [T; 6] = core::array::from_fn(|c| sigma[c][k]);
        let (h, m) = ([moment[0][k], moment[1][k], moment[2][k]], moment[3][k]);
        // R Σ, row by row (Σ symmetric), then (R Σ) Rᵀ's upper triangle.
        let rs: [[T; 3]; 3] = core::array::from_fn(|i| symmetric_apply(&sg, r[i]));
        let g: [T; 3] = core::array::from_fn(|i| {
            mul_add(r[i][0], h[0], mul_add(r[i][1], h[1], r[i][2] * h[2]))
        });
        let hg: [T; 3] = core::array::from_fn(|i| mul_add(m, p[i], g[i]));
        const PAIRS: [(usize, usize); 6] = [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)];
        for (c, &(i, j)) in PAIRS.iter().enumerate() {
            let rsr = mul_add(rs[i][0], r[j][0], mul_add(rs[i][1], r[j][1], rs[i][2] * r[j][2]));
            out[c][k] = mul_add(hg[i], p[j], mul_add(p[i], g[j], rsr));
        }
        for c in 0..3 {
            out[6 + c][k] = hg[c];
        }
        out[9][k] = m;
    }
}

/// Six consecutive families of `sums` from `first`, as one.
#[inline(always)]
fn family<T, const P: usize, const F: usize>(sums: &[[T; P]; F], first: usize) -> &Family<T, P> {
    sums[first..first + 6].try_into().expect("six families within the sums")
}

/// The number of subtree sums [`coriolis_nodes`] keeps per node: the pseudo-inertia `J` (second
/// moments 6, first moment 3, mass 1), its rate `J̇` (6 and 3; the mass does not change) and the
/// momentum `h = I v` (6).
const SUMS: usize = 25;

/// `C` from the node vectors `v = [S, Ṡ, V, R₀₁, R₂p]` and `local = [Σ, (h, m)]` (each
/// `v[f][component][node]`) of a tree whose node j's descendants are `j + 1 .. ends[j]` and
/// whose node k's parent is `parents[k]` (`k` itself at a root): in ground coordinates each
/// node's motion axis S, its rate `Ṡ = v_parent × S` and its twist `V = [ω; v]`; the node
/// frame's ground pose `T = [R p; 0 1]` as `R₀₁ = [R_00, R_01, R_02, R_10, R_11, R_12]` and
/// `R₂p = [R_20, R_21, R_22, p_x, p_y, p_z]`; and in the node frame the pseudo-inertia
/// `J = ∫ [r; 1] [r; 1]ᵀ dm` of the bodies the node carries, its second moments `Σ` as
/// `[xx, yy, zz, xy, xz, yz]` and its first moment and mass as `[h_x, h_y, h_z, m, 0, 0]`.
///
/// The generated code computes the kinematics, where the model's structure (joint axes,
/// offsets, zero parameters) folds away most of the work; what follows is the same dense
/// arithmetic at every node, done here in loops over the nodes:
/// - the ground pseudo-inertia `T J Tᵀ`, its rate `J̇ = Ω J + J Ωᵀ` (`Ω = [ω× v; 0 0]`) and
///   the momentum `h = I V` of each node;
/// - their subtree sums `I^C`, `İ^C` and `h^C`;
/// - `F = I^C Ṡ + ½ (İ^C S + S ×* h^C)`, `I^C S` and `B^{Cᵀ} S = ½ (İ^C S − S ×* h^C)`;
///
/// then the products of [`coriolis_pairs`]. `wip-derive`'s `dynamics::coriolis` derives the
/// formulas (after Echeandia and Wensing 2021) and emits them symbolically where that is cheaper.
///
/// The families hold `P ≥ N` nodes, `P` a multiple of four: the generated code pads them with
/// zeros, so that the loops over the nodes and the pair products run whole vectors, with no
/// node left to a scalar remainder (a third of the work at 6 nodes); the padding is computed on
/// (zeros, no division) and never read into an entry.
pub fn coriolis_nodes<T: Scalar, const N: usize, const P: usize>(
    v: &[Family<T, P>; 5],
    local: &[Family<T, P>; 2],
    ends: &[usize; N],
    parents: &[usize; N],
) -> SMatrix<T, N, N> {
    const { assert!(P >= N, "the families hold every node") };
    let [s, sd, twist, pose_a, pose_b] = v;
    let [local_sigma, local_moment] = local;
    let zero = nalgebra::zero::<T>();
    // sums[f][k]: Σ (0..6), first moment (6..9), mass (9), Σ̇ (10..16), its first moment
    // (16..19), h (19..25); the ground pseudo-inertias first, then their rates and momenta.
    // One array for every per-node number the kernel keeps (at 30 nodes each array it
    // zero-initialises is a `memset` of 1.5 kB per family), F, I^C S and B^{Cᵀ} S written over
    // the sums once they are read.
    let mut sums = [[zero; P]; SUMS];
    ground_inertias([pose_a, pose_b], [local_sigma, local_moment], &mut sums);
    for k in 0..P {
        let w = [twist[0][k], twist[1][k], twist[2][k]];
        let u = [twist[3][k], twist[4][k], twist[5][k]];
        let sg: [T; 6] = core::array::from_fn(|c| sums[c][k]);
        let h = [sums[6][k], sums[7][k], sums[8][k]];
        let m = sums[9][k];
        // Columns of Ω J above its zero last row: ω × J_{:3,b} + v J_{3,b}.
        let column = |b: usize| match b {
            0 => [sg[0], sg[3], sg[4]],
            1 => [sg[3], sg[1], sg[5]],
            _ => [sg[4], sg[5], sg[2]],
        };
        let oj: [[T; 3]; 3] = core::array::from_fn(|b| {
            let t = cross(w, column(b));
            [mul_add(u[0], h[b], t[0]), mul_add(u[1], h[b], t[1]), mul_add(u[2], h[b], t[2])]
        });
        let t = cross(w, h);
        let rate_moment = [mul_add(u[0], m, t[0]), mul_add(u[1], m, t[1]), mul_add(u[2], m, t[2])];
        // oj[b][a] is (Ω J)_ab; J̇ = Ω J + (Ω J)ᵀ above the last row.
        let rate = [
            oj[0][0] + oj[0][0],
            oj[1][1] + oj[1][1],
            oj[2][2] + oj[2][2],
            oj[1][0] + oj[0][1],
            oj[2][0] + oj[0][2],
            oj[2][1] + oj[1][2],
        ];
        let momentum =
            inertia_apply(&rotational(&sg), h, Some(m), [w[0], w[1], w[2], u[0], u[1], u[2]]);
        #[rustfmt::skip]
        let values: [T; SUMS - 10] = [
            rate[0], rate[1], rate[2], rate[3], rate[4], rate[5],
            rate_moment[0], rate_moment[1], rate_moment[2],
            momentum[0], momentum[1], momentum[2], momentum[3], momentum[4], momentum[5],
        ];
        for (sum, x) in sums[10..].iter_mut().zip(values) {
            sum[k] = x;
        }
    }
    sum_subtrees(&mut sums, parents);
    let half = nalgebra::convert::<f64, T>(0.5);
    for k in 0..P {
        let at_k: [T; SUMS] = core::array::from_fn(|f| sums[f][k]);
        let sum = |f: usize| at_k[f];
        let sk: [T; 6] = core::array::from_fn(|c| s[c][k]);
        let sdk: [T; 6] = core::array::from_fn(|c| sd[c][k]);
        let sg: [T; 6] = core::array::from_fn(sum);
        let h = [sum(6), sum(7), sum(8)];
        let rate: [T; 6] = core::array::from_fn(|c| sum(10 + c));
        let rate_moment = [sum(16), sum(17), sum(18)];
        let (n, p) = ([sum(19), sum(20), sum(21)], [sum(22), sum(23), sum(24)]);
        let rot = rotational(&sg);
        let ic_sd = inertia_apply(&rot, h, Some(sum(9)), sdk);
        let ic_s = inertia_apply(&rot, h, Some(sum(9)), sk);
        let rate_s = inertia_apply(&rotational(&rate), rate_moment, None, sk);
        // S ×* h^C = [ω_S × n + v_S × p; ω_S × p].
        let (ws, vs) = ([sk[0], sk[1], sk[2]], [sk[3], sk[4], sk[5]]);
        let (x, y, z) = (cross(ws, n), cross(vs, p), cross(ws, p));
        let s_h = [x[0] + y[0], x[1] + y[1], x[2] + y[2], z[0], z[1], z[2]];
        // F in sums[0..6], I^C S in sums[6..12], B^{Cᵀ} S in sums[12..18].
        for c in 0..6 {
            sums[c][k] = mul_add(half, rate_s[c] + s_h[c], ic_sd[c]);
            sums[6 + c][k] = ic_s[c];
            sums[12 + c][k] = half * (rate_s[c] - s_h[c]);
        }
    }
    let (f, a, b) = (family(&sums, 0), family(&sums, 6), family(&sums, 12));
    pairs_of(s, sd, f, a, b, ends)
}

/// Each family's subtree sums, in place: children come after their parents, so one backward
/// pass sums every subtree, each node's children added in descending order. A bad table (a
/// parent not before its child) is skipped rather than indexed.
///
/// A node's first child is the next node (numbered depth first), and in a chain it is its only
/// one: its sum goes to its parent in registers (`carry`), the other children's through the
/// parent's entry in memory. Added through memory alone, every node's sums waited for the
/// store of its child's before they could be loaded, a store-to-load round trip per node on the
/// chain's critical path, where the carry costs one addition.
#[inline(always)]
fn sum_subtrees<T: Scalar, const N: usize, const P: usize, const F: usize>(
    sums: &mut [[T; P]; F],
    parents: &[usize; N],
) {
    let mut carry = [nalgebra::zero::<T>(); F];
    let mut carried = false;
    for k in (0..N).rev() {
        // Node k's own numbers plus its later children's, then its first child's, last.
        let mut total: [T; F] = core::array::from_fn(|f| sums[f][k]);
        if carried {
            for (t, c) in total.iter_mut().zip(carry) {
                *t += c;
            }
        }
        for (sum, t) in sums.iter_mut().zip(total) {
            sum[k] = t;
        }
        let p = parents[k];
        carried = k > 0 && p == k - 1;
        if p < k && !carried {
            for (sum, t) in sums.iter_mut().zip(total) {
                sum[p] += t;
            }
        }
        carry = total;
    }
}

/// `M` from the node vectors `v = [S, R₀₁, R₂p]` and `local = [Σ, (h, m)]` (as for
/// [`coriolis_nodes`]): the
/// ground pseudo-inertias of the nodes' bodies, their subtree sums `I^C` and `I^C S` in a loop
/// over the nodes, then the products of [`mass_pairs`]; padded families as for
/// [`coriolis_nodes`].
pub fn mass_nodes<T: Scalar, const N: usize, const P: usize>(
    v: &[Family<T, P>; 3],
    local: &[Family<T, P>; 2],
    ends: &[usize; N],
    parents: &[usize; N],
) -> SMatrix<T, N, N> {
    const { assert!(P >= N, "the families hold every node") };
    let [s, pose_a, pose_b] = v;
    let [local_sigma, local_moment] = local;
    // The ground pseudo-inertias, then their subtree sums in place: I^C.
    // (I^C S written over I^C once read, as in [`coriolis_nodes`].)
    let mut sums = [[nalgebra::zero::<T>(); P]; 10];
    ground_inertias([pose_a, pose_b], [local_sigma, local_moment], &mut sums);
    sum_subtrees(&mut sums, parents);
    for k in 0..P {
        let sg: [T; 6] = core::array::from_fn(|c| sums[c][k]);
        let h = [sums[6][k], sums[7][k], sums[8][k]];
        let sk: [T; 6] = core::array::from_fn(|c| s[c][k]);
        let ic_s = inertia_apply(&rotational(&sg), h, Some(sums[9][k]), sk);
        for c in 0..6 {
            sums[c][k] = ic_s[c];
        }
    }
    mass_pairs_of(s, family(&sums, 0), ends)
}

/// `M` from the node vectors `v = [S, I^C S]` (as for [`coriolis_pairs`], padded the same way):
/// `M_jk = M_kj = S_jᵀ (I^C S)_k` for `j ≤ k < ends[j]`, zero for pairs where neither node
/// descends from the other.
pub fn mass_pairs<T: Scalar, const N: usize, const P: usize>(
    v: &[Family<T, P>; 2],
    ends: &[usize; N],
) -> SMatrix<T, N, N> {
    let [s, a] = v;
    mass_pairs_of::<T, N, P>(s, a, ends)
}

/// [`mass_pairs`] of the families one by one: the upper triangle in chunks of rows, as for
/// [`pair_columns`]' ancestors, then mirrored. (The descendants' products computed in chunks
/// too took as long again, and the chunk holding the diagonal, computed both ways and written
/// twice, more than either: LLVM left its four rows to scalar code.)
#[inline(always)]
fn mass_pairs_of<T: Scalar, const N: usize, const P: usize>(
    s: &Family<T, P>,
    a: &Family<T, P>,
    ends: &[usize; N],
) -> SMatrix<T, N, N> {
    const { assert!(P >= N && P.is_multiple_of(LANES), "the families hold whole chunks of nodes") };
    let mut out = SMatrix::<T, N, N>::zeros();
    // The upper triangle column by column, M_jk = S_j · (I^C S)_k for the rows j ≤ k, in whole
    // chunks: the chunk holding the diagonal is written whole, its rows past k (products that
    // are no entry of M) overwritten by the mirror below. The least end of the rows up to k:
    // k's rows before it are all its ancestors iff it exceeds k.
    let mut least_end = N;
    for k in 0..N {
        least_end = least_end.min(ends[k]);
        let ak = node(a, k);
        let column = &mut out.as_mut_slice()[k * N..(k + 1) * N];
        ancestor_chunks(column, k, |r0| dot_chunk(&ak, s, r0));
        let r0 = k / LANES * LANES;
        write_chunk::<T, N>(column, r0, dot_chunk(&ak, s, r0));
        zero_unrelated(column, k, least_end, ends);
    }
    // The lower triangle from the upper: M_kj = M_jk, the same six products added in the same
    // order as (I^C S)_j · S_k (multiplication commutes exactly), so the matrix is what the
    // descendants' products gave, at half the products.
    for k in 0..N {
        one_chunk();
        for j in k + 1..N {
            out[(j, k)] = out[(k, j)];
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The 6×6 `x̃` of a 3-vector, `x̃ y = x × y`.
    fn tilde(x: &[f64]) -> nalgebra::Matrix3<f64> {
        nalgebra::Matrix3::new(0.0, -x[2], x[1], x[2], 0.0, -x[0], -x[1], x[0], 0.0)
    }

    /// `v×` for a motion vector `[ω; v]`, as a 6×6 matrix.
    fn motion_cross(v: &[f64; 6]) -> nalgebra::Matrix6<f64> {
        let mut x = nalgebra::Matrix6::zeros();
        let (w, u) = (tilde(&v[..3]), tilde(&v[3..]));
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&w);
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&w);
        x.fixed_view_mut::<3, 3>(3, 0).copy_from(&u);
        x
    }

    /// C of a tree from its nodes by the definition summed over bodies (Echeandia and Wensing
    /// 2021, eq. 13): `C = Σ_i J_iᵀ (I_i J̇_i + B(I_i, v_i) J_i)` with `J_i`'s columns the axes
    /// `S_k` of the nodes from the root to i, `J̇_i`'s the rates `Ṡ_k`, and
    /// `B(I, v) = ½ [v×* I − I v× + (I v)×̄]`, `(f ×̄) w = w ×* f`: 6×6 matrices throughout,
    /// where [`coriolis_nodes`] uses subtree sums of pseudo-inertias, their rates and momenta.
    const N: usize = 5;
    const ENDS: [usize; N] = [5, 3, 3, 5, 5];
    const PARENTS: [usize; N] = [0, 0, 1, 0, 3];

    /// The test tree's node data: families `[S, Ṡ, V]` of fixed pseudo-random numbers, ground
    /// poses (rotations about varied axes, offsets) and node-frame pseudo-inertias (a dominant
    /// diagonal of second moments, a first moment, a mass); and each node's ground spatial
    /// inertia, from `T J Tᵀ` as 4×4 matrices.
    #[allow(clippy::type_complexity)]
    fn tree(
    ) -> ([Family<f64, N>; 3], [Family<f64, N>; 2], [Family<f64, N>; 2], Vec<nalgebra::Matrix6<f64>>)
    {
        let x = |f: usize, c: usize, k: usize| ((f * 37 + c * 11 + k * 5) % 17) as f64 / 7.0 - 1.0;
        let mut motion = [[[0.0f64; N]; 6]; 3];
        for (f, family) in motion.iter_mut().enumerate() {
            for (c, comp) in family.iter_mut().enumerate() {
                for (k, y) in comp.iter_mut().enumerate() {
                    *y = x(f, c, k);
                }
            }
        }
        let (mut pose, mut local) = ([[[0.0f64; N]; 6]; 2], [[[0.0f64; N]; 6]; 2]);
        let mut inertias = Vec::new();
        for k in 0..N {
            let axis = nalgebra::Vector3::new(1.0, 0.3 * k as f64, -0.5).normalize();
            let r = nalgebra::Rotation3::from_axis_angle(
                &nalgebra::Unit::new_normalize(axis),
                0.4 + 0.7 * k as f64,
            );
            let p = nalgebra::Vector3::new(0.1 * k as f64, -0.2, 0.05 + 0.1 * k as f64);
            for c in 0..3 {
                pose[0][c][k] = r[(0, c)];
                pose[0][3 + c][k] = r[(1, c)];
                pose[1][c][k] = r[(2, c)];
                pose[1][3 + c][k] = p[c];
            }
            let sg =
                [0.5 + 0.1 * k as f64, 0.6, 0.7 - 0.05 * k as f64, 0.02, -0.03, 0.01 * k as f64];
            let (h, m) = ([0.1, -0.05 * k as f64, 0.2], 1.0 + 0.2 * k as f64);
            for c in 0..6 {
                local[0][c][k] = sg[c];
            }
            for c in 0..3 {
                local[1][c][k] = h[c];
            }
            local[1][3][k] = m;
            #[rustfmt::skip]
            let j = nalgebra::Matrix4::new(
                sg[0], sg[3], sg[4], h[0],
                sg[3], sg[1], sg[5], h[1],
                sg[4], sg[5], sg[2], h[2],
                h[0], h[1], h[2], m,
            );
            let mut t = nalgebra::Matrix4::identity();
            t.fixed_view_mut::<3, 3>(0, 0).copy_from(r.matrix());
            t.fixed_view_mut::<3, 1>(0, 3).copy_from(&p);
            let jg = t * j * t.transpose();
            let sigma = jg.fixed_view::<3, 3>(0, 0).into_owned();
            let bar = nalgebra::Matrix3::identity() * sigma.trace() - sigma;
            let hx = tilde(&[jg[(0, 3)], jg[(1, 3)], jg[(2, 3)]]);
            let mut i = nalgebra::Matrix6::zeros();
            i.fixed_view_mut::<3, 3>(0, 0).copy_from(&bar);
            i.fixed_view_mut::<3, 3>(0, 3).copy_from(&hx);
            i.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-hx));
            i.fixed_view_mut::<3, 3>(3, 3).copy_from(&(nalgebra::Matrix3::identity() * jg[(3, 3)]));
            inertias.push(i);
        }
        (motion, pose, local, inertias)
    }

    /// Node i's Jacobian: the columns of family `f` at the nodes from the root to i.
    fn jacobian(family: &Family<f64, N>, i: usize) -> nalgebra::SMatrix<f64, 6, N> {
        let mut jac = nalgebra::SMatrix::<f64, 6, N>::zeros();
        let mut k = i;
        loop {
            jac.set_column(k, &nalgebra::Vector6::from_fn(|c, _| family[c][k]));
            if PARENTS[k] == k {
                return jac;
            }
            k = PARENTS[k];
        }
    }

    /// C of a tree from its nodes by the definition summed over bodies (Echeandia and Wensing
    /// 2021, eq. 13): `C = Σ_i J_iᵀ (I_i J̇_i + B(I_i, v_i) J_i)` with `J_i`'s columns the axes
    /// `S_k` of the nodes from the root to i, `J̇_i`'s the rates `Ṡ_k`, and
    /// `B(I, v) = ½ [v×* I − I v× + (I v)×̄]`, `(f ×̄) w = w ×* f`: 6×6 matrices throughout,
    /// where [`coriolis_nodes`] uses ground pseudo-inertias and subtree sums of them, their rates
    /// and momenta. And M the same way, `M = Σ_i J_iᵀ I_i J_i`, against [`mass_nodes`].
    #[test]
    fn the_node_loops_give_c_and_m_summed_over_bodies() {
        let (motion, pose, local, inertias) = tree();
        let [s, sd, twists] = &motion;
        let mut expected = nalgebra::SMatrix::<f64, N, N>::zeros();
        let mut expected_m = nalgebra::SMatrix::<f64, N, N>::zeros();
        for i in 0..N {
            let twist: [f64; 6] = core::array::from_fn(|c| twists[c][i]);
            let (ii, vx) = (inertias[i], motion_cross(&twist));
            let star = -vx.transpose();
            let momentum = ii * nalgebra::Vector6::from(twist);
            let b = 0.5 * (star * ii - ii * vx);
            let (jac, jac_rate) = (jacobian(s, i), jacobian(sd, i));
            // B's last term, column by column: (I v)×̄ S = S ×* (I v).
            let mut b_jac = b * jac;
            for c in 0..N {
                let sc: [f64; 6] = core::array::from_fn(|r| jac[(r, c)]);
                let term = -motion_cross(&sc).transpose() * momentum;
                let mut column = b_jac.column_mut(c);
                column += 0.5 * term;
            }
            expected += jac.transpose() * (ii * jac_rate + b_jac);
            expected_m += jac.transpose() * ii * jac;
        }
        // The families padded with zeros past the last node, as the generated code stores them
        // (to a multiple of four).
        fn pad<const P: usize>(f: &Family<f64, N>) -> Family<f64, P> {
            core::array::from_fn(|c| core::array::from_fn(|k| if k < N { f[c][k] } else { 0.0 }))
        }
        let families = [s, sd, twists, &pose[0], &pose[1], &local[0], &local[1]];
        let v = families.map(pad::<8>);
        // The node-frame inertias as the generated code reads them, from its constants.
        let mut constants = [0.0; 3 + 2 * 6 * 8];
        constants[3..].copy_from_slice(v[5..].as_flattened().as_flattened());
        let local = constant_families(&constants, 3);
        assert_eq!(local, &[v[5], v[6]]);
        let (computed, split) = split_families::<_, 8, 7, 5, 2>(&v);
        assert_eq!(split, local);
        let c = coriolis_nodes(computed, local, &ENDS, &PARENTS);
        let [vs, _, _, va, vb, _, _] = v;
        let m = mass_nodes(&[vs, va, vb], local, &ENDS, &PARENTS);
        for j in 0..N {
            for k in 0..N {
                assert!(
                    (c[(j, k)] - expected[(j, k)]).abs() <= 1e-12,
                    "C[{j}][{k}] = {} against {}",
                    c[(j, k)],
                    expected[(j, k)]
                );
                assert!(
                    (m[(j, k)] - expected_m[(j, k)]).abs() <= 1e-12,
                    "M[{j}][{k}] = {} against {}",
                    m[(j, k)],
                    expected_m[(j, k)]
                );
            }
        }
        // More padding gives the same matrices: the padding is never read into an entry.
        let padded = families.map(pad::<12>);
        let [ps, psd, pt, pa, pb, pl, pm] = padded;
        assert_eq!(coriolis_nodes(&[ps, psd, pt, pa, pb], &[pl, pm], &ENDS, &PARENTS), c);
        assert_eq!(mass_nodes(&[ps, pa, pb], &[pl, pm], &ENDS, &PARENTS), m);
        // The non-ancestor pairs are zero on both sides, and nothing else is.
        assert_eq!(expected.iter().filter(|x| **x == 0.0).count(), 8);
        assert_eq!(expected_m.iter().filter(|x| **x == 0.0).count(), 8);
    }

    /// `ends` of a tree given by its parents (`parents[k] < k`, `k` itself at a root), numbered
    /// depth first: node j's descendants are `j + 1 .. ends[j]`.
    fn ends_of<const N: usize>(parents: &[usize; N]) -> [usize; N] {
        let mut ends: [usize; N] = core::array::from_fn(|j| j + 1);
        for k in (0..N).rev() {
            if parents[k] < k {
                ends[parents[k]] = ends[parents[k]].max(ends[k]);
            }
        }
        ends
    }

    /// Every entry of [`coriolis_pairs`] and [`mass_pairs`] against the dot products written out,
    /// on a tree of `N` nodes with families stored for `P`.
    fn check_pairs<const N: usize, const P: usize>(parents: &[usize; N]) {
        let ends = ends_of(parents);
        let mut v = [[[0.0f64; P]; 6]; 5];
        for (f, family) in v.iter_mut().enumerate() {
            for (c, comp) in family.iter_mut().enumerate() {
                for (k, x) in comp.iter_mut().enumerate().take(N) {
                    *x = ((f * 37 + c * 11 + k * 5) % 17) as f64 / 7.0 - 1.0;
                }
            }
        }
        let dot = |x: usize, i: usize, y: usize, j: usize| -> f64 {
            (0..6).map(|c| v[x][c][i] * v[y][c][j]).sum()
        };
        let ancestor = |j: usize, k: usize| j <= k && k < ends[j];
        let c = coriolis_pairs(&v, &ends);
        let m = mass_pairs(&[v[0], v[3]], &ends);
        let mut unrelated = 0;
        for j in 0..N {
            for k in 0..N {
                let (expected, expected_m) = if ancestor(j, k) {
                    (dot(0, j, 2, k), dot(0, j, 3, k))
                } else if ancestor(k, j) {
                    (dot(3, j, 1, k) + dot(4, j, 0, k), dot(0, k, 3, j))
                } else {
                    unrelated += 1;
                    (0.0, 0.0)
                };
                assert!(
                    (c[(j, k)] - expected).abs() <= 1e-14,
                    "C[{j}][{k}] = {} against {expected}",
                    c[(j, k)]
                );
                assert!(
                    (m[(j, k)] - expected_m).abs() <= 1e-14,
                    "M[{j}][{k}] = {} against {expected_m}",
                    m[(j, k)]
                );
            }
        }
        // Not every entry is trivially zero: the unrelated pairs are the only zeros.
        assert_eq!(c.iter().filter(|x| **x == 0.0).count(), unrelated);
        assert_eq!(m.iter().filter(|x| **x == 0.0).count(), unrelated);
    }

    /// The subtree sums with the first child carried in registers are the sums added through
    /// memory, bit for bit (the same additions in the same order), on a tree with branches,
    /// runs, two roots and a bad entry (a parent after its child, skipped).
    #[test]
    fn subtree_sums_carry_the_first_child() {
        const PARENTS: [usize; 12] = [0, 0, 1, 2, 1, 7, 0, 6, 8, 8, 9, 10];
        let mut sums = [[0.0f64; 12]; 3];
        for (f, family) in sums.iter_mut().enumerate() {
            for (k, x) in family.iter_mut().enumerate() {
                *x = 1.0 / (1.0 + (f * 12 + k) as f64) + (k as f64).sqrt();
            }
        }
        let mut expected = sums;
        for k in (0..12).rev() {
            let p = PARENTS[k];
            if p < k {
                for sum in expected.iter_mut() {
                    sum[p] += sum[k];
                }
            }
        }
        sum_subtrees(&mut sums, &PARENTS);
        assert_eq!(sums, expected);
        // Node 0's sums are those of nodes 0..8 but 5 (whose parent, 7, comes after it; node 8
        // is the second root).
        let own = |k: usize| 1.0 / (1.0 + k as f64) + (k as f64).sqrt();
        let direct: f64 = (0..8).filter(|&k| k != 5).map(own).sum();
        assert!((sums[0][0] - direct).abs() <= 1e-14 * direct);
    }

    /// A tree of 5 nodes, numbered depth first: 0 → {1 → 2, 3 → 4}. Its pairs are the
    /// ancestor-descendant ones; (1, 3), (2, 3), (2, 4), (1, 4) are not and stay zero.
    #[test]
    fn entries_are_the_dot_products_of_ancestor_pairs() {
        assert_eq!(ends_of(&PARENTS), ENDS);
        check_pairs::<5, 8>(&PARENTS);
        check_pairs::<5, 12>(&PARENTS);
    }

    /// Trees across several chunks of four rows: subtrees that start and end inside a chunk
    /// and across chunk boundaries, a chain (every column's rows all ancestors or descendants),
    /// a star (every node a child of the root), and a last chunk with a single row.
    #[test]
    fn pair_products_across_chunks() {
        // 0 → {1 → {2 → 3, 4 → 5}, 6 → 7 → {8, 9 → 10}}.
        check_pairs::<11, 12>(&[0, 0, 1, 2, 1, 4, 0, 6, 7, 7, 9]);
        check_pairs::<11, 16>(&[0, 0, 1, 2, 1, 4, 0, 6, 7, 7, 9]);
        check_pairs::<9, 12>(&core::array::from_fn(|k| k.saturating_sub(1)));
        check_pairs::<9, 12>(&[0; 9]);
        // A chain and a star of 13 nodes in four chunks, a tree of 11 with three chunks of
        // padding.
        check_pairs::<13, 16>(&core::array::from_fn(|k| k.saturating_sub(1)));
        check_pairs::<13, 16>(&[0; 13]);
        check_pairs::<11, 24>(&[0, 0, 1, 2, 1, 4, 0, 6, 7, 7, 9]);
        // Two roots.
        check_pairs::<7, 8>(&[0, 0, 1, 3, 3, 4, 4]);
    }
}
