//! Spatial (6-D) vector algebra in Plücker coordinates, after Featherstone, "Rigid Body Dynamics
//! Algorithms", 2008, ch. 2.
//!
//! Conventions (Featherstone's throughout):
//! - a spatial vector is expressed in the coordinates of one frame, with that frame's origin `O`
//!   as reference point;
//! - motion vectors are `[ω; v_O]` (angular part first, rad/s and m/s), where `v_O` is the velocity
//!   of the body-fixed point that currently coincides with `O`;
//! - force vectors are `[n_O; f]` (moment about `O` first, N·m and N);
//! - `ᴮX_A` maps motion vectors from `A` coordinates to `B` coordinates; its force counterpart is
//!   `ᴮX_A* = ᴮX_A⁻ᵀ`, and its transpose `ᴮX_Aᵀ = ᴬX_B*` maps forces from `B` back to `A`.
//!
//! Every operation works on the 3-D parts directly (no 6×6 products); [`MotionVector::to_vector`],
//! [`PluckerTransform::to_matrix`] and friends give the 6×6 forms of the book for checking.

use core::ops::{Add, AddAssign, Mul, Neg, Sub};

use nalgebra::{Matrix3, Matrix4, Matrix6, Vector3, Vector6};

use crate::{ElementaryKind, Scalar};

/// The unit vector along axis `axis` (0 = x, 1 = y, 2 = z).
///
/// # Panics
/// If `axis > 2`.
fn unit<T: Scalar>(axis: usize) -> Vector3<T> {
    assert!(axis < 3, "axis index {axis} out of range 0..3");
    let mut u = Vector3::zeros();
    u[axis] = T::one();
    u
}

/// A spatial motion vector `m̂ = [ω; v_O]` ∈ M⁶ (Featherstone ch. 2, spatial velocity): spatial velocity,
/// spatial acceleration, or a joint motion subspace column.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotionVector<T: Scalar> {
    /// Angular part `ω` (rad/s for a velocity, rad/s² for an acceleration).
    pub angular: Vector3<T>,
    /// Linear part `v_O` (m/s or m/s²) of the body-fixed point at the frame origin.
    pub linear: Vector3<T>,
}

/// A spatial force vector `f̂ = [n_O; f]` ∈ F⁶ (Featherstone ch. 2, spatial force): a wrench, or a
/// spatial momentum.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForceVector<T: Scalar> {
    /// Moment `n_O` about the frame origin (N·m).
    pub angular: Vector3<T>,
    /// Resultant force `f` (N).
    pub linear: Vector3<T>,
}

impl<T: Scalar> MotionVector<T> {
    /// `[angular; linear]`.
    pub fn new(angular: Vector3<T>, linear: Vector3<T>) -> Self {
        Self { angular, linear }
    }

    /// The zero motion vector.
    pub fn zeros() -> Self {
        Self::new(Vector3::zeros(), Vector3::zeros())
    }

    /// The motion subspace `S` of a 1-DoF joint about or along a coordinate axis (Featherstone
    /// Table 4.1, revolute and prismatic joints): `[u; 0]` for a rotation, `[0; u]` for a
    /// translation, `u` the unit vector of `axis` (0 = x, 1 = y, 2 = z). `S` is the same in the
    /// frames before and after the joint.
    ///
    /// # Panics
    /// If `axis > 2`.
    pub fn subspace(kind: ElementaryKind, axis: usize) -> Self {
        match kind {
            ElementaryKind::Rotation => Self::new(unit(axis), Vector3::zeros()),
            ElementaryKind::Translation => Self::new(Vector3::zeros(), unit(axis)),
        }
    }

    /// The 6-vector `[ω; v_O]`.
    pub fn to_vector(&self) -> Vector6<T> {
        Vector6::new(
            self.angular.x,
            self.angular.y,
            self.angular.z,
            self.linear.x,
            self.linear.y,
            self.linear.z,
        )
    }

    /// From the 6-vector `[ω; v_O]`.
    pub fn from_vector(v: &Vector6<T>) -> Self {
        Self::new(v.fixed_rows::<3>(0).into_owned(), v.fixed_rows::<3>(3).into_owned())
    }

    /// Spatial cross product for motion vectors, `v̂ × m̂ = [ω × m_ω; ω × m_v + v_O × m_ω]`
    /// (Featherstone ch. 2, spatial cross products): the rate of change of `m̂` fixed in a frame moving with velocity `v̂`.
    pub fn cross_motion(&self, m: &MotionVector<T>) -> MotionVector<T> {
        MotionVector::new(
            self.angular.cross(&m.angular),
            self.angular.cross(&m.linear) + self.linear.cross(&m.angular),
        )
    }

    /// Spatial cross product for force vectors, `v̂ ×* f̂ = [ω × n + v_O × f; ω × f]`
    /// (Featherstone ch. 2), with `v̂ ×* = −(v̂ ×)ᵀ`.
    pub fn cross_force(&self, f: &ForceVector<T>) -> ForceVector<T> {
        ForceVector::new(
            self.angular.cross(&f.angular) + self.linear.cross(&f.linear),
            self.angular.cross(&f.linear),
        )
    }

    /// Scalar product `m̂ · f̂ = ω · n_O + v_O · f` (power in W if `m̂` is a velocity), the
    /// pairing of M⁶ and F⁶ (Featherstone ch. 2).
    pub fn dot(&self, f: &ForceVector<T>) -> T {
        self.angular.dot(&f.angular) + self.linear.dot(&f.linear)
    }
}

impl<T: Scalar> ForceVector<T> {
    /// `[angular; linear]`.
    pub fn new(angular: Vector3<T>, linear: Vector3<T>) -> Self {
        Self { angular, linear }
    }

    /// The zero force vector.
    pub fn zeros() -> Self {
        Self::new(Vector3::zeros(), Vector3::zeros())
    }

    /// The 6-vector `[n_O; f]`.
    pub fn to_vector(&self) -> Vector6<T> {
        Vector6::new(
            self.angular.x,
            self.angular.y,
            self.angular.z,
            self.linear.x,
            self.linear.y,
            self.linear.z,
        )
    }

    /// From the 6-vector `[n_O; f]`.
    pub fn from_vector(v: &Vector6<T>) -> Self {
        Self::new(v.fixed_rows::<3>(0).into_owned(), v.fixed_rows::<3>(3).into_owned())
    }

    /// Scalar product `f̂ · m̂`; see [`MotionVector::dot`].
    pub fn dot(&self, m: &MotionVector<T>) -> T {
        m.dot(self)
    }
}

macro_rules! impl_vector_ops {
    ($ty:ident) => {
        impl<T: Scalar> Add for $ty<T> {
            type Output = Self;
            fn add(self, rhs: Self) -> Self {
                Self::new(self.angular + rhs.angular, self.linear + rhs.linear)
            }
        }

        impl<T: Scalar> AddAssign for $ty<T> {
            fn add_assign(&mut self, rhs: Self) {
                self.angular += rhs.angular;
                self.linear += rhs.linear;
            }
        }

        impl<T: Scalar> Sub for $ty<T> {
            type Output = Self;
            fn sub(self, rhs: Self) -> Self {
                Self::new(self.angular - rhs.angular, self.linear - rhs.linear)
            }
        }

        impl<T: Scalar> Neg for $ty<T> {
            type Output = Self;
            fn neg(self) -> Self {
                Self::new(-self.angular, -self.linear)
            }
        }

        impl<T: Scalar> Mul<T> for $ty<T> {
            type Output = Self;
            fn mul(self, s: T) -> Self {
                Self::new(self.angular * s, self.linear * s)
            }
        }
    };
}

impl_vector_ops!(MotionVector);
impl_vector_ops!(ForceVector);

/// A Plücker coordinate transform `ᴮX_A = [E 0; −E r× E]` (Featherstone ch. 2, Plücker coordinate transforms), from frame `A` to
/// frame `B`, where `E` maps 3-D vectors from `A` to `B` coordinates and `r` is the position of
/// `B`'s origin in `A` coordinates (m).
///
/// For homogeneous transforms: if `ᴬT_B = [R p; 0 1]` gives frame `B` in `A`, then `E = Rᵀ` and
/// `r = p`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PluckerTransform<T: Scalar> {
    /// `E`, the rotation from `A` coordinates to `B` coordinates (orthonormal, det 1).
    pub rotation: Matrix3<T>,
    /// `r`, the origin of `B` in `A` coordinates (m).
    pub translation: Vector3<T>,
}

impl<T: Scalar> PluckerTransform<T> {
    /// The identity transform.
    pub fn identity() -> Self {
        Self { rotation: Matrix3::identity(), translation: Vector3::zeros() }
    }

    /// `ᴮX_A` for a frame `B` obtained from `A` by rotating by `angle` (rad, right-handed) about
    /// `A`'s axis `axis` (0 = x, 1 = y, 2 = z): `E = R(axis, angle)ᵀ`, `r = 0` (Featherstone's
    /// `rot(E)`).
    ///
    /// # Panics
    /// If `axis > 2`.
    pub fn rotation_about(axis: usize, angle: T) -> Self {
        assert!(axis < 3, "axis index {axis} out of range 0..3");
        let (s, c) = angle.sin_cos();
        let (i, j) = ((axis + 1) % 3, (axis + 2) % 3);
        let mut e = Matrix3::zeros();
        e[(axis, axis)] = T::one();
        e[(i, i)] = c;
        e[(j, j)] = c;
        e[(i, j)] = s;
        e[(j, i)] = -s;
        Self { rotation: e, translation: Vector3::zeros() }
    }

    /// `ᴮX_A` for a frame `B` obtained from `A` by translating by `distance` (m) along `A`'s axis
    /// `axis`: `E = 1`, `r = distance · u` (Featherstone's `xlt(r)`).
    ///
    /// # Panics
    /// If `axis > 2`.
    pub fn translation_along(axis: usize, distance: T) -> Self {
        Self { rotation: Matrix3::identity(), translation: unit::<T>(axis) * distance }
    }

    /// `ᴮX_A` for a frame `B` given in `A` by the homogeneous transform `ᴬT_B = [R p; 0 1]`:
    /// `E = Rᵀ`, `r = p` (Featherstone ch. 2, Plücker coordinate transforms). `rotation` (`R`,
    /// `B`'s axes in `A` coordinates) must be orthonormal with det 1; `translation` (`p`, m) is
    /// `B`'s origin in `A` coordinates. For any rotation matrix, not only about `x`, `y`, `z`.
    pub fn from_pose(rotation: Matrix3<T>, translation: Vector3<T>) -> Self {
        Self { rotation: rotation.transpose(), translation }
    }

    /// `ᴮX_A` for one elementary factor `E(a)` of a link frame (`ᴬT_B = E(a)`): a rotation by `a`
    /// about, or a translation by `a` along, `A`'s axis `axis`.
    ///
    /// # Panics
    /// If `axis > 2`.
    pub fn elementary(kind: ElementaryKind, axis: usize, a: T) -> Self {
        match kind {
            ElementaryKind::Rotation => Self::rotation_about(axis, a),
            ElementaryKind::Translation => Self::translation_along(axis, a),
        }
    }

    /// The 6×6 matrix `[E 0; −E r× E]`.
    pub fn to_matrix(&self) -> Matrix6<T> {
        let e = self.rotation;
        let mut x = Matrix6::zeros();
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&e);
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&e);
        x.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-e * self.translation.cross_matrix()));
        x
    }

    /// `ᴮX_A m̂ = [E ω; E (v_O − r × ω)]`: a motion vector from `A` to `B` coordinates.
    pub fn apply_motion(&self, m: &MotionVector<T>) -> MotionVector<T> {
        MotionVector::new(
            self.rotation * m.angular,
            self.rotation * (m.linear - self.translation.cross(&m.angular)),
        )
    }

    /// `ᴮX_A* f̂ = [E (n_O − r × f); E f]`: a force vector from `A` to `B` coordinates.
    pub fn apply_force(&self, f: &ForceVector<T>) -> ForceVector<T> {
        ForceVector::new(
            self.rotation * (f.angular - self.translation.cross(&f.linear)),
            self.rotation * f.linear,
        )
    }

    /// `ᴮX_A⁻¹ m̂ = ᴬX_B m̂ = [Eᵀ ω; Eᵀ v + r × Eᵀ ω]`: a motion vector from `B` back to `A`.
    pub fn inverse_apply_motion(&self, m: &MotionVector<T>) -> MotionVector<T> {
        let angular = self.rotation.tr_mul(&m.angular);
        MotionVector::new(
            angular,
            self.rotation.tr_mul(&m.linear) + self.translation.cross(&angular),
        )
    }

    /// `ᴮX_Aᵀ f̂ = ᴬX_B* f̂ = [Eᵀ n + r × Eᵀ f; Eᵀ f]`: a force vector from `B` back to `A`
    /// (used to pass a child's force to its parent, Featherstone Table 5.1).
    pub fn transpose_apply_force(&self, f: &ForceVector<T>) -> ForceVector<T> {
        let linear = self.rotation.tr_mul(&f.linear);
        ForceVector::new(self.rotation.tr_mul(&f.angular) + self.translation.cross(&linear), linear)
    }

    /// Composition `ᶜX_A = ᶜX_B ᴮX_A` with `self = ᶜX_B`: `E = E_CB E_BA`,
    /// `r = r_BA + E_BAᵀ r_CB`.
    pub fn compose(&self, inner: &PluckerTransform<T>) -> PluckerTransform<T> {
        PluckerTransform {
            rotation: self.rotation * inner.rotation,
            translation: inner.translation + inner.rotation.tr_mul(&self.translation),
        }
    }

    /// `ᴮX_Aᵀ I ᴮX_A`: a rigid-body inertia from `B` coordinates to `A` coordinates
    /// (Featherstone ch. 2, rigid-body inertia; the step `I^c_λ += ᵢX_λᵀ I^c_i ᵢX_λ` of Table 6.2).
    ///
    /// With `h' = Eᵀ h` and `I' = Eᵀ I_O E`: `m_A = m`, `h_A = h' + m r`,
    /// `I_A = I' − r× h'× − h'× r× − m r× r×`.
    pub fn transpose_apply_inertia(&self, inertia: &SpatialInertia<T>) -> SpatialInertia<T> {
        let e = &self.rotation;
        let m = inertia.mass;
        let h = e.tr_mul(&inertia.first_moment);
        let r = self.translation.cross_matrix();
        let hx = h.cross_matrix();
        let rotational = e.transpose() * inertia.rotational * e - r * hx - hx * r - r * r * m;
        SpatialInertia { mass: m, first_moment: h + self.translation * m, rotational }
    }
}

/// A rigid-body spatial inertia about the frame origin `O` (Featherstone ch. 2, rigid-body inertia),
/// `I = [I_O  h×; h×ᵀ  m 1]` with mass `m` (kg), first moment `h = m c` (kg·m, `c` the centre of
/// mass) and rotational inertia about `O`, `I_O = I_C − m c× c×` (kg·m²).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpatialInertia<T: Scalar> {
    /// Mass `m` (kg).
    pub mass: T,
    /// First moment `h = m c` about the origin (kg·m).
    pub first_moment: Vector3<T>,
    /// Rotational inertia `I_O` about the origin (kg·m²), symmetric.
    pub rotational: Matrix3<T>,
}

impl<T: Scalar> SpatialInertia<T> {
    /// The zero inertia (a massless body).
    pub fn zeros() -> Self {
        Self { mass: T::zero(), first_moment: Vector3::zeros(), rotational: Matrix3::zeros() }
    }

    /// From a 4×4 pseudo-inertia `J = ∫ r rᵀ dm = [Σ h; hᵀ m]` in the same frame (the
    /// chapter's eq. 3.46, see [`crate::Mechanism::pseudo_inertias`]): `m = J₃₃`, `h = J[0..3, 3]`,
    /// `I_O = tr(Σ) 1 − Σ`. Only the symmetric part of `Σ` is used.
    pub fn from_pseudo_inertia(j: &Matrix4<T>) -> Self {
        let sigma = j.fixed_view::<3, 3>(0, 0);
        let sigma = (sigma + sigma.transpose()) * nalgebra::convert::<f64, T>(0.5);
        Self {
            mass: j[(3, 3)],
            first_moment: j.fixed_view::<3, 1>(0, 3).into_owned(),
            rotational: Matrix3::identity() * sigma.trace() - sigma,
        }
    }

    /// The 6×6 matrix `[I_O h×; h×ᵀ m 1]`.
    pub fn to_matrix(&self) -> Matrix6<T> {
        let hx = self.first_moment.cross_matrix();
        let mut i = Matrix6::zeros();
        i.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rotational);
        i.fixed_view_mut::<3, 3>(0, 3).copy_from(&hx);
        i.fixed_view_mut::<3, 3>(3, 0).copy_from(&hx.transpose());
        i.fixed_view_mut::<3, 3>(3, 3).copy_from(&(Matrix3::identity() * self.mass));
        i
    }

    /// Momentum `I v̂ = [I_O ω + h × v_O; m v_O − h × ω]` of a body moving with velocity `v̂`, or
    /// the force `I â` needed for acceleration `â`.
    pub fn mul_motion(&self, v: &MotionVector<T>) -> ForceVector<T> {
        ForceVector::new(
            self.rotational * v.angular + self.first_moment.cross(&v.linear),
            v.linear * self.mass - self.first_moment.cross(&v.angular),
        )
    }

    /// Kinetic energy `½ v̂ᵀ I v̂` (J) of a body moving with spatial velocity `v̂`.
    pub fn kinetic_energy(&self, v: &MotionVector<T>) -> T {
        v.dot(&self.mul_motion(v)) * nalgebra::convert::<f64, T>(0.5)
    }
}

impl<T: Scalar> Add for SpatialInertia<T> {
    type Output = Self;
    fn add(self, rhs: Self) -> Self {
        Self {
            mass: self.mass + rhs.mass,
            first_moment: self.first_moment + rhs.first_moment,
            rotational: self.rotational + rhs.rotational,
        }
    }
}

impl<T: Scalar> AddAssign for SpatialInertia<T> {
    fn add_assign(&mut self, rhs: Self) {
        self.mass += rhs.mass;
        self.first_moment += rhs.first_moment;
        self.rotational += rhs.rotational;
    }
}

#[cfg(test)]
mod tests {
    //! Each fast 3-D formula against the 6×6 matrix form of the book, on fixed values.

    use approx::assert_relative_eq;
    use nalgebra::{Matrix3, Matrix4, Vector3, Vector6};

    use super::*;

    fn sample_motion() -> MotionVector<f64> {
        MotionVector::new(Vector3::new(0.3, -1.2, 0.7), Vector3::new(-0.4, 0.9, 2.1))
    }

    fn sample_force() -> ForceVector<f64> {
        ForceVector::new(Vector3::new(1.5, 0.2, -0.8), Vector3::new(0.6, -2.2, 0.4))
    }

    fn sample_transform() -> PluckerTransform<f64> {
        PluckerTransform::rotation_about(0, 0.4)
            .compose(&PluckerTransform::translation_along(1, -0.7))
            .compose(&PluckerTransform::rotation_about(2, 1.1))
            .compose(&PluckerTransform::translation_along(0, 0.3))
    }

    fn sample_inertia() -> SpatialInertia<f64> {
        let sigma = Matrix3::new(0.5, 0.02, -0.03, 0.02, 0.4, 0.01, -0.03, 0.01, 0.3);
        let mut j = Matrix4::zeros();
        j.fixed_view_mut::<3, 3>(0, 0).copy_from(&sigma);
        let h = Vector3::new(0.1, -0.2, 0.15);
        j.fixed_view_mut::<3, 1>(0, 3).copy_from(&h);
        j.fixed_view_mut::<1, 3>(3, 0).copy_from(&h.transpose());
        j[(3, 3)] = 2.0;
        SpatialInertia::from_pseudo_inertia(&j)
    }

    fn cross_motion_matrix(v: &MotionVector<f64>) -> nalgebra::Matrix6<f64> {
        let mut x = nalgebra::Matrix6::zeros();
        let w = v.angular.cross_matrix();
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&w);
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&w);
        x.fixed_view_mut::<3, 3>(3, 0).copy_from(&v.linear.cross_matrix());
        x
    }

    #[test]
    fn rotation_matches_right_handed_rotation() {
        // Rotating B by +90° about z: A's x axis is B's −y axis, so E maps (1,0,0) to (0,−1,0).
        let x = PluckerTransform::rotation_about(2, core::f64::consts::FRAC_PI_2);
        assert_relative_eq!(x.rotation * Vector3::x(), -Vector3::y(), epsilon = 1e-15);
    }

    #[test]
    fn pose_matches_elementary_factors() {
        // ᴬT_B = Rx(0.4)·Trans(0.2, -0.7, 0.5): the same transform as the two elementary factors.
        let (s, c) = 0.4_f64.sin_cos();
        let r = Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c);
        let p = r * Vector3::new(0.2, -0.7, 0.5);
        let elementary = PluckerTransform::translation_along(2, 0.5)
            .compose(&PluckerTransform::translation_along(1, -0.7))
            .compose(&PluckerTransform::translation_along(0, 0.2))
            .compose(&PluckerTransform::rotation_about(0, 0.4));
        assert_relative_eq!(
            PluckerTransform::from_pose(r, p).to_matrix(),
            elementary.to_matrix(),
            epsilon = 1e-15
        );
    }

    #[test]
    fn transforms_match_matrix_form() {
        let x = sample_transform();
        let xm = x.to_matrix();
        let m = sample_motion();
        let f = sample_force();
        assert_relative_eq!(x.apply_motion(&m).to_vector(), xm * m.to_vector(), epsilon = 1e-14);
        let xstar = xm.try_inverse().unwrap().transpose();
        assert_relative_eq!(x.apply_force(&f).to_vector(), xstar * f.to_vector(), epsilon = 1e-14);
        assert_relative_eq!(
            x.inverse_apply_motion(&m).to_vector(),
            xm.try_inverse().unwrap() * m.to_vector(),
            epsilon = 1e-14
        );
        assert_relative_eq!(
            x.transpose_apply_force(&f).to_vector(),
            xm.transpose() * f.to_vector(),
            epsilon = 1e-14
        );
        let y = PluckerTransform::rotation_about(1, -0.6)
            .compose(&PluckerTransform::translation_along(2, 0.5));
        assert_relative_eq!(y.compose(&x).to_matrix(), y.to_matrix() * xm, epsilon = 1e-14);
    }

    #[test]
    fn cross_products_match_matrix_form() {
        let v = sample_motion();
        let m = MotionVector::from_vector(&Vector6::new(0.1, 0.2, -0.3, 0.5, -0.1, 0.8));
        let f = sample_force();
        let vx = cross_motion_matrix(&v);
        assert_relative_eq!(v.cross_motion(&m).to_vector(), vx * m.to_vector(), epsilon = 1e-14);
        assert_relative_eq!(
            v.cross_force(&f).to_vector(),
            -vx.transpose() * f.to_vector(),
            epsilon = 1e-14
        );
        assert_relative_eq!(v.dot(&f), v.to_vector().dot(&f.to_vector()), epsilon = 1e-14);
    }

    #[test]
    fn inertia_matches_matrix_form() {
        let i = sample_inertia();
        let v = sample_motion();
        assert_relative_eq!(
            i.mul_motion(&v).to_vector(),
            i.to_matrix() * v.to_vector(),
            epsilon = 1e-14
        );
        let x = sample_transform();
        let xm = x.to_matrix();
        assert_relative_eq!(
            x.transpose_apply_inertia(&i).to_matrix(),
            xm.transpose() * i.to_matrix() * xm,
            epsilon = 1e-13
        );
    }

    #[test]
    fn kinetic_energy_of_point_mass() {
        // A point mass m at c: I_O = m (|c|² 1 − c cᵀ); moving with ω only, K = ½ m |ω × c|².
        let (m, c) = (3.0, Vector3::new(0.2, -0.5, 0.4));
        let mut j = Matrix4::zeros();
        let hom = c.push(1.0);
        j += hom * hom.transpose() * m;
        let i = SpatialInertia::from_pseudo_inertia(&j);
        let w = Vector3::new(0.7, 0.1, -1.3);
        let v = MotionVector::new(w, Vector3::zeros());
        assert_relative_eq!(
            i.kinetic_energy(&v),
            0.5 * m * w.cross(&c).norm_squared(),
            epsilon = 1e-14
        );
    }
}
