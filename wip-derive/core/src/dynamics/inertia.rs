//! The pseudo-inertia J_i = ∫ r rᵀ dm of each link (eq. 3.46).

use crate::dynamics::lower::LowerExpr;
use crate::model::Inertia;
use crate::sym::{Poly, Rational, Sym};

/// J_i in the link frame, row-major.
///
/// From mass m, centre of mass c and the inertia tensor I about the centre of mass (usual sign
/// convention, off-diagonals −∫xy dm), with Σ = ∫ p pᵀ dm about the link origin:
/// `Σ = m c cᵀ + tr(I)/2 · E − I`, `J = [Σ, m c; m cᵀ, m]`. On the diagonal this is the chapter's
/// `(−I_xx + I_yy + I_zz)/2` (plus the parallel-axis part m c cᵀ); off the diagonal the chapter
/// writes `I_xy` for the product of inertia `+∫xy dm`, which is `−I[0][1]` here.
pub fn pseudo_inertia(sym: &mut Sym, inertia: &Inertia) -> Option<[[Poly; 4]; 4]> {
    match inertia {
        Inertia::Pseudo(j) => {
            let mut out: [[Poly; 4]; 4] = Default::default();
            for (a, row) in j.iter().enumerate() {
                for (b, e) in row.iter().enumerate() {
                    out[a][b] = sym.lower_expr(e)?;
                }
            }
            Some(out)
        }
        Inertia::Rigid { mass, com, tensor } => {
            let m = sym.lower_expr(mass)?;
            let c = [sym.lower_expr(&com[0])?, sym.lower_expr(&com[1])?, sym.lower_expr(&com[2])?];
            let mut t: [[Poly; 3]; 3] = Default::default();
            for a in 0..3 {
                for b in 0..3 {
                    t[a][b] = sym.lower_expr(&tensor[a][b])?;
                }
            }
            let trace = {
                let s = sym.add(&t[0][0], &t[1][1]);
                let s = sym.add(&s, &t[2][2]);
                sym.scale(&s, Rational::new(1, 2)?)
            };
            let mc: Vec<Poly> = c.iter().map(|ci| sym.mul(&m, ci)).collect();
            let mut out: [[Poly; 4]; 4] = Default::default();
            for a in 0..3 {
                for b in 0..3 {
                    let mut s = sym.mul(&mc[a], &c[b]);
                    if a == b {
                        s = sym.add(&s, &trace);
                    }
                    out[a][b] = sym.sub(&s, &t[a][b]);
                }
                out[a][3] = mc[a].clone();
                out[3][a] = mc[a].clone();
            }
            out[3][3] = m;
            Some(out)
        }
    }
}
