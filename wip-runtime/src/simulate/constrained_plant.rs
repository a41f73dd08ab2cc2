//! The simulation plant of a constrained model: its reduced dynamics in (q, ν), next to
//! [`super::UnconstrainedPlant`]'s full dynamics in (q, q̇).

use core::marker::PhantomData;

use nalgebra::SVector;

use super::{check_finite, DriftCorrection, Plant};
use crate::error::Error;
use crate::{Constrained, Scalar};

/// Carries the dimensions in the type without storing anything.
type Dims<const N: usize, const NV: usize, const NC: usize, const NU: usize> =
    ([(); N], [(); NV], [(); NC], [(); NU]);

/// A [`Constrained`] model as a [`Plant`]: state (q, ν) with `q̇ = S(q) ν` (chapter eq. 3.7) and
/// `M̄ ν̇ + C̄ ν + Ḡ = B̄ u + d̄`, solved with a Cholesky factorization of M̄ = SᵀMS. The inputs u are
/// the model's `#[input(...)]`s, in order; the disturbance d̄ acts in ν-space (N or N·m per
/// independent velocity).
#[derive(Clone, Debug)]
pub struct ConstrainedPlant<M, const N: usize, const NV: usize, const NC: usize, const NU: usize> {
    /// The model.
    pub model: M,
    /// Drift control of the model's position constraints (`Constrained::POSITION_CONSTRAINTS`):
    /// after a step whose max |φ| exceeds this, q is projected back onto φ = 0 (to a thousandth
    /// of it). `None` turns it off. Default 1e-10.
    pub drift_tolerance: Option<f64>,
    _dims: PhantomData<Dims<N, NV, NC, NU>>,
}

impl<M, const N: usize, const NV: usize, const NC: usize, const NU: usize>
    ConstrainedPlant<M, N, NV, NC, NU>
where
    M: Constrained<N, NV, NC, NU>,
{
    /// The reduced plant of `model`.
    pub fn new(model: M) -> Self {
        Self { model, drift_tolerance: Some(1e-10), _dims: PhantomData }
    }

    /// ν from a q̇ that satisfies the constraints: the least-squares solution of S ν = q̇.
    ///
    /// # Errors
    /// [`Error::SingularMassMatrix`] if SᵀS is singular at q (S rank-deficient there).
    pub fn velocities_from_rates(
        &self,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Result<SVector<f64, NV>, Error> {
        let s = self.model.null_space_basis(q);
        let sts = s.transpose() * s;
        let c = sts.cholesky().ok_or(Error::SingularMassMatrix)?;
        Ok(c.solve(&(s.transpose() * qd)))
    }
}

impl<M, const N: usize, const NV: usize, const NC: usize, const NU: usize> Plant<N, NV, NU>
    for ConstrainedPlant<M, N, NV, NC, NU>
where
    M: Constrained<N, NV, NC, NU>,
{
    type Cache<T: Scalar> = M::Constants<T>;

    fn prepare<T: Scalar>(&self) -> Self::Cache<T> {
        self.model.constants()
    }

    fn kinematics<T: Scalar>(
        &self,
        k: &Self::Cache<T>,
        q: &SVector<T, N>,
        v: &SVector<T, NV>,
    ) -> SVector<T, N> {
        M::null_space_basis_with(k, q) * v
    }

    fn acceleration<T: Scalar>(
        &self,
        k: &Self::Cache<T>,
        _t: f64,
        q: &SVector<T, N>,
        v: &SVector<T, NV>,
        u: &SVector<T, NU>,
        d: &SVector<T, NV>,
    ) -> Result<SVector<T, NV>, Error> {
        check_finite("q", q)?;
        check_finite("nu", v)?;
        check_finite("u", u)?;
        check_finite("d", d)?;
        let rhs =
            M::reduced_input_matrix_with(k, q) * u + d - M::reduced_nonlinear_effects_with(k, q, v);
        let chol = M::reduced_mass_matrix_with(k, q).cholesky().ok_or(Error::SingularMassMatrix)?;
        let nud = chol.solve(&rhs);
        check_finite("nu_dot", &nud)?;
        Ok(nud)
    }

    fn kinetic_energy<T: Scalar>(
        &self,
        k: &Self::Cache<T>,
        q: &SVector<T, N>,
        v: &SVector<T, NV>,
    ) -> T {
        let m = M::reduced_mass_matrix_with(k, q);
        (v.transpose() * m * v)[(0, 0)] * nalgebra::convert::<f64, T>(0.5)
    }

    fn potential_energy<T: Scalar>(&self, k: &Self::Cache<T>, q: &SVector<T, N>) -> T {
        M::potential_energy_with(k, q)
    }

    fn correct_drift(&self, q: &mut SVector<f64, N>) -> Result<DriftCorrection, Error> {
        if M::POSITION_CONSTRAINTS.is_empty() {
            return Ok(DriftCorrection::default());
        }
        let residual = self.model.position_residual(q).amax();
        match self.drift_tolerance {
            Some(tolerance) if residual > tolerance => {
                crate::project_positions(&self.model, q, tolerance * 1e-3, 20)?;
                Ok(DriftCorrection { residual, corrected: true })
            }
            _ => Ok(DriftCorrection { residual, corrected: false }),
        }
    }
}
