//! The typed error of `wip-runtime`: non-physical parameters, singular configurations, NaN states
//! and malformed model descriptions.

use core::fmt;

/// What is wrong with a link's 4×4 pseudo-inertia `J = [Σ h; hᵀ m]` (`Σ = ∫ p pᵀ dm`, `h = m c`);
/// see [`crate::check_pseudo_inertia`].
///
/// The numbers are converted to `f64` for reporting (NaN if the scalar type cannot say).
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum InertiaDefect {
    /// Entry `J[row][column]` is NaN or infinite.
    NonFinite {
        /// Row of the entry, 0..4.
        row: usize,
        /// Column of the entry, 0..4.
        column: usize,
    },
    /// `J` is not symmetric: `J[row][column] − J[column][row] = difference`, more than the
    /// tolerance allows.
    Asymmetric {
        /// Row of the upper-triangle entry.
        row: usize,
        /// Column of the upper-triangle entry.
        column: usize,
        /// `J[row][column] − J[column][row]`.
        difference: f64,
    },
    /// The mass `m = J[3][3]` (kg) is negative.
    NegativeMass {
        /// The mass, kg.
        mass: f64,
    },
    /// `Σ` has a negative eigenvalue (kg·m²): the principal moments of the rotational inertia
    /// about the link origin, `I_O = tr(Σ) 1 − Σ`, violate the triangle inequality
    /// `I_a + I_b ≥ I_c` (each eigenvalue of `Σ` is `½ (I_a + I_b − I_c)`).
    TriangleInequality {
        /// The smallest eigenvalue of `Σ`, kg·m².
        eigenvalue: f64,
    },
    /// `m ≥ 0` and `Σ ⪰ 0`, but `J` itself has a negative eigenvalue: the rotational inertia about
    /// the centre of mass violates the triangle inequality, or a massless link has a non-zero
    /// first moment (Wensing, Kim & Slotine, "Linear matrix inequalities for physically consistent
    /// inertial parameter identification", IEEE RA-L 2018).
    NotPositiveSemidefinite {
        /// The smallest eigenvalue of `J`.
        eigenvalue: f64,
    },
}

/// The error of the fallible (`try_…`) functions of `wip-runtime`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Error {
    /// A link's pseudo-inertia is not the inertia of any physical body.
    NonPhysicalInertia {
        /// The link's name, as in [`crate::LinkSpec::name`].
        link: &'static str,
        /// What is wrong with it.
        defect: InertiaDefect,
    },
    /// An input holds NaN or an infinity.
    NonFinite {
        /// Which input: `"q"`, `"qd"`, `"tau"`, ...
        input: &'static str,
        /// Index of the first non-finite entry.
        index: usize,
    },
    /// The mass matrix `M(q)` is singular or not positive definite at this configuration (its
    /// Cholesky factorization failed), so `q̈ = M⁻¹ (τ − C q̇ − G)` does not exist.
    SingularMassMatrix,
    /// Two sizes that must agree do not.
    DimensionMismatch {
        /// What was measured.
        what: &'static str,
        /// The size required.
        expected: usize,
        /// The size found.
        found: usize,
    },
    /// A [`crate::LinkSpec`] of [`crate::Mechanism::LINKS`] is malformed.
    InvalidLink {
        /// The link's name.
        link: &'static str,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// An adaptive integrator needed a step smaller than its minimum step (or than the rounding
    /// resolution of `t`) to meet its tolerances: the solution is too stiff, singular (finite-time
    /// blow-up) or the tolerances are unreachable.
    StepSizeUnderflow {
        /// Time at which the step was attempted, s.
        t: f64,
        /// The step size that was still too large, s.
        step: f64,
    },
    /// An iteration (implicit integrator, Riccati solver) did not converge.
    NoConvergence {
        /// Which iteration: `"implicit midpoint"`, `"matrix sign function"`, ...
        what: &'static str,
        /// Iterations performed.
        iterations: usize,
    },
    /// The continuous algebraic Riccati equation has no stabilizing solution: the Hamiltonian
    /// matrix has eigenvalues on (or numerically at) the imaginary axis, which happens when (A, B)
    /// is not stabilizable or (Q, A) has an unobservable mode on the imaginary axis.
    NoStabilizingSolution,
    /// A weight matrix that must be symmetric positive (semi)definite is not.
    NotPositiveDefinite {
        /// Which matrix: `"R"`, `"Q"`.
        what: &'static str,
    },
    /// An argument or option is out of its domain.
    InvalidArgument {
        /// Which argument: `"rtol"`, `"output_interval"`, ...
        what: &'static str,
        /// What is required of it.
        reason: &'static str,
    },
    /// An exact derivative was requested of something that only exists in `f64` (a closure), at a
    /// point where the missing term does not vanish.
    NotDifferentiable {
        /// What cannot be differentiated.
        what: &'static str,
    },
    /// S(q) does not exist at this configuration: det [A; H], which a configuration-dependent
    /// null space divides by, is (numerically) zero, so the chosen independent velocities no
    /// longer determine q̇ (a linkage's change point, a straightened leg).
    SingularNullSpace {
        /// det [A; H] here.
        determinant: f64,
        /// The model's `NULL_SPACE_SINGULAR`: the determinant as an expression.
        expression: &'static str,
    },
}

impl fmt::Display for InertiaDefect {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::NonFinite { row, column } => {
                write!(f, "pseudo-inertia entry [{row}][{column}] is not finite")
            }
            Self::Asymmetric { row, column, difference } => write!(
                f,
                "pseudo-inertia is not symmetric: J[{row}][{column}] - J[{column}][{row}] = {difference:e}"
            ),
            Self::NegativeMass { mass } => write!(f, "mass {mass} kg is negative"),
            Self::TriangleInequality { eigenvalue } => write!(
                f,
                "rotational inertia about the link origin violates the triangle inequality \
                 (second moment has eigenvalue {eigenvalue:e} kg m^2 < 0)"
            ),
            Self::NotPositiveSemidefinite { eigenvalue } => write!(
                f,
                "pseudo-inertia is not positive semidefinite (eigenvalue {eigenvalue:e}): the \
                 inertia about the centre of mass violates the triangle inequality, or a massless \
                 link has a centre of mass offset"
            ),
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::NonPhysicalInertia { link, defect } => {
                write!(f, "link `{link}` has a non-physical inertia: {defect}")
            }
            Self::NonFinite { input, index } => write!(f, "`{input}[{index}]` is not finite"),
            Self::SingularMassMatrix => {
                f.write_str("mass matrix is singular or not positive definite")
            }
            Self::DimensionMismatch { what, expected, found } => {
                write!(f, "dimension mismatch in {what}: expected {expected}, found {found}")
            }
            Self::InvalidLink { link, reason } => write!(f, "link `{link}` is malformed: {reason}"),
            Self::StepSizeUnderflow { t, step } => {
                write!(
                    f,
                    "step size underflow at t = {t}: step {step:e} s still fails the tolerances"
                )
            }
            Self::NoConvergence { what, iterations } => {
                write!(f, "{what} did not converge in {iterations} iterations")
            }
            Self::NoStabilizingSolution => f.write_str(
                "the Riccati equation has no stabilizing solution (Hamiltonian eigenvalues on the \
                 imaginary axis: (A, B) not stabilizable or (Q, A) not detectable)",
            ),
            Self::NotPositiveDefinite { what } => {
                write!(f, "`{what}` is not symmetric positive (semi)definite")
            }
            Self::InvalidArgument { what, reason } => write!(f, "invalid `{what}`: {reason}"),
            Self::NotDifferentiable { what } => {
                write!(f, "{what} has no exact derivative (it is an f64 closure)")
            }
            Self::SingularNullSpace { determinant, expression } => write!(
                f,
                "S(q) is singular here: det [A; H] = {expression} is {determinant:e}, so the \
                 independent velocities no longer determine the others; move away from this pose \
                 or choose other independent velocities"
            ),
        }
    }
}

/// `core::error::Error` is `std::error::Error` when `std` is enabled, so this covers both.
impl core::error::Error for Error {}
