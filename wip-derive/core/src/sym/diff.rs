//! Differentiation with respect to a coordinate.
//!
//! `∂/∂q_j` is applied term by term with the product rule; atoms differentiate as
//! `∂q_j/∂q_j = 1`, `∂ sin(k q_j)/∂q_j = k cos(k q_j)`, `∂ cos(k q_j)/∂q_j = −k sin(k q_j)`, and an
//! intermediate by the chain rule into a new intermediate (memoised, so each `∂v/∂q_j` is built
//! once). Velocities and parameters are constants here.

use super::{Angle, Atom, AtomId, Poly, Rational, Sym};

impl Sym {
    /// `∂p/∂q_j`.
    pub fn diff(&mut self, p: &Poly, j: usize) -> Poly {
        let bit = 1u64 << j;
        let mut acc = Poly::zero();
        for (m, c) in p.terms().to_vec() {
            for (pos, &(a, e)) in m.iter().enumerate() {
                if self.atom(a).coord_deps & bit == 0 {
                    continue;
                }
                let da = self.diff_atom(a, j);
                if da.is_zero() {
                    continue;
                }
                // c · e · a^(e−1) · (other factors) · ∂a
                let mut rest = m.clone();
                if e == 1 {
                    rest.remove(pos);
                } else {
                    rest[pos].1 = e - 1;
                }
                let k = c.checked_mul(Rational::int(e as i128));
                let k = self.checked(k);
                let term = self.mul_term(&da, &rest, k);
                acc = self.add(&acc, &term);
            }
        }
        acc
    }

    fn checked(&mut self, r: Option<Rational>) -> Rational {
        match r {
            Some(r) => r,
            None => {
                self.mark_overflow();
                Rational::ZERO
            }
        }
    }

    /// `∂a/∂q_j` for one atom.
    pub fn diff_atom(&mut self, a: AtomId, j: usize) -> Poly {
        if self.atom(a).coord_deps & (1u64 << j) == 0 {
            return Poly::zero();
        }
        match self.atom(a).atom.clone() {
            Atom::Coord(_) => Poly::one(),
            Atom::Sin(Angle::Coordinate { coeff, scale, .. }) => {
                let partner = self.atom(a).partner.expect("sin has a cos partner");
                let cos = self.atom_poly(partner);
                self.mul_term(&cos, &scale, coeff)
            }
            Atom::Cos(Angle::Coordinate { coeff, scale, .. }) => {
                let partner = self.atom(a).partner.expect("cos has a sin partner");
                let sin = self.atom_poly(partner);
                let k = coeff.checked_neg();
                let k = self.checked(k);
                self.mul_term(&sin, &scale, k)
            }
            Atom::Var(_) => {
                if let Some(d) = self.memo_derivative(a, j) {
                    return d;
                }
                let def = self.var_def(a).cloned().unwrap_or_default();
                let d = self.diff(&def, j);
                let d = self.share(d);
                self.remember_derivative(a, j, d.clone());
                d
            }
            Atom::Reciprocal(b) => {
                if let Some(d) = self.memo_derivative(a, j) {
                    return d;
                }
                // ∂(1/b) = −(1/b)² ∂b
                let db = self.diff_atom(b, j);
                let r = self.atom_poly(a);
                let r2 = self.mul(&r, &r);
                let d = self.mul(&r2, &db);
                let d = self.neg(&d);
                let d = self.share(d);
                self.remember_derivative(a, j, d.clone());
                d
            }
            Atom::Param(_)
            | Atom::Pi
            | Atom::Vel(_)
            | Atom::Sin(Angle::Constant(_))
            | Atom::Cos(Angle::Constant(_)) => Poly::zero(),
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::sym::{Poly, Rational, Sym};

    /// Table of `d/dq0` results, written as the polynomials they must equal.
    #[test]
    fn derivative_table() {
        let mut s = Sym::new();
        let q = s.coord(0);
        let r = s.param(0);
        let (sn, cs) = s.sin_cos(&q).unwrap();
        // d(sin q)/dq ⇒ cos q
        assert_eq!(s.diff(&sn, 0), cs);
        // d(cos q)/dq ⇒ −sin q
        let neg_sn = s.neg(&sn);
        assert_eq!(s.diff(&cs, 0), neg_sn);
        // d(q³)/dq ⇒ 3 q²
        let q2 = s.mul(&q, &q);
        let q3 = s.mul(&q2, &q);
        let three_q2 = s.scale(&q2, Rational::int(3));
        assert_eq!(s.diff(&q3, 0), three_q2);
        // d(sin(q / r))/dq ⇒ cos(q / r) / r
        let inv_r = s.recip(&r).unwrap();
        let q_over_r = s.mul(&q, &inv_r);
        let (s_r, c_r) = s.sin_cos(&q_over_r).unwrap();
        let want = s.mul(&c_r, &inv_r);
        assert_eq!(s.diff(&s_r, 0), want);
        // d(sin q cos q)/dq ⇒ cos² − sin² = 1 − 2 sin²
        let sc = s.mul(&sn, &cs);
        let s2 = s.mul(&sn, &sn);
        let two_s2 = s.scale(&s2, Rational::int(2));
        let want = s.sub(&Poly::one(), &two_s2);
        assert_eq!(s.diff(&sc, 0), want);
        // d(r)/dq ⇒ 0 and d(q1)/dq0 ⇒ 0
        assert!(s.diff(&r, 0).is_zero());
        let q1 = s.coord(1);
        assert!(s.diff(&q1, 0).is_zero());
    }

    #[test]
    fn chain_rule_through_intermediates() {
        let mut s = Sym::with_limits(crate::sym::Limits { inline: 1, term_cap: usize::MAX });
        let q = s.coord(0);
        let a = s.param(0);
        let (sn, cs) = s.sin_cos(&q).unwrap();
        let sum = s.add(&sn, &cs);
        let sum = s.add(&sum, &a);
        let v = s.share(sum.clone());
        assert_eq!(s.vars().len(), 1);
        let v2 = s.mul(&v, &v);
        let dv2 = s.diff(&v2, 0);
        // Compare numerically with the expanded derivative 2 (sin + cos + a)(cos − sin).
        let expanded = s.mul(&sum, &sum);
        let dexp = s.diff(&expanded, 0);
        for &(qv, av) in &[(0.3, 1.5), (-1.2, 0.7), (2.5, -0.4)] {
            let env = crate::sym::eval::Env { params: &[av], q: &[qv], qd: &[] };
            let x = s.eval(&dv2, &env);
            let y = s.eval(&dexp, &env);
            assert!((x - y).abs() < 1e-12, "{x} vs {y}");
        }
    }
}
