//! The O(n²) part of the generated Christoffel-consistent C(q, q̇) and of M(q) in their pair
//! forms: the products of per-node vectors the generated code has computed (O(n) of them,
//! symbolically specialised), in loops the compiler vectorises; and, for the node forms, the
//! dense per-node arithmetic before them (ground inertias, their rates, momenta, subtree sums) in
//! loops over the nodes. `wip-derive` documents the vectors (`dynamics::coriolis::CoriolisPairs`,
//! `CoriolisNodes`, `MassNodes`, after Echeandia and Wensing 2021).

use nalgebra::SMatrix;

use super::__private::mul_add;
use crate::Scalar;

/// `acc + Σ_c x_c ys_c[j]`, the terms added in order.
#[inline(always)]
fn add_dot<T: Scalar, const P: usize>(mut acc: T, x: &[T; 6], ys: &[[T; P]; 6], j: usize) -> T {
    for c in 0..6 {
        acc = mul_add(x[c], ys[c][j], acc);
    }
    acc
}

/// `Σ_c x_c ys_c[j]`, from the first product on.
#[inline(always)]
fn dot<T: Scalar, const P: usize>(x: &[T; 6], ys: &[[T; P]; 6], j: usize) -> T {
    let mut acc = x[0] * ys[0][j];
    for c in 1..6 {
        acc = mul_add(x[c], ys[c][j], acc);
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
/// The result is written column by column (it is column-major), each column k in two runs: the
/// rows j ≤ k (`C_jk = S_jᵀ F_k`, zero where j is not an ancestor of k) and the rows of k's
/// descendants `k + 1 .. ends[k]`. The vectors are stored component by component, so both runs
/// read and write consecutive numbers and vectorise, with no strided stores and no mirror; each
/// product adds its six terms in order through [`mul_add`](super::__private::mul_add), fused
/// where the generated sums are.
pub fn coriolis_pairs<T: Scalar, const N: usize>(
    v: &[[[T; N]; 6]; 5],
    ends: &[usize; N],
) -> SMatrix<T, N, N> {
    let [s, sd, f, a, b] = v;
    pairs_of::<T, N, N>(s, sd, f, a, b, ends)
}

/// Node `k`'s six numbers of a family stored component by component.
type Family<T, const N: usize> = [[T; N]; 6];

/// [`coriolis_pairs`] of families stored for `P ≥ N` nodes (the rest padding).
fn pairs_of<T: Scalar, const N: usize, const P: usize>(
    s: &Family<T, P>,
    sd: &Family<T, P>,
    f: &Family<T, P>,
    a: &Family<T, P>,
    b: &Family<T, P>,
    ends: &[usize; N],
) -> SMatrix<T, N, N> {
    let zero = nalgebra::zero::<T>();
    let mut out = SMatrix::<T, N, N>::zeros();
    for k in 0..N {
        let (sk, sdk, fk) = (node(s, k), node(sd, k), node(f, k));
        let end = ends[k].clamp(k + 1, N);
        let column = &mut out.as_mut_slice()[k * N..(k + 1) * N];
        let (upper, lower) = column.split_at_mut(k + 1);
        // Rows j ≤ k, the ancestors of k among them: C_jk = S_j · F_k.
        for (j, o) in upper.iter_mut().enumerate() {
            *o = if k < ends[j] { dot(&fk, s, j) } else { zero };
        }
        // Rows k < j < ends[k], its descendants: C_jk = (I^C S)_j · Ṡ_k + (B^{Cᵀ} S)_j · S_k.
        for (i, o) in lower[..end - k - 1].iter_mut().enumerate() {
            let j = k + 1 + i;
            *o = add_dot(dot(&sdk, a, j), &sk, b, j);
        }
    }
    out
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
/// and the result `[Σ, (h, m)]` as in [`coriolis_nodes`].
#[inline(always)]
fn ground_inertias<T: Scalar, const N: usize>(
    pose: [&Family<T, N>; 2],
    local: [&Family<T, N>; 2],
) -> [Family<T, N>; 2] {
    let zero = nalgebra::zero::<T>();
    let mut out = [[[zero; N]; 6]; 2];
    let [a, b] = pose;
    let [sigma, moment] = local;
    for k in 0..N {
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
            out[0][c][k] = mul_add(hg[i], p[j], mul_add(p[i], g[j], rsr));
        }
        for c in 0..3 {
            out[1][c][k] = hg[c];
        }
        out[1][3][k] = m;
    }
    out
}

/// The number of subtree sums [`coriolis_nodes`] keeps per node: the pseudo-inertia `J` (second
/// moments 6, first moment 3, mass 1), its rate `J̇` (6 and 3; the mass does not change) and the
/// momentum `h = I v` (6).
const SUMS: usize = 25;

/// `C` from the node vectors `v = [S, Ṡ, V, R₀₁, R₂p, Σ, (h, m)]` (each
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
/// The families may hold `P ≥ N` nodes: the generated code pads them with zeros to a multiple of
/// four, so that the loops over the nodes run whole vectors, with no node left to a scalar
/// remainder (a third of the work at 6 nodes); the padding is computed on (zeros, no division)
/// and never read back.
pub fn coriolis_nodes<T: Scalar, const N: usize, const P: usize>(
    v: &[Family<T, P>; 7],
    ends: &[usize; N],
    parents: &[usize; N],
) -> SMatrix<T, N, N> {
    const { assert!(P >= N, "the families hold every node") };
    let [s, sd, twist, pose_a, pose_b, local_sigma, local_moment] = v;
    let [sigma, moment] = ground_inertias([pose_a, pose_b], [local_sigma, local_moment]);
    let zero = nalgebra::zero::<T>();
    // sums[f][k]: Σ (0..6), first moment (6..9), mass (9), Σ̇ (10..16), its first moment
    // (16..19), h (19..25).
    let mut sums = [[zero; P]; SUMS];
    for k in 0..P {
        let w = [twist[0][k], twist[1][k], twist[2][k]];
        let u = [twist[3][k], twist[4][k], twist[5][k]];
        let sg: [T; 6] = core::array::from_fn(|c| sigma[c][k]);
        let h = [moment[0][k], moment[1][k], moment[2][k]];
        let m = moment[3][k];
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
        let values: [T; SUMS] = [
            sg[0], sg[1], sg[2], sg[3], sg[4], sg[5], h[0], h[1], h[2], m,
            rate[0], rate[1], rate[2], rate[3], rate[4], rate[5],
            rate_moment[0], rate_moment[1], rate_moment[2],
            momentum[0], momentum[1], momentum[2], momentum[3], momentum[4], momentum[5],
        ];
        for (sum, x) in sums.iter_mut().zip(values) {
            sum[k] = x;
        }
    }
    sum_subtrees(&mut sums, parents);
    let mut f = [[zero; P]; 6];
    let mut a = [[zero; P]; 6];
    let mut b = [[zero; P]; 6];
    let half = nalgebra::convert::<f64, T>(0.5);
    for k in 0..P {
        let sum = |f: usize| sums[f][k];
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
        for c in 0..6 {
            f[c][k] = mul_add(half, rate_s[c] + s_h[c], ic_sd[c]);
            a[c][k] = ic_s[c];
            b[c][k] = half * (rate_s[c] - s_h[c]);
        }
    }
    pairs_of(s, sd, &f, &a, &b, ends)
}

/// Each family's subtree sums, in place: children come after their parents, so one backward
/// pass sums every subtree. A bad table (a parent not before its child) is skipped rather than
/// indexed.
#[inline(always)]
fn sum_subtrees<T: Scalar, const N: usize, const P: usize, const F: usize>(
    sums: &mut [[T; P]; F],
    parents: &[usize; N],
) {
    for k in (0..N).rev() {
        let p = parents[k];
        if p < k {
            for sum in sums.iter_mut() {
                sum[p] += sum[k];
            }
        }
    }
}

/// `M` from the node vectors `v = [S, R₀₁, R₂p, Σ, (h, m)]` (as for [`coriolis_nodes`]): the
/// ground pseudo-inertias of the nodes' bodies, their subtree sums `I^C` and `I^C S` in a loop
/// over the nodes, then the products of [`mass_pairs`]; padded families as for
/// [`coriolis_nodes`].
pub fn mass_nodes<T: Scalar, const N: usize, const P: usize>(
    v: &[Family<T, P>; 5],
    ends: &[usize; N],
    parents: &[usize; N],
) -> SMatrix<T, N, N> {
    const { assert!(P >= N, "the families hold every node") };
    let [s, pose_a, pose_b, local_sigma, local_moment] = v;
    // The ground pseudo-inertias, then their subtree sums in place: I^C.
    let [mut sigma, mut moment] = ground_inertias([pose_a, pose_b], [local_sigma, local_moment]);
    sum_subtrees(&mut sigma, parents);
    sum_subtrees(&mut moment, parents);
    let zero = nalgebra::zero::<T>();
    let mut a = [[zero; P]; 6];
    for k in 0..P {
        let sg: [T; 6] = core::array::from_fn(|c| sigma[c][k]);
        let h = [moment[0][k], moment[1][k], moment[2][k]];
        let sk: [T; 6] = core::array::from_fn(|c| s[c][k]);
        let ic_s = inertia_apply(&rotational(&sg), h, Some(moment[3][k]), sk);
        for c in 0..6 {
            a[c][k] = ic_s[c];
        }
    }
    mass_pairs_of(s, &a, ends)
}

/// `M` from the node vectors `v = [S, I^C S]` (as for [`coriolis_pairs`]):
/// `M_jk = M_kj = S_jᵀ (I^C S)_k` for `j ≤ k < ends[j]`, zero for pairs where neither node
/// descends from the other.
pub fn mass_pairs<T: Scalar, const N: usize>(
    v: &[Family<T, N>; 2],
    ends: &[usize; N],
) -> SMatrix<T, N, N> {
    let [s, a] = v;
    mass_pairs_of::<T, N, N>(s, a, ends)
}

/// [`mass_pairs`] of families stored for `P ≥ N` nodes (the rest padding).
fn mass_pairs_of<T: Scalar, const N: usize, const P: usize>(
    s: &Family<T, P>,
    a: &Family<T, P>,
    ends: &[usize; N],
) -> SMatrix<T, N, N> {
    let zero = nalgebra::zero::<T>();
    let mut out = SMatrix::<T, N, N>::zeros();
    for k in 0..N {
        let (sk, ak) = (node(s, k), node(a, k));
        let end = ends[k].clamp(k + 1, N);
        let column = &mut out.as_mut_slice()[k * N..(k + 1) * N];
        let (upper, lower) = column.split_at_mut(k + 1);
        // M_jk = S_j · (I^C S)_k for the ancestors j ≤ k, (I^C S)_j · S_k for the descendants.
        for (j, o) in upper.iter_mut().enumerate() {
            *o = if k < ends[j] { dot(&ak, s, j) } else { zero };
        }
        for (i, o) in lower[..end - k - 1].iter_mut().enumerate() {
            *o = dot(&sk, a, k + 1 + i);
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
        let v = [*s, *sd, *twists, pose[0], pose[1], local[0], local[1]];
        let c = coriolis_nodes(&v, &ENDS, &PARENTS);
        let m = mass_nodes(&[*s, pose[0], pose[1], local[0], local[1]], &ENDS, &PARENTS);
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
        // Families padded with zeros past the last node (as the generated code stores them, to
        // a multiple of four) give the same matrices.
        let pad = |f: &Family<f64, N>| -> Family<f64, 8> {
            core::array::from_fn(|c| core::array::from_fn(|k| if k < N { f[c][k] } else { 0.0 }))
        };
        let padded = [s, sd, twists, &pose[0], &pose[1], &local[0], &local[1]].map(pad);
        assert_eq!(coriolis_nodes(&padded, &ENDS, &PARENTS), c);
        let [ps, _, _, pa, pb, pl, pm] = padded;
        assert_eq!(mass_nodes(&[ps, pa, pb, pl, pm], &ENDS, &PARENTS), m);
        // The non-ancestor pairs are zero on both sides, and nothing else is.
        assert_eq!(expected.iter().filter(|x| **x == 0.0).count(), 8);
        assert_eq!(expected_m.iter().filter(|x| **x == 0.0).count(), 8);
    }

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
