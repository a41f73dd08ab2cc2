//! The inertia matrix, `m_jk = Σ_i trace(∂T_i/∂q_j J_i ∂T_i/∂q_kᵀ)` (eq. 3.48).

use super::kinematics::Kinematics;
use crate::sym::{Poly, Sym};

/// `D = [ω̂ v; 0 0]` from a twist `[ω; v]`.
fn twist_matrix(sym: &mut Sym, t: &[Poly; 6]) -> [[Poly; 4]; 4] {
    let mut d: [[Poly; 4]; 4] = Default::default();
    d[0][1] = sym.neg(&t[2]);
    d[0][2] = t[1].clone();
    d[1][0] = t[2].clone();
    d[1][2] = sym.neg(&t[0]);
    d[2][0] = sym.neg(&t[1]);
    d[2][1] = t[0].clone();
    for k in 0..3 {
        d[k][3] = t[3 + k].clone();
    }
    d
}

/// M(q), full n×n. With `∂T_i/∂q_j = T_i D_ij`, each term is `trace(D_ij J_i D_ikᵀ)` (the rigid
/// `T_i` drops out of the trace); each symmetric entry is computed once.
pub fn mass_matrix(
    sym: &mut Sym,
    kin: &Kinematics,
    j_links: &[[[Poly; 4]; 4]],
    n: usize,
) -> Vec<Vec<Poly>> {
    let mut m = vec![vec![Poly::zero(); n]; n];
    for (i, jl) in j_links.iter().enumerate() {
        if jl.iter().all(|row| row.iter().all(Poly::is_zero)) {
            continue;
        }
        let (deps, _) = {
            let mut d = 0u64;
            for (e, _) in &kin.twists[i] {
                d |= sym.deps_of(&kin.elementaries[*e].argument).0;
            }
            (d, ())
        };
        let mut d_mats = Vec::with_capacity(n);
        let mut dj_mats = Vec::with_capacity(n);
        for j in 0..n {
            if deps & (1u64 << j) == 0 {
                d_mats.push(None);
                dj_mats.push(None);
                continue;
            }
            let col = kin.jacobian_column(sym, i, j);
            let d = twist_matrix(sym, &col);
            // D J, only the top three rows are non-zero.
            let mut dj: [[Poly; 4]; 3] = Default::default();
            for a in 0..3 {
                for b in 0..4 {
                    let mut s = Poly::zero();
                    for c in 0..4 {
                        if d[a][c].is_zero() || jl[c][b].is_zero() {
                            continue;
                        }
                        let t = sym.mul(&d[a][c], &jl[c][b]);
                        s = sym.add(&s, &t);
                    }
                    dj[a][b] = s;
                }
            }
            d_mats.push(Some(d));
            dj_mats.push(Some(dj));
        }
        for j in 0..n {
            let Some(dj) = &dj_mats[j] else { continue };
            for k in j..n {
                let Some(dk) = &d_mats[k] else { continue };
                // trace(X D_kᵀ) = Σ_ab X_ab (D_k)_ab
                let mut s = Poly::zero();
                for a in 0..3 {
                    for b in 0..4 {
                        if dj[a][b].is_zero() || dk[a][b].is_zero() {
                            continue;
                        }
                        let t = sym.mul(&dj[a][b], &dk[a][b]);
                        s = sym.add(&s, &t);
                    }
                }
                m[j][k] = sym.add(&m[j][k], &s);
            }
        }
    }
    for j in 0..n {
        for k in 0..j {
            m[j][k] = m[k][j].clone();
        }
    }
    m
}
