//! Stage 3: RNEA and CRBA (Featherstone, "Rigid Body Dynamics Algorithms", 2008, Tables 5.1 and
//! 6.2) on the full tree of 1-DoF joints about general axes, and the map to the coordinates.

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

use super::assemble::{Assembly, Primitive};
use super::pose::{rotation_about, Pose};
use crate::spatial::{ForceVector, MotionVector, PluckerTransform};
use crate::ElementaryKind;

impl Primitive {
    /// `S = [u; 0]` (rotation about `u`) or `[0; u]` (translation along `u`), the same in the
    /// frames before and after the joint.
    fn subspace(&self) -> MotionVector<f64> {
        match self.kind {
            ElementaryKind::Rotation => MotionVector::new(self.axis, Vector3::zeros()),
            ElementaryKind::Translation => MotionVector::new(Vector3::zeros(), self.axis),
        }
    }

    /// The joint's motion: the frame after it in the joint frame, at coordinate `q`.
    fn motion(&self, q: f64) -> Pose {
        match self.kind {
            ElementaryKind::Rotation => {
                Pose { rotation: rotation_about(&self.axis, q), translation: Vector3::zeros() }
            }
            ElementaryKind::Translation => {
                Pose { rotation: Matrix3::identity(), translation: self.axis * q }
            }
        }
    }

    /// `ⁱX_λ(i)`: from the parent body's coordinates to this body's.
    fn transform(&self, q: f64) -> PluckerTransform<f64> {
        self.placement.then(&self.motion(q)).plucker()
    }
}

impl Assembly {
    /// `q_full = G q + offsets`: the value of every primitive's coordinate.
    pub(super) fn expand(&self, q: &DVector<f64>) -> DVector<f64> {
        DVector::from_iterator(
            self.reductions.len(),
            self.reductions.iter().map(|r| r.multiplier * q[r.coordinate] + r.offset),
        )
    }

    /// `q̇_full = G q̇` (and `q̈_full = G q̈`: `G` is constant).
    pub(super) fn expand_rate(&self, qd: &DVector<f64>) -> DVector<f64> {
        DVector::from_iterator(
            self.reductions.len(),
            self.reductions.iter().map(|r| r.multiplier * qd[r.coordinate]),
        )
    }

    /// `Gᵀ τ_full`.
    fn reduce_force(&self, tau_full: &DVector<f64>) -> DVector<f64> {
        let mut tau = DVector::zeros(self.coordinates.len());
        for (r, t) in self.reductions.iter().zip(tau_full.iter()) {
            tau[r.coordinate] += r.multiplier * t;
        }
        tau
    }

    /// RNEA, `τ = H(q) q̈ + c(q, q̇)` of the full tree with the world accelerating at `−g`
    /// (Featherstone §5.3), reduced to the coordinates: `Gᵀ τ_full`.
    pub(super) fn rnea(
        &self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        qdd: &DVector<f64>,
        gravity: &Vector3<f64>,
    ) -> DVector<f64> {
        let (q, qd, qdd) = (self.expand(q), self.expand_rate(qd), self.expand_rate(qdd));
        let n = self.primitives.len();
        let world = (MotionVector::zeros(), MotionVector::new(Vector3::zeros(), -gravity));
        let mut transforms = Vec::with_capacity(n);
        let mut velocities: Vec<MotionVector<f64>> = Vec::with_capacity(n);
        let mut accelerations: Vec<MotionVector<f64>> = Vec::with_capacity(n);
        let mut forces = Vec::with_capacity(n);
        for (i, p) in self.primitives.iter().enumerate() {
            let x = p.transform(q[i]);
            let (v_parent, a_parent) = match p.parent {
                Some(k) => (velocities[k], accelerations[k]),
                None => world,
            };
            let s = p.subspace();
            let v = x.apply_motion(&v_parent) + s * qd[i];
            let a = x.apply_motion(&a_parent) + s * qdd[i] + v.cross_motion(&(s * qd[i]));
            forces.push(p.inertia.mul_motion(&a) + v.cross_force(&p.inertia.mul_motion(&v)));
            transforms.push(x);
            velocities.push(v);
            accelerations.push(a);
        }
        let mut tau_full = DVector::zeros(n);
        for i in (0..n).rev() {
            let p = &self.primitives[i];
            tau_full[i] = p.subspace().dot(&forces[i]);
            if let Some(k) = p.parent {
                let f = transforms[i].transpose_apply_force(&forces[i]);
                forces[k] += f;
            }
        }
        self.reduce_force(&tau_full)
    }

    /// CRBA, the full tree's `H(q)` (Featherstone Table 6.2), reduced: `M = Gᵀ H G`.
    pub(super) fn crba(&self, q: &DVector<f64>) -> DMatrix<f64> {
        let q = self.expand(q);
        let n = self.primitives.len();
        let transforms: Vec<_> =
            self.primitives.iter().enumerate().map(|(i, p)| p.transform(q[i])).collect();
        let mut composites: Vec<_> = self.primitives.iter().map(|p| p.inertia).collect();
        for i in (0..n).rev() {
            if let Some(k) = self.primitives[i].parent {
                let c = transforms[i].transpose_apply_inertia(&composites[i]);
                composites[k] += c;
            }
        }
        let mut h = DMatrix::zeros(n, n);
        for i in 0..n {
            let mut f: ForceVector<f64> = composites[i].mul_motion(&self.primitives[i].subspace());
            h[(i, i)] = self.primitives[i].subspace().dot(&f);
            let mut j = i;
            while let Some(k) = self.primitives[j].parent {
                f = transforms[j].transpose_apply_force(&f);
                j = k;
                let hij = self.primitives[j].subspace().dot(&f);
                h[(i, j)] = hij;
                h[(j, i)] = hij;
            }
        }
        let m = self.coordinates.len();
        let mut g = DMatrix::zeros(n, m);
        for (i, r) in self.reductions.iter().enumerate() {
            g[(i, r.coordinate)] = r.multiplier;
        }
        g.transpose() * h * g
    }

    /// Each primitive body's pose in the world.
    pub(super) fn body_poses(&self, q: &DVector<f64>) -> Vec<Pose> {
        let q = self.expand(q);
        let mut poses: Vec<Pose> = Vec::with_capacity(self.primitives.len());
        for (i, p) in self.primitives.iter().enumerate() {
            let parent = p.parent.map_or_else(Pose::identity, |k| poses[k]);
            poses.push(parent.then(&p.placement).then(&p.motion(q[i])));
        }
        poses
    }
}
