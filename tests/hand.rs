//! Hand-written closed forms of the planar WIP and the two-link arm, written as a careful engineer
//! would for a control loop: every parameter-only product is computed once in `new`, each sine and
//! cosine once per call, nothing is allocated. They are the baselines the benchmarks divide the
//! generated code's time by (`tests/benches/dynamics.rs`); `tests/tests/suite/hand_baselines.rs` checks
//! that they equal the generated code.
//!
//! Arguments: `q` (rad or m) and `q̇` (rad/s or m/s), dimension 2. Results: M (kg, kg·m, kg·m²),
//! C q̇ and G (N or N·m), both triangles of M filled. The full WIP's baseline is its reduced
//! dynamics in ν = (v, ω, α̇), the form the chapter writes (eqs. 3.78–3.80), completed.

use wip_models::{FullWip, PlanarWip, TwoLinkArm};
use wip_runtime::nalgebra::{Matrix2, Matrix3, SVector, Vector2, Vector3};

/// The sagittal-plane WIP, q = (x, α), chapter eqs. 3.78 and 3.80:
/// `M = [[M + 2M_w + m + 2I_w/r², m l cos α], [m l cos α, m l² + I_M]]`,
/// `C q̇ = [−m l α̇² sin α, 0]`, `G = [0, −m g l sin α]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HandPlanarWip {
    /// `M + 2M_w + m + 2I_w/r²` (kg).
    m11: f64,
    /// `m l` (kg·m).
    ml: f64,
    /// `m l² + I_M` (kg·m²).
    m22: f64,
    /// `m g l` (N·m).
    mgl: f64,
}

impl HandPlanarWip {
    /// Precomputes the parameter-only products.
    pub fn new(p: &PlanarWip) -> Self {
        HandPlanarWip {
            m11: p.m_p + 2.0 * p.m_w + p.m + 2.0 * p.i_w / (p.r * p.r),
            ml: p.m * p.l,
            m22: p.m * p.l * p.l + p.i_m,
            mgl: p.m * p.g * p.l,
        }
    }

    /// `M(q)`.
    #[inline]
    pub fn mass_matrix(&self, q: &Vector2<f64>) -> Matrix2<f64> {
        let m12 = self.ml * q[1].cos();
        Matrix2::new(self.m11, m12, m12, self.m22)
    }

    /// `C(q, q̇) q̇`.
    #[inline]
    pub fn coriolis_vector(&self, q: &Vector2<f64>, qd: &Vector2<f64>) -> Vector2<f64> {
        Vector2::new(-self.ml * qd[1] * qd[1] * q[1].sin(), 0.0)
    }

    /// `G(q)`.
    #[inline]
    pub fn gravity(&self, q: &Vector2<f64>) -> Vector2<f64> {
        Vector2::new(0.0, -self.mgl * q[1].sin())
    }

    /// `C(q, q̇) q̇ + G(q)`, with one sine.
    #[inline]
    pub fn nonlinear_effects(&self, q: &Vector2<f64>, qd: &Vector2<f64>) -> Vector2<f64> {
        let s = q[1].sin();
        Vector2::new(-self.ml * qd[1] * qd[1] * s, -self.mgl * s)
    }
}

/// The two-link planar arm, q = (q1, q2), Spong, Hutchinson & Vidyasagar (2006) §7.4.1:
/// `m11 = m1 lc1² + m2 (l1² + lc2² + 2 l1 lc2 cos q2) + I1 + I2`,
/// `m12 = m2 (lc2² + l1 lc2 cos q2) + I2`, `m22 = m2 lc2² + I2`;
/// with `h = −m2 l1 lc2 sin q2`, `C q̇ = [h (2 q̇1 q̇2 + q̇2²), −h q̇1²]`;
/// `G = [(m1 lc1 + m2 l1) g cos q1 + m2 lc2 g cos(q1 + q2), m2 lc2 g cos(q1 + q2)]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HandTwoLinkArm {
    /// `m1 lc1² + m2 (l1² + lc2²) + I1 + I2` (kg·m²).
    a: f64,
    /// `m2 l1 lc2` (kg·m²).
    b: f64,
    /// `m2 lc2² + I2` (kg·m²).
    d: f64,
    /// `(m1 lc1 + m2 l1) g` (N·m).
    g1: f64,
    /// `m2 lc2 g` (N·m).
    g2: f64,
}

impl HandTwoLinkArm {
    /// Precomputes the parameter-only products.
    pub fn new(p: &TwoLinkArm) -> Self {
        HandTwoLinkArm {
            a: p.m1 * p.lc1 * p.lc1 + p.m2 * (p.l1 * p.l1 + p.lc2 * p.lc2) + p.i1 + p.i2,
            b: p.m2 * p.l1 * p.lc2,
            d: p.m2 * p.lc2 * p.lc2 + p.i2,
            g1: (p.m1 * p.lc1 + p.m2 * p.l1) * p.g,
            g2: p.m2 * p.lc2 * p.g,
        }
    }

    /// `M(q)`.
    #[inline]
    pub fn mass_matrix(&self, q: &Vector2<f64>) -> Matrix2<f64> {
        let bc2 = self.b * q[1].cos();
        let m12 = self.d + bc2;
        Matrix2::new(self.a + 2.0 * bc2, m12, m12, self.d)
    }

    /// `C(q, q̇) q̇`.
    #[inline]
    pub fn coriolis_vector(&self, q: &Vector2<f64>, qd: &Vector2<f64>) -> Vector2<f64> {
        let h = -self.b * q[1].sin();
        Vector2::new(h * qd[1] * (2.0 * qd[0] + qd[1]), -h * qd[0] * qd[0])
    }

    /// `G(q)`, with `cos(q1 + q2) = cos q1 cos q2 − sin q1 sin q2` from one `sin_cos` per angle.
    #[inline]
    pub fn gravity(&self, q: &Vector2<f64>) -> Vector2<f64> {
        let (s1, c1) = q[0].sin_cos();
        let (s2, c2) = q[1].sin_cos();
        let g12 = self.g2 * (c1 * c2 - s1 * s2);
        Vector2::new(self.g1 * c1 + g12, g12)
    }

    /// `C(q, q̇) q̇ + G(q)`, sharing `sin q2` between the two.
    #[inline]
    pub fn nonlinear_effects(&self, q: &Vector2<f64>, qd: &Vector2<f64>) -> Vector2<f64> {
        let (s1, c1) = q[0].sin_cos();
        let (s2, c2) = q[1].sin_cos();
        let h = -self.b * s2;
        let g12 = self.g2 * (c1 * c2 - s1 * s2);
        Vector2::new(
            h * qd[1] * (2.0 * qd[0] + qd[1]) + self.g1 * c1 + g12,
            -h * qd[0] * qd[0] + g12,
        )
    }
}

/// The full WIP's reduced dynamics `M̄(α) ν̇ + C̄(α, ν) ν + Ḡ(α)`, ν = (v, ω, α̇), derived by hand
/// (Lagrange in v and α, Newton–Euler about the vertical for ω) in the model's conventions (full
/// track d, right wheel at −d/2, inertias about the centres of mass):
///
/// - `M̄ = [[a, 0, m l cos α], [0, I_ω(α), 0], [m l cos α, 0, m l² + I_M]]`, with
///   `a = M + 2M_w + m + 2I_w/r²` (eq. 3.78's coefficient) and the yaw inertia
///   `I_ω(α) = I_pz + 2 I_wd + (M_w + I_w/r²) d²/2 + (m l² + I_xx) sin²α + I_zz cos²α
///   − 2 I_xz sin α cos α` (eq. 3.79's, plus the pendulum's ΔI(α) the chapter drops);
/// - `C̄ν + Ḡ = [−m l sin α (α̇² + ω²), I_ω'(α) α̇ ω + m l sin α v ω, −½ I_ω'(α) ω² − m g l sin α]`:
///   eq. 3.78's α̇² term and eq. 3.80's gravity term, with the yaw terms a planar model cannot
///   have (the centripetal `m l sin α ω²` of the centre of mass ahead of the axle, its reaction in
///   the yaw row, and the pitch moment of ΔI).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HandFullWip {
    /// `a = M + 2M_w + m + 2I_w/r²` (kg).
    a: f64,
    /// `m l` (kg·m).
    ml: f64,
    /// `m l² + I_M` (kg·m²).
    pitch: f64,
    /// `I_pz + 2 I_wd + (M_w + I_w/r²) d²/2 + I_zz`: the yaw inertia at α = 0 (kg·m²).
    yaw0: f64,
    /// `m l² + I_xx − I_zz` (kg·m²).
    yaw_sin2: f64,
    /// `I_xz` (kg·m²).
    i_xz: f64,
    /// `m g l` (N·m).
    mgl: f64,
}

impl HandFullWip {
    /// Precomputes the parameter-only products.
    pub fn new(p: &FullWip) -> Self {
        let ml = p.m * p.l;
        HandFullWip {
            a: p.m_p + 2.0 * p.m_w + p.m + 2.0 * p.i_w / (p.r * p.r),
            ml,
            pitch: ml * p.l + p.i_m,
            yaw0: p.i_pz + 2.0 * p.i_wd + (p.m_w + p.i_w / (p.r * p.r)) * p.d * p.d * 0.5 + p.i_zz,
            yaw_sin2: ml * p.l + p.i_xx - p.i_zz,
            i_xz: p.i_xz,
            mgl: ml * p.g,
        }
    }

    /// `M̄(q)`; only α = q[3] enters.
    #[inline]
    pub fn reduced_mass_matrix(&self, q: &SVector<f64, 6>) -> Matrix3<f64> {
        let (s, c) = q[3].sin_cos();
        let m13 = self.ml * c;
        let yaw = self.yaw0 + self.yaw_sin2 * s * s - 2.0 * self.i_xz * s * c;
        Matrix3::new(self.a, 0.0, m13, 0.0, yaw, 0.0, m13, 0.0, self.pitch)
    }

    /// `C̄(q, ν) ν + Ḡ(q)`.
    #[inline]
    pub fn reduced_nonlinear_effects(
        &self,
        q: &SVector<f64, 6>,
        nu: &Vector3<f64>,
    ) -> Vector3<f64> {
        let (s, c) = q[3].sin_cos();
        let (v, w, ad) = (nu[0], nu[1], nu[2]);
        // dI_ω/dα, with sin 2α and cos 2α written out.
        let slope = 2.0 * (self.yaw_sin2 * s * c - self.i_xz * (c * c - s * s));
        let mls = self.ml * s;
        Vector3::new(
            -mls * (ad * ad + w * w),
            (slope * ad + mls * v) * w,
            -0.5 * slope * w * w - self.mgl * s,
        )
    }
}
