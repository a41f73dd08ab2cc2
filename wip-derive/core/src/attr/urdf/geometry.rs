//! Rigid-body arithmetic in f64 for the URDF reader: poses, welded inertias, rpy angles and the
//! snapping of nearly exact angles and axes.

/// Within this distance (rad) of a multiple of π/2, an rpy angle is that multiple.
const SNAP_ANGLE: f64 = 1e-6;
/// Axis components smaller than this (after normalising) are zero.
const SNAP_AXIS: f64 = 1e-9;

/// A rigid transform: rotation (row-major) and translation.
#[derive(Clone, Copy, Debug)]
pub(super) struct Pose {
    pub(super) rotation: [[f64; 3]; 3],
    pub(super) translation: [f64; 3],
    /// The snapped rpy as written, when the rotation is exactly `Rz Ry Rx` of them (no welded
    /// ancestor composed in): kept so the frame uses the file's angles, not a decomposition.
    pub(super) rpy: Option<[f64; 3]>,
}

/// Mass, centre of mass and tensor about it, in some link's axes.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Body {
    pub(super) mass: f64,
    pub(super) com: [f64; 3],
    pub(super) tensor: [[f64; 3]; 3],
}

/// The multiple of π/2 within [`SNAP_ANGLE`], or the angle itself.
pub(super) fn snap_angle(angle: f64) -> f64 {
    let quarter = (angle / std::f64::consts::FRAC_PI_2).round();
    if (angle - quarter * std::f64::consts::FRAC_PI_2).abs() < SNAP_ANGLE {
        // Exact for the π/2 multiples: `angle` and `Declare::angle` recognise the same value.
        quarter * std::f64::consts::FRAC_PI_2
    } else {
        angle
    }
}

/// Normalised, components below [`SNAP_AXIS`] dropped; `None` for a zero vector.
pub(super) fn snap_axis(a: [f64; 3]) -> Option<[f64; 3]> {
    let norm = |a: [f64; 3]| (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    let n = norm(a);
    if n == 0.0 {
        return None;
    }
    let a = a.map(|c| if (c / n).abs() < SNAP_AXIS { 0.0 } else { c / n });
    let n = norm(a);
    let a = a.map(|c| c / n);
    // An axis along a coordinate axis is exactly that axis.
    Some(match (0..3).find(|&k| a[k].abs() > 1.0 - 1e-15) {
        Some(k) => {
            let mut e = [0.0; 3];
            e[k] = a[k].signum();
            e
        }
        None => a,
    })
}

impl Pose {
    pub(super) fn identity() -> Pose {
        Pose { rotation: IDENTITY, translation: [0.0; 3], rpy: Some([0.0; 3]) }
    }

    /// `self · other`.
    pub(super) fn compose(&self, other: &Pose) -> Pose {
        let rotation = mul(&self.rotation, &other.rotation);
        let moved = apply(&self.rotation, &other.translation);
        let translation = [0, 1, 2].map(|k| self.translation[k] + moved[k]);
        let rpy = if self.rotation == IDENTITY { other.rpy } else { None };
        Pose { rotation, translation, rpy }
    }
}

impl Body {
    /// This body seen from a frame in which its own frame has pose `pose`.
    pub(super) fn moved(&self, pose: &Pose) -> Body {
        let r = pose.rotation;
        let c = apply(&r, &self.com);
        Body {
            mass: self.mass,
            com: [0, 1, 2].map(|k| c[k] + pose.translation[k]),
            tensor: mul(&mul(&r, &self.tensor), &transpose(&r)),
        }
    }

    /// Two bodies in the same axes, welded: masses add, centres of mass average, and the tensors
    /// about the common centre add by the parallel-axis theorem.
    pub(super) fn merged(&self, other: &Body) -> Body {
        let mass = self.mass + other.mass;
        if mass == 0.0 {
            return Body::default();
        }
        let com = [0, 1, 2].map(|k| (self.mass * self.com[k] + other.mass * other.com[k]) / mass);
        let shifted = |b: &Body| {
            let d = [0, 1, 2].map(|k| b.com[k] - com[k]);
            let d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            let mut t = b.tensor;
            for r in 0..3 {
                for c in 0..3 {
                    t[r][c] += b.mass * (if r == c { d2 } else { 0.0 } - d[r] * d[c]);
                }
            }
            t
        };
        let (a, b) = (shifted(self), shifted(other));
        let mut tensor = [[0.0; 3]; 3];
        for r in 0..3 {
            for c in 0..3 {
                tensor[r][c] = a[r][c] + b[r][c];
            }
        }
        Body { mass, com, tensor }
    }
}

const IDENTITY: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

pub(super) fn mul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut out = [[0.0; 3]; 3];
    for r in 0..3 {
        for c in 0..3 {
            out[r][c] = (0..3).map(|k| a[r][k] * b[k][c]).sum();
        }
    }
    out
}

pub(super) fn transpose(a: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    [0, 1, 2].map(|r| [0, 1, 2].map(|c| a[c][r]))
}

pub(super) fn apply(a: &[[f64; 3]; 3], v: &[f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|r| (0..3).map(|k| a[r][k] * v[k]).sum())
}

/// `Rz(yaw) Ry(pitch) Rx(roll)` of `[roll, pitch, yaw]`, with exact entries at multiples of π/2.
pub(super) fn rpy_matrix([roll, pitch, yaw]: [f64; 3]) -> [[f64; 3]; 3] {
    let (sr, cr) = sin_cos(roll);
    let (sp, cp) = sin_cos(pitch);
    let (sy, cy) = sin_cos(yaw);
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

/// sin and cos, exact at multiples of π/2 (as the symbolic engine evaluates them).
pub(super) fn sin_cos(angle: f64) -> (f64, f64) {
    if let Some(k) = quarter_turns(angle) {
        match k.rem_euclid(4) {
            0 => (0.0, 1.0),
            1 => (1.0, 0.0),
            2 => (0.0, -1.0),
            _ => (-1.0, 0.0),
        }
    } else {
        angle.sin_cos()
    }
}

/// `k` when `angle` is exactly `k · π/2` (as [`snap_angle`] leaves a snapped angle).
pub(super) fn quarter_turns(angle: f64) -> Option<i64> {
    let k = (angle / std::f64::consts::FRAC_PI_2).round();
    (k.abs() < 1e6 && angle == k * std::f64::consts::FRAC_PI_2).then_some(k as i64)
}

/// `[roll, pitch, yaw]` with `r = Rz(yaw) Ry(pitch) Rx(roll)`.
pub(super) fn matrix_rpy(r: &[[f64; 3]; 3]) -> [f64; 3] {
    let pitch = (-r[2][0]).atan2((r[0][0] * r[0][0] + r[1][0] * r[1][0]).sqrt());
    if (r[0][0] * r[0][0] + r[1][0] * r[1][0]).sqrt() > 1e-12 {
        [r[2][1].atan2(r[2][2]), pitch, r[1][0].atan2(r[0][0])]
    } else {
        // Gimbal lock: only roll − yaw (or roll + yaw) is defined; put it all in roll.
        [(-r[1][2]).atan2(r[1][1]), pitch, 0.0]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(super) fn close(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> bool {
        a.iter().flatten().zip(b.iter().flatten()).all(|(x, y)| (x - y).abs() < 1e-12)
    }

    #[test]
    pub(super) fn rpy_round_trips_through_the_matrix() {
        for rpy in [[0.3, -0.4, 1.2], [0.0, std::f64::consts::FRAC_PI_2, 0.7], [2.0, 0.1, -3.0]] {
            let r = rpy_matrix(rpy);
            assert!(close(&rpy_matrix(matrix_rpy(&r)), &r), "{rpy:?}");
        }
    }

    #[test]
    #[allow(clippy::approx_constant)] // the rounded values real URDF files write
    pub(super) fn snapping_keeps_other_angles() {
        assert_eq!(snap_angle(1.57079632679), std::f64::consts::FRAC_PI_2);
        assert_eq!(snap_angle(-3.14159265359), -std::f64::consts::PI);
        assert_eq!(snap_angle(0.5235987755982988), 0.5235987755982988);
        assert_eq!(snap_axis([0.0, 0.0, -2.0]), Some([0.0, 0.0, -1.0]));
        assert_eq!(snap_axis([0.0, 0.0, 0.0]), None);
        let a = snap_axis([0.0, 0.6, 0.8]).unwrap();
        assert!((a[1] - 0.6).abs() < 1e-15 && (a[2] - 0.8).abs() < 1e-15);
    }

    #[test]
    pub(super) fn welding_adds_the_parallel_axis_terms() {
        // Two unit point masses at x = ±1: mass 2 at the origin, I_yy = I_zz = 2.
        let a = Body { mass: 1.0, com: [1.0, 0.0, 0.0], tensor: [[0.0; 3]; 3] };
        let b = Body { mass: 1.0, com: [-1.0, 0.0, 0.0], tensor: [[0.0; 3]; 3] };
        let m = a.merged(&b);
        assert_eq!(m.mass, 2.0);
        assert_eq!(m.com, [0.0; 3]);
        assert!(close(&m.tensor, &[[0.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 2.0]]));
    }
}
