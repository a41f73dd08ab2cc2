//! The linear-in-parameters form, implemented by `#[derive(Model)]` (chapter Property 3.13,
//! Remark 3.14), and its reduced form for constrained models.
//!
//! Base parameters are the macro's exact regrouping of the standard ones: each column of Y that
//! is a combination of earlier columns (with coefficients that are functions of the fields, e.g.
//! `l1^2` or `d^2/4 + r^2`) is dropped and its parameter added, times those coefficients, to
//! theirs. `BASE_PARAMETERS` and the model's `EQUATIONS_TEXT` spell out every rule.

use nalgebra::{SMatrix, SVector};

use crate::{Model, Scalar};

/// `M(q) q̈ + C(q, q̇) q̇ + G(q) = Y(q, q̇, q̈) P` with P the `NP = 10 × links` standard inertial
/// parameters `(m, m c_x, m c_y, m c_z, I_xx, I_yy, I_zz, I_xy, I_xz, I_yz)` of each link (I about
/// the link frame's origin, usual sign convention), and the same with the `NB` base parameters.
pub trait Regressor<const N: usize, const NP: usize, const NB: usize>: Model<N> {
    /// `link.m`, `link.mc_x`, … in the order of P.
    const STANDARD_PARAMETERS: [&'static str; NP];
    /// Each base parameter as a combination of standard ones, e.g. `pendulum.I_yy + ...`.
    const BASE_PARAMETERS: [&'static str; NB];
    /// Whether the base regressor had full column rank at the macro's random samples (seeded
    /// random states and fields), i.e. whether the regrouping is complete. `false` only when a
    /// dependency could not be expressed exactly; `EQUATIONS_TEXT` then names the columns.
    const BASE_FULL_RANK: bool;

    /// P from the fields.
    fn standard_parameters<T: Scalar>(&self) -> SVector<T, NP>;
    /// The base parameters from the fields.
    fn base_parameters<T: Scalar>(&self) -> SVector<T, NB>;
    /// Y(q, q̇, q̈), N × NP.
    fn regressor_with<T: Scalar>(
        k: &Self::Constants<T>,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        qdd: &SVector<T, N>,
    ) -> SMatrix<T, N, NP>;
    /// Φ(q, q̇, q̇_r, q̈_r) with `M q̈_r + C(q, q̇) q̇_r + G = Φ P` (Slotine–Li), N × NP.
    fn slotine_li_regressor_with<T: Scalar>(
        k: &Self::Constants<T>,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        qd_r: &SVector<T, N>,
        qdd_r: &SVector<T, N>,
    ) -> SMatrix<T, N, NP>;
    /// The base regressor, N × NB: `M q̈ + C q̇ + G = Y_b P_b`.
    fn base_regressor_with<T: Scalar>(
        k: &Self::Constants<T>,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        qdd: &SVector<T, N>,
    ) -> SMatrix<T, N, NB>;

    /// Y; see [`Regressor::regressor_with`].
    fn regressor<T: Scalar>(
        &self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        qdd: &SVector<T, N>,
    ) -> SMatrix<T, N, NP> {
        Self::regressor_with(&self.constants(), q, qd, qdd)
    }
    /// Φ; see [`Regressor::slotine_li_regressor_with`].
    fn slotine_li_regressor<T: Scalar>(
        &self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        qd_r: &SVector<T, N>,
        qdd_r: &SVector<T, N>,
    ) -> SMatrix<T, N, NP> {
        Self::slotine_li_regressor_with(&self.constants(), q, qd, qd_r, qdd_r)
    }
    /// Y_b; see [`Regressor::base_regressor_with`].
    fn base_regressor<T: Scalar>(
        &self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        qdd: &SVector<T, N>,
    ) -> SMatrix<T, N, NB> {
        Self::base_regressor_with(&self.constants(), q, qd, qdd)
    }
}

/// The reduced linear-in-parameters form of a constrained model (see
/// [`Constrained`](crate::Constrained)): with `q̇ = S(q) ν` and `q̈ = S ν̇ + Ṡ ν`,
/// `M̄ ν̇ + C̄ ν + Ḡ = Ȳ(q, ν, ν̇) P` where `Ȳ = Sᵀ Y(q, Sν, Sν̇ + Ṡν)`, NV × NP, and P is
/// [`Regressor::standard_parameters`].
///
/// Regrouping applies again: the constraints tie motions together (for a wheeled robot, wheel
/// spin to the chassis' travel), so columns of `Sᵀ Y_b` that were independent in Y can be
/// dependent in Ȳ. The macro regroups Ȳ's columns the same way as Y's, giving the `NR ≤ NB`
/// reduced base parameters, each a combination of standard parameters, and the reduced base
/// regressor `Ȳ_b`, whose columns are columns of `Sᵀ Y_b`: `M̄ ν̇ + C̄ ν + Ḡ = Ȳ_b P̄_b`.
pub trait ReducedRegressor<const N: usize, const NV: usize, const NP: usize, const NR: usize>:
    Model<N>
{
    /// Each reduced base parameter as a combination of standard ones.
    const REDUCED_BASE_PARAMETERS: [&'static str; NR];
    /// Whether the reduced base regressor had full column rank at the macro's random samples.
    const REDUCED_BASE_FULL_RANK: bool;

    /// The reduced base parameters P̄_b from the fields.
    fn reduced_base_parameters<T: Scalar>(&self) -> SVector<T, NR>;
    /// Ȳ(q, ν, ν̇), NV × NP: q (dim N), the independent velocities ν and their rates ν̇ (dim NV,
    /// the units of [`Constrained::VELOCITIES`](crate::Constrained::VELOCITIES)).
    fn reduced_regressor_with<T: Scalar>(
        k: &Self::Constants<T>,
        q: &SVector<T, N>,
        nu: &SVector<T, NV>,
        nud: &SVector<T, NV>,
    ) -> SMatrix<T, NV, NP>;
    /// Ȳ_b(q, ν, ν̇), NV × NR: `M̄ ν̇ + C̄ ν + Ḡ = Ȳ_b P̄_b`.
    fn reduced_base_regressor_with<T: Scalar>(
        k: &Self::Constants<T>,
        q: &SVector<T, N>,
        nu: &SVector<T, NV>,
        nud: &SVector<T, NV>,
    ) -> SMatrix<T, NV, NR>;

    /// Ȳ; see [`ReducedRegressor::reduced_regressor_with`].
    fn reduced_regressor<T: Scalar>(
        &self,
        q: &SVector<T, N>,
        nu: &SVector<T, NV>,
        nud: &SVector<T, NV>,
    ) -> SMatrix<T, NV, NP> {
        Self::reduced_regressor_with(&self.constants(), q, nu, nud)
    }
    /// Ȳ_b; see [`ReducedRegressor::reduced_base_regressor_with`].
    fn reduced_base_regressor<T: Scalar>(
        &self,
        q: &SVector<T, N>,
        nu: &SVector<T, NV>,
        nud: &SVector<T, NV>,
    ) -> SMatrix<T, NV, NR> {
        Self::reduced_base_regressor_with(&self.constants(), q, nu, nud)
    }
}
