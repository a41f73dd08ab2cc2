//! Traits for models with inputs and with velocity constraints, implemented by `#[derive(Model)]`
//! when the description has `#[input(...)]`, `#[rolling(...)]` or `#[constraint(...)]`.

use nalgebra::{SMatrix, SVector};

use crate::{Model, Scalar};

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
}
