//! Recursive forms of M(q) and C(q, q̇) q̇ + G(q): the composite-rigid-body and Newton–Euler
//! algorithms run on symbols, so the emitted code is the model's own customised recursion.
//!
//! The Lagrangian forms (eq. 3.48 for M, eqs. 3.57 and 3.60 for C) expand every product, which
//! is the best code for short chains (sin² + cos² = 1 applies across the whole entry) but grows
//! as n³ Christoffel symbols for long ones. Here each link-level quantity (a twist, an
//! acceleration, a wrench, a composite inertia) is kept as a handful of shared intermediates, so
//! the cost grows as n (Newton–Euler) or n² (composite inertias), with every zero, one and
//! parameter-only product of the particular model folded away at compile time. The emitter
//! compiles both forms and keeps the cheaper one per function.
//!
//! Frames. Every elementary transform whose argument depends on q is a one-degree-of-freedom
//! joint; its *node* frame is the frame just after it, where its axis `s` is a unit vector.
//! Constant transforms before a joint merge into the joint's node transform, and constant
//! transforms after a link's last joint move the link's pseudo-inertia into that joint's frame
//! at the parameter level. Spatial vectors are `[ω; v]` (motion, v the velocity of the frame's
//! origin) and `[n; f]` (force, n the moment about the origin), in node coordinates
//! (Featherstone, *Rigid Body Dynamics Algorithms*, 2008, ch. 2, 5 and 6).

use super::kinematics::{Kinematics, Transform};
use super::{FrameArgument, PseudoInertia};
use crate::model::{ElementaryKind, Model};
use crate::sym::{Poly, Sym};

/// The recursive forms, in the same symbolic context as the rest of the derivation.
#[derive(Debug)]
pub struct Recursive {
    /// `M(q)` by composite rigid bodies, full n×n.
    pub mass_matrix: Vec<Vec<Poly>>,
    /// `C(q, q̇) q̇ + G(q)` by Newton–Euler with `q̈ = 0` and the base accelerating at `−g`.
    pub nonlinear_effects: Vec<Poly>,
    /// `C(q, q̇) q̇` by Newton–Euler with `q̈ = 0` and no gravity.
    pub coriolis_vector: Vec<Poly>,
    /// `G(q)` by Newton–Euler with `q̇ = q̈ = 0`, the subtrees' wrenches lumped into their masses
    /// and first moments.
    pub gravity: Vec<Poly>,
    /// The Christoffel-consistent `C(q, q̇)` (row k, column j) by the recursion of
    /// [`super::coriolis`].
    pub coriolis_matrix: Vec<Vec<Poly>>,
    /// The same C as per-node vectors and a loop over node pairs, where the tree allows it.
    pub coriolis_pairs: Option<super::coriolis::CoriolisPairs>,
    /// C from fewer per-node vectors, the dense rest in loops over the nodes and the pairs.
    pub coriolis_nodes: Option<super::coriolis::CoriolisNodes>,
    /// M the same way, in ground coordinates.
    pub mass_pairs: Option<super::coriolis::MassPairs>,
    /// M from fewer per-node vectors, the dense rest in loops over the nodes and the pairs.
    pub mass_nodes: Option<super::coriolis::MassNodes>,
    /// `q̈(q, q̇, τ)` by the articulated-body algorithm of [`super::articulated`], the generalized
    /// forces τ_j being the velocity atoms `n + j`; `None` where it does not apply.
    pub forward_dynamics: Option<Vec<Poly>>,
}

/// A joint: an elementary transform whose argument depends on q.
pub(super) struct Node {
    pub(super) parent: Option<usize>,
    /// Parent node frame (or base) → this node's frame.
    pub(super) x: Transform,
    pub(super) kind: ElementaryKind,
    pub(super) axis: usize,
    /// `∂a/∂q_j`.
    pub(super) gradient: Vec<Poly>,
    /// `q̇ᵀ ∇²a q̇`.
    pub(super) convective: Poly,
    /// Pseudo-inertia of the links rigidly attached to this frame, in its coordinates.
    pub(super) inertia: PseudoInertia,
}

pub(super) type Vec3 = [Poly; 3];
pub(super) type Spatial = [Poly; 6];

pub(super) fn cross(sym: &mut Sym, a: &[Poly], b: &[Poly]) -> Vec3 {
    let mut out: Vec3 = Default::default();
    for (i, o) in out.iter_mut().enumerate() {
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        let x = sym.mul(&a[j], &b[k]);
        let y = sym.mul(&a[k], &b[j]);
        *o = sym.sub(&x, &y);
    }
    out
}

pub(super) fn add3(sym: &mut Sym, a: &[Poly], b: &[Poly]) -> Vec3 {
    [sym.add(&a[0], &b[0]), sym.add(&a[1], &b[1]), sym.add(&a[2], &b[2])]
}

/// `R v`.
pub(super) fn rotate(sym: &mut Sym, r: &[[Poly; 3]; 3], v: &[Poly]) -> Vec3 {
    let mut out: Vec3 = Default::default();
    for (i, o) in out.iter_mut().enumerate() {
        for k in 0..3 {
            if r[i][k].is_zero() || v[k].is_zero() {
                continue;
            }
            let t = sym.mul(&r[i][k], &v[k]);
            *o = sym.add(o, &t);
        }
    }
    out
}

/// `Rᵀ v`.
fn rotate_back(sym: &mut Sym, r: &[[Poly; 3]; 3], v: &[Poly]) -> Vec3 {
    let mut out: Vec3 = Default::default();
    for (i, o) in out.iter_mut().enumerate() {
        for k in 0..3 {
            if r[k][i].is_zero() || v[k].is_zero() {
                continue;
            }
            let t = sym.mul(&r[k][i], &v[k]);
            *o = sym.add(o, &t);
        }
    }
    out
}

pub(super) fn share6(sym: &mut Sym, v: Spatial) -> Spatial {
    v.map(|p| sym.share(p))
}

/// A motion vector from the parent's frame into the child's: `ω' = Rᵀ ω`, `v' = Rᵀ (v + ω × p)`.
pub(super) fn motion_to_child(sym: &mut Sym, x: &Transform, m: &Spatial) -> Spatial {
    let w = rotate_back(sym, &x.r, &m[..3]);
    let wp = cross(sym, &m[..3], &x.p);
    let vo = add3(sym, &m[3..], &wp);
    let v = rotate_back(sym, &x.r, &vo);
    [w[0].clone(), w[1].clone(), w[2].clone(), v[0].clone(), v[1].clone(), v[2].clone()]
}

/// A force vector from the child's frame into the parent's: `f' = R f`, `n' = R n + p × f'`.
pub(super) fn force_to_parent(sym: &mut Sym, x: &Transform, f: &Spatial) -> Spatial {
    let lin = rotate(sym, &x.r, &f[3..]);
    let rn = rotate(sym, &x.r, &f[..3]);
    let pf = cross(sym, &x.p, &lin);
    let n = add3(sym, &rn, &pf);
    [n[0].clone(), n[1].clone(), n[2].clone(), lin[0].clone(), lin[1].clone(), lin[2].clone()]
}

/// Mass, first moment and rotational inertia about the origin of a pseudo-inertia
/// `J = [Σ h; hᵀ m]`: `Ī = trace(Σ) 1 − Σ`.
pub(super) struct SpatialInertia {
    pub(super) mass: Poly,
    pub(super) first_moment: Vec3,
    pub(super) rotational: [[Poly; 3]; 3],
}

impl SpatialInertia {
    pub(super) fn from_pseudo(sym: &mut Sym, j: &PseudoInertia) -> SpatialInertia {
        let mut trace = Poly::zero();
        for a in 0..3 {
            trace = sym.add(&trace, &j[a][a]);
        }
        let mut rotational: [[Poly; 3]; 3] = Default::default();
        for a in 0..3 {
            for b in 0..3 {
                rotational[a][b] =
                    if a == b { sym.sub(&trace, &j[a][a]) } else { sym.neg(&j[a][b]) };
                rotational[a][b] = sym.share(rotational[a][b].clone());
            }
        }
        SpatialInertia {
            mass: j[3][3].clone(),
            first_moment: [j[0][3].clone(), j[1][3].clone(), j[2][3].clone()],
            rotational,
        }
    }

    /// `I [ω; v] = [Ī ω + h × v; m v − h × ω]`.
    pub(super) fn apply(&self, sym: &mut Sym, m: &Spatial) -> Spatial {
        let iw = rotate(sym, &self.rotational, &m[..3]);
        let hv = cross(sym, &self.first_moment, &m[3..]);
        let hw = cross(sym, &self.first_moment, &m[..3]);
        let mut out: Spatial = Default::default();
        for k in 0..3 {
            out[k] = sym.add(&iw[k], &hv[k]);
            let mv = sym.mul(&self.mass, &m[3 + k]);
            out[3 + k] = sym.sub(&mv, &hw[k]);
        }
        share6(sym, out)
    }
}

/// `T J Tᵀ` for a rigid `T`: a pseudo-inertia moved into the frame `T` is expressed in.
pub(super) fn congruence(sym: &mut Sym, t: &Transform, j: &PseudoInertia) -> PseudoInertia {
    let full = |a: usize, b: usize| -> Poly {
        match (a, b) {
            (3, 3) => Poly::one(),
            (3, _) => Poly::zero(),
            (a, 3) => t.p[a].clone(),
            (a, b) => t.r[a][b].clone(),
        }
    };
    let mut tj: PseudoInertia = Default::default();
    for a in 0..4 {
        for b in 0..4 {
            for c in 0..4 {
                let tac = full(a, c);
                if tac.is_zero() || j[c][b].is_zero() {
                    continue;
                }
                let x = sym.mul(&tac, &j[c][b]);
                tj[a][b] = sym.add(&tj[a][b], &x);
            }
            tj[a][b] = sym.share(tj[a][b].clone());
        }
    }
    let mut out: PseudoInertia = Default::default();
    for a in 0..4 {
        for b in a..4 {
            for c in 0..4 {
                let tbc = full(b, c);
                if tbc.is_zero() || tj[a][c].is_zero() {
                    continue;
                }
                let x = sym.mul(&tj[a][c], &tbc);
                out[a][b] = sym.add(&out[a][b], &x);
            }
            out[a][b] = sym.share(out[a][b].clone());
            out[b][a] = out[a][b].clone();
        }
    }
    out
}

pub(super) fn add_pseudo(sym: &mut Sym, a: &PseudoInertia, b: &PseudoInertia) -> PseudoInertia {
    let mut out: PseudoInertia = Default::default();
    for r in 0..4 {
        for c in r..4 {
            out[r][c] = sym.add(&a[r][c], &b[r][c]);
            out[r][c] = sym.share(out[r][c].clone());
            out[c][r] = out[r][c].clone();
        }
    }
    out
}

/// For each link: the node its frame is rigidly attached to (`None`: the base) and the constant
/// transform from that node's frame to the link's.
pub(super) type Anchors = Vec<(Option<usize>, Transform)>;

/// The joint tree: one node per state-dependent elementary transform, in link order.
pub(super) fn nodes(
    sym: &mut Sym,
    model: &Model,
    kin: &Kinematics,
    frame_arguments: &[FrameArgument],
    pseudo_inertias: &[PseudoInertia],
) -> (Vec<Node>, Anchors) {
    let mut nodes: Vec<Node> = Vec::new();
    let mut anchors: Anchors = Vec::with_capacity(model.links.len());
    let mut e = 0;
    for (i, link) in model.links.iter().enumerate() {
        let (mut node, mut pending) = match link.parent {
            Some(p) => anchors[p].clone(),
            None => (None, Transform::identity()),
        };
        for _ in &link.frame {
            let el = &kin.elementaries[e];
            if sym.deps_of(&el.argument).0 != 0 {
                let x = pending.compose(sym, &el.transform);
                nodes.push(Node {
                    parent: node,
                    x,
                    kind: el.kind,
                    axis: el.axis,
                    gradient: frame_arguments[e].gradient.clone(),
                    convective: frame_arguments[e].convective.clone(),
                    inertia: Default::default(),
                });
                node = Some(nodes.len() - 1);
                pending = Transform::identity();
            } else {
                pending = pending.compose(sym, &el.transform);
            }
            e += 1;
        }
        // A link fixed to the base moves with nothing: it adds no term.
        if let Some(k) = node {
            let moved = congruence(sym, &pending, &pseudo_inertias[i]);
            nodes[k].inertia = add_pseudo(sym, &nodes[k].inertia, &moved);
        }
        anchors.push((node, pending));
    }
    (nodes, anchors)
}

/// The joint's motion subspace `s` (a unit twist) scaled by `x`.
pub(super) fn along_axis(node: &Node, x: &Poly) -> Spatial {
    let mut out: Spatial = Default::default();
    let offset = match node.kind {
        ElementaryKind::Rotation => 0,
        ElementaryKind::Translation => 3,
    };
    out[offset + node.axis] = x.clone();
    out
}

/// `sᵀ f`: the component of a wrench along the joint's axis.
fn project(node: &Node, f: &Spatial) -> Poly {
    match node.kind {
        ElementaryKind::Rotation => f[node.axis].clone(),
        ElementaryKind::Translation => f[3 + node.axis].clone(),
    }
}

/// Derives both recursive forms. `gravity_vector` is g in the base frame.
pub fn recursive(
    sym: &mut Sym,
    model: &Model,
    kin: &Kinematics,
    frame_arguments: &[FrameArgument],
    pseudo_inertias: &[PseudoInertia],
    gravity_vector: &[Poly; 3],
    n: usize,
) -> Recursive {
    let (nodes, _) = nodes(sym, model, kin, frame_arguments, pseudo_inertias);
    let inertias: Vec<SpatialInertia> =
        nodes.iter().map(|nd| SpatialInertia::from_pseudo(sym, &nd.inertia)).collect();

    let nonlinear_effects = newton_euler(sym, &nodes, &inertias, gravity_vector, n);
    let coriolis_vector = newton_euler(sym, &nodes, &inertias, &Default::default(), n);
    let gravity = gravity_by_first_moments(sym, &nodes, &inertias, gravity_vector, n);
    let (coriolis_matrix, pairs) = super::coriolis::coriolis_matrix(sym, &nodes, n);
    let (coriolis_pairs, mass_pairs, coriolis_nodes, mass_nodes) = match pairs {
        Some(p) => {
            (Some(p.coriolis_pairs), Some(p.mass_pairs), Some(p.coriolis_nodes), Some(p.mass_nodes))
        }
        None => (None, None, None, None),
    };
    let forward_dynamics =
        super::articulated::forward_dynamics(sym, &nodes, &inertias, gravity_vector, n);

    // Composite rigid bodies: H over the joints, then M = Aᵀ H A with A_kj = ∂a_k/∂q_j.
    let mut composite: Vec<PseudoInertia> = nodes.iter().map(|nd| nd.inertia.clone()).collect();
    for k in (0..nodes.len()).rev() {
        if let Some(p) = nodes[k].parent {
            let moved = congruence(sym, &nodes[k].x, &composite[k]);
            composite[p] = add_pseudo(sym, &composite[p], &moved);
        }
    }
    let nk = nodes.len();
    let mut joint_inertia = vec![vec![Poly::zero(); nk]; nk];
    for k in 0..nk {
        let ic = SpatialInertia::from_pseudo(sym, &composite[k]);
        let s = along_axis(&nodes[k], &Poly::one());
        let mut f = ic.apply(sym, &s);
        joint_inertia[k][k] = project(&nodes[k], &f);
        let mut j = k;
        while let Some(p) = nodes[j].parent {
            f = force_to_parent(sym, &nodes[j].x, &f);
            f = share6(sym, f);
            joint_inertia[p][k] = project(&nodes[p], &f);
            joint_inertia[k][p] = joint_inertia[p][k].clone();
            j = p;
        }
    }
    let mut mass_matrix = vec![vec![Poly::zero(); n]; n];
    for a in 0..n {
        for b in a..n {
            let mut s = Poly::zero();
            for k in 0..nk {
                let ga = &nodes[k].gradient[a];
                if ga.is_zero() {
                    continue;
                }
                for l in 0..nk {
                    let gb = &nodes[l].gradient[b];
                    if gb.is_zero() || joint_inertia[k][l].is_zero() {
                        continue;
                    }
                    let t = sym.mul(ga, &joint_inertia[k][l]);
                    let t = sym.mul(&t, gb);
                    s = sym.add(&s, &t);
                }
            }
            mass_matrix[a][b] = s.clone();
            mass_matrix[b][a] = s;
        }
    }
    Recursive {
        mass_matrix,
        nonlinear_effects,
        coriolis_vector,
        gravity,
        coriolis_matrix,
        coriolis_pairs,
        coriolis_nodes,
        mass_pairs,
        mass_nodes,
        forward_dynamics,
    }
}

/// Newton–Euler with `q̈ = 0`: `C(q, q̇) q̇ + G(q)` with the base accelerating at `−g` (`C q̇`
/// alone for g = 0).
fn newton_euler(
    sym: &mut Sym,
    nodes: &[Node],
    inertias: &[SpatialInertia],
    gravity_vector: &[Poly; 3],
    n: usize,
) -> Vec<Poly> {
    let (twists, accelerations) = forward(sym, nodes, gravity_vector, None);
    let mut wrenches: Vec<Spatial> = Vec::with_capacity(nodes.len());
    for k in 0..nodes.len() {
        let f = body_wrench(sym, &inertias[k], &twists[k], &accelerations[k]);
        wrenches.push(f);
    }
    // Backward: each node's wrench carries its subtree; the joint takes its axis component.
    let mut joint_forces = vec![Poly::zero(); nodes.len()];
    for k in (0..nodes.len()).rev() {
        joint_forces[k] = project(&nodes[k], &wrenches[k]);
        if let Some(p) = nodes[k].parent {
            let up = force_to_parent(sym, &nodes[k].x, &wrenches[k]);
            for i in 0..6 {
                wrenches[p][i] = sym.add(&wrenches[p][i], &up[i]);
            }
            wrenches[p] = share6(sym, wrenches[p].clone());
        }
    }
    generalized(sym, nodes, &joint_forces, n)
}

/// `G(q)`: Newton–Euler at rest, with each subtree's gravity wrench lumped. At q̇ = q̈ = 0 with
/// the base accelerating at `a = −g`, every body's wrench is `[h × a; m a]` (mass m, first moment
/// h about the node's origin), and a wrench sum is linear in (m, h): so the backward pass can
/// carry the subtree's mass `M_k` (parameters only, folded) and first moment `H_k` instead of its
/// wrench, `H_parent += M_k p_k + R_k H_k`, and each joint takes `sᵀ [H_k × a_k; M_k a_k]`, a_k
/// being `a` in node k's coordinates (`a_k = R_kᵀ a_parent`). Per joint that is one rotation of
/// H, one of a and one component of a cross product, where the plain recursion moves a whole
/// wrench (two rotations and a cross product) and forms every body's.
fn gravity_by_first_moments(
    sym: &mut Sym,
    nodes: &[Node],
    inertias: &[SpatialInertia],
    gravity_vector: &[Poly; 3],
    n: usize,
) -> Vec<Poly> {
    let base: Vec3 = gravity_vector.clone().map(|g| sym.neg(&g));
    let mut accelerations: Vec<Vec3> = Vec::with_capacity(nodes.len());
    for node in nodes {
        let parent = node.parent.map_or(&base, |p| &accelerations[p]);
        let a = rotate_back(sym, &node.x.r, parent);
        accelerations.push(a.map(|x| sym.share(x)));
    }
    let mut masses: Vec<Poly> = inertias.iter().map(|i| i.mass.clone()).collect();
    let mut moments: Vec<Vec3> = inertias.iter().map(|i| i.first_moment.clone()).collect();
    let mut joint_forces = vec![Poly::zero(); nodes.len()];
    for k in (0..nodes.len()).rev() {
        let (m, h, a) = (&masses[k], &moments[k], &accelerations[k]);
        let axis = nodes[k].axis;
        joint_forces[k] = match nodes[k].kind {
            // (H × a)_axis
            ElementaryKind::Rotation => {
                let (i, j) = ((axis + 1) % 3, (axis + 2) % 3);
                let x = sym.mul(&h[i], &a[j]);
                let y = sym.mul(&h[j], &a[i]);
                sym.sub(&x, &y)
            }
            ElementaryKind::Translation => sym.mul(m, &a[axis]),
        };
        if let Some(p) = nodes[k].parent {
            let x = &nodes[k].x;
            let rh = rotate(sym, &x.r, h);
            let mut up: Vec3 = Default::default();
            for i in 0..3 {
                let mp = sym.mul(m, &x.p[i]);
                up[i] = sym.add(&mp, &rh[i]);
                up[i] = sym.add(&moments[p][i], &up[i]);
                up[i] = sym.share(up[i].clone());
            }
            let total = sym.add(&masses[p], m);
            masses[p] = total;
            moments[p] = up;
        }
    }
    generalized(sym, nodes, &joint_forces, n)
}

/// `Q_j = Σ_k (∂a_k/∂q_j) τ_k`: joint forces back onto the coordinates (virtual work).
pub(super) fn generalized(
    sym: &mut Sym,
    nodes: &[Node],
    joint_forces: &[Poly],
    n: usize,
) -> Vec<Poly> {
    let mut q = vec![Poly::zero(); n];
    for (node, tau) in nodes.iter().zip(joint_forces) {
        for (j, g) in node.gradient.iter().enumerate() {
            if g.is_zero() || tau.is_zero() {
                continue;
            }
            let t = sym.mul(g, tau);
            q[j] = sym.add(&q[j], &t);
        }
    }
    q
}

/// The base's spatial acceleration `[0; −g]`: accelerating the base against gravity puts gravity
/// into every body's acceleration.
pub(super) fn base_acceleration(sym: &mut Sym, gravity_vector: &[Poly; 3]) -> Spatial {
    [
        Poly::zero(),
        Poly::zero(),
        Poly::zero(),
        sym.neg(&gravity_vector[0]),
        sym.neg(&gravity_vector[1]),
        sym.neg(&gravity_vector[2]),
    ]
}

/// Newton–Euler's forward pass: every node's twist and acceleration. The base accelerates at
/// −g, which puts gravity into every acceleration (and so into the wrenches). `qdd` holds the
/// accelerations q̈ (as symbols), or `None` for q̈ = 0.
pub(super) fn forward(
    sym: &mut Sym,
    nodes: &[Node],
    gravity_vector: &[Poly; 3],
    qdd: Option<&[Poly]>,
) -> (Vec<Spatial>, Vec<Spatial>) {
    let base_acceleration = base_acceleration(sym, gravity_vector);
    let mut twists: Vec<Spatial> = Vec::with_capacity(nodes.len());
    let mut accelerations: Vec<Spatial> = Vec::with_capacity(nodes.len());
    for node in nodes {
        let (vp, ap) = match node.parent {
            Some(p) => (twists[p].clone(), accelerations[p].clone()),
            None => (Spatial::default(), base_acceleration.clone()),
        };
        let mut rate = Poly::zero();
        let mut second = node.convective.clone();
        for (j, g) in node.gradient.iter().enumerate() {
            if g.is_zero() {
                continue;
            }
            let qd = sym.vel(j);
            let t = sym.mul(g, &qd);
            rate = sym.add(&rate, &t);
            if let Some(qdd) = qdd {
                let t = sym.mul(g, &qdd[j]);
                second = sym.add(&second, &t);
            }
        }
        let rate = sym.share(rate);
        let second = sym.share(second);
        let joint_twist = along_axis(node, &rate);
        let vt = motion_to_child(sym, &node.x, &vp);
        let mut v: Spatial = Default::default();
        for i in 0..6 {
            v[i] = sym.add(&vt[i], &joint_twist[i]);
        }
        let v = share6(sym, v);
        // a = X a_parent + s ä + v ×ₘ (s ȧ), ä = ∇a · q̈ + q̇ᵀ ∇²a q̇.
        let at = motion_to_child(sym, &node.x, &ap);
        let w = cross(sym, &v[..3], &joint_twist[..3]);
        let wl = cross(sym, &v[..3], &joint_twist[3..]);
        let vl = cross(sym, &v[3..], &joint_twist[..3]);
        let joint_acceleration = along_axis(node, &second);
        let mut a: Spatial = Default::default();
        for i in 0..3 {
            a[i] = sym.add(&at[i], &w[i]);
            a[i] = sym.add(&a[i], &joint_acceleration[i]);
            let lin = sym.add(&wl[i], &vl[i]);
            a[3 + i] = sym.add(&at[3 + i], &lin);
            a[3 + i] = sym.add(&a[3 + i], &joint_acceleration[3 + i]);
        }
        twists.push(v);
        accelerations.push(share6(sym, a));
    }
    (twists, accelerations)
}

/// A body's wrench `f = I a + v ×* (I v)`, with `v ×* [n; f] = [ω × n + v × f; ω × f]`.
pub(super) fn body_wrench(
    sym: &mut Sym,
    inertia: &SpatialInertia,
    v: &Spatial,
    a: &Spatial,
) -> Spatial {
    let ia = inertia.apply(sym, a);
    let iv = inertia.apply(sym, v);
    let wn = cross(sym, &v[..3], &iv[..3]);
    let vf = cross(sym, &v[3..], &iv[3..]);
    let wf = cross(sym, &v[..3], &iv[3..]);
    let mut f: Spatial = Default::default();
    for i in 0..3 {
        f[i] = sym.add(&ia[i], &wn[i]);
        f[i] = sym.add(&f[i], &vf[i]);
        f[3 + i] = sym.add(&ia[3 + i], &wf[i]);
    }
    share6(sym, f)
}

/// The columns of the regressor `Y(q, q̇, q̈)` by Newton–Euler: column `(l, p)` is the joint
/// force that link `l`'s standard parameter `p` alone produces, `unit_inertias[l][p]` being the
/// pseudo-inertia of that parameter at one (in the link's frame). The accelerations q̈ are the
/// velocity atoms `n + j`. Every column is linear in the parameters by construction (Newton–Euler
/// is linear in each body's inertia).
///
/// The force a body's wrench `f` (in node k's frame) puts on an ancestor joint j is
/// `s_jᵀ X_{j←k}ᵀ f = (X_{k←j} s_j)ᵀ f`: so instead of carrying each of a link's ten unit wrenches
/// up to the base (ten 6-vector transforms per ancestor), each joint's axis is carried down once
/// into every descendant's frame (one transform per ancestor pair, shared by the descendant's
/// ten columns), and each column entry is one dot product with the unit wrench's few non-zeros.
pub fn regressor_columns(
    sym: &mut Sym,
    model: &Model,
    kin: &Kinematics,
    frame_arguments: &[FrameArgument],
    unit_inertias: &[Vec<PseudoInertia>],
    gravity_vector: &[Poly; 3],
    n: usize,
) -> Vec<Vec<Poly>> {
    let zero: Vec<PseudoInertia> = vec![Default::default(); model.links.len()];
    let (nodes, anchors) = nodes(sym, model, kin, frame_arguments, &zero);
    let qdd: Vec<Poly> = (0..n).map(|j| sym.vel(n + j)).collect();
    let (twists, accelerations) = forward(sym, &nodes, gravity_vector, Some(&qdd));
    // axes[k]: (j, X_{k←j} s_j) for every joint j from the root to k.
    let mut axes: Vec<Vec<(usize, Spatial)>> = Vec::with_capacity(nodes.len());
    for (k, node) in nodes.iter().enumerate() {
        let mut here = Vec::new();
        if let Some(p) = node.parent {
            for (j, s) in &axes[p] {
                let moved = motion_to_child(sym, &node.x, s);
                here.push((*j, share6(sym, moved)));
            }
        }
        here.push((k, along_axis(node, &Poly::one())));
        axes.push(here);
    }
    let mut columns = Vec::new();
    for (l, units) in unit_inertias.iter().enumerate() {
        for unit in units {
            let Some(k) = anchors[l].0 else {
                columns.push(vec![Poly::zero(); n]);
                continue;
            };
            let moved = congruence(sym, &anchors[l].1, unit);
            let inertia = SpatialInertia::from_pseudo(sym, &moved);
            let f = body_wrench(sym, &inertia, &twists[k], &accelerations[k]);
            let mut joint_forces = vec![Poly::zero(); nodes.len()];
            for (j, s) in &axes[k] {
                let mut tau = Poly::zero();
                for (a, b) in s.iter().zip(&f) {
                    if a.is_zero() || b.is_zero() {
                        continue;
                    }
                    let t = sym.mul(a, b);
                    tau = sym.add(&tau, &t);
                }
                joint_forces[*j] = tau;
            }
            columns.push(generalized(sym, &nodes, &joint_forces, n));
        }
    }
    columns
}
