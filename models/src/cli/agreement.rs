//! The generated dynamics of one model against the numerical reference algorithms of
//! `wip_runtime::reference` (CRBA for M, RNEA for C q̇ + G), on seeded random states.

use wip_rng::Rng;
use wip_runtime::nalgebra::SVector;
use wip_runtime::reference::{self, ReferenceWorkspace};
use wip_runtime::{Constrained, Model};

/// Relative tolerance below which generated and reference agree: rounding of a few hundred
/// operations on O(1) numbers, with a wide margin.
pub const AGREEMENT_TOLERANCE: f64 = 1e-10;

/// How closely one model's generated dynamics match the reference, over `samples` states.
#[derive(Clone, Debug, PartialEq)]
pub struct Agreement {
    /// Number of states compared.
    pub samples: usize,
    /// `max |M_gen − M_ref|_∞ / |M_ref|_∞` over the samples.
    pub mass_matrix: f64,
    /// `max |b_gen − b_ref|_∞ / max(|b_ref|_∞, |M_ref|_∞ |q̇|_∞²)` with `b = C(q, q̇) q̇ + G(q)`.
    pub bias: f64,
    /// For constrained models, `max |A(q) S(q)|_∞ / (|A|_∞ |S|_∞)`: S spans the null space of A.
    pub null_space: Option<f64>,
    /// Why the comparison could not be made, if it could not.
    pub error: Option<String>,
}

impl Agreement {
    /// Whether every measure is below [`AGREEMENT_TOLERANCE`].
    pub fn agrees(&self) -> bool {
        self.error.is_none()
            && self.mass_matrix <= AGREEMENT_TOLERANCE
            && self.bias <= AGREEMENT_TOLERANCE
            && self.null_space.is_none_or(|e| e <= AGREEMENT_TOLERANCE)
    }

    /// The worst of the measures.
    pub fn worst(&self) -> f64 {
        self.mass_matrix.max(self.bias).max(self.null_space.unwrap_or(0.0))
    }
}

/// `|a − b|_∞ / |b|_∞`, or the absolute difference when the reference is zero.
fn relative(difference: f64, scale: f64) -> f64 {
    if scale > 0.0 {
        difference / scale
    } else {
        difference
    }
}

/// Compares M and C q̇ + G of `M::default()` with CRBA and RNEA at `samples` states,
/// q uniform in [−π, π], q̇ in [−2, 2] (per coordinate).
pub fn agreement<M: Model<N> + Default, const N: usize>(samples: usize) -> Agreement {
    let model = M::default();
    let mut result =
        Agreement { samples, mass_matrix: 0.0, bias: 0.0, null_space: None, error: None };
    let mut ws = match ReferenceWorkspace::<f64, N>::try_new::<M>() {
        Ok(ws) => ws,
        Err(e) => {
            result.error = Some(e.to_string());
            return result;
        }
    };
    let mut rng = Rng::new(0x5eed_0004 ^ ((N as u64) << 32) ^ (M::NAME.len() as u64));
    for _ in 0..samples {
        let q = SVector::<f64, N>::from_fn(|_, _| {
            rng.uniform(-std::f64::consts::PI, std::f64::consts::PI)
        });
        let qd = SVector::<f64, N>::from_fn(|_, _| rng.uniform(-2.0, 2.0));
        let m_ref = reference::mass_matrix(&model, &mut ws, &q);
        let m_gen = model.mass_matrix(&q);
        result.mass_matrix = result.mass_matrix.max(relative((m_gen - m_ref).amax(), m_ref.amax()));
        let b_ref = reference::nonlinear_effects(&model, &mut ws, &q, &qd);
        let b_gen = model.coriolis_vector(&q, &qd) + model.gravity(&q);
        // Scaled by the size of the velocity terms too: where C q̇ + G vanishes (a flat
        // platform at rest in some direction) the reference's rounding is not a relative error.
        let scale = b_ref.amax().max(m_ref.amax() * qd.amax() * qd.amax());
        result.bias = result.bias.max(relative((b_gen - b_ref).amax(), scale));
    }
    result
}

/// [`agreement`], and `A S = 0` on the same kind of samples.
pub fn constrained_agreement<M, const N: usize, const NV: usize, const NC: usize, const NU: usize>(
    samples: usize,
) -> Agreement
where
    M: Constrained<N, NV, NC, NU> + Default,
{
    let mut result = agreement::<M, N>(samples);
    let model = M::default();
    let mut rng = Rng::new(0x5eed_0005);
    let mut worst = 0.0f64;
    for _ in 0..samples {
        let q = SVector::<f64, N>::from_fn(|_, _| {
            rng.uniform(-std::f64::consts::PI, std::f64::consts::PI)
        });
        let a = model.constraint_matrix(&q);
        let s = model.null_space_basis(&q);
        worst = worst.max(relative((a * s).amax(), a.amax() * s.amax()));
    }
    result.null_space = Some(worst);
    result
}
