//! Forward dynamics `q̈ = M⁻¹ (τ − C q̇ − G)` by the articulated-body algorithm, run on symbols:
//! O(n) code for a tree of n joints, where the sparse `M = Lᵀ D L` costs Σ_k d_k² for depths d_k
//! (n³/6 for a chain) on top of M and C q̇ + G themselves.
//!
//! Featherstone, *Rigid Body Dynamics Algorithms* (2008), §7.3, in node coordinates
//! (see [`super::recursive`] for the frames), with the base accelerating at `−g`:
//!
//! ```text
//! forward:   v_k = X_k v_p + s_k q̇_k,   c_k = v_k ×ₘ s_k q̇_k,
//!            I^A_k = I_k,   p^A_k = v_k ×* I_k v_k
//! backward:  U_k = I^A_k s_k,   D_k = s_kᵀ U_k,   u_k = τ_k − s_kᵀ p^A_k
//!            I^a = I^A_k − U_k U_kᵀ / D_k,   p^a = p^A_k + I^a c_k + U_k u_k / D_k
//!            I^A_p += X_kᵀ I^a X_k,   p^A_p += X_kᵀ p^a
//! forward:   a'_k = X_k a_p + c_k,   q̈_k = (u_k − U_kᵀ a'_k) / D_k,   a_k = a'_k + s_k q̈_k
//! ```
//!
//! `X_k` is the motion transform from the parent's node frame into node k's. Every `1 / D_k` is one
//! reciprocal, shared by its uses; `D_k` of a leaf is parameter-only and so a constant.
//!
//! The algorithm works in joint space. It applies when every joint is driven by exactly one
//! coordinate with unit gradient (`a_k = q_j + const`) and every coordinate drives exactly one
//! joint, so that joint forces are the generalized forces and joint accelerations are q̈: every
//! serial or branched arm, the URDF models, and the spatial WIPs (their base is a chain of joints
//! x, y, ψ, θ and the wheels turn on their own coordinates; the constraints act on top). The
//! planar WIPs, whose wheel angle `x / r − θ` is two coordinates in one joint, keep the
//! factorization of M.

use super::coriolis::motion_cross;
use super::recursive::{
    along_axis, base_acceleration, body_wrench, cross, force_to_parent, motion_to_child, share6,
    Node, Spatial, SpatialInertia,
};
use crate::model::ElementaryKind;
use crate::sym::{Poly, Sym};

type Mat3 = [[Poly; 3]; 3];

/// A symmetric spatial inertia `[A B; Bᵀ C]` mapping a motion `[ω; v]` to a force `[n; f]`
/// (A and C symmetric, stored in full). Articulated inertias are not rigid-body inertias (the
/// rank-one updates break the `[Ī h×; −h× m1]` pattern), so all 21 entries are kept.
#[derive(Clone)]
struct Articulated {
    a: Mat3,
    b: Mat3,
    c: Mat3,
}

impl Articulated {
    /// A rigid body's inertia: `A = Ī`, `B = [h]×`, `C = m 1`.
    fn rigid(sym: &mut Sym, i: &SpatialInertia) -> Articulated {
        let h = &i.first_moment;
        let mut b: Mat3 = Default::default();
        for r in 0..3 {
            let (j, k) = ((r + 1) % 3, (r + 2) % 3);
            // ([h]× v)_r = h_j v_k − h_k v_j.
            b[r][k] = h[j].clone();
            b[r][j] = sym.neg(&h[k]);
        }
        let mut c: Mat3 = Default::default();
        for (r, row) in c.iter_mut().enumerate() {
            row[r] = i.mass.clone();
        }
        Articulated { a: i.rotational.clone(), b, c }
    }

    /// Entry `(r, c)` of the 6×6 matrix.
    fn entry(&self, r: usize, c: usize) -> &Poly {
        match (r < 3, c < 3) {
            (true, true) => &self.a[r][c],
            (true, false) => &self.b[r][c - 3],
            (false, true) => &self.b[c][r - 3],
            (false, false) => &self.c[r - 3][c - 3],
        }
    }

    fn apply(&self, sym: &mut Sym, m: &Spatial) -> Spatial {
        let mut out: Spatial = Default::default();
        for (r, o) in out.iter_mut().enumerate() {
            for (c, x) in m.iter().enumerate() {
                let e = self.entry(r, c);
                if e.is_zero() || x.is_zero() {
                    continue;
                }
                let t = sym.mul(e, x);
                *o = sym.add(o, &t);
            }
        }
        share6(sym, out)
    }

    /// `I − U Wᵀ` for `W = U / D` (so the result stays symmetric: `U Wᵀ = U Uᵀ / D`).
    fn minus_outer(&self, sym: &mut Sym, u: &Spatial, w: &Spatial) -> Articulated {
        let mut out = self.clone();
        for r in 0..6 {
            for c in r..6 {
                if u[r].is_zero() || w[c].is_zero() {
                    continue;
                }
                let t = sym.mul(&u[r], &w[c]);
                let e = sym.sub(self.entry(r, c), &t);
                out.set(r, c, sym.share(e));
            }
        }
        out
    }

    /// Sets entry `(r, c)` and its mirror.
    fn set(&mut self, r: usize, c: usize, v: Poly) {
        match (r < 3, c < 3) {
            (true, true) => {
                self.a[r][c] = v.clone();
                self.a[c][r] = v;
            }
            (true, false) => self.b[r][c - 3] = v,
            (false, true) => self.b[c][r - 3] = v,
            (false, false) => {
                self.c[r - 3][c - 3] = v.clone();
                self.c[c - 3][r - 3] = v;
            }
        }
    }

    fn add(&self, sym: &mut Sym, o: &Articulated) -> Articulated {
        let mut out = self.clone();
        for r in 0..6 {
            for c in r..6 {
                let e = sym.add(self.entry(r, c), o.entry(r, c));
                out.set(r, c, sym.share(e));
            }
        }
        out
    }

    /// `Xᵀ I X`: the inertia moved from node k's frame into its parent's, rotated and then
    /// translated: with `I_r = diag(R, R) I diag(Rᵀ, Rᵀ) = [A_r B_r; B_rᵀ C_r]` and
    /// `X = diag(Rᵀ, Rᵀ) [1 0; −[p]× 1]`, `C' = C_r`, `B' = B_r + [p]× C_r` and
    /// `A' = A_r + [p]× B'ᵀ − B_r [p]×`. (A plane rotation about the joint's axis by the
    /// double-angle formulas, four multiplications instead of sixteen per 2×2 block, measured
    /// no cheaper here: the product's zeros and ones already fold.)
    fn to_parent(&self, sym: &mut Sym, node: &Node) -> Articulated {
        let r = &node.x.r;
        let rotated = if is_identity(r) {
            self.clone()
        } else {
            Articulated {
                a: congruent(sym, r, &self.a, true),
                b: congruent(sym, r, &self.b, false),
                c: congruent(sym, r, &self.c, true),
            }
        };
        rotated.translated(sym, &node.x.p)
    }

    /// `C' = C`, `B' = B + [p]× C`, `A' = A + [p]× B'ᵀ − B [p]×` (see [`Articulated::to_parent`]).
    fn translated(&self, sym: &mut Sym, p: &[Poly; 3]) -> Articulated {
        if p.iter().all(Poly::is_zero) {
            return self.clone();
        }
        // [p]× M: column by column, p × (column j of M).
        let px = |sym: &mut Sym, m: &Mat3| -> Mat3 {
            let mut out: Mat3 = Default::default();
            for j in 0..3 {
                let col = [m[0][j].clone(), m[1][j].clone(), m[2][j].clone()];
                let x = cross(sym, p, &col);
                for i in 0..3 {
                    out[i][j] = x[i].clone();
                }
            }
            out
        };
        let pc = px(sym, &self.c);
        let mut b: Mat3 = Default::default();
        for i in 0..3 {
            for j in 0..3 {
                let e = sym.add(&self.b[i][j], &pc[i][j]);
                b[i][j] = sym.share(e);
            }
        }
        // [p]× B'ᵀ, and B [p]× = −([p]× Bᵀ)ᵀ.
        let pbt = px(sym, &transpose(&b));
        let pbrt = px(sym, &transpose(&self.b));
        let mut a: Mat3 = Default::default();
        for i in 0..3 {
            for j in i..3 {
                let e = sym.add(&self.a[i][j], &pbt[i][j]);
                let e = sym.add(&e, &pbrt[j][i]);
                a[i][j] = sym.share(e);
                a[j][i] = a[i][j].clone();
            }
        }
        Articulated { a, b, c: self.c.clone() }
    }
}

fn is_identity(r: &Mat3) -> bool {
    (0..3).all(|i| (0..3).all(|j| r[i][j] == if i == j { Poly::one() } else { Poly::zero() }))
}

fn transpose(m: &Mat3) -> Mat3 {
    let mut out: Mat3 = Default::default();
    for i in 0..3 {
        for j in 0..3 {
            out[i][j] = m[j][i].clone();
        }
    }
    out
}

/// `R M Rᵀ`, in two shared steps; only the upper triangle is computed when M is symmetric.
fn congruent(sym: &mut Sym, r: &Mat3, m: &Mat3, symmetric: bool) -> Mat3 {
    let mut mrt: Mat3 = Default::default();
    for i in 0..3 {
        for j in 0..3 {
            for k in 0..3 {
                if m[i][k].is_zero() || r[j][k].is_zero() {
                    continue;
                }
                let t = sym.mul(&m[i][k], &r[j][k]);
                mrt[i][j] = sym.add(&mrt[i][j], &t);
            }
            mrt[i][j] = sym.share(mrt[i][j].clone());
        }
    }
    let mut out: Mat3 = Default::default();
    for i in 0..3 {
        for j in (if symmetric { i } else { 0 })..3 {
            for k in 0..3 {
                if r[i][k].is_zero() || mrt[k][j].is_zero() {
                    continue;
                }
                let t = sym.mul(&r[i][k], &mrt[k][j]);
                out[i][j] = sym.add(&out[i][j], &t);
            }
            out[i][j] = sym.share(out[i][j].clone());
            if symmetric {
                out[j][i] = out[i][j].clone();
            }
        }
    }
    out
}

/// The coordinate of each node when the articulated-body algorithm applies (see the module
/// docs), `None` otherwise. Generalized forces τ are read as the velocity atoms `n + j`, so
/// `2n` must fit the atoms' 64-bit dependency masks.
fn joint_coordinates(nodes: &[Node], n: usize) -> Option<Vec<usize>> {
    if nodes.len() != n || 2 * n > 64 {
        return None;
    }
    let mut used = vec![false; n];
    let mut coordinates = Vec::with_capacity(n);
    for node in nodes {
        if !node.convective.is_zero() {
            return None;
        }
        let mut driving = node.gradient.iter().enumerate().filter(|(_, g)| !g.is_zero());
        let (j, g) = driving.next()?;
        if driving.next().is_some() || *g != Poly::one() || used[j] {
            return None;
        }
        used[j] = true;
        coordinates.push(j);
    }
    Some(coordinates)
}

/// `q̈(q, q̇, τ)` by the articulated-body algorithm, τ_j being the velocity atom `n + j`; `None`
/// when the model's joints are not its coordinates (see [`joint_coordinates`]).
pub(super) fn forward_dynamics(
    sym: &mut Sym,
    nodes: &[Node],
    inertias: &[SpatialInertia],
    gravity_vector: &[Poly; 3],
    n: usize,
) -> Option<Vec<Poly>> {
    let coordinates = joint_coordinates(nodes, n)?;
    let axis_index = |node: &Node| match node.kind {
        ElementaryKind::Rotation => node.axis,
        ElementaryKind::Translation => 3 + node.axis,
    };
    // Forward: twists and velocity-product accelerations.
    let mut twists: Vec<Spatial> = Vec::with_capacity(nodes.len());
    let mut bias: Vec<Spatial> = Vec::with_capacity(nodes.len());
    for (node, &j) in nodes.iter().zip(&coordinates) {
        let qd = sym.vel(j);
        let joint = along_axis(node, &qd);
        let mut v = match node.parent {
            Some(p) => motion_to_child(sym, &node.x, &twists[p]),
            None => Spatial::default(),
        };
        let o = axis_index(node);
        v[o] = sym.add(&v[o], &qd);
        let v = share6(sym, v);
        let c = motion_cross(sym, &v, &joint);
        bias.push(share6(sym, c));
        twists.push(v);
    }
    // Backward: articulated inertias and bias forces.
    let mut articulated: Vec<Articulated> =
        inertias.iter().map(|i| Articulated::rigid(sym, i)).collect();
    let mut forces: Vec<Spatial> = (0..nodes.len())
        .map(|k| body_wrench(sym, &inertias[k], &twists[k], &Spatial::default()))
        .collect();
    let mut scaled: Vec<Spatial> = vec![Spatial::default(); nodes.len()];
    let mut inverse_d: Vec<Poly> = vec![Poly::zero(); nodes.len()];
    let mut drive: Vec<Poly> = vec![Poly::zero(); nodes.len()];
    for k in (0..nodes.len()).rev() {
        let o = axis_index(&nodes[k]);
        let ia = &articulated[k];
        let u: Spatial = std::array::from_fn(|r| ia.entry(r, o).clone());
        let d = u[o].clone();
        // A joint whose subtree has no inertia about its axis: M is singular, and so is D.
        let dinv = sym.reciprocal(&d)?;
        let tau = sym.vel(n + coordinates[k]);
        let uk = sym.sub(&tau, &forces[k][o]);
        let uk = sym.share(uk);
        // U / D as intermediates even where a product is a single term: each is read seven
        // times (the rank-one update, p^a, q̈), and a monomial would be multiplied out at every
        // read.
        let w: Spatial = std::array::from_fn(|r| {
            let x = sym.mul(&u[r], &dinv);
            sym.make_var(x)
        });
        if let Some(p) = nodes[k].parent {
            let reduced = ia.minus_outer(sym, &u, &w);
            let ic = reduced.apply(sym, &bias[k]);
            let mut pa: Spatial = Default::default();
            for r in 0..6 {
                let t = sym.mul(&w[r], &uk);
                pa[r] = sym.add(&forces[k][r], &ic[r]);
                pa[r] = sym.add(&pa[r], &t);
            }
            let pa = share6(sym, pa);
            let moved = reduced.to_parent(sym, &nodes[k]);
            articulated[p] = articulated[p].add(sym, &moved);
            let up = force_to_parent(sym, &nodes[k].x, &pa);
            for r in 0..6 {
                forces[p][r] = sym.add(&forces[p][r], &up[r]);
            }
            forces[p] = share6(sym, forces[p].clone());
        }
        scaled[k] = w;
        inverse_d[k] = dinv;
        drive[k] = uk;
    }
    // Forward: accelerations.
    let base = base_acceleration(sym, gravity_vector);
    let mut accelerations: Vec<Spatial> = Vec::with_capacity(nodes.len());
    let mut qdd = vec![Poly::zero(); n];
    for (k, node) in nodes.iter().enumerate() {
        let parent = node.parent.map_or(&base, |p| &accelerations[p]);
        let mut a = motion_to_child(sym, &node.x, parent);
        for r in 0..6 {
            a[r] = sym.add(&a[r], &bias[k][r]);
        }
        let a = share6(sym, a);
        // q̈_k = u_k / D_k − (U_k / D_k)ᵀ a'_k.
        let mut x = sym.mul(&drive[k], &inverse_d[k]);
        for r in 0..6 {
            if scaled[k][r].is_zero() || a[r].is_zero() {
                continue;
            }
            let t = sym.mul(&scaled[k][r], &a[r]);
            x = sym.sub(&x, &t);
        }
        let x = sym.share(x);
        let mut a = a;
        let o = axis_index(node);
        a[o] = sym.add(&a[o], &x);
        a[o] = sym.share(a[o].clone());
        qdd[coordinates[k]] = x;
        accelerations.push(a);
    }
    Some(qdd)
}
