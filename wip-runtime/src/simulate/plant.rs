//! The plant abstraction the integrators, the driver and the linearization work on, and its
//! adapter for unconstrained models.

use core::marker::PhantomData;

use nalgebra::{SMatrix, SVector};

use crate::constrained::Actuated;
use crate::error::Error;
use crate::model::{Model, Prepared, Scalar};

/// A mechanical system in first-order form with configuration `q` (dimension `NQ`), velocities `ν`
/// (dimension `NV`) and inputs `u` (dimension `NU`):
///
/// - `q̇ = kinematics(q, ν)`, e.g. `q̇ = ν` (unconstrained, `NV = NQ`) or `q̇ = S(q) ν` (reduced
///   form of a constrained model, chapter eq. 3.7);
/// - `ν̇ = acceleration(t, q, ν, u, d)`, solving `M(q) q̈ + C q̇ + G = B u + d` or the reduced
///   `M̄ ν̇ + C̄ ν + Ḡ = B̄ u + d̄` (chapter Sect. 3.2);
/// - kinetic energy `K(q, ν)` and potential energy `P(q)`, J.
///
/// `d` is a generalized disturbance force in velocity space (dimension `NV`: N or N·m per
/// coordinate, or `Sᵀ d` for a reduced model), added to the plant's own input forces.
///
/// Like [`Model`], every function is generic over the [`Scalar`] `T`, so the same plant runs on
/// `f64` for simulation and on dual numbers for exact linearization
/// ([`crate::linearize::linearize`]). Parameter-only work is done once in
/// [`Plant::prepare`] and passed back as `cache` (the `*_with` pattern of [`Model`]).
pub trait Plant<const NQ: usize, const NV: usize, const NU: usize> {
    /// Whatever [`Plant::prepare`] computes once per scalar type (for models: [`Prepared`]).
    type Cache<T: Scalar>: Clone;

    /// Computes the parameter-only data for scalar `T`; call it once, not per step.
    fn prepare<T: Scalar>(&self) -> Self::Cache<T>;

    /// `q̇ = kinematics(q, ν)`, dimension `NQ`.
    fn kinematics<T: Scalar>(
        &self,
        cache: &Self::Cache<T>,
        q: &SVector<T, NQ>,
        v: &SVector<T, NV>,
    ) -> SVector<T, NQ>;

    /// `ν̇` at time `t` (s) with input `u` and generalized disturbance `d`.
    ///
    /// # Errors
    /// [`Error::NonFinite`] if `q`, `ν`, `u`, `d` or the result hold NaN or an infinity;
    /// [`Error::SingularMassMatrix`] if the (reduced) mass matrix is not positive definite.
    fn acceleration<T: Scalar>(
        &self,
        cache: &Self::Cache<T>,
        t: f64,
        q: &SVector<T, NQ>,
        v: &SVector<T, NV>,
        u: &SVector<T, NU>,
        d: &SVector<T, NV>,
    ) -> Result<SVector<T, NV>, Error>;

    /// Kinetic energy `K = ½ νᵀ M̄(q) ν` (J).
    fn kinetic_energy<T: Scalar>(
        &self,
        cache: &Self::Cache<T>,
        q: &SVector<T, NQ>,
        v: &SVector<T, NV>,
    ) -> T;

    /// Potential energy `P(q)` (J).
    fn potential_energy<T: Scalar>(&self, cache: &Self::Cache<T>, q: &SVector<T, NQ>) -> T;

    /// Whether [`Plant::acceleration`] propagates derivatives with respect to `q` exactly when `T`
    /// is a dual number at an operating point with input `u`. `true` unless part of the plant is
    /// an `f64` closure (see [`InputFn`]); [`crate::linearize::linearize`] refuses otherwise.
    fn exact_derivatives(&self, u: &SVector<f64, NU>) -> bool {
        let _ = u;
        true
    }

    /// Drift control, called by the driver after every accepted step: a plant with
    /// position-level constraints φ(q) = 0 that its velocities keep only to first order (a
    /// closed loop integrated in reduced velocities, a wheel held to the ground) moves q back
    /// onto them. Returns max |φ| before the correction and whether q changed (the driver
    /// then restarts a multistep or FSAL integrator). The default has nothing to correct.
    fn correct_drift(&self, q: &mut SVector<f64, NQ>) -> Result<DriftCorrection, Error> {
        let _ = q;
        Ok(DriftCorrection::default())
    }
}

/// What one [`Plant::correct_drift`] call did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DriftCorrection {
    /// max |φ_i(q)| before the correction, m or rad.
    pub residual: f64,
    /// Whether q was moved.
    pub corrected: bool,
}

/// A plant whose velocities are the time derivatives of its coordinates (`q̇ = ν`, `NQ = NV = N`)
/// and which has a canonical momentum `p = M(q) q̇`, so Hamilton's equations
/// `q̇ = M⁻¹ p`, `ṗ = Cᵀ(q, q̇) q̇ − G(q) + B u + d` hold (from `d/dt (M q̇) = Ṁ q̇ + M q̈` and
/// `Ṁ = C + Cᵀ`, which the Christoffel construction of C guarantees, chapter eq. 3.60).
///
/// This is what the symplectic [`crate::simulate::ImplicitMidpoint`] integrates. A
/// nonholonomic (reduced) plant has no such form and does not implement it.
pub trait CanonicalPlant<const N: usize, const NU: usize>: Plant<N, N, NU> {
    /// `p = M(q) q̇` (kg·m/s or kg·m²/s per coordinate).
    fn momentum(
        &self,
        cache: &Self::Cache<f64>,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
    ) -> SVector<f64, N>;

    /// `q̇ = M(q)⁻¹ p`.
    ///
    /// # Errors
    /// [`Error::SingularMassMatrix`] if M(q) is not positive definite.
    fn velocity(
        &self,
        cache: &Self::Cache<f64>,
        q: &SVector<f64, N>,
        p: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, Error>;

    /// `ṗ = Cᵀ(q, q̇) q̇ − G(q) + B u + d` at time `t`.
    ///
    /// # Errors
    /// [`Error::NonFinite`] for non-finite arguments or results.
    fn momentum_rate(
        &self,
        cache: &Self::Cache<f64>,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
        u: &SVector<f64, NU>,
        d: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, Error>;
}

/// The input matrix `B(q)` (N × NU) of an [`UnconstrainedPlant`]: column `i` is the generalized
/// force of a unit input `i`, by virtual work.
pub trait InputMap<const N: usize, const NU: usize> {
    /// `B(q)`, for any scalar (dual numbers during linearization).
    fn input_matrix<T: Scalar>(&self, q: &SVector<T, N>) -> SMatrix<T, N, NU>;

    /// Whether `∂B/∂q` is exact under dual numbers; `false` for [`InputFn`].
    fn differentiable(&self) -> bool {
        true
    }
}

/// A constant input matrix.
impl<const N: usize, const NU: usize> InputMap<N, NU> for SMatrix<f64, N, NU> {
    fn input_matrix<T: Scalar>(&self, _q: &SVector<T, N>) -> SMatrix<T, N, NU> {
        self.map(nalgebra::convert::<f64, T>)
    }
}

/// A configuration-dependent input matrix given as an `f64` closure `q ↦ B(q)`.
///
/// A closure cannot be evaluated on dual numbers, so under a dual scalar `B` is evaluated at the
/// real part of `q` and its derivative `∂B/∂q` is taken as zero. The linearization then misses
/// the term `(∂B/∂q) u*`, which vanishes at an operating point with `u* = 0` (the upright
/// equilibria of the WIP family); [`crate::linearize::linearize`] returns
/// [`Error::NotDifferentiable`] otherwise. For exact derivatives at `u* ≠ 0`, implement
/// [`InputMap`] on a type of your own with a generic `input_matrix`.
#[derive(Clone, Copy, Debug)]
pub struct InputFn<F>(pub F);

impl<F, const N: usize, const NU: usize> InputMap<N, NU> for InputFn<F>
where
    F: Fn(&SVector<f64, N>) -> SMatrix<f64, N, NU>,
{
    fn input_matrix<T: Scalar>(&self, q: &SVector<T, N>) -> SMatrix<T, N, NU> {
        let real = q.map(|x| x.to_subset_unchecked());
        (self.0)(&real).map(nalgebra::convert::<f64, T>)
    }

    fn differentiable(&self) -> bool {
        false
    }
}

/// The input matrix a derived model states with its `#[input(...)]` attributes: `B(q)` is
/// [`Actuated::input_matrix`] of the model kept here, exact under dual numbers (so the
/// linearization sees `∂B/∂q`). Build the plant with [`UnconstrainedPlant::actuated`]; a change
/// of the plant's `model` field after that does not reach this copy.
#[derive(Clone, Debug)]
pub struct DerivedInput<M>(pub M);

impl<M: Actuated<N, NU>, const N: usize, const NU: usize> InputMap<N, NU> for DerivedInput<M> {
    fn input_matrix<T: Scalar>(&self, q: &SVector<T, N>) -> SMatrix<T, N, NU> {
        self.0.input_matrix(q)
    }
}

/// The plant of an unconstrained model `M(q) q̈ + C(q, q̇) q̇ + G(q) = B(q) u + d` (chapter
/// eq. 3.59) with state `(q, q̇)`, `NQ = NV = N`.
///
/// `q̈` is solved with a Cholesky factorization of `M(q)`, which exists exactly when `M(q)` is
/// positive definite: a failure is [`Error::SingularMassMatrix`], never NaN. The model's
/// parameter-only constants are computed once by [`Plant::prepare`] ([`Model::prepare`]).
///
/// ```
/// # use wip_runtime::nalgebra::{Matrix2x1, Vector1, Vector2};
/// # use wip_runtime::simulate::{Plant, UnconstrainedPlant};
/// # use wip_runtime::Model;
/// # #[derive(Model)]
/// # #[model(coordinates(x, theta), gravity = [0, 0, -g])]
/// # #[body(name = cart, frame = [trans_x(x)], mass = m_c)]
/// # #[body(name = pole, parent = cart, frame = [rot_y(theta)], mass = m_p, com = [0, 0, l])]
/// # struct CartPole { m_c: f64, m_p: f64, l: f64, g: f64 }
/// let cart_pole = CartPole { m_c: 1.0, m_p: 0.1, l: 0.5, g: 9.81 };
/// // A horizontal force (N) on the cart: B = [1, 0]ᵀ.
/// let plant = UnconstrainedPlant::new(cart_pole, Matrix2x1::new(1.0, 0.0));
/// let cache = plant.prepare::<f64>();
/// let qdd = plant
///     .acceleration(&cache, 0.0, &Vector2::zeros(), &Vector2::zeros(), &Vector1::new(2.0), &Vector2::zeros())
///     .unwrap();
/// // Upright and at rest, a point-mass pole: θ̈ = −ẍ / l, so ẍ = F / m_c and θ̈ = −F / (m_c l).
/// assert!((qdd[0] - 2.0).abs() < 1e-12 && (qdd[1] + 4.0).abs() < 1e-12);
/// ```
#[derive(Clone, Debug)]
pub struct UnconstrainedPlant<M, B, const N: usize, const NU: usize> {
    /// The model (its fields are the physical parameters).
    pub model: M,
    /// The input matrix `B(q)`, N × NU.
    pub input: B,
    _dims: PhantomData<[(); N]>,
}

impl<M: Model<N>, B: InputMap<N, NU>, const N: usize, const NU: usize>
    UnconstrainedPlant<M, B, N, NU>
{
    /// The plant of `model` with input matrix `input` (an `SMatrix<f64, N, NU>` or an
    /// [`InputFn`]).
    pub fn new(model: M, input: B) -> Self {
        Self { model, input, _dims: PhantomData }
    }
}

impl<M: Actuated<N, NU> + Clone, const N: usize, const NU: usize>
    UnconstrainedPlant<M, DerivedInput<M>, N, NU>
{
    /// The plant of `model` driven through the inputs it declares (`#[input(...)]`), `B(q)` =
    /// [`Actuated::input_matrix`]: no input matrix typed by hand.
    pub fn actuated(model: M) -> Self {
        let input = DerivedInput(model.clone());
        Self::new(model, input)
    }
}

/// `Err(NonFinite)` naming the first entry of `x` that is NaN or infinite.
pub(crate) fn check_finite<T: Scalar, const R: usize, const C: usize>(
    input: &'static str,
    x: &SMatrix<T, R, C>,
) -> Result<(), Error> {
    match x.iter().position(|e| !e.is_finite()) {
        Some(index) => Err(Error::NonFinite { input, index }),
        None => Ok(()),
    }
}

impl<M: Model<N>, B: InputMap<N, NU>, const N: usize, const NU: usize> Plant<N, N, NU>
    for UnconstrainedPlant<M, B, N, NU>
{
    type Cache<T: Scalar> = Prepared<M, T, N>;

    fn prepare<T: Scalar>(&self) -> Prepared<M, T, N> {
        self.model.prepare()
    }

    fn kinematics<T: Scalar>(
        &self,
        _cache: &Prepared<M, T, N>,
        _q: &SVector<T, N>,
        v: &SVector<T, N>,
    ) -> SVector<T, N> {
        *v
    }

    fn acceleration<T: Scalar>(
        &self,
        cache: &Prepared<M, T, N>,
        _t: f64,
        q: &SVector<T, N>,
        v: &SVector<T, N>,
        u: &SVector<T, NU>,
        d: &SVector<T, N>,
    ) -> Result<SVector<T, N>, Error> {
        check_finite("q", q)?;
        check_finite("qd", v)?;
        check_finite("u", u)?;
        check_finite("d", d)?;
        let rhs = self.input.input_matrix(q) * u + d - cache.nonlinear_effects(q, v);
        let cholesky = cache.mass_matrix(q).cholesky().ok_or(Error::SingularMassMatrix)?;
        let qdd = cholesky.solve(&rhs);
        check_finite("qdd", &qdd)?;
        Ok(qdd)
    }

    fn kinetic_energy<T: Scalar>(
        &self,
        cache: &Prepared<M, T, N>,
        q: &SVector<T, N>,
        v: &SVector<T, N>,
    ) -> T {
        cache.kinetic_energy(q, v)
    }

    fn potential_energy<T: Scalar>(&self, cache: &Prepared<M, T, N>, q: &SVector<T, N>) -> T {
        cache.potential_energy(q)
    }

    fn exact_derivatives(&self, u: &SVector<f64, NU>) -> bool {
        self.input.differentiable() || u.iter().all(|&x| x == 0.0)
    }
}

impl<M: Model<N>, B: InputMap<N, NU>, const N: usize, const NU: usize> CanonicalPlant<N, NU>
    for UnconstrainedPlant<M, B, N, NU>
{
    fn momentum(
        &self,
        cache: &Prepared<M, f64, N>,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        cache.mass_matrix(q) * v
    }

    fn velocity(
        &self,
        cache: &Prepared<M, f64, N>,
        q: &SVector<f64, N>,
        p: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, Error> {
        check_finite("q", q)?;
        check_finite("p", p)?;
        let cholesky = cache.mass_matrix(q).cholesky().ok_or(Error::SingularMassMatrix)?;
        let v = cholesky.solve(p);
        check_finite("qd", &v)?;
        Ok(v)
    }

    fn momentum_rate(
        &self,
        cache: &Prepared<M, f64, N>,
        _t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
        u: &SVector<f64, NU>,
        d: &SVector<f64, N>,
    ) -> Result<SVector<f64, N>, Error> {
        check_finite("q", q)?;
        check_finite("qd", v)?;
        check_finite("u", u)?;
        check_finite("d", d)?;
        let pd = cache.coriolis_matrix(q, v).tr_mul(v) - cache.gravity(q)
            + self.input.input_matrix(q) * u
            + d;
        check_finite("pd", &pd)?;
        Ok(pd)
    }
}
