//! Numerical reference dynamics, independent of the symbolic derivation: the recursive
//! Newton–Euler algorithm (RNEA) and the composite-rigid-body algorithm (CRBA) of Featherstone,
//! "Rigid Body Dynamics Algorithms", 2008, ch. 5 and 6, run on nothing but a model's kinematic
//! description ([`Mechanism::LINKS`], [`Mechanism::frame_arguments`]), its pseudo-inertias and its
//! gravity vector.
//!
//! # Elementary space
//!
//! Every elementary transform `E_e(a_e)` of every link frame is treated as a 1-DoF joint between
//! two bodies, with motion subspace `S_e = [u; 0]` (rotation about axis `u`) or `[0; u]`
//! (translation along `u`), joint coordinate `a_e`, rate `ȧ_e = ∇a_e · q̇` and acceleration
//! `ä_e = ∇a_e · q̈ + q̇ᵀ ∇²a_e q̇`. Only the body after a link's last factor carries mass: the
//! link's inertia, in the link frame. This gives a kinematic tree of `n_e =`
//! [`Mechanism::FRAME_ARGUMENTS`] joints whose equations of motion are `H(a) ä + c(a, ȧ) = τ_e`.
//! With `G = ∂a/∂q` (`n_e × N`), virtual work `τ_eᵀ δa = (Gᵀ τ_e)ᵀ δq` gives
//!
//! - `M(q) = Gᵀ H G`,
//! - `M(q) q̈ + C(q, q̇) q̇ + G(q) = Gᵀ τ_e(a, ȧ, ä)`.
//!
//! Factors with a constant argument (`trans_x(l1)`) have `∇a = 0`: they act as fixed joints.
//!
//! # Frames and units
//!
//! Spatial quantities of body `e` are in the coordinates of the frame after factor `e`
//! (Featherstone's body coordinates). SI units: rad, m, kg, s; generalized forces are in N·m or
//! N according to the coordinate.
//!
//! All functions take a [`ReferenceWorkspace`] built once per model type; after that they do not
//! allocate.
//!
//! # Names
//!
//! Every function needs only the [`Mechanism`], so it also runs on a description that has no
//! closed-form dynamics, and bears the name of the [`Model`](crate::Model) function it is the
//! reference for: [`mass_matrix`] for `M`, [`nonlinear_effects`] for `C q̇ + G`, [`gravity`] for
//! `G`, [`inverse_dynamics`], [`kinetic_energy`], [`potential_energy`], [`try_forward_dynamics`].

use std::vec::Vec;

use nalgebra::{Cholesky, DMatrixView, Matrix3, Matrix4, SMatrix, SVector, Vector3};

use crate::error::Error;
use crate::spatial::{ForceVector, MotionVector, PluckerTransform, SpatialInertia};
use crate::{ElementaryKind, FrameArgument, Mechanism, Scalar};

/// The static structure of one elementary joint.
#[derive(Clone, Copy, Debug)]
struct Joint {
    /// The elementary joint this one is attached to, `None` for the base.
    parent: Option<usize>,
    kind: ElementaryKind,
    axis: usize,
    /// Index into the frame-argument array.
    argument: usize,
    /// Whether a link's inertia sits on the body after this joint.
    carries_inertia: bool,
}

impl Joint {
    /// `S_e`.
    fn subspace<T: Scalar>(&self) -> MotionVector<T> {
        MotionVector::subspace(self.kind, self.axis)
    }

    /// `S_e s`.
    fn motion<T: Scalar>(&self, s: T) -> MotionVector<T> {
        let mut m = MotionVector::zeros();
        match self.kind {
            ElementaryKind::Rotation => m.angular[self.axis] = s,
            ElementaryKind::Translation => m.linear[self.axis] = s,
        }
        m
    }

    /// `S_eᵀ f`.
    fn project<T: Scalar>(&self, f: &ForceVector<T>) -> T {
        match self.kind {
            ElementaryKind::Rotation => f.angular[self.axis],
            ElementaryKind::Translation => f.linear[self.axis],
        }
    }
}

/// Scratch memory for the reference algorithms of one model type `M: Mechanism<N>` and scalar `T`:
/// the elementary-joint tree derived from [`Mechanism::LINKS`] and per-joint buffers. Build it once
/// with [`ReferenceWorkspace::new`]; every algorithm call then runs without allocating.
///
/// After a call it also holds that call's intermediate results, for inspection:
/// [`Self::elementary_forces`], [`Self::elementary_mass_matrix`], [`Self::link_transform`].
#[derive(Clone, Debug)]
pub struct ReferenceWorkspace<T: Scalar, const N: usize> {
    model: &'static str,
    joints: Vec<Joint>,
    /// The elementary body whose frame is each link's frame; `None` for a link fixed to the base.
    link_body: Vec<Option<usize>>,
    arguments: Vec<FrameArgument<T, N>>,
    pseudo_inertias: Vec<Matrix4<T>>,
    /// Per body: the sum of the inertias of the links whose frame is that body's frame.
    inertias: Vec<SpatialInertia<T>>,
    /// First moment (kg·m, base frame) of the links fixed to the base; enters only `P`.
    ground_first_moment: Vector3<T>,
    composites: Vec<SpatialInertia<T>>,
    /// `ᵉX_parent(e)` per joint.
    transforms: Vec<PluckerTransform<T>>,
    velocities: Vec<MotionVector<T>>,
    accelerations: Vec<MotionVector<T>>,
    forces: Vec<ForceVector<T>>,
    elementary_forces: Vec<T>,
    /// `H`, `n_e × n_e`, column-major.
    elementary_mass_matrix: Vec<T>,
    /// Base-frame orientation `⁰R_e` and origin `⁰p_e` of each body.
    rotations: Vec<Matrix3<T>>,
    positions: Vec<Vector3<T>>,
}

impl<T: Scalar, const N: usize> ReferenceWorkspace<T, N> {
    /// Builds the elementary-joint tree of `M` (see the [module docs](crate::reference)) and buffers for
    /// `n_e = M::FRAME_ARGUMENTS` joints and `M::LINKS.len()` links.
    ///
    /// # Panics
    /// If [`Self::try_new`] fails, i.e. `M::LINKS` is malformed.
    pub fn new<M: Mechanism<N>>() -> Self {
        Self::try_new::<M>().unwrap_or_else(|error| panic!("{error}"))
    }

    /// [`Self::new`], reporting a malformed [`Mechanism::LINKS`] instead of panicking.
    ///
    /// # Errors
    /// - [`Error::InvalidLink`] if a link's parent does not come before it, an axis is not 0, 1
    ///   or 2, or an argument index is not below `M::FRAME_ARGUMENTS`;
    /// - [`Error::DimensionMismatch`] if the links have a different number of elementary
    ///   transforms than `M::FRAME_ARGUMENTS`.
    pub fn try_new<M: Mechanism<N>>() -> Result<Self, Error> {
        let mut joints = Vec::with_capacity(M::FRAME_ARGUMENTS);
        let mut link_body: Vec<Option<usize>> = Vec::with_capacity(M::LINKS.len());
        for (i, link) in M::LINKS.iter().enumerate() {
            let invalid = |reason| Error::InvalidLink { link: link.name, reason };
            let mut body = match link.parent {
                Some(p) if p >= i => {
                    return Err(invalid("its parent must come before it in LINKS"))
                }
                Some(p) => link_body[p],
                None => None,
            };
            for elementary in link.frame {
                if elementary.axis > 2 {
                    return Err(invalid("an elementary transform has an axis other than 0, 1, 2"));
                }
                if elementary.argument >= M::FRAME_ARGUMENTS {
                    return Err(invalid("a frame argument index is not below FRAME_ARGUMENTS"));
                }
                joints.push(Joint {
                    parent: body,
                    kind: elementary.kind,
                    axis: elementary.axis,
                    argument: elementary.argument,
                    carries_inertia: false,
                });
                body = Some(joints.len() - 1);
            }
            if let Some(b) = body {
                joints[b].carries_inertia = true;
            }
            link_body.push(body);
        }
        if joints.len() != M::FRAME_ARGUMENTS {
            return Err(Error::DimensionMismatch {
                what: "FRAME_ARGUMENTS against the elementary transforms of LINKS",
                expected: joints.len(),
                found: M::FRAME_ARGUMENTS,
            });
        }
        let n = joints.len();
        Ok(Self {
            model: M::NAME,
            link_body,
            arguments: std::vec![FrameArgument::default(); M::FRAME_ARGUMENTS],
            pseudo_inertias: std::vec![Matrix4::zeros(); M::LINKS.len()],
            inertias: std::vec![SpatialInertia::zeros(); n],
            ground_first_moment: Vector3::zeros(),
            composites: std::vec![SpatialInertia::zeros(); n],
            transforms: std::vec![PluckerTransform::identity(); n],
            velocities: std::vec![MotionVector::zeros(); n],
            accelerations: std::vec![MotionVector::zeros(); n],
            forces: std::vec![ForceVector::zeros(); n],
            elementary_forces: std::vec![T::zero(); n],
            elementary_mass_matrix: std::vec![T::zero(); n * n],
            rotations: std::vec![Matrix3::identity(); n],
            positions: std::vec![Vector3::zeros(); n],
            joints,
        })
    }

    /// `n_e`, the number of elementary joints (= [`Mechanism::FRAME_ARGUMENTS`]).
    pub fn elementary_count(&self) -> usize {
        self.joints.len()
    }

    /// `τ_e = S_eᵀ f_e` (N·m or N) of every elementary joint, in the order of [`Mechanism::LINKS`]
    /// and their frames, from the last RNEA call ([`inverse_dynamics`], [`nonlinear_effects`],
    /// [`gravity`], [`try_forward_dynamics`]).
    pub fn elementary_forces(&self) -> &[T] {
        &self.elementary_forces
    }

    /// The elementary-space inertia `H(a)` (`n_e × n_e`, symmetric, both triangles filled; zero
    /// where neither joint supports the other) from the last [`mass_matrix`] call.
    pub fn elementary_mass_matrix(&self) -> DMatrixView<'_, T> {
        let n = self.joints.len();
        DMatrixView::from_slice(&self.elementary_mass_matrix, n, n)
    }

    /// The homogeneous transform `T_i⁰` (4×4, m) of link `i`'s frame in the base frame, from the
    /// last [`forward_kinematics`] or [`potential_energy`] call.
    ///
    /// # Panics
    /// If `link >= LINKS.len()`.
    pub fn link_transform(&self, link: usize) -> Matrix4<T> {
        let mut t = Matrix4::identity();
        if let Some(b) = self.link_body[link] {
            t.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rotations[b]);
            t.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.positions[b]);
        }
        t
    }

    /// Panics unless this workspace was built for `M` (same name and sizes).
    fn check_model<M: Mechanism<N>>(&self) {
        assert!(
            self.model == M::NAME
                && self.link_body.len() == M::LINKS.len()
                && self.arguments.len() == M::FRAME_ARGUMENTS,
            "reference workspace built for `{}` used with model `{}`",
            self.model,
            M::NAME
        );
    }

    /// Evaluates the frame arguments at `(q, q̇)`, the link inertias, and the joint transforms.
    fn load<M: Mechanism<N>>(&mut self, model: &M, q: &SVector<T, N>, qd: &SVector<T, N>) {
        self.check_model::<M>();
        model.frame_arguments(q, qd, &mut self.arguments);
        model.pseudo_inertias(&mut self.pseudo_inertias);
        self.inertias.fill(SpatialInertia::zeros());
        self.ground_first_moment = Vector3::zeros();
        for (body, j) in self.link_body.iter().zip(&self.pseudo_inertias) {
            let inertia = SpatialInertia::from_pseudo_inertia(j);
            match body {
                Some(b) => self.inertias[*b] += inertia,
                None => self.ground_first_moment += inertia.first_moment,
            }
        }
        for (x, joint) in self.transforms.iter_mut().zip(&self.joints) {
            *x = PluckerTransform::elementary(
                joint.kind,
                joint.axis,
                self.arguments[joint.argument].value,
            );
        }
    }

    /// RNEA (Featherstone Table 5.1) in elementary space, then `Gᵀ τ_e`. `qdd = None` means
    /// `q̈ = 0`; `base_acceleration` is `[0; −g]` or zero.
    fn newton_euler(
        &mut self,
        qd: &SVector<T, N>,
        qdd: Option<&SVector<T, N>>,
        base_acceleration: MotionVector<T>,
    ) -> SVector<T, N> {
        for (e, joint) in self.joints.iter().enumerate() {
            let argument = &self.arguments[joint.argument];
            let rate = argument.gradient.dot(qd);
            let acceleration =
                argument.convective + qdd.map_or(T::zero(), |qdd| argument.gradient.dot(qdd));
            let (parent_velocity, parent_acceleration) = match joint.parent {
                Some(p) => (self.velocities[p], self.accelerations[p]),
                None => (MotionVector::zeros(), base_acceleration),
            };
            let x = &self.transforms[e];
            let joint_velocity = joint.motion(rate);
            let v = x.apply_motion(&parent_velocity) + joint_velocity;
            let a = x.apply_motion(&parent_acceleration)
                + joint.motion(acceleration)
                + v.cross_motion(&joint_velocity);
            self.forces[e] = if joint.carries_inertia {
                let inertia = &self.inertias[e];
                inertia.mul_motion(&a) + v.cross_force(&inertia.mul_motion(&v))
            } else {
                ForceVector::zeros()
            };
            self.velocities[e] = v;
            self.accelerations[e] = a;
        }
        let mut tau = SVector::zeros();
        for (e, joint) in self.joints.iter().enumerate().rev() {
            let f = self.forces[e];
            let tau_e = joint.project(&f);
            self.elementary_forces[e] = tau_e;
            tau += self.arguments[joint.argument].gradient * tau_e;
            if let Some(p) = joint.parent {
                let transmitted = self.transforms[e].transpose_apply_force(&f);
                self.forces[p] += transmitted;
            }
        }
        tau
    }

    /// Base-frame pose of every body from the joint transforms: `⁰R_e = ⁰R_p E_eᵀ`,
    /// `⁰p_e = ⁰p_p + ⁰R_p r_e`.
    fn poses(&mut self) {
        for (e, joint) in self.joints.iter().enumerate() {
            let (rotation, position) = match joint.parent {
                Some(p) => (self.rotations[p], self.positions[p]),
                None => (Matrix3::identity(), Vector3::zeros()),
            };
            let x = &self.transforms[e];
            self.rotations[e] = rotation * x.rotation.transpose();
            self.positions[e] = position + rotation * x.translation;
        }
    }
}

/// `[0; −g]`: gravity as a fictitious upward acceleration of the base (Featherstone §5.3).
fn gravity_acceleration<M: Mechanism<N>, T: Scalar, const N: usize>(model: &M) -> MotionVector<T> {
    MotionVector::new(Vector3::zeros(), -model.gravity_vector::<T>())
}

/// Inverse dynamics by the recursive Newton–Euler algorithm (Featherstone, RBDA 2008, §5.3 and
/// Table 5.1) in elementary space:
///
/// `τ = M(q) q̈ + C(q, q̇) q̇ + G(q) = Σ_e ∇a_e · S_eᵀ f_e`,
///
/// where `f_e` is the spatial force transmitted across elementary joint `e` when every joint
/// moves with `ȧ_e = ∇a_e · q̇`, `ä_e = ∇a_e · q̈ + q̇ᵀ ∇²a_e q̇` and the base accelerates with
/// `−g` ([`Mechanism::gravity_vector`]).
///
/// `q` (N, rad or m), `q̇` (N, per s), `q̈` (N, per s²); returns `τ` (N, N·m or N). The elementary
/// forces `τ_e` are left in [`ReferenceWorkspace::elementary_forces`].
///
/// # Panics
/// If `ws` was built for another model type.
pub fn inverse_dynamics<M: Mechanism<N>, T: Scalar, const N: usize>(
    model: &M,
    ws: &mut ReferenceWorkspace<T, N>,
    q: &SVector<T, N>,
    qd: &SVector<T, N>,
    qdd: &SVector<T, N>,
) -> SVector<T, N> {
    ws.load(model, q, qd);
    ws.newton_euler(qd, Some(qdd), gravity_acceleration(model))
}

/// The nonlinear effects `C(q, q̇) q̇ + G(q)` (the bias force), the reference for
/// [`Model::nonlinear_effects`](crate::Model::nonlinear_effects): [`inverse_dynamics`] with
/// `q̈ = 0` (Featherstone §5.3). Dimensions and units as there.
///
/// # Panics
/// If `ws` was built for another model type.
pub fn nonlinear_effects<M: Mechanism<N>, T: Scalar, const N: usize>(
    model: &M,
    ws: &mut ReferenceWorkspace<T, N>,
    q: &SVector<T, N>,
    qd: &SVector<T, N>,
) -> SVector<T, N> {
    ws.load(model, q, qd);
    ws.newton_euler(qd, None, gravity_acceleration(model))
}

/// Generalized gravity `G(q) = ∂P/∂q`, the reference for [`Model::gravity`](crate::Model::gravity):
/// [`inverse_dynamics`] with `q̇ = q̈ = 0`. `q` (N, rad or m); returns N·m or N.
///
/// # Panics
/// If `ws` was built for another model type.
pub fn gravity<M: Mechanism<N>, T: Scalar, const N: usize>(
    model: &M,
    ws: &mut ReferenceWorkspace<T, N>,
    q: &SVector<T, N>,
) -> SVector<T, N> {
    let zero = SVector::zeros();
    ws.load(model, q, &zero);
    ws.newton_euler(&zero, None, gravity_acceleration(model))
}

/// The mass matrix `M(q) = Gᵀ H(a) G` (N × N, symmetric, both triangles filled; kg, kg·m, kg·m²
/// by coordinate type), with `H` from the composite-rigid-body algorithm (Featherstone, RBDA
/// 2008, §6.2 and Table 6.2) over the elementary joints and `G = ∂a/∂q`:
///
/// - composite inertias, tip to base: `I^c_p += ᵉX_pᵀ I^c_e ᵉX_p`;
/// - `H_ee = S_eᵀ I^c_e S_e`, and for each ancestor `j` of `e`, `H_ej = H_je = S_jᵀ F` with
///   `F = I^c_e S_e` carried to `j`'s coordinates by the transposed joint transforms;
/// - `M = Σ_e (g_e yᵀ + y g_eᵀ)`, `y = ½ H_ee g_e + Σ_{j ancestor of e} H_ej g_j`, `g_e = ∇a_e`,
///   which visits only the non-zero pattern of `H` and skips joints with `∇a_e = 0`.
///
/// `H` is left in [`ReferenceWorkspace::elementary_mass_matrix`].
///
/// # Panics
/// If `ws` was built for another model type.
pub fn mass_matrix<M: Mechanism<N>, T: Scalar, const N: usize>(
    model: &M,
    ws: &mut ReferenceWorkspace<T, N>,
    q: &SVector<T, N>,
) -> SMatrix<T, N, N> {
    ws.load(model, q, &SVector::zeros());
    let n = ws.joints.len();
    ws.composites.copy_from_slice(&ws.inertias);
    for (e, joint) in ws.joints.iter().enumerate().rev() {
        if let Some(p) = joint.parent {
            let carried = ws.transforms[e].transpose_apply_inertia(&ws.composites[e]);
            ws.composites[p] += carried;
        }
    }
    let half = nalgebra::convert::<f64, T>(0.5);
    let h = &mut ws.elementary_mass_matrix;
    h.fill(T::zero());
    let mut m = SMatrix::<T, N, N>::zeros();
    for (e, joint) in ws.joints.iter().enumerate() {
        let mut f = ws.composites[e].mul_motion(&joint.subspace());
        let h_ee = joint.project(&f);
        h[e * n + e] = h_ee;
        let g_e = &ws.arguments[joint.argument].gradient;
        let mut y = g_e * (h_ee * half);
        let mut j = e;
        while let Some(p) = ws.joints[j].parent {
            f = ws.transforms[j].transpose_apply_force(&f);
            j = p;
            let h_ej = ws.joints[j].project(&f);
            h[e * n + j] = h_ej;
            h[j * n + e] = h_ej;
            y += ws.arguments[ws.joints[j].argument].gradient * h_ej;
        }
        if g_e.iter().any(|x| !x.is_zero()) {
            m += g_e * y.transpose() + y * g_e.transpose();
        }
    }
    m
}

/// Kinetic energy `K = ½ Σ_i v̂_iᵀ I_i v̂_i` (J) from the spatial velocity `v̂_i` of each link,
/// computed by the velocity pass of the RNEA (Featherstone §5.3), without forming `M`.
/// `q` (N, rad or m), `q̇` (N, per s).
///
/// # Panics
/// If `ws` was built for another model type.
pub fn kinetic_energy<M: Mechanism<N>, T: Scalar, const N: usize>(
    model: &M,
    ws: &mut ReferenceWorkspace<T, N>,
    q: &SVector<T, N>,
    qd: &SVector<T, N>,
) -> T {
    ws.load(model, q, qd);
    let mut energy = T::zero();
    for (e, joint) in ws.joints.iter().enumerate() {
        let rate = ws.arguments[joint.argument].gradient.dot(qd);
        let parent = joint.parent.map_or(MotionVector::zeros(), |p| ws.velocities[p]);
        let v = ws.transforms[e].apply_motion(&parent) + joint.motion(rate);
        if joint.carries_inertia {
            energy += ws.inertias[e].kinetic_energy(&v);
        }
        ws.velocities[e] = v;
    }
    energy
}

/// Computes the base-frame pose `T_i⁰` of every link at `q`, for
/// [`ReferenceWorkspace::link_transform`].
///
/// # Panics
/// If `ws` was built for another model type.
pub fn forward_kinematics<M: Mechanism<N>, T: Scalar, const N: usize>(
    model: &M,
    ws: &mut ReferenceWorkspace<T, N>,
    q: &SVector<T, N>,
) {
    ws.load(model, q, &SVector::zeros());
    ws.poses();
}

/// Potential energy `P(q) = −Σ_i gᵀ (m_i ⁰p_i + ⁰R_i h_i) = −Σ_i m_i gᵀ p_com,i` (J) from the
/// link poses (`h_i = m_i c_i` the first moment in the link frame); links fixed to the base
/// contribute their constant term too. `q` (N, rad or m). Also leaves the poses for
/// [`ReferenceWorkspace::link_transform`].
///
/// # Panics
/// If `ws` was built for another model type.
pub fn potential_energy<M: Mechanism<N>, T: Scalar, const N: usize>(
    model: &M,
    ws: &mut ReferenceWorkspace<T, N>,
    q: &SVector<T, N>,
) -> T {
    forward_kinematics(model, ws, q);
    let mut moment = ws.ground_first_moment;
    for (e, joint) in ws.joints.iter().enumerate() {
        if joint.carries_inertia {
            let inertia = &ws.inertias[e];
            moment += ws.positions[e] * inertia.mass + ws.rotations[e] * inertia.first_moment;
        }
    }
    -model.gravity_vector::<T>().dot(&moment)
}

/// Forward dynamics `q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − G(q))` with `M` from [`mass_matrix`] (CRBA),
/// the bias from [`nonlinear_effects`] (RNEA) and a Cholesky solve (Featherstone ch. 6).
/// `q` (N, rad or m), `q̇` (N, per s), `τ` (N, N·m or N); returns `q̈` (N, per s²).
///
/// # Errors
/// - [`Error::NonFinite`] naming `"q"`, `"qd"` or `"tau"` and the first bad index;
/// - [`Error::SingularMassMatrix`] if the Cholesky factorization of `M(q)` fails (a zero or
///   negative pivot: massless coordinates, or non-physical inertias).
///
/// # Panics
/// If `ws` was built for another model type.
pub fn try_forward_dynamics<M: Mechanism<N>, T: Scalar, const N: usize>(
    model: &M,
    ws: &mut ReferenceWorkspace<T, N>,
    q: &SVector<T, N>,
    qd: &SVector<T, N>,
    tau: &SVector<T, N>,
) -> Result<SVector<T, N>, Error> {
    for (input, values) in [("q", q), ("qd", qd), ("tau", tau)] {
        if let Some(index) = values.iter().position(|x| !x.is_finite()) {
            return Err(Error::NonFinite { input, index });
        }
    }
    let m = mass_matrix(model, ws, q);
    let bias = nonlinear_effects(model, ws, q, qd);
    let cholesky = Cholesky::new(m).ok_or(Error::SingularMassMatrix)?;
    Ok(cholesky.solve(&(tau - bias)))
}

/// The former name of [`nonlinear_effects`], from before the reference took the names of
/// [`Model`](crate::Model).
#[deprecated(since = "0.1.0", note = "renamed to `nonlinear_effects`, as in `Model`")]
pub fn coriolis_plus_gravity<M: Mechanism<N>, T: Scalar, const N: usize>(
    model: &M,
    ws: &mut ReferenceWorkspace<T, N>,
    q: &SVector<T, N>,
    qd: &SVector<T, N>,
) -> SVector<T, N> {
    nonlinear_effects(model, ws, q, qd)
}

/// The former name of [`gravity`], from before the reference took the names of
/// [`Model`](crate::Model).
#[deprecated(since = "0.1.0", note = "renamed to `gravity`, as in `Model`")]
pub fn gravity_torque<M: Mechanism<N>, T: Scalar, const N: usize>(
    model: &M,
    ws: &mut ReferenceWorkspace<T, N>,
    q: &SVector<T, N>,
) -> SVector<T, N> {
    gravity(model, ws, q)
}
