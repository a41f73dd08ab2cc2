//! A numeric evaluator for symbolic expressions, used by tests to compare derived expressions
//! with independent computations.

use super::{Angle, Atom, AtomId, Mono, Poly, Sym};

/// Values for the atoms' leaves.
#[derive(Clone, Copy, Debug)]
pub struct Env<'a> {
    /// Parameter values, by field index.
    pub params: &'a [f64],
    /// Coordinates q.
    pub q: &'a [f64],
    /// Velocities q̇ (may be empty when no velocity occurs).
    pub qd: &'a [f64],
}

impl Sym {
    /// Evaluates `p` at `env`.
    pub fn eval(&self, p: &Poly, env: &Env<'_>) -> f64 {
        let mut cache = vec![None; self.atoms().len()];
        self.eval_poly(p, env, &mut cache)
    }

    /// Every polynomial of `ps` at one point, each shared intermediate evaluated once.
    pub fn eval_many<'p>(&self, ps: impl IntoIterator<Item = &'p Poly>, env: &Env<'_>) -> Vec<f64> {
        let mut cache = vec![None; self.atoms().len()];
        ps.into_iter().map(|p| self.eval_poly(p, env, &mut cache)).collect()
    }

    fn eval_poly(&self, p: &Poly, env: &Env<'_>, cache: &mut Vec<Option<f64>>) -> f64 {
        p.terms().iter().map(|(m, c)| c.to_f64() * self.eval_mono(m, env, cache)).sum()
    }

    fn eval_mono(&self, m: &Mono, env: &Env<'_>, cache: &mut Vec<Option<f64>>) -> f64 {
        m.iter().map(|&(a, e)| self.eval_atom(a, env, cache).powi(e)).product()
    }

    fn eval_atom(&self, a: AtomId, env: &Env<'_>, cache: &mut Vec<Option<f64>>) -> f64 {
        if let Some(v) = cache[a as usize] {
            return v;
        }
        let angle = |ang: &Angle, cache: &mut Vec<Option<f64>>| match ang {
            Angle::Coordinate { coord, coeff, scale } => {
                coeff.to_f64() * self.eval_mono(scale, env, cache) * env.q[*coord]
            }
            Angle::Constant(p) => self.eval_poly(p, env, cache),
        };
        let v = match &self.atom(a).atom {
            Atom::Param(i) => env.params[*i],
            Atom::Pi => core::f64::consts::PI,
            Atom::Coord(j) => env.q[*j],
            Atom::Vel(j) => env.qd[*j],
            Atom::Sin(ang) => angle(ang, cache).sin(),
            Atom::Cos(ang) => angle(ang, cache).cos(),
            Atom::Var(v) => {
                let def = self.vars()[*v as usize].def.clone();
                self.eval_poly(&def, env, cache)
            }
            Atom::Reciprocal(b) => 1.0 / self.eval_atom(*b, env, cache),
        };
        cache[a as usize] = Some(v);
        v
    }
}
