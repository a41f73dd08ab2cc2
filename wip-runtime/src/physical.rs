//! Physical-consistency checks of a model's inertial parameters.

use nalgebra::{Matrix3, Matrix4, SymmetricEigen};

use crate::error::{Error, InertiaDefect};
use crate::Scalar;

/// Relative tolerance of [`check_pseudo_inertia`] for `f64`: asymmetries and negative eigenvalues
/// smaller than `PHYSICAL_TOLERANCE · max |J_ij|` are rounding, not physics. Parameters written
/// with a few significant digits (a thin rod, a point mass, `I_a + I_b = I_c` exactly) sit on the
/// boundary of the physical set and must pass; any real violation is many orders larger.
pub const PHYSICAL_TOLERANCE: f64 = 1e-9;

fn to_f64<T: Scalar>(x: T) -> f64 {
    nalgebra::try_convert::<T, f64>(x).unwrap_or(f64::NAN)
}

/// Checks that a 4×4 pseudo-inertia `J = ∫ r rᵀ dm = [Σ h; hᵀ m]` (link frame, `r` homogeneous;
/// `Σ = ∫ p pᵀ dm` in kg·m², `h = m c` in kg·m, `m` in kg; the chapter's eq. 3.46) is the inertia
/// of a physical body, in this order:
///
/// 1. every entry is finite;
/// 2. `J` is symmetric;
/// 3. `m ≥ 0`;
/// 4. `Σ ⪰ 0`, which is the triangle inequality `I_a + I_b ≥ I_c` for the principal moments of
///    the rotational inertia about the link origin `I_O = tr(Σ) 1 − Σ`;
/// 5. `J ⪰ 0`, which adds the triangle inequality about the centre of mass and `h = 0` when
///    `m = 0` (Wensing, Kim & Slotine, IEEE RA-L 2018).
///
/// Tolerances are relative to `s = max |J_ij|`: `max(PHYSICAL_TOLERANCE, 64 ε) · s` with `ε` the
/// scalar type's machine epsilon. Eigenvalues come from nalgebra's `SymmetricEigen`.
///
/// # Errors
/// [`Error::NonPhysicalInertia`] naming `link` and the first [`InertiaDefect`] found.
pub fn check_pseudo_inertia<T: Scalar>(link: &'static str, j: &Matrix4<T>) -> Result<(), Error> {
    let fail = |defect| Err(Error::NonPhysicalInertia { link, defect });
    for row in 0..4 {
        for column in 0..4 {
            if !j[(row, column)].is_finite() {
                return fail(InertiaDefect::NonFinite { row, column });
            }
        }
    }
    let scale = j.amax();
    let epsilon = T::default_epsilon() * nalgebra::convert::<f64, T>(64.0);
    let tolerance = scale * epsilon.max(nalgebra::convert(PHYSICAL_TOLERANCE));
    for row in 0..4 {
        for column in row + 1..4 {
            let difference = j[(row, column)] - j[(column, row)];
            if difference.abs() > tolerance {
                return fail(InertiaDefect::Asymmetric {
                    row,
                    column,
                    difference: to_f64(difference),
                });
            }
        }
    }
    let mass = j[(3, 3)];
    if mass < -tolerance {
        return fail(InertiaDefect::NegativeMass { mass: to_f64(mass) });
    }
    let symmetric = (j + j.transpose()) * nalgebra::convert::<f64, T>(0.5);
    let sigma: Matrix3<T> = symmetric.fixed_view::<3, 3>(0, 0).into_owned();
    let eigenvalue = SymmetricEigen::new(sigma).eigenvalues.min();
    if eigenvalue < -tolerance {
        return fail(InertiaDefect::TriangleInequality { eigenvalue: to_f64(eigenvalue) });
    }
    let eigenvalue = SymmetricEigen::new(symmetric).eigenvalues.min();
    if eigenvalue < -tolerance {
        return fail(InertiaDefect::NotPositiveSemidefinite { eigenvalue: to_f64(eigenvalue) });
    }
    Ok(())
}

/// Checks every link's pseudo-inertia of `model` with [`check_pseudo_inertia`] (evaluated in
/// `f64`), links in the order of [`crate::Mechanism::LINKS`].
///
/// # Errors
/// The first [`Error::NonPhysicalInertia`], naming the link.
#[cfg(feature = "std")]
pub fn check_physical<M: crate::Mechanism<N>, const N: usize>(model: &M) -> Result<(), Error> {
    let mut inertias = std::vec![Matrix4::<f64>::zeros(); M::LINKS.len()];
    model.pseudo_inertias(&mut inertias);
    for (link, j) in M::LINKS.iter().zip(&inertias) {
        check_pseudo_inertia(link.name, j)?;
    }
    Ok(())
}
