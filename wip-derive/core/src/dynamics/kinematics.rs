//! Link kinematics: the homogeneous transforms T_i^0(q) and their derivatives ∂T_i^0/∂q_j.
//!
//! `∂T_i^0/∂q_j` is kept in the form `T_i^0 · D_ij`, where `D_ij = (T_i^0)⁻¹ ∂T_i^0/∂q_j =
//! [ω̂ v; 0 0]` is the body-frame twist of the coordinate in link i. For a frame
//! `T = E_1 ⋯ E_n` of elementary transforms with arguments a_e(q),
//! `D_ij = Σ_e (∂a_e/∂q_j) B_e⁻¹ Ĝ_e B_e` with `B_e = E_{e+1} ⋯ E_n` and `Ĝ_e` the generator
//! of E_e (a unit rotation or translation about its axis). Its entries only involve the part of
//! the chain beyond the joint, which keeps them small; the trace of the mass matrix formula does
//! not change, because `trace(T X Tᵀ)` over the 3×3 block equals `trace(X)` for a rigid `T`.

use super::FrameArgument;
use crate::dynamics::lower::LowerExpr;
use crate::model::{ElementaryKind, Model};
use crate::sym::{Poly, Sym};

/// A rigid transform `[R p; 0 1]`.
#[derive(Clone, Debug)]
pub struct Transform {
    /// Rotation, row-major.
    pub r: [[Poly; 3]; 3],
    /// Translation.
    pub p: [Poly; 3],
}

impl Transform {
    /// The identity.
    pub fn identity() -> Transform {
        let mut r: [[Poly; 3]; 3] = Default::default();
        for (i, row) in r.iter_mut().enumerate() {
            row[i] = Poly::one();
        }
        Transform { r, p: Default::default() }
    }

    /// `self · other`, each entry shared.
    pub fn compose(&self, sym: &mut Sym, other: &Transform) -> Transform {
        let mut out = Transform::identity();
        for i in 0..3 {
            for j in 0..3 {
                let mut s = Poly::zero();
                for k in 0..3 {
                    if self.r[i][k].is_zero() || other.r[k][j].is_zero() {
                        continue;
                    }
                    let t = sym.mul(&self.r[i][k], &other.r[k][j]);
                    s = sym.add(&s, &t);
                }
                out.r[i][j] = sym.share(s);
            }
            let mut s = self.p[i].clone();
            for k in 0..3 {
                if self.r[i][k].is_zero() || other.p[k].is_zero() {
                    continue;
                }
                let t = sym.mul(&self.r[i][k], &other.p[k]);
                s = sym.add(&s, &t);
            }
            out.p[i] = sym.share(s);
        }
        out
    }
}

/// One elementary transform with its argument.
#[derive(Clone, Debug)]
pub struct ElementaryArg {
    /// Rotation or translation.
    pub kind: ElementaryKind,
    /// 0, 1, 2 for x, y, z.
    pub axis: usize,
    /// Its argument a(q).
    pub argument: Poly,
    /// The transform E(a).
    pub transform: Transform,
}

/// Kinematics of every link.
#[derive(Debug)]
pub struct Kinematics {
    /// All elementary transforms, links in order, each link's frame in order.
    pub elementaries: Vec<ElementaryArg>,
    /// For each link, the elementary transforms from the base to the link.
    pub paths: Vec<Vec<usize>>,
    /// `T_i^0` of each link.
    pub world: Vec<Transform>,
    /// For each link, `(elementary, [ω; v])`: the body twist of each state-dependent elementary
    /// transform on its path, in the link's frame.
    pub twists: Vec<Vec<(usize, [Poly; 6])>>,
}

fn elementary_transform(
    sym: &mut Sym,
    kind: ElementaryKind,
    axis: usize,
    a: &Poly,
) -> Option<Transform> {
    let mut t = Transform::identity();
    match kind {
        ElementaryKind::Translation => t.p[axis] = a.clone(),
        ElementaryKind::Rotation => {
            let (s, c) = sym.sin_cos(a)?;
            let (i, j) = ((axis + 1) % 3, (axis + 2) % 3);
            let ns = sym.neg(&s);
            t.r[i][i] = c.clone();
            t.r[j][j] = c;
            t.r[i][j] = ns;
            t.r[j][i] = s;
        }
    }
    Some(t)
}

impl Kinematics {
    /// Builds T_i^0 and the body twists of every link.
    pub fn build(sym: &mut Sym, model: &Model) -> Option<Kinematics> {
        let mut elementaries = Vec::new();
        let mut paths: Vec<Vec<usize>> = Vec::new();
        let mut world: Vec<Transform> = Vec::new();
        for link in &model.links {
            let mut path = link.parent.map(|p| paths[p].clone()).unwrap_or_default();
            let mut t = link.parent.map(|p| world[p].clone()).unwrap_or_else(Transform::identity);
            for e in &link.frame {
                let argument = sym.lower_expr(&e.argument)?;
                let transform = elementary_transform(sym, e.kind, e.axis, &argument)?;
                t = t.compose(sym, &transform);
                path.push(elementaries.len());
                elementaries.push(ElementaryArg {
                    kind: e.kind,
                    axis: e.axis,
                    argument,
                    transform,
                });
            }
            paths.push(path);
            world.push(t);
        }
        let mut twists = Vec::with_capacity(paths.len());
        for path in &paths {
            twists.push(body_twists(sym, &elementaries, path));
        }
        Some(Kinematics { elementaries, paths, world, twists })
    }

    /// `D_ij` as `[ω; v]`: the body twist of coordinate j in link i.
    pub fn jacobian_column(&self, sym: &mut Sym, link: usize, j: usize) -> [Poly; 6] {
        let mut out: [Poly; 6] = Default::default();
        for (e, twist) in &self.twists[link] {
            let da = sym.diff(&self.elementaries[*e].argument, j);
            if da.is_zero() {
                continue;
            }
            for (o, t) in out.iter_mut().zip(twist) {
                if t.is_zero() {
                    continue;
                }
                let x = sym.mul(&da, t);
                *o = sym.add(o, &x);
            }
        }
        out
    }

    /// Value, gradient and convective term of every elementary argument.
    pub fn frame_arguments(&self, sym: &mut Sym, n: usize) -> Vec<FrameArgument> {
        self.elementaries
            .iter()
            .map(|e| {
                let gradient: Vec<Poly> = (0..n).map(|j| sym.diff(&e.argument, j)).collect();
                let mut convective = Poly::zero();
                for (i, gi) in gradient.iter().enumerate() {
                    for j in 0..n {
                        let h = sym.diff(gi, j);
                        if h.is_zero() {
                            continue;
                        }
                        let vi = sym.vel(i);
                        let vj = sym.vel(j);
                        let t = sym.mul(&h, &vi);
                        let t = sym.mul(&t, &vj);
                        convective = sym.add(&convective, &t);
                    }
                }
                FrameArgument { value: e.argument.clone(), gradient, convective }
            })
            .collect()
    }
}

/// Body twists `B_e⁻¹ Ĝ_e B_e = [Rᵀ u; Rᵀ (u × p)]` (rotation) or `[0; Rᵀ u]` (translation) of
/// each state-dependent elementary transform on `path`, where `B_e = [R p; 0 1]` is the product
/// of the transforms after it.
fn body_twists(
    sym: &mut Sym,
    elementaries: &[ElementaryArg],
    path: &[usize],
) -> Vec<(usize, [Poly; 6])> {
    let mut tail = Transform::identity();
    let mut out = Vec::new();
    for &e in path.iter().rev() {
        let el = &elementaries[e];
        let (deps, _) = sym.deps_of(&el.argument);
        if deps != 0 {
            let u = el.axis;
            let mut twist: [Poly; 6] = Default::default();
            // Rᵀ u is row u of R.
            let rt_u: [Poly; 3] =
                [tail.r[u][0].clone(), tail.r[u][1].clone(), tail.r[u][2].clone()];
            match el.kind {
                ElementaryKind::Rotation => {
                    // u × p for a unit axis u.
                    let (i, j) = ((u + 1) % 3, (u + 2) % 3);
                    let mut cross: [Poly; 3] = Default::default();
                    cross[i] = sym.neg(&tail.p[j]);
                    cross[j] = tail.p[i].clone();
                    for k in 0..3 {
                        twist[k] = rt_u[k].clone();
                        let mut s = Poly::zero();
                        for l in 0..3 {
                            if tail.r[l][k].is_zero() || cross[l].is_zero() {
                                continue;
                            }
                            let t = sym.mul(&tail.r[l][k], &cross[l]);
                            s = sym.add(&s, &t);
                        }
                        twist[3 + k] = sym.share(s);
                    }
                }
                ElementaryKind::Translation => {
                    twist[3..].clone_from_slice(&rt_u);
                }
            }
            out.push((e, twist));
        }
        tail = el.transform.compose(sym, &tail);
    }
    out.reverse();
    out
}
