//! The Christoffel-consistent Coriolis matrix C(q, q̇) by a recursion over the joint tree, run on
//! symbols: O(n²) code instead of the O(n³) Christoffel symbols of eq. 3.57.
//!
//! Echeandia and Wensing (2021, "Numerical methods to compute the Coriolis matrix and Christoffel
//! symbols for rigid-body systems", J. Comput. Nonlinear Dynam. 16(9)) write the Christoffel C of
//! a tree of bodies with velocities `v_i = J_i(q) q̇` (spatial, ground coordinates) and ground
//! inertias `I_i(q)` as
//!
//! ```text
//! C = Σ_i J_iᵀ (I_i J̇_i + B_i J_i),   B(I, v) w = ½ [v ×* (I w) − I (v × w) + w ×* (I v)],
//! ```
//!
//! which is the unique C with C(q, q̇) q̇ the Coriolis and centrifugal forces, Christoffel symbols
//! symmetric in their first two indices, and `Ṁ − 2C = J̇ᵀIJ − JᵀIJ̇ − Jᵀ (Iv)×̄ J` skew. In
//! ground coordinates a joint's motion axis `S_k` (a unit twist in its own frame) is a column of
//! every descendant's Jacobian, and `Ṡ_k = v_k × S_k`; summing over the subtree gives, for node
//! `j` an ancestor of (or equal to) node `k`,
//!
//! ```text
//! C_jk = S_jᵀ F_k,                          F_k = I_k^C Ṡ_k + B_k^C S_k,
//! C_kj = (I_k^C S_k)ᵀ Ṡ_j + (B_k^{Cᵀ} S_k)ᵀ S_j,
//! ```
//!
//! with `I^C`, `B^C` the sums over the subtree (plain sums: everything is in ground coordinates).
//! That is O(n) composites and one or two 6-vector products per ancestor pair.
//!
//! Joints here are the model's state-dependent elementary transforms (nodes) with arguments
//! `a(q)`; the recursion gives the node-space C_a and H for `ȧ = G q̇`, `G_kj = ∂a_k/∂q_j`. The
//! first-kind Christoffel symbols of the pulled-back metric `M = Gᵀ H G` are
//! `Gᵀ Γ_a G G + Gᵀ H ∂²a/∂q²` (differentiate `Gᵀ H G` and collect), so `C = Gᵀ C_a G + Gᵀ H Ġ`,
//! which is exact for nodes driven by several coordinates or by a nonlinear function of them.

use super::kinematics::Transform;
use super::recursive::{add_pseudo, congruence, cross, Node, Spatial, SpatialInertia, Vec3};
use super::PseudoInertia;
use crate::model::ElementaryKind;
use crate::sym::{Poly, Rational, Sym};

/// `v × w` for motion vectors `[ω; v]`: `[ω × w_ω; ω × w_v + v × w_ω]`.
pub(super) fn motion_cross(sym: &mut Sym, v: &Spatial, w: &Spatial) -> Spatial {
    let a = cross(sym, &v[..3], &w[..3]);
    let b = cross(sym, &v[..3], &w[3..]);
    let c = cross(sym, &v[3..], &w[..3]);
    let mut out: Spatial = Default::default();
    for i in 0..3 {
        out[i] = a[i].clone();
        out[3 + i] = sym.add(&b[i], &c[i]);
    }
    out
}

/// `v ×* f` for a motion `[ω; v]` and a force `[n; f]`: `[ω × n + v × f; ω × f]`.
fn force_cross(sym: &mut Sym, v: &Spatial, f: &Spatial) -> Spatial {
    let a = cross(sym, &v[..3], &f[..3]);
    let b = cross(sym, &v[3..], &f[3..]);
    let c = cross(sym, &v[..3], &f[3..]);
    let mut out: Spatial = Default::default();
    for i in 0..3 {
        out[i] = sym.add(&a[i], &b[i]);
        out[3 + i] = c[i].clone();
    }
    out
}

/// `aᵀ b` over six components.
fn dot(sym: &mut Sym, a: &Spatial, b: &Spatial) -> Poly {
    let mut s = Poly::zero();
    for i in 0..6 {
        if a[i].is_zero() || b[i].is_zero() {
            continue;
        }
        let t = sym.mul(&a[i], &b[i]);
        s = sym.add(&s, &t);
    }
    s
}

fn share(sym: &mut Sym, v: Spatial) -> Spatial {
    v.map(|p| sym.share(p))
}

/// A pose `[R p; 0 1]` as two 6-vectors, `[R_00, R_01, R_02, R_10, R_11, R_12]` and
/// `[R_20, R_21, R_22, p_x, p_y, p_z]`.
fn pose_vectors(t: &Transform) -> ([Poly; 6], [Poly; 6]) {
    let [r0, r1, r2] = &t.r;
    let [a, b, c] = r0.clone();
    let [d, e, f] = r1.clone();
    let [g, h, i] = r2.clone();
    let [x, y, z] = t.p.clone();
    ([a, b, c, d, e, f], [g, h, i, x, y, z])
}

/// A pseudo-inertia's second moments `[xx, yy, zz, xy, xz, yz]`.
fn second_moments(j: &PseudoInertia) -> [Poly; 6] {
    [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)].map(|(a, b)| j[a][b].clone())
}

/// A pseudo-inertia's first moment and mass `[h_x, h_y, h_z, m, 0, 0]`.
fn first_moment_and_mass(j: &PseudoInertia) -> [Poly; 6] {
    [j[0][3].clone(), j[1][3].clone(), j[2][3].clone(), j[3][3].clone(), Poly::zero(), Poly::zero()]
}

/// `J̇ = Ω J + J Ωᵀ`, `Ω = [ω× v; 0 0]`: the rate of a ground pseudo-inertia whose points move
/// with the twist `[ω; v]` (`ṙ = ω × r + v`), so that its spatial inertia's rate is
/// `İ = v ×* I − I v×`.
fn pseudo_rate(sym: &mut Sym, j: &PseudoInertia, twist: &Spatial) -> PseudoInertia {
    let (w, v) = (&twist[..3], &twist[3..]);
    // Columns of Ω J above its zero last row: ω × J_{:3,b} + v J_{3,b}.
    let mut oj: [[Poly; 4]; 3] = Default::default();
    for b in 0..4 {
        let column = [j[0][b].clone(), j[1][b].clone(), j[2][b].clone()];
        let turned = cross(sym, w, &column);
        for a in 0..3 {
            let t = sym.mul(&v[a], &j[3][b]);
            oj[a][b] = sym.add(&turned[a], &t);
        }
    }
    let mut out: PseudoInertia = Default::default();
    for a in 0..3 {
        for b in a..3 {
            let s = sym.add(&oj[a][b], &oj[b][a]);
            out[a][b] = sym.share(s);
            out[b][a] = out[a][b].clone();
        }
        out[a][3] = sym.share(oj[a][3].clone());
        out[3][a] = out[a][3].clone();
    }
    out
}

fn add6(sym: &mut Sym, a: &Spatial, b: &Spatial) -> Spatial {
    let mut out: Spatial = Default::default();
    for i in 0..6 {
        out[i] = sym.add(&a[i], &b[i]);
    }
    share(sym, out)
}

/// The node's motion axis in ground coordinates, for a node frame at `world`:
/// `[R e; p × R e]` (rotation about axis e) or `[0; R e]` (translation).
fn ground_axis(sym: &mut Sym, node: &Node, world: &Transform) -> Spatial {
    let e: Vec3 = [
        world.r[0][node.axis].clone(),
        world.r[1][node.axis].clone(),
        world.r[2][node.axis].clone(),
    ];
    let mut out: Spatial = Default::default();
    match node.kind {
        ElementaryKind::Rotation => {
            let pe = cross(sym, &world.p, &e);
            out[..3].clone_from_slice(&e);
            out[3..].clone_from_slice(&pe);
        }
        ElementaryKind::Translation => {
            out[3..].clone_from_slice(&e);
        }
    }
    share(sym, out)
}

/// The recursion's C as the per-node vectors its entries are dot products of, for a tree whose
/// node k is driven by coordinate k alone (`a_k = q_k`, so G = 1) and whose subtrees are runs
/// of consecutive nodes (numbered depth first). With `j` an ancestor of or equal to `k`,
/// `C_jk = S_jᵀ F_k` and, for `k ≠ j`, `C_kj = (I_k^C S_k)ᵀ Ṡ_j + (B_k^{Cᵀ} S_k)ᵀ S_j`: the
/// generated code computes the five vectors of each node symbolically (O(n)) and the O(n²)
/// products in a loop over the pairs (`wip_runtime::__private::coriolis_pairs`), each a dense
/// six-term dot product of numbers in memory; a loop the compiler vectorises, in code of O(n)
/// size, where the straight-line form is one instruction stream of O(n²).
#[derive(Clone, Debug)]
pub struct CoriolisPairs {
    /// `[S, Ṡ, F, I^C S, B^{Cᵀ} S]`, each one ground-coordinate 6-vector per node.
    pub vectors: [Vec<[Poly; 6]>; 5],
    /// Node j's descendants are the nodes `j + 1 .. ends[j]`.
    pub ends: Vec<usize>,
}

/// The same C from fewer symbolic vectors: `[S, Ṡ, V, R₀₁, R₂p, Σ, (h, m)]` per node, the
/// kinematics in ground coordinates (axis, its rate, the twist; the node frame's pose
/// `[R p; 0 1]` as `[R_00, R_01, R_02, R_10, R_11, R_12]` and `[R_20, R_21, R_22, p_x, p_y, p_z]`)
/// and, in the node frame, the pseudo-inertia of the bodies the node carries (second moments
/// `[xx, yy, zz, xy, xz, yz]`, first moment and mass `[h_x, h_y, h_z, m, 0, 0]`). The
/// kinematics are where the model's structure folds most of the work. The rest (ground
/// pseudo-inertias, their rates, momenta, subtree sums, `F`, `I^C S`, `B^{Cᵀ} S`) is the same
/// dense arithmetic at every node, and `wip_runtime::__private::coriolis_nodes` does it in loops
/// over the nodes, in code whose size does not grow with the tree, before the pair products.
#[derive(Clone, Debug)]
pub struct CoriolisNodes {
    /// `[S, Ṡ, V, R₀₁, R₂p, Σ, (h, m)]`, each one 6-vector per node.
    pub vectors: [Vec<[Poly; 6]>; 7],
    /// Node j's descendants are the nodes `j + 1 .. ends[j]`.
    pub ends: Vec<usize>,
}

/// M from `[S, R₀₁, R₂p, Σ, (h, m)]` per node (as for [`CoriolisNodes`]): the ground
/// pseudo-inertias, their subtree sums and `I^C S` in `wip_runtime::__private::mass_nodes`' loop
/// over the nodes, then the pair products.
#[derive(Clone, Debug)]
pub struct MassNodes {
    /// `[S, R₀₁, R₂p, Σ, (h, m)]`, each one 6-vector per node.
    pub vectors: [Vec<[Poly; 6]>; 5],
    /// Node j's descendants are the nodes `j + 1 .. ends[j]`.
    pub ends: Vec<usize>,
}

/// The multiplications and additions `wip_runtime::__private::coriolis_nodes` does per node
/// before the pair products, as its loops are written (a `mul_add` is one of each): the ground
/// pseudo-inertia `T J Tᵀ` (69 and 51: `R Σ` 27 and 18, `(R Σ) Rᵀ` 18 and 12, `R h` 9 and 6,
/// `h_g` 3 and 3, the cross terms 12 and 12); its rate (36 and 30) and the momentum (24 and
/// 23); the 25 subtree sums; `I^C Ṡ` (24 and 23), `I^C S` (24 and 18), `İ^C S` (21 and 20),
/// `S ×* h^C` (18 and 12), `F` and `B^{Cᵀ} S` (12 and 18).
pub const CORIOLIS_NODE_OPS: (usize, usize) =
    (69 + 36 + 24 + 24 + 24 + 21 + 18 + 12, 51 + 30 + 23 + 25 + 23 + 18 + 20 + 12 + 18);

/// The same for `wip_runtime::__private::mass_nodes`: the ground pseudo-inertia (69 and 51),
/// the 10 subtree sums, and `I^C S` (24 and 23).
pub const MASS_NODE_OPS: (usize, usize) = (69 + 24, 51 + 10 + 23);

/// M(q) in the same pair form, from two of those vectors: `M_jk = M_kj = S_jᵀ (I^C S)_k` for `j`
/// an ancestor of or equal to `k` (the composite-rigid-body M in ground coordinates).
#[derive(Clone, Debug)]
pub struct MassPairs {
    /// `[S, I^C S]`, each one ground-coordinate 6-vector per node.
    pub vectors: [Vec<[Poly; 6]>; 2],
    /// Node j's descendants are the nodes `j + 1 .. ends[j]`.
    pub ends: Vec<usize>,
}

/// The forms of M and C from per-node vectors, for trees that admit them.
pub(super) struct PairForms {
    pub(super) coriolis_pairs: CoriolisPairs,
    pub(super) mass_pairs: MassPairs,
    pub(super) coriolis_nodes: CoriolisNodes,
    pub(super) mass_nodes: MassNodes,
}

/// Each node's end of subtree, where every subtree is a run of consecutive nodes after its root
/// (parents numbered first); `None` otherwise.
fn contiguous_subtrees(nodes: &[Node]) -> Option<Vec<usize>> {
    let nk = nodes.len();
    let mut ends: Vec<usize> = (0..nk).map(|j| j + 1).collect();
    for k in (0..nk).rev() {
        if let Some(p) = nodes[k].parent {
            if p >= k {
                return None;
            }
            ends[p] = ends[p].max(ends[k]);
        }
    }
    // Each node inside j's run must descend from j.
    for j in 0..nk {
        for k in j + 1..ends[j] {
            let mut a = nodes[k].parent;
            while let Some(x) = a {
                if x <= j {
                    break;
                }
                a = nodes[x].parent;
            }
            if a != Some(j) {
                return None;
            }
        }
    }
    Some(ends)
}

/// `C(q, q̇)` (row k, column j: `(C q̇)_k = Σ_j C_kj q̇_j`), full n×n; and, where the tree admits
/// them, C's and M's pair forms (see [`CoriolisPairs`]).
pub(super) fn coriolis_matrix(
    sym: &mut Sym,
    nodes: &[Node],
    n: usize,
) -> (Vec<Vec<Poly>>, Option<PairForms>) {
    let nk = nodes.len();
    // Ground poses, axes, twists and inertias of the nodes.
    let mut world: Vec<Transform> = Vec::with_capacity(nk);
    let mut axes: Vec<Spatial> = Vec::with_capacity(nk);
    let mut twists: Vec<Spatial> = Vec::with_capacity(nk);
    let mut ground_inertia = Vec::with_capacity(nk);
    for node in nodes {
        let pose = match node.parent {
            Some(p) => world[p].compose(sym, &node.x),
            None => node.x.clone(),
        };
        let s = ground_axis(sym, node, &pose);
        let mut rate = Poly::zero();
        for (j, g) in node.gradient.iter().enumerate() {
            if g.is_zero() {
                continue;
            }
            let qd = sym.vel(j);
            let t = sym.mul(g, &qd);
            rate = sym.add(&rate, &t);
        }
        let rate = sym.share(rate);
        let mut v: Spatial = match node.parent {
            Some(p) => twists[p].clone(),
            None => Spatial::default(),
        };
        for i in 0..6 {
            if s[i].is_zero() {
                continue;
            }
            let t = sym.mul(&s[i], &rate);
            v[i] = sym.add(&v[i], &t);
        }
        let v = share(sym, v);
        ground_inertia.push(congruence(sym, &pose, &node.inertia));
        world.push(pose);
        axes.push(s);
        twists.push(v);
    }
    // Subtree composites. `B(I, v) w = ½ [İ w + w ×* h]` with `İ = v ×* I − I v×` (symmetric)
    // and `h = I v` (the momentum), and `w ↦ w ×* h` is skew, so a subtree's
    // `B^C = Σ B(I_i, v_i)` is fixed by the sums `İ^C` (a pseudo-inertia rate, 9 numbers) and
    // `h^C` (6), and `B^C S = ½ (İ^C S + S ×* h^C)`, `B^{Cᵀ} S = ½ (İ^C S − S ×* h^C)`: no
    // 6×6 matrix is formed or summed.
    let mut composite = ground_inertia;
    let mut rate_composite: Vec<PseudoInertia> = Vec::with_capacity(nk);
    let mut momentum: Vec<Spatial> = Vec::with_capacity(nk);
    for k in 0..nk {
        rate_composite.push(pseudo_rate(sym, &composite[k], &twists[k]));
        let inertia = SpatialInertia::from_pseudo(sym, &composite[k]);
        momentum.push(inertia.apply(sym, &twists[k]));
    }
    for k in (0..nk).rev() {
        if let Some(p) = nodes[k].parent {
            composite[p] = add_pseudo(sym, &composite[p], &composite[k]);
            rate_composite[p] = add_pseudo(sym, &rate_composite[p], &rate_composite[k]);
            momentum[p] = add6(sym, &momentum[p], &momentum[k]);
        }
    }
    let half = Rational::new(1, 2).expect("½");
    let mut rate_axes: Vec<Spatial> = Vec::with_capacity(nk);
    let mut f: Vec<Spatial> = Vec::with_capacity(nk);
    let mut r1: Vec<Spatial> = Vec::with_capacity(nk);
    let mut r2: Vec<Spatial> = Vec::with_capacity(nk);
    for k in 0..nk {
        // `Ṡ_k = v_k × S_k = v_parent × S_k` (`S_k × S_k = 0`), which is zero at a root.
        let sd = match nodes[k].parent {
            Some(p) => motion_cross(sym, &twists[p], &axes[k]),
            None => Spatial::default(),
        };
        let sd = share(sym, sd);
        let ic = SpatialInertia::from_pseudo(sym, &composite[k]);
        let ic_sd = ic.apply(sym, &sd);
        let rate = SpatialInertia::from_pseudo(sym, &rate_composite[k]);
        let rate_s = rate.apply(sym, &axes[k]);
        let s_h = force_cross(sym, &axes[k], &momentum[k]);
        let mut fk: Spatial = Default::default();
        let mut r2k: Spatial = Default::default();
        for i in 0..6 {
            let plus = sym.add(&rate_s[i], &s_h[i]);
            let plus = sym.scale(&plus, half);
            fk[i] = sym.add(&ic_sd[i], &plus);
            let minus = sym.sub(&rate_s[i], &s_h[i]);
            r2k[i] = sym.scale(&minus, half);
        }
        f.push(share(sym, fk));
        r1.push(ic.apply(sym, &axes[k]));
        r2.push(share(sym, r2k));
        rate_axes.push(sd);
    }
    let identity_gradient = nodes.len() == n
        && nodes.iter().enumerate().all(|(k, node)| {
            node.gradient.iter().enumerate().all(|(j, g)| {
                if j == k {
                    g.as_constant().is_some_and(|c| c.is_one())
                } else {
                    g.is_zero()
                }
            })
        });
    let pairs = match (identity_gradient, contiguous_subtrees(nodes)) {
        (true, Some(ends)) => {
            let (pose_a, pose_b): (Vec<_>, Vec<_>) = world.iter().map(pose_vectors).unzip();
            let sigma: Vec<_> = nodes.iter().map(|n| second_moments(&n.inertia)).collect();
            let moment: Vec<_> = nodes.iter().map(|n| first_moment_and_mass(&n.inertia)).collect();
            Some(PairForms {
                coriolis_pairs: CoriolisPairs {
                    vectors: [axes.clone(), rate_axes.clone(), f.clone(), r1.clone(), r2.clone()],
                    ends: ends.clone(),
                },
                mass_pairs: MassPairs { vectors: [axes.clone(), r1.clone()], ends: ends.clone() },
                coriolis_nodes: CoriolisNodes {
                    vectors: [
                        axes.clone(),
                        rate_axes.clone(),
                        twists.clone(),
                        pose_a.clone(),
                        pose_b.clone(),
                        sigma.clone(),
                        moment.clone(),
                    ],
                    ends: ends.clone(),
                },
                mass_nodes: MassNodes {
                    vectors: [axes.clone(), pose_a, pose_b, sigma, moment],
                    ends,
                },
            })
        }
        _ => None,
    };
    // Node space: C_a and, where some node's gradient depends on q, H.
    let mut ca = vec![vec![Poly::zero(); nk]; nk];
    for k in 0..nk {
        let mut j = Some(k);
        while let Some(a) = j {
            ca[a][k] = dot(sym, &axes[a], &f[k]);
            ca[a][k] = sym.share(ca[a][k].clone());
            if a != k {
                let x = dot(sym, &r1[k], &rate_axes[a]);
                let y = dot(sym, &r2[k], &axes[a]);
                let s = sym.add(&x, &y);
                ca[k][a] = sym.share(s);
            }
            j = nodes[a].parent;
        }
    }
    let gradient_rates: Vec<Vec<Poly>> = nodes
        .iter()
        .map(|node| {
            node.gradient
                .iter()
                .map(|g| {
                    let mut s = Poly::zero();
                    for i in 0..n {
                        let d = sym.diff(g, i);
                        if d.is_zero() {
                            continue;
                        }
                        let qd = sym.vel(i);
                        let t = sym.mul(&d, &qd);
                        s = sym.add(&s, &t);
                    }
                    s
                })
                .collect()
        })
        .collect();
    let moving_gradients = gradient_rates.iter().flatten().any(|p| !p.is_zero());
    let mut h = vec![vec![Poly::zero(); nk]; nk];
    if moving_gradients {
        for k in 0..nk {
            let mut j = Some(k);
            while let Some(a) = j {
                h[a][k] = dot(sym, &axes[a], &r1[k]);
                h[a][k] = sym.share(h[a][k].clone());
                h[k][a] = h[a][k].clone();
                j = nodes[a].parent;
            }
        }
    }
    // D = C_a G + H Ġ (nodes × coordinates), then C = Gᵀ D.
    let mut d = vec![vec![Poly::zero(); n]; nk];
    for k in 0..nk {
        for b in 0..n {
            let mut s = Poly::zero();
            for l in 0..nk {
                let g = &nodes[l].gradient[b];
                if !g.is_zero() && !ca[k][l].is_zero() {
                    let t = sym.mul(&ca[k][l], g);
                    s = sym.add(&s, &t);
                }
                let gd = &gradient_rates[l][b];
                if !gd.is_zero() && !h[k][l].is_zero() {
                    let t = sym.mul(&h[k][l], gd);
                    s = sym.add(&s, &t);
                }
            }
            d[k][b] = sym.share(s);
        }
    }
    let mut c = vec![vec![Poly::zero(); n]; n];
    for a in 0..n {
        for b in 0..n {
            let mut s = Poly::zero();
            for k in 0..nk {
                let g = &nodes[k].gradient[a];
                if g.is_zero() || d[k][b].is_zero() {
                    continue;
                }
                let t = sym.mul(g, &d[k][b]);
                s = sym.add(&s, &t);
            }
            c[a][b] = s;
        }
    }
    (c, pairs)
}
