//! Lowering the checked model's expressions into the symbolic engine's polynomials.
//!
//! It lives here, above both, so that `sym` knows nothing of the model: the engine's algebra is
//! the lowest layer and imports nothing above it.

use crate::model::Expr;
use crate::sym::{Poly, Sym};

/// A checked model expression as a polynomial of the engine.
pub trait LowerExpr {
    /// Converts a checked expression. Returns `None` only if an invariant that `check`
    /// establishes is broken (a division by a sum or by a coordinate).
    fn lower_expr(&mut self, e: &Expr) -> Option<Poly>;
}

impl LowerExpr for Sym {
    fn lower_expr(&mut self, e: &Expr) -> Option<Poly> {
        Some(match e {
            Expr::Number(r) => Poly::constant(*r),
            Expr::Parameter(i) => self.param(*i),
            Expr::Coordinate(j) => self.coord(*j),
            Expr::Pi => self.pi(),
            Expr::Neg(a) => {
                let a = self.lower_expr(a)?;
                self.neg(&a)
            }
            Expr::Add(a, b) => {
                let (a, b) = (self.lower_expr(a)?, self.lower_expr(b)?);
                self.add(&a, &b)
            }
            Expr::Sub(a, b) => {
                let (a, b) = (self.lower_expr(a)?, self.lower_expr(b)?);
                self.sub(&a, &b)
            }
            Expr::Mul(a, b) => {
                let (a, b) = (self.lower_expr(a)?, self.lower_expr(b)?);
                self.mul(&a, &b)
            }
            Expr::Div(a, b) => {
                let a = self.lower_expr(a)?;
                let b = self.lower_expr(b)?;
                let inv = self.recip(&b)?;
                self.mul(&a, &inv)
            }
            Expr::Velocity(j) => self.vel(*j),
            Expr::Sin(a) => {
                let a = self.lower_expr(a)?;
                self.sin_cos(&a)?.0
            }
            Expr::Cos(a) => {
                let a = self.lower_expr(a)?;
                self.sin_cos(&a)?.1
            }
            Expr::Pow(a, n) => {
                let a = self.lower_expr(a)?;
                if *n >= 0 {
                    self.pow(&a, n.unsigned_abs())
                } else {
                    let inv = self.recip(&a)?;
                    self.pow(&inv, n.unsigned_abs())
                }
            }
        })
    }
}
