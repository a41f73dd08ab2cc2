//! The reduced dynamics by substituting S(q) into the expanded closed forms: M̄ = SᵀMS,
//! C̄ = Sᵀ(MṠ + CS) with q̇ = Sν, C̄ν and Ḡ = SᵀG.

use super::{mat_mul, substitute_velocities, transpose, ReducedDynamics};
use crate::sym::{Poly, Sym};

/// M̄, C̄, C̄ν and Ḡ from the expanded M and C, with q̇ = S ν (ν_κ the velocity atoms n + κ).
pub(super) fn reduce(
    sym: &mut Sym,
    null_space: &[Vec<Poly>],
    null_space_rate: &[Vec<Poly>],
    m: &[Vec<Poly>],
    c_matrix: &[Vec<Poly>],
    g: &[Poly],
) -> ReducedDynamics {
    let n = null_space.len();
    let k = null_space.first().map_or(0, Vec::len);
    let nu: Vec<Poly> = (0..k).map(|kappa| sym.vel(n + kappa)).collect();
    let qd_of_nu: Vec<Poly> = (0..n)
        .map(|i| {
            let mut acc = Poly::zero();
            for kappa in 0..k {
                let t = sym.mul(&null_space[i][kappa], &nu[kappa]);
                acc = sym.add(&acc, &t);
            }
            acc
        })
        .collect();
    let st = transpose(null_space);
    let ms = mat_mul(sym, m, null_space);
    let reduced_mass_matrix = mat_mul(sym, &st, &ms);
    let sdot: Vec<Vec<Poly>> = null_space_rate
        .iter()
        .map(|r| r.iter().map(|p| substitute_velocities(sym, p, n, &qd_of_nu)).collect())
        .collect();
    let c_sub: Vec<Vec<Poly>> = c_matrix
        .iter()
        .map(|r| r.iter().map(|p| substitute_velocities(sym, p, n, &qd_of_nu)).collect())
        .collect();
    let msdot = mat_mul(sym, m, &sdot);
    let cs = mat_mul(sym, &c_sub, null_space);
    let inner: Vec<Vec<Poly>> = msdot
        .iter()
        .zip(&cs)
        .map(|(a, b)| a.iter().zip(b).map(|(x, y)| sym.add(x, y)).collect())
        .collect();
    let reduced_coriolis_matrix = mat_mul(sym, &st, &inner);
    let nu_col: Vec<Vec<Poly>> = nu.iter().map(|p| vec![p.clone()]).collect();
    let reduced_coriolis_vector: Vec<Poly> = mat_mul(sym, &reduced_coriolis_matrix, &nu_col)
        .into_iter()
        .map(|mut r| r.remove(0))
        .collect();
    let g_col: Vec<Vec<Poly>> = g.iter().map(|p| vec![p.clone()]).collect();
    let reduced_gravity: Vec<Poly> =
        mat_mul(sym, &st, &g_col).into_iter().map(|mut r| r.remove(0)).collect();
    ReducedDynamics {
        mass_matrix: reduced_mass_matrix,
        coriolis_matrix: reduced_coriolis_matrix,
        coriolis_vector: reduced_coriolis_vector,
        gravity: reduced_gravity,
    }
}
