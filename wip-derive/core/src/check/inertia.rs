//! Inertias: masses, centres of mass, tensors and pseudo-inertias lowered, and the literal ones
//! checked physical (non-negative mass, symmetric, triangle inequality, positive semidefinite).

use crate::attr::ast::{self, InertiaDecl, MatrixDecl, TensorDecl};
use crate::ctxt::{Ctxt, SpanRange};
use crate::model::{self, Inertia};
use crate::sym::rational::Rational;

use super::scope::Scope;

/// Lowers and checks a link's inertia.
pub(super) fn check_inertia(
    cx: &Ctxt,
    scope: &Scope,
    described: &str,
    decl: &InertiaDecl,
) -> Option<Inertia> {
    match decl {
        InertiaDecl::Rigid { mass, com, tensor } => {
            let mass_expr = scope.lower_constant(cx, mass);
            scope.check_constant(
                cx,
                mass,
                &format!("the mass of {described}"),
                CONSTANT_IN_LINK_FRAME,
            );
            if let Some(m) = &mass_expr {
                check_mass_sign(cx, described, mass, m);
            }
            let com_expr = match com {
                None => Some(zeros()),
                Some(com) => {
                    let lowered = com.each_ref().map(|e| {
                        let lowered = scope.lower_constant(cx, e);
                        let what = format!("the centre of mass of {described}");
                        scope.check_constant(cx, e, &what, CONSTANT_IN_LINK_FRAME);
                        lowered
                    });
                    let [x, y, z] = lowered;
                    Some([x?, y?, z?])
                }
            };
            let tensor_expr = match tensor {
                None => Some([zeros(), zeros(), zeros()]),
                Some(TensorDecl::Diag { entries, span }) => {
                    let what = format!("the inertia of {described}");
                    let d = lower_all(cx, scope, entries, &what)?;
                    let [a, b, c] = d;
                    let tensor = [
                        [a, model::Expr::zero(), model::Expr::zero()],
                        [model::Expr::zero(), b, model::Expr::zero()],
                        [model::Expr::zero(), model::Expr::zero(), c],
                    ];
                    let diagonal = [&entries[0], &entries[1], &entries[2]];
                    check_tensor_physical(cx, described, &tensor, diagonal, *span, true);
                    Some(tensor)
                }
                Some(TensorDecl::Full(matrix)) => {
                    let what = format!("the inertia of {described}");
                    let tensor = lower_matrix(cx, scope, matrix, &what)?;
                    if check_symmetric(
                        cx,
                        described,
                        "inertia tensor",
                        &tensor,
                        matrix,
                        inertia_entry_name,
                    ) {
                        let diagonal =
                            [&matrix.entries[0][0], &matrix.entries[1][1], &matrix.entries[2][2]];
                        check_tensor_physical(cx, described, &tensor, diagonal, matrix.span, false);
                    }
                    Some(tensor)
                }
            };
            Some(Inertia::Rigid { mass: mass_expr?, com: com_expr?, tensor: tensor_expr? })
        }
        InertiaDecl::Pseudo(matrix) => {
            let what = format!("the pseudo-inertia of {described}");
            let j = lower_matrix(cx, scope, matrix, &what)?;
            if check_symmetric(cx, described, "pseudo-inertia", &j, matrix, pseudo_entry_name) {
                check_pseudo_inertia_psd(cx, described, &j, matrix.span);
            }
            Some(Inertia::Pseudo(j))
        }
    }
}

const CONSTANT_IN_LINK_FRAME: &str =
    "mass, centre of mass and inertia are constants of the link frame";

pub(super) fn zeros() -> [model::Expr; 3] {
    [model::Expr::zero(), model::Expr::zero(), model::Expr::zero()]
}

/// Lowers `N` entries that must not depend on the coordinates; reports every failure.
pub(super) fn lower_all<const N: usize>(
    cx: &Ctxt,
    scope: &Scope,
    entries: &[ast::Expr; N],
    what: &str,
) -> Option<[model::Expr; N]> {
    let lowered: Vec<Option<model::Expr>> = entries
        .iter()
        .map(|e| {
            let lowered = scope.lower_constant(cx, e);
            scope.check_constant(cx, e, what, CONSTANT_IN_LINK_FRAME);
            lowered
        })
        .collect();
    lowered.into_iter().collect::<Option<Vec<_>>>()?.try_into().ok()
}

pub(super) fn lower_matrix<const N: usize>(
    cx: &Ctxt,
    scope: &Scope,
    matrix: &MatrixDecl<N>,
    what: &str,
) -> Option<[[model::Expr; N]; N]> {
    let rows: Vec<Option<[model::Expr; N]>> =
        matrix.entries.iter().map(|row| lower_all(cx, scope, row, what)).collect();
    rows.into_iter().collect::<Option<Vec<_>>>()?.try_into().ok()
}

/// A literal mass must not be negative.
///
/// Negative mass makes the mass matrix indefinite, so the forward dynamics would be meaningless;
/// only constant masses can be checked here, the runtime checks the parameter values.
pub(super) fn check_mass_sign(cx: &Ctxt, described: &str, written: &ast::Expr, mass: &model::Expr) {
    if mass.as_constant().is_some_and(Rational::is_negative) {
        cx.error_spanned_by(
            written.span,
            format!(
                "{described} has negative mass `{written}`: a mass must be ≥ 0 (`mass = 0` for a massless frame)"
            ),
        );
    }
}

/// `I_xy` for row 0, column 1.
pub(super) fn inertia_entry_name(i: usize, j: usize) -> String {
    const AXES: [char; 3] = ['x', 'y', 'z'];
    format!("I_{}{} (row {}, column {})", AXES[i], AXES[j], i + 1, j + 1)
}

pub(super) fn pseudo_entry_name(i: usize, j: usize) -> String {
    format!("row {}, column {}", i + 1, j + 1)
}

/// A full inertia tensor or a pseudo-inertia must be symmetric, entry by entry as written.
///
/// Both are symmetric by definition; an asymmetric one is a typo (usually a sign), and using
/// either triangle silently would hide it. The comparison is structural (`y * m` is not `m * y`),
/// so the message asks for the same expression in both places. Returns `true` if symmetric.
pub(super) fn check_symmetric<const N: usize>(
    cx: &Ctxt,
    described: &str,
    what: &str,
    lowered: &[[model::Expr; N]; N],
    written: &MatrixDecl<N>,
    entry_name: fn(usize, usize) -> String,
) -> bool {
    let mut symmetric = true;
    for (i, row) in lowered.iter().enumerate() {
        for (j, entry) in row.iter().enumerate().skip(i + 1) {
            if *entry != lowered[j][i] {
                symmetric = false;
                cx.error_spanned_by(
                    written.entries[j][i].span,
                    format!(
                        "{what} of {described} is not symmetric: {} is `{}` but {} is `{}`; write the \
                         same expression in both",
                        entry_name(i, j),
                        written.entries[i][j],
                        entry_name(j, i),
                        written.entries[j][i],
                    ),
                );
            }
        }
    }
    symmetric
}

/// A literal inertia tensor must be one that a rigid body can have.
///
/// The moments of inertia on the diagonal must not be negative, and the whole tensor must make
/// `Σ = tr(I)/2·E − I = ∫ r rᵀ dm` positive semidefinite (chapter eq. 3.46: Σ is the upper-left
/// block of the pseudo-inertia). For a diagonal tensor that is the triangle inequality between
/// the moments. Only tensors whose entries are all numbers are checked (the runtime checks
/// parameter values); a violation would make the mass matrix indefinite for some motion.
pub(super) fn check_tensor_physical(
    cx: &Ctxt,
    described: &str,
    tensor: &[[model::Expr; 3]; 3],
    diagonal: [&ast::Expr; 3],
    span: SpanRange,
    is_diag: bool,
) {
    const NAMES: [&str; 3] = ["I_xx", "I_yy", "I_zz"];
    let mut negative = false;
    for (k, written) in diagonal.iter().enumerate() {
        if tensor[k][k].as_constant().is_some_and(Rational::is_negative) {
            negative = true;
            cx.error_spanned_by(
                written.span,
                format!(
                    "moment of inertia {} of {described} is negative (`{written}`): moments of inertia must be ≥ 0",
                    NAMES[k]
                ),
            );
        }
    }
    if negative {
        return;
    }
    let Some(values) = constant_matrix(tensor) else { return };
    let what = if is_diag {
        format!("inertia `diag({}, {}, {})`", diagonal[0], diagonal[1], diagonal[2])
    } else {
        "inertia tensor".to_owned()
    };
    let Some(sigma) = sigma_of(&values) else {
        cx.error_spanned_by(span, too_large(&what, described));
        return;
    };
    match first_negative_principal_minor(&sigma) {
        Err(()) => cx.error_spanned_by(span, too_large(&what, described)),
        Ok(None) => {}
        Ok(Some((rows, _))) if rows.len() == 1 => {
            let k = rows[0];
            let (a, b) = ((k + 1) % 3, (k + 2) % 3);
            let (a, b) = (a.min(b), a.max(b));
            cx.error_spanned_by(
                span,
                format!(
                    "{what} of {described} violates the triangle inequality: {} ≤ {} + {} must hold \
                     (here {} > {} + {})",
                    NAMES[k], NAMES[a], NAMES[b], values[k][k], values[a][a], values[b][b]
                ),
            );
        }
        Ok(Some((rows, minor))) => cx.error_spanned_by(
            span,
            format!(
                "{what} of {described} is not physically possible: its products of inertia are too \
                 large for its moments (`tr(I)/2·E − I` must be positive semidefinite, but its \
                 principal minor of rows {} is {minor})",
                quoted_rows(&rows)
            ),
        ),
    }
}

/// A literal pseudo-inertia must be positive semidefinite.
///
/// `J = ∫ [r; 1][r; 1]ᵀ dm` (chapter eq. 3.46) is positive semidefinite for every rigid body;
/// the kinetic energy `½ tr(Ṫ J Ṫᵀ)` would otherwise be negative for some motion. Checked when
/// all entries are numbers, through all principal minors, exactly.
pub(super) fn check_pseudo_inertia_psd(
    cx: &Ctxt,
    described: &str,
    j: &[[model::Expr; 4]; 4],
    span: SpanRange,
) {
    let Some(values) = constant_matrix(j) else { return };
    match first_negative_principal_minor(&values) {
        Err(()) => cx.error_spanned_by(span, too_large("pseudo-inertia", described)),
        Ok(None) => {}
        Ok(Some((rows, minor))) => cx.error_spanned_by(
            span,
            format!(
                "pseudo-inertia of {described} is not positive semidefinite, so no rigid body has it: \
                 its principal minor of rows {} is {minor}, and every principal minor must be ≥ 0",
                quoted_rows(&rows)
            ),
        ),
    }
}

pub(super) fn too_large(what: &str, described: &str) -> String {
    format!("{what} of {described} has numbers too large to check exactly: use smaller units")
}

pub(super) fn quoted_rows(rows: &[usize]) -> String {
    let rows: Vec<String> = rows.iter().map(|r| (r + 1).to_string()).collect();
    match rows.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} and {last}", rest.join(", ")),
        _ => rows.join(""),
    }
}

pub(super) fn constant_matrix<const N: usize>(
    m: &[[model::Expr; N]; N],
) -> Option<Vec<Vec<Rational>>> {
    m.iter().map(|row| row.iter().map(model::Expr::as_constant).collect()).collect()
}

/// `tr(I)/2·E − I`.
pub(super) fn sigma_of(values: &[Vec<Rational>]) -> Option<Vec<Vec<Rational>>> {
    let trace = values[0][0].checked_add(values[1][1])?.checked_add(values[2][2])?;
    let half = trace.checked_div(Rational::int(2))?;
    let mut sigma = Vec::with_capacity(3);
    for (i, row) in values.iter().enumerate() {
        let mut out = Vec::with_capacity(3);
        for (j, &v) in row.iter().enumerate() {
            let diagonal = if i == j { half } else { Rational::ZERO };
            out.push(diagonal.checked_sub(v)?);
        }
        sigma.push(out);
    }
    Some(sigma)
}

/// The first principal minor (by size, then rows) that is negative, with its rows;
/// `Err` on arithmetic overflow. A symmetric matrix is positive semidefinite exactly when none is.
#[allow(clippy::type_complexity)] // (rows, value) of the failing minor, or overflow
pub(super) fn first_negative_principal_minor(
    m: &[Vec<Rational>],
) -> Result<Option<(Vec<usize>, Rational)>, ()> {
    let n = m.len();
    for size in 1..=n {
        for mask in 1u32..(1 << n) {
            if mask.count_ones() as usize != size {
                continue;
            }
            let rows: Vec<usize> = (0..n).filter(|i| mask & (1 << i) != 0).collect();
            let sub: Vec<Vec<Rational>> =
                rows.iter().map(|&i| rows.iter().map(|&j| m[i][j]).collect()).collect();
            let det = determinant(&sub).ok_or(())?;
            if det.is_negative() {
                return Ok(Some((rows, det)));
            }
        }
    }
    Ok(None)
}

/// Laplace expansion along the first row; fine for the 4×4 matrices here.
pub(super) fn determinant(m: &[Vec<Rational>]) -> Option<Rational> {
    match m.len() {
        0 => Some(Rational::ONE),
        1 => Some(m[0][0]),
        n => {
            let mut det = Rational::ZERO;
            for col in 0..n {
                if m[0][col].is_zero() {
                    continue;
                }
                let minor: Vec<Vec<Rational>> = m[1..]
                    .iter()
                    .map(|row| {
                        row.iter().enumerate().filter(|&(j, _)| j != col).map(|(_, &v)| v).collect()
                    })
                    .collect();
                let term = m[0][col].checked_mul(determinant(&minor)?)?;
                det = if col % 2 == 0 { det.checked_add(term)? } else { det.checked_sub(term)? };
            }
            Some(det)
        }
    }
}
