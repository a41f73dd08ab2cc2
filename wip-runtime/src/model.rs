//! The traits that `#[derive(Model)]` implements: [`Mechanism`], the kinematic description
//! (links, frames, inertias, gravity), and [`Model`], the closed-form dynamics built on it; and
//! the static description of a model's links.

use core::fmt::Debug;

use nalgebra::{Matrix4, RealField, SMatrix, SVector, Vector3};

/// A scalar the generated code can compute with: `f64`, `f32`, or a dual number for exact
/// derivatives. Anything that is a `nalgebra::RealField` and `Copy` qualifies.
pub trait Scalar: RealField + Copy {}

impl<T: RealField + Copy> Scalar for T {}

/// Whether an elementary transform rotates about an axis or translates along it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ElementaryKind {
    /// `rot_x`, `rot_y`, `rot_z`: rotation by the argument (radians) about the current axis.
    Rotation,
    /// `trans_x`, `trans_y`, `trans_z`: translation by the argument along the current axis.
    Translation,
}

/// One factor of a link frame: `rot_y(alpha)`, `trans_x(x)`, ...
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Elementary {
    /// Rotation or translation.
    pub kind: ElementaryKind,
    /// Axis of the current (already transformed) frame: 0 = x, 1 = y, 2 = z.
    pub axis: usize,
    /// Index of this factor's argument in the array written by
    /// [`Mechanism::frame_arguments`].
    pub argument: usize,
}

/// Static description of one link, as written in `#[link(...)]`.
///
/// The link frame is `T_i^0 = T_parent^0 · E_1 · E_2 ⋯ E_k` where `E_1 … E_k` are the
/// elementary transforms of [`LinkSpec::frame`], applied in the order written (each about or
/// along the axes of the frame produced by the previous factors).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct LinkSpec {
    /// The link's name as written in `name = ...`.
    pub name: &'static str,
    /// Index of the parent link in [`Mechanism::LINKS`], or `None` for a link attached to the
    /// ground (base) frame. Parents always come before their children.
    pub parent: Option<usize>,
    /// The elementary transforms from the parent frame to this link's frame.
    pub frame: &'static [Elementary],
}

/// The limits of one coordinate's joint, as a URDF's `<limit>` gives them; ±∞ where none is
/// given (a continuous joint has no position limits).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimit {
    /// Index of the coordinate in [`Mechanism::COORDINATES`].
    pub coordinate: usize,
    /// Lowest position (rad or m).
    pub lower: f64,
    /// Highest position (rad or m).
    pub upper: f64,
    /// Largest effort magnitude (N·m or N).
    pub effort: f64,
    /// Largest speed (rad/s or m/s).
    pub velocity: f64,
}

impl JointLimit {
    /// `effort` clamped to `[−self.effort, self.effort]` (torque saturation).
    pub fn saturate(&self, effort: f64) -> f64 {
        effort.clamp(-self.effort, self.effort)
    }

    /// `true` if `position` lies within `[lower, upper]`.
    pub fn admits(&self, position: f64) -> bool {
        (self.lower..=self.upper).contains(&position)
    }
}

/// Value and derivatives of one elementary transform's argument `a(q)` at a state `(q, q̇)`.
///
/// With these, `ȧ = gradient · q̇` and `ä = gradient · q̈ + convective`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameArgument<T: Scalar, const N: usize> {
    /// `a(q)`: an angle in radians or a length in metres.
    pub value: T,
    /// `∂a/∂q`, dimension N.
    pub gradient: SVector<T, N>,
    /// `q̇ᵀ (∂²a/∂q²) q̇`, the part of `ä` that does not depend on `q̈`.
    pub convective: T,
}

impl<T: Scalar, const N: usize> Default for FrameArgument<T, N> {
    fn default() -> Self {
        Self { value: T::zero(), gradient: SVector::zeros(), convective: T::zero() }
    }
}

/// The kinematic description of a rigid multibody system with `N` generalized coordinates: its
/// links, their frames as functions of q, each link's inertia and the gravity vector. This is all
/// the numerical reference algorithms ([`crate::reference`]) and [`crate::check_physical`] need;
/// it involves no dynamics. (RigidBodyDynamics.jl calls the same description a `Mechanism`.)
///
/// Implemented by `#[derive(Model)]` together with [`Model`]. Implement it alone, by hand, to run
/// the reference algorithms on a description that has no closed-form dynamics.
pub trait Mechanism<const N: usize>: Sized {
    /// The struct's name.
    const NAME: &'static str;
    /// Names of the generalized coordinates q, in order.
    const COORDINATES: [&'static str; N];
    /// The links, parents before children.
    const LINKS: &'static [LinkSpec];
    /// Number of elementary transforms over all links (length of the array that
    /// [`Mechanism::frame_arguments`] writes).
    const FRAME_ARGUMENTS: usize;
    /// Joint limits of the coordinates that have them (from a URDF's `<limit>`); empty when
    /// the description gives none.
    const JOINT_LIMITS: &'static [JointLimit] = &[];

    /// Writes the value and derivatives of every elementary transform's argument at `(q, q̇)`
    /// (N each, rad or m and per s), in the order of [`Mechanism::LINKS`] and their frames, into
    /// `out[..FRAME_ARGUMENTS]`. This is the kinematic input of the numerical reference
    /// algorithms. The derive computes it with [`Model::frame_arguments_with`].
    ///
    /// # Panics
    /// If `out` is shorter than [`Mechanism::FRAME_ARGUMENTS`].
    fn frame_arguments<T: Scalar>(
        &self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        out: &mut [FrameArgument<T, N>],
    );

    /// Writes each link's 4×4 pseudo-inertia `J_i = ∫ r rᵀ dm` (eq. 3.46, in the link frame) into
    /// `out[..LINKS.len()]`.
    ///
    /// # Panics
    /// If `out` is shorter than `LINKS.len()`.
    fn pseudo_inertias<T: Scalar>(&self, out: &mut [Matrix4<T>]);

    /// The gravity vector `g` in the base frame (m/s²), as written in `gravity = [...]`.
    fn gravity_vector<T: Scalar>(&self) -> Vector3<T>;
}

/// Closed-form dynamics of a rigid multibody system with `N` generalized coordinates,
/// `M(q) q̈ + C(q, q̇) q̇ + G(q) = τ` (chapter eq. 3.59), for the [`Mechanism`] it describes.
///
/// Implemented by `#[derive(Model)]`. The `*_with` functions take the parameter-only
/// subexpressions computed once by [`Model::constants`]; the provided methods without the suffix
/// compute them on every call (convenient), while [`Model::prepare`] keeps them (fast).
///
/// Every function works for any [`Scalar`] `T` and needs no `std`.
pub trait Model<const N: usize>: Mechanism<N> {
    /// Parameter-only subexpressions (products of masses, lengths, inertias, trigonometric
    /// functions of constant angles) that do not depend on the state.
    type Constants<T: Scalar>: Clone + Debug;

    /// The derived equations (M, C q̇, G, P) as plain text.
    const EQUATIONS_TEXT: &'static str;
    /// The derived equations as LaTeX.
    const EQUATIONS_LATEX: &'static str;
    /// Operations each generated function performs per call: `(function, [multiplications,
    /// additions, divisions, sin_cos calls])`, counted on the emitted straight-line code
    /// (`constants` is the once-per-parameter-set part). Empty for hand-written implementations.
    const OPERATION_COUNTS: &'static [(&'static str, [usize; 4])] = &[];

    /// Computes the parameter-only subexpressions from the struct's fields.
    fn constants<T: Scalar>(&self) -> Self::Constants<T>;

    /// Inertia matrix `M(q)`, `m_jk = Σ_i trace(∂T_i/∂q_j J_i ∂T_i/∂q_kᵀ)` (eq. 3.48);
    /// symmetric, both triangles filled. Units: kg, kg·m, kg·m² by coordinate type.
    fn mass_matrix_with<T: Scalar>(k: &Self::Constants<T>, q: &SVector<T, N>) -> SMatrix<T, N, N>;

    /// Coriolis and centrifugal matrix `C(q, q̇)`, `c_kj = Σ_i c_ijk q̇_i` (eq. 3.60), built from
    /// the Christoffel symbols of the first kind so that `Ṁ − 2C` is skew-symmetric.
    fn coriolis_matrix_with<T: Scalar>(
        k: &Self::Constants<T>,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
    ) -> SMatrix<T, N, N>;

    /// `C(q, q̇) q̇ = Σ_ij c_ijk q̇_i q̇_j` computed directly, without forming C.
    fn coriolis_vector_with<T: Scalar>(
        k: &Self::Constants<T>,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
    ) -> SVector<T, N>;

    /// Generalized gravity `G(q) = ∂P/∂q` (eq. 3.58); its numerical reference, from the
    /// [`Mechanism`] alone, is `reference::gravity`.
    fn gravity_with<T: Scalar>(k: &Self::Constants<T>, q: &SVector<T, N>) -> SVector<T, N>;

    /// `C(q, q̇) q̇ + G(q)` in one call: what forward dynamics and computed-torque control need.
    /// The derive macro emits whichever of its two derivations is cheaper for the model (the
    /// Christoffel symbols plus ∂P/∂q, or a symbolic Newton–Euler recursion) and reports which in
    /// [`Model::EQUATIONS_TEXT`]; the default adds the two functions. Its numerical reference, from
    /// the [`Mechanism`] alone, is `reference::nonlinear_effects`.
    fn nonlinear_effects_with<T: Scalar>(
        k: &Self::Constants<T>,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
    ) -> SVector<T, N> {
        Self::coriolis_vector_with(k, q, qd) + Self::gravity_with(k, q)
    }

    /// Forward dynamics `q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − G(q))` (eq. 3.59 solved for q̈), `tau` the
    /// generalized forces (N·m or N by coordinate type). The derive emits the cheaper of two
    /// forms: M and C q̇ + G followed by a factorization `M = Lᵀ D L` that follows the tree's
    /// sparsity (Featherstone, *Rigid Body Dynamics Algorithms*, 2008, §6.5, with any fill worked
    /// out at compile time), or, where every joint is one coordinate, the articulated-body
    /// algorithm run on symbols (ibid. §7.3), O(n) for any tree. This default, for hand-written
    /// models, is a dense Cholesky solve. A singular M (non-physical parameters)
    /// gives non-finite components: [`Model::try_forward_dynamics`] reports it as an error.
    fn forward_dynamics_with<T: Scalar>(
        k: &Self::Constants<T>,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        tau: &SVector<T, N>,
    ) -> SVector<T, N> {
        let rhs = tau - Self::nonlinear_effects_with(k, q, qd);
        match Self::mass_matrix_with(k, q).cholesky() {
            Some(c) => c.solve(&rhs),
            None => SVector::from_element(crate::__private::lit(f64::NAN)),
        }
    }

    /// Christoffel symbols of the first kind, `c[i][j][k] = c_ijk = ½(∂m_kj/∂q_i + ∂m_ki/∂q_j −
    /// ∂m_ij/∂q_k)` (eq. 3.57); symmetric in `i, j`.
    fn christoffel_with<T: Scalar>(k: &Self::Constants<T>, q: &SVector<T, N>) -> [[[T; N]; N]; N];

    /// Potential energy `P(q) = −Σ_i m_i gᵀ T_i^0 r̄_i` (eq. 3.49 with the sign corrected, see the
    /// README), in joules.
    fn potential_energy_with<T: Scalar>(k: &Self::Constants<T>, q: &SVector<T, N>) -> T;

    /// [`Mechanism::frame_arguments`] from the constants: the same values, without computing
    /// the constants again.
    ///
    /// # Panics
    /// If `out` is shorter than [`Mechanism::FRAME_ARGUMENTS`].
    fn frame_arguments_with<T: Scalar>(
        k: &Self::Constants<T>,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        out: &mut [FrameArgument<T, N>],
    );

    /// `M(q)`, computing the constants on the way; see [`Model::mass_matrix_with`].
    fn mass_matrix<T: Scalar>(&self, q: &SVector<T, N>) -> SMatrix<T, N, N> {
        Self::mass_matrix_with(&self.constants(), q)
    }

    /// `C(q, q̇)`; see [`Model::coriolis_matrix_with`].
    fn coriolis_matrix<T: Scalar>(
        &self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
    ) -> SMatrix<T, N, N> {
        Self::coriolis_matrix_with(&self.constants(), q, qd)
    }

    /// `C(q, q̇) q̇`; see [`Model::coriolis_vector_with`].
    fn coriolis_vector<T: Scalar>(&self, q: &SVector<T, N>, qd: &SVector<T, N>) -> SVector<T, N> {
        Self::coriolis_vector_with(&self.constants(), q, qd)
    }

    /// `G(q)`; see [`Model::gravity_with`].
    fn gravity<T: Scalar>(&self, q: &SVector<T, N>) -> SVector<T, N> {
        Self::gravity_with(&self.constants(), q)
    }

    /// `C(q, q̇) q̇ + G(q)`; see [`Model::nonlinear_effects_with`].
    fn nonlinear_effects<T: Scalar>(&self, q: &SVector<T, N>, qd: &SVector<T, N>) -> SVector<T, N> {
        Self::nonlinear_effects_with(&self.constants(), q, qd)
    }

    /// `q̈` from `τ`; see [`Model::forward_dynamics_with`].
    fn forward_dynamics<T: Scalar>(
        &self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        tau: &SVector<T, N>,
    ) -> SVector<T, N> {
        Self::forward_dynamics_with(&self.constants(), q, qd, tau)
    }

    /// `q̈` from `τ`, or an error: a non-finite input ([`crate::Error::NonFinite`]) or a singular M
    /// ([`crate::Error::SingularMassMatrix`]); see [`Model::forward_dynamics_with`].
    ///
    /// # Errors
    /// As above; nothing is computed from a non-finite input.
    fn try_forward_dynamics<T: Scalar>(
        &self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        tau: &SVector<T, N>,
    ) -> Result<SVector<T, N>, crate::Error> {
        for (input, v) in [("q", q), ("qd", qd), ("tau", tau)] {
            if let Some(index) = v.iter().position(|x| !x.is_finite()) {
                return Err(crate::Error::NonFinite { input, index });
            }
        }
        let qdd = self.forward_dynamics(q, qd, tau);
        if qdd.iter().all(|x| x.is_finite()) {
            Ok(qdd)
        } else {
            Err(crate::Error::SingularMassMatrix)
        }
    }

    /// Christoffel symbols; see [`Model::christoffel_with`].
    fn christoffel<T: Scalar>(&self, q: &SVector<T, N>) -> [[[T; N]; N]; N] {
        Self::christoffel_with(&self.constants(), q)
    }

    /// Kinetic energy `K = ½ q̇ᵀ M(q) q̇` (eq. 3.47), in joules.
    fn kinetic_energy<T: Scalar>(&self, q: &SVector<T, N>, qd: &SVector<T, N>) -> T {
        let m = self.mass_matrix(q);
        (qd.transpose() * m * qd)[(0, 0)] * nalgebra::convert::<f64, T>(0.5)
    }

    /// Potential energy; see [`Model::potential_energy_with`].
    fn potential_energy<T: Scalar>(&self, q: &SVector<T, N>) -> T {
        Self::potential_energy_with(&self.constants(), q)
    }

    /// Computes the parameter-only subexpressions once and keeps them with the model.
    fn prepare<T: Scalar>(&self) -> Prepared<Self, T, N> {
        Prepared { constants: self.constants() }
    }
}

/// A model whose parameter-only subexpressions have been computed once: every call evaluates only
/// what depends on the state. Build it with [`Model::prepare`]; rebuild it when a field changes.
pub struct Prepared<M: Model<N>, T: Scalar, const N: usize> {
    constants: M::Constants<T>,
}

impl<M: Model<N>, T: Scalar, const N: usize> Clone for Prepared<M, T, N> {
    fn clone(&self) -> Self {
        Self { constants: self.constants.clone() }
    }
}

impl<M: Model<N>, T: Scalar, const N: usize> Debug for Prepared<M, T, N> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Prepared")
            .field("model", &M::NAME)
            .field("constants", &self.constants)
            .finish()
    }
}

impl<M: Model<N>, T: Scalar, const N: usize> Prepared<M, T, N> {
    /// The parameter-only subexpressions.
    pub fn constants(&self) -> &M::Constants<T> {
        &self.constants
    }

    /// `M(q)`; see [`Model::mass_matrix_with`].
    pub fn mass_matrix(&self, q: &SVector<T, N>) -> SMatrix<T, N, N> {
        M::mass_matrix_with(&self.constants, q)
    }

    /// `C(q, q̇)`; see [`Model::coriolis_matrix_with`].
    pub fn coriolis_matrix(&self, q: &SVector<T, N>, qd: &SVector<T, N>) -> SMatrix<T, N, N> {
        M::coriolis_matrix_with(&self.constants, q, qd)
    }

    /// `C(q, q̇) q̇`; see [`Model::coriolis_vector_with`].
    pub fn coriolis_vector(&self, q: &SVector<T, N>, qd: &SVector<T, N>) -> SVector<T, N> {
        M::coriolis_vector_with(&self.constants, q, qd)
    }

    /// `G(q)`; see [`Model::gravity_with`].
    pub fn gravity(&self, q: &SVector<T, N>) -> SVector<T, N> {
        M::gravity_with(&self.constants, q)
    }

    /// `C(q, q̇) q̇ + G(q)`; see [`Model::nonlinear_effects_with`].
    pub fn nonlinear_effects(&self, q: &SVector<T, N>, qd: &SVector<T, N>) -> SVector<T, N> {
        M::nonlinear_effects_with(&self.constants, q, qd)
    }

    /// `q̈ = M⁻¹ (τ − C q̇ − G)`; see [`Model::forward_dynamics_with`].
    pub fn forward_dynamics(
        &self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        tau: &SVector<T, N>,
    ) -> SVector<T, N> {
        M::forward_dynamics_with(&self.constants, q, qd, tau)
    }

    /// Joint forces `τ = M(q) q̈ + C(q, q̇) q̇ + G(q)` for a desired motion (computed torque).
    pub fn inverse_dynamics(
        &self,
        q: &SVector<T, N>,
        qd: &SVector<T, N>,
        qdd: &SVector<T, N>,
    ) -> SVector<T, N> {
        self.mass_matrix(q) * qdd + self.nonlinear_effects(q, qd)
    }

    /// Christoffel symbols; see [`Model::christoffel_with`].
    pub fn christoffel(&self, q: &SVector<T, N>) -> [[[T; N]; N]; N] {
        M::christoffel_with(&self.constants, q)
    }

    /// Kinetic energy `½ q̇ᵀ M q̇`.
    pub fn kinetic_energy(&self, q: &SVector<T, N>, qd: &SVector<T, N>) -> T {
        let m = self.mass_matrix(q);
        (qd.transpose() * m * qd)[(0, 0)] * nalgebra::convert::<f64, T>(0.5)
    }

    /// Potential energy; see [`Model::potential_energy_with`].
    pub fn potential_energy(&self, q: &SVector<T, N>) -> T {
        M::potential_energy_with(&self.constants, q)
    }
}

/// Named access to a model's physical parameters (its struct fields), implemented by
/// `#[derive(Model)]`: for reading parameter files and command lines.
pub trait Parameters {
    /// The fields' names, in declaration order.
    const PARAMETERS: &'static [&'static str];

    /// The value of parameter `i` (`f32` fields are widened).
    ///
    /// # Panics
    /// If `i >= PARAMETERS.len()`.
    fn parameter(&self, i: usize) -> f64;

    /// Sets parameter `i` (`f32` fields are narrowed).
    ///
    /// # Panics
    /// If `i >= PARAMETERS.len()`.
    fn set_parameter(&mut self, i: usize, value: f64);

    /// Sets the parameter called `name`; `false` if there is none.
    fn set_parameter_by_name(&mut self, name: &str, value: f64) -> bool {
        match Self::PARAMETERS.iter().position(|p| *p == name) {
            Some(i) => {
                self.set_parameter(i, value);
                true
            }
            None => false,
        }
    }
}
