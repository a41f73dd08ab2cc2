//! Rigid transforms with general rotation matrices: URDF origins and joint motions.

use nalgebra::{Matrix3, Matrix4, Vector3};

use crate::spatial::PluckerTransform;

/// A frame `B` in a frame `A`, `ᴬT_B = [R p; 0 1]`: `rotation` holds `B`'s axes in `A`
/// coordinates, `translation` is `B`'s origin in `A` (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Pose {
    pub rotation: Matrix3<f64>,
    pub translation: Vector3<f64>,
}

impl Pose {
    pub(super) fn identity() -> Self {
        Self { rotation: Matrix3::identity(), translation: Vector3::zeros() }
    }

    /// `ᴬT_C = ᴬT_B ᴮT_C` with `self = ᴬT_B`.
    pub(super) fn then(&self, inner: &Pose) -> Pose {
        Pose {
            rotation: self.rotation * inner.rotation,
            translation: self.translation + self.rotation * inner.translation,
        }
    }

    /// `ᴮX_A`, the Plücker transform of motion vectors from `A` to `B` coordinates.
    pub(super) fn plucker(&self) -> PluckerTransform<f64> {
        PluckerTransform::from_pose(self.rotation, self.translation)
    }

    /// The 4×4 homogeneous matrix.
    pub(super) fn to_matrix(self) -> Matrix4<f64> {
        let mut t = Matrix4::identity();
        t.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rotation);
        t.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.translation);
        t
    }
}

/// Rotation by `angle` (rad, right-handed) about the unit axis `u` (Rodrigues):
/// `R = 1 + sin θ [u]× + (1 − cos θ) [u]×²`.
pub(super) fn rotation_about(u: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    let k = u.cross_matrix();
    Matrix3::identity() + k * s + k * k * (1.0 - c)
}

/// URDF's roll-pitch-yaw, `R = Rz(yaw) · Ry(pitch) · Rx(roll)` (fixed axes x, y, z in turn).
pub(super) fn rotation_rpy(rpy: Vector3<f64>) -> Matrix3<f64> {
    rotation_about(&Vector3::z(), rpy.z)
        * rotation_about(&Vector3::y(), rpy.y)
        * rotation_about(&Vector3::x(), rpy.x)
}
