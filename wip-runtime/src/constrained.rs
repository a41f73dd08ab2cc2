//! Traits for models with inputs and with velocity constraints, implemented by `#[derive(Model)]`
//! when the description has `#[input(...)]`, `#[rolling(...)]` or `#[constraint(...)]`.

use nalgebra::{DMatrix, DVector, SMatrix, SVector};

use crate::{Error, Model, Scalar};

/// A model with `NU` inputs (actuator torques, external forces): `M q̈ + C q̇ + G = B(q) u`.
pub trait Actuated<const N: usize, const NU: usize>: Model<N> {
    /// The inputs' names, in the order of B's columns.
    const INPUTS: [&'static str; NU];

    /// B(q), N × NU: column i is the generalized force of a unit input i, by virtual work.
    fn input_matrix_with<T: Scalar>(k: &Self::Constants<T>, q: &SVector<T, N>)
        -> SMatrix<T, N, NU>;

    /// B(q); see [`Actuated::input_matrix_with`].
    fn input_matrix<T: Scalar>(&self, q: &SVector<T, N>) -> SMatrix<T, N, NU> {
        Self::input_matrix_with(&self.constants(), q)
    }
}

/// A model with `NC` independent Pfaffian constraints `A(q) q̇ = 0` (chapter eq. 3.1), `NV = N − NC`
/// independent velocities ν with `q̇ = S(q) ν` (eq. 3.7), and reduced dynamics
/// `M̄ ν̇ + C̄ ν + Ḡ = B̄ u` with `M̄ = SᵀMS`, `C̄ = Sᵀ(MṠ + CS)`, `Ḡ = SᵀG`, `B̄ = SᵀB`.
pub trait Constrained<const N: usize, const NV: usize, const NC: usize, const NU: usize>:
    Actuated<N, NU>
{
    /// The independent velocities' names.
    const VELOCITIES: [&'static str; NV];
    /// Number of holonomic constraints, `N − dim Δ*` (Remark 3.1).
    const HOLONOMIC: usize;
    /// Number of nonholonomic constraints, `NC − HOLONOMIC`.
    const NONHOLONOMIC: usize;
    /// dim Δ*, the involutive closure of span(S).
    const CLOSURE_DIMENSION: usize;
    /// The classification in words: S, the Lie brackets that raised the rank, Δ*, and the
    /// integrated holonomic constraints.
    const CLASSIFICATION: &'static str;

    /// What each position-level constraint φ_i(q) = 0 holds, in the order of
    /// [`Constrained::position_residual`]: the `#[holonomic]` axes and the ground contact of a
    /// wheel whose centre moves vertically. Empty when the model states none.
    const POSITION_CONSTRAINTS: &'static [&'static str] = &[];
    /// det [A; H] as an expression, when S(q) divides by a determinant that depends on the
    /// configuration (S is singular where it vanishes); `None` when S(q) is defined everywhere.
    const NULL_SPACE_SINGULAR: Option<&'static str> = None;

    /// φ(q), one entry per [`Constrained::POSITION_CONSTRAINTS`]; its gradient rows are rows of
    /// A(q), so a motion q̇ = S ν keeps φ̇ = 0 and φ drifts only with the integrator's error.
    fn position_residual_with<T: Scalar>(
        _k: &Self::Constants<T>,
        _q: &SVector<T, N>,
    ) -> DVector<T> {
        DVector::zeros(0)
    }
    /// ∂φ/∂q, `POSITION_CONSTRAINTS.len()` × N.
    fn position_jacobian_with<T: Scalar>(
        _k: &Self::Constants<T>,
        _q: &SVector<T, N>,
    ) -> DMatrix<T> {
        DMatrix::zeros(0, N)
    }
    /// det [A; H] at q when [`Constrained::NULL_SPACE_SINGULAR`] is `Some`; one otherwise.
    fn null_space_determinant_with<T: Scalar>(_k: &Self::Constants<T>, _q: &SVector<T, N>) -> T {
        T::one()
    }

    /// A(q), NC × N, independent rows.
    fn constraint_matrix_with<T: Scalar>(
        k: &Self::Constants<T>,
        q: &SVector<T, N>,
    ) -> SMatrix<T, NC, N>;
    /// S(q), N × NV, with A S = 0.
    fn null_space_basis_with<T: Scalar>(
        k: &Self::Constants<T>,
        q: &SVector<T, N>,
    ) -> SMatrix<T, N, NV>;
    /// Ṡ(q, q̇) = Σ_j ∂S/∂q_j q̇_j.
    fn null_space_basis_rate_with<T: Scalar>(
        k: &Self::Constants<T>,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
    ) -> SMatrix<T, N, NV>;
    /// M̄(q) = SᵀMS, NV × NV.
    fn reduced_mass_matrix_with<T: Scalar>(
        k: &Self::Constants<T>,
        q: &SVector<T, N>,
    ) -> SMatrix<T, NV, NV>;
    /// C̄(q, ν) = Sᵀ(MṠ + CS) with q̇ = Sν.
    fn reduced_coriolis_matrix_with<T: Scalar>(
        k: &Self::Constants<T>,
        q: &SVector<T, N>,
        nu: &SVector<T, NV>,
    ) -> SMatrix<T, NV, NV>;
    /// C̄(q, ν) ν.
    fn reduced_coriolis_vector_with<T: Scalar>(
        k: &Self::Constants<T>,
        q: &SVector<T, N>,
        nu: &SVector<T, NV>,
    ) -> SVector<T, NV>;
    /// Ḡ(q) = SᵀG.
    fn reduced_gravity_with<T: Scalar>(k: &Self::Constants<T>, q: &SVector<T, N>)
        -> SVector<T, NV>;
    /// `C̄(q, ν) ν + Ḡ(q)` in one call (the derive macro computes the two in one program, sharing
    /// their sines and cosines); the default adds the two functions.
    fn reduced_nonlinear_effects_with<T: Scalar>(
        k: &Self::Constants<T>,
        q: &SVector<T, N>,
        nu: &SVector<T, NV>,
    ) -> SVector<T, NV> {
        Self::reduced_coriolis_vector_with(k, q, nu) + Self::reduced_gravity_with(k, q)
    }
    /// B̄(q) = SᵀB, NV × NU.
    fn reduced_input_matrix_with<T: Scalar>(
        k: &Self::Constants<T>,
        q: &SVector<T, N>,
    ) -> SMatrix<T, NV, NU>;

    /// A(q); see [`Constrained::constraint_matrix_with`].
    fn constraint_matrix<T: Scalar>(&self, q: &SVector<T, N>) -> SMatrix<T, NC, N> {
        Self::constraint_matrix_with(&self.constants(), q)
    }
    /// S(q); see [`Constrained::null_space_basis_with`].
    fn null_space_basis<T: Scalar>(&self, q: &SVector<T, N>) -> SMatrix<T, N, NV> {
        Self::null_space_basis_with(&self.constants(), q)
    }
    /// Ṡ(q, q̇); see [`Constrained::null_space_basis_rate_with`].
    fn null_space_basis_rate<T: Scalar>(
        &self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
    ) -> SMatrix<T, N, NV> {
        Self::null_space_basis_rate_with(&self.constants(), q, qd)
    }
    /// M̄(q); see [`Constrained::reduced_mass_matrix_with`].
    fn reduced_mass_matrix<T: Scalar>(&self, q: &SVector<T, N>) -> SMatrix<T, NV, NV> {
        Self::reduced_mass_matrix_with(&self.constants(), q)
    }
    /// C̄(q, ν); see [`Constrained::reduced_coriolis_matrix_with`].
    fn reduced_coriolis_matrix<T: Scalar>(
        &self,
        q: &SVector<T, N>,
        nu: &SVector<T, NV>,
    ) -> SMatrix<T, NV, NV> {
        Self::reduced_coriolis_matrix_with(&self.constants(), q, nu)
    }
    /// C̄ν; see [`Constrained::reduced_coriolis_vector_with`].
    fn reduced_coriolis_vector<T: Scalar>(
        &self,
        q: &SVector<T, N>,
        nu: &SVector<T, NV>,
    ) -> SVector<T, NV> {
        Self::reduced_coriolis_vector_with(&self.constants(), q, nu)
    }
    /// Ḡ(q); see [`Constrained::reduced_gravity_with`].
    fn reduced_gravity<T: Scalar>(&self, q: &SVector<T, N>) -> SVector<T, NV> {
        Self::reduced_gravity_with(&self.constants(), q)
    }
    /// C̄ν + Ḡ; see [`Constrained::reduced_nonlinear_effects_with`].
    fn reduced_nonlinear_effects<T: Scalar>(
        &self,
        q: &SVector<T, N>,
        nu: &SVector<T, NV>,
    ) -> SVector<T, NV> {
        Self::reduced_nonlinear_effects_with(&self.constants(), q, nu)
    }
    /// B̄(q); see [`Constrained::reduced_input_matrix_with`].
    fn reduced_input_matrix<T: Scalar>(&self, q: &SVector<T, N>) -> SMatrix<T, NV, NU> {
        Self::reduced_input_matrix_with(&self.constants(), q)
    }
    /// φ(q); see [`Constrained::position_residual_with`].
    fn position_residual<T: Scalar>(&self, q: &SVector<T, N>) -> DVector<T> {
        Self::position_residual_with(&self.constants(), q)
    }
    /// ∂φ/∂q; see [`Constrained::position_jacobian_with`].
    fn position_jacobian<T: Scalar>(&self, q: &SVector<T, N>) -> DMatrix<T> {
        Self::position_jacobian_with(&self.constants(), q)
    }
    /// det [A; H]; see [`Constrained::null_space_determinant_with`].
    fn null_space_determinant<T: Scalar>(&self, q: &SVector<T, N>) -> T {
        Self::null_space_determinant_with(&self.constants(), q)
    }
    /// S(q), or [`Error::SingularNullSpace`] where the determinant it divides by is below
    /// `tolerance` times its scale (the largest |det| of the parameters' units is not known, so
    /// the scale is 1: pass a tolerance in the determinant's own units).
    fn try_null_space_basis(
        &self,
        q: &SVector<f64, N>,
        tolerance: f64,
    ) -> Result<SMatrix<f64, N, NV>, Error> {
        if let Some(index) = q.iter().position(|x| !x.is_finite()) {
            return Err(Error::NonFinite { input: "q", index });
        }
        if let Some(expression) = Self::NULL_SPACE_SINGULAR {
            let determinant = self.null_space_determinant(q);
            // NaN (a non-finite parameter) counts as singular too.
            if determinant.is_nan() || determinant.abs() <= tolerance {
                return Err(Error::SingularNullSpace { determinant, expression });
            }
        }
        Ok(self.null_space_basis(q))
    }
}

/// Moves q onto φ(q) = 0 by Gauss–Newton steps of least norm, Δq = −Jᵀ (J Jᵀ)⁻¹ φ: the
/// projection that drift control applies after an integration step, since integrating
/// q̇ = S ν keeps φ̇ = 0 but lets φ itself drift with the integrator's error. Returns the final
/// max |φ_i|; [`Error::NoConvergence`] if it is not below `tolerance` after `max_iterations`
/// or where the gradients of φ are dependent (J Jᵀ singular: `iterations` is then 0). A model
/// without position constraints returns 0 at once.
pub fn project_positions<M, const N: usize, const NV: usize, const NC: usize, const NU: usize>(
    model: &M,
    q: &mut SVector<f64, N>,
    tolerance: f64,
    max_iterations: usize,
) -> Result<f64, Error>
where
    M: Constrained<N, NV, NC, NU>,
{
    if M::POSITION_CONSTRAINTS.is_empty() {
        return Ok(0.0);
    }
    if let Some(index) = q.iter().position(|x| !x.is_finite()) {
        return Err(Error::NonFinite { input: "q", index });
    }
    let k = model.constants::<f64>();
    for _ in 0..max_iterations {
        let phi = M::position_residual_with(&k, q);
        let worst = phi.amax();
        if worst <= tolerance {
            return Ok(worst);
        }
        let j = M::position_jacobian_with(&k, q);
        let jjt = &j * j.transpose();
        let Some(lambda) = jjt.cholesky().map(|c| c.solve(&phi)) else {
            // The constraints' gradients are dependent here: a singular pose of the loop.
            return Err(Error::NoConvergence { what: "position projection", iterations: 0 });
        };
        let step = j.transpose() * lambda;
        for i in 0..N {
            q[i] -= step[i];
        }
    }
    let worst = M::position_residual_with(&k, q).amax();
    if worst <= tolerance {
        Ok(worst)
    } else {
        Err(Error::NoConvergence { what: "position projection", iterations: max_iterations })
    }
}
