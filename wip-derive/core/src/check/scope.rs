//! Names and expressions: what a name refers to, lowering to the model's expressions, divisors
//! and the affine-angle rule.

use std::collections::btree_map::BTreeMap;

use syn::Ident;

use crate::attr::ast::Func;
use crate::attr::ast::{self, BinOp, ExprKind};
use crate::ctxt::{did_you_mean, quoted_list, Ctxt};
use crate::model::{self};

/// What a name in an expression refers to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Name {
    Parameter(usize),
    Coordinate(usize),
    Pi,
}

/// The names expressions may use.
pub(super) struct Scope {
    pub(super) names: BTreeMap<String, Name>,
    /// Every name, for suggestions: parameters, then coordinates, then `pi`.
    pub(super) all: Vec<String>,
    /// `false` when `coordinates(...)` is missing or malformed: then an unknown name is most
    /// likely a coordinate, and reporting each use would only repeat that error.
    pub(super) report_unknown: bool,
}

/// What an expression being lowered stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Value {
    /// A frame's argument, a constraint row: coordinates may appear.
    MayDependOnState,
    /// A mass, centre of mass, inertia, gravity, a radius, an input's direction or point: an
    /// unknown name there can only be a missing field, never a coordinate, and the message must
    /// not offer one.
    Constant,
}

impl Scope {
    pub(super) fn resolve(&self, ident: &Ident) -> Option<Name> {
        self.names.get(&ident.to_string()).copied()
    }

    /// Resolves names and checks divisors; reports every unknown name and every bad divisor.
    pub(super) fn lower(&self, cx: &Ctxt, e: &ast::Expr) -> Option<model::Expr> {
        self.lower_as(cx, e, Value::MayDependOnState)
    }

    pub(super) fn lower_as(&self, cx: &Ctxt, e: &ast::Expr, value: Value) -> Option<model::Expr> {
        use model::Expr as M;
        let boxed = |e: &ast::Expr| self.lower_as(cx, e, value).map(Box::new);
        match &e.kind {
            ExprKind::Number(value, _) => Some(M::Number(*value)),
            ExprKind::Ident(ident) => match self.resolve(ident) {
                Some(Name::Parameter(i)) => Some(M::Parameter(i)),
                Some(Name::Coordinate(j)) => Some(M::Coordinate(j)),
                Some(Name::Pi) => Some(M::Pi),
                None => {
                    if self.report_unknown {
                        self.report_unknown(cx, ident, value);
                    }
                    None
                }
            },
            ExprKind::Paren(a) => self.lower_as(cx, a, value),
            ExprKind::Neg(a) => Some(M::Neg(boxed(a)?)),
            ExprKind::Binary(op, a, b) => {
                let (la, lb) = (boxed(a), boxed(b));
                if *op == BinOp::Div {
                    self.check_divisor(cx, b, &format!("cannot divide by `{b}`"), "a divisor");
                }
                let (la, lb) = (la?, lb?);
                Some(match op {
                    BinOp::Add => M::Add(la, lb),
                    BinOp::Sub => M::Sub(la, lb),
                    BinOp::Mul => M::Mul(la, lb),
                    BinOp::Div => M::Div(la, lb),
                })
            }
            ExprKind::Pow(a, n) => {
                let la = boxed(a);
                if *n < 0 {
                    let what = format!("cannot raise `{a}` to the negative power {n}");
                    self.check_divisor(cx, a, &what, "the base of a negative power");
                }
                Some(M::Pow(la?, *n))
            }
            ExprKind::Func(Func::Sin, a) => Some(M::Sin(boxed(a)?)),
            ExprKind::Func(Func::Cos, a) => Some(M::Cos(boxed(a)?)),
            ExprKind::Func(Func::Dot, a) => match &a.unparen().kind {
                ExprKind::Ident(ident) => match self.resolve(ident) {
                    Some(Name::Coordinate(j)) => Some(M::Velocity(j)),
                    _ => {
                        cx.error_spanned_by(
                            a.span,
                            format!("`dot({a})` needs a coordinate: `dot(q)` is the rate of coordinate `q`"),
                        );
                        None
                    }
                },
                _ => {
                    cx.error_spanned_by(
                        a.span,
                        format!("`dot({a})` needs a coordinate name, like `dot(theta)`"),
                    );
                    None
                }
            },
            ExprKind::Invalid(_, parts) => {
                for part in parts {
                    self.lower_as(cx, part, value);
                }
                None
            }
        }
    }

    /// [`Scope::lower`] for a value that must not depend on the state (see `constant`).
    pub(super) fn lower_constant(&self, cx: &Ctxt, e: &ast::Expr) -> Option<model::Expr> {
        self.lower_as(cx, e, Value::Constant)
    }

    /// An unknown name: the closest known names if any, and always how to declare it, as a
    /// field or (where the state may appear) as a coordinate.
    pub(super) fn report_unknown(&self, cx: &Ctxt, ident: &Ident, value: Value) {
        let constant = value == Value::Constant;
        let known: Vec<&str> = self
            .all
            .iter()
            .map(String::as_str)
            .filter(|n| !constant || !matches!(self.names.get(*n), Some(Name::Coordinate(_))))
            .collect();
        let close = did_you_mean(&ident.to_string(), known.iter().copied());
        let message = match (constant, close) {
            (true, Some(suggestion)) => format!(
                "unknown parameter `{ident}`{suggestion} Otherwise add a field `{ident}: f64` to \
                 the struct (this value is a constant, so it cannot be a coordinate)"
            ),
            (true, None) => format!(
                "unknown parameter `{ident}`: add a field `{ident}: f64` to the struct (this value \
                 is a constant, so it cannot be a coordinate), or use one of {}",
                quoted_list(&known, "or")
            ),
            (false, Some(suggestion)) => format!(
                "unknown parameter or coordinate `{ident}`{suggestion} Otherwise declare it: add \
                 `{ident}` to `coordinates(...)` if it is a generalized coordinate, or a field \
                 `{ident}: f64` if it is a parameter"
            ),
            (false, None) => format!(
                "unknown parameter or coordinate `{ident}`: declare it (add `{ident}` to \
                 `coordinates(...)` if it is a generalized coordinate, or a field `{ident}: f64` if \
                 it is a parameter) or use one of {}",
                quoted_list(&known, "or")
            ),
        };
        cx.error_spanned_by(ident, message);
    }

    /// The right-hand side of `/` and the base of a negative `powi` must be a monomial: a
    /// product or quotient of numbers, parameters, `pi` and their integer powers, and not
    /// literally zero.
    ///
    /// The symbolic engine keeps expressions as polynomials in the coordinates with coefficients
    /// that are rational functions of monomials; dividing by a sum or by anything that depends on
    /// the state would leave that form (and could divide by zero at run time), and a literal zero
    /// is certainly a mistake. A sum of parameters can always become a parameter of its own.
    pub(super) fn check_divisor(&self, cx: &Ctxt, divisor: &ast::Expr, what: &str, role: &str) {
        let Some(fault) = self.divisor_fault(divisor) else { return };
        let rule = format!("{role} must be a product of numbers, parameters and `pi`");
        let message = match fault {
            DivisorFault::Sum(sum) if std::ptr::eq(sum, divisor.unparen()) => format!(
                "{what}, a sum: {rule}; add a parameter field for `{sum}` and use it instead"
            ),
            DivisorFault::Sum(sum) => format!(
                "{what}, which contains the sum `{sum}`: {rule}; add a parameter field for `{sum}` \
                 and use it instead"
            ),
            DivisorFault::Coordinate(c) => {
                format!("{what}, which depends on the coordinate `{c}`: {rule}")
            }
            DivisorFault::Zero => format!("{what}, which is zero"),
        };
        cx.error_spanned_by(divisor.span, message);
    }

    /// Why `e` cannot be a divisor, looking through everything except the divisors of nested
    /// quotients and the bases of nested negative powers (those get their own check).
    pub(super) fn divisor_fault<'e>(&self, e: &'e ast::Expr) -> Option<DivisorFault<'e>> {
        match &e.kind {
            ExprKind::Number(value, _) => value.is_zero().then_some(DivisorFault::Zero),
            ExprKind::Ident(ident) => match self.resolve(ident) {
                Some(Name::Coordinate(_)) => Some(DivisorFault::Coordinate(ident)),
                _ => None,
            },
            ExprKind::Paren(a) | ExprKind::Neg(a) => self.divisor_fault(a),
            ExprKind::Binary(BinOp::Add | BinOp::Sub, ..) => Some(DivisorFault::Sum(e)),
            ExprKind::Binary(BinOp::Mul, a, b) => {
                self.divisor_fault(a).or_else(|| self.divisor_fault(b))
            }
            ExprKind::Binary(BinOp::Div, a, _) => self.divisor_fault(a),
            ExprKind::Pow(a, n) if *n > 0 => self.divisor_fault(a),
            ExprKind::Pow(..) | ExprKind::Invalid(..) => None,
            ExprKind::Func(..) => Some(DivisorFault::Sum(e)),
        }
    }

    /// A rotation's angle must be affine in the coordinates: degree at most 1, like
    /// `x / r + alpha`.
    ///
    /// With `θ = a·q + b`, `∂θ/∂q` is constant, so the derivatives of `sin θ` and `cos θ` are
    /// again `sin θ` and `cos θ` times constants: the trigonometric terms of M, C and G stay a
    /// closed family the symbolic engine simplifies exactly (`sin² + cos² = 1`). Translations
    /// carry no trigonometry and may be any polynomial.
    pub(super) fn check_rotation_affine(&self, cx: &Ctxt, transform: &Ident, angle: &ast::Expr) {
        if let Some(term) = self.nonlinear_term(angle) {
            cx.error_spanned_by(
                term.span,
                format!(
                    "the angle of `{transform}` must be affine in the coordinates, like `x / r + alpha`, \
                     but `{term}` has degree {} in them: a rotation angle may only add coordinates \
                     multiplied by constants",
                    self.degree(term)
                ),
            );
        }
    }

    /// The degree in the coordinates. Divisors and negative-power bases count 0: they may not
    /// contain coordinates, which `check_divisor` reports.
    pub(super) fn degree(&self, e: &ast::Expr) -> u32 {
        match &e.kind {
            ExprKind::Number(..) | ExprKind::Invalid(..) => 0,
            ExprKind::Func(Func::Dot, _) => 1,
            ExprKind::Func(..) => 2,
            ExprKind::Ident(ident) => {
                u32::from(matches!(self.resolve(ident), Some(Name::Coordinate(_))))
            }
            ExprKind::Paren(a) | ExprKind::Neg(a) | ExprKind::Binary(BinOp::Div, a, _) => {
                self.degree(a)
            }
            ExprKind::Binary(BinOp::Add | BinOp::Sub, a, b) => self.degree(a).max(self.degree(b)),
            ExprKind::Binary(BinOp::Mul, a, b) => self.degree(a).saturating_add(self.degree(b)),
            ExprKind::Pow(a, n) => self.degree(a).saturating_mul(u32::try_from(*n).unwrap_or(0)),
        }
    }

    /// The smallest sub-expression of degree ≥ 2 in the coordinates.
    pub(super) fn nonlinear_term<'e>(&self, e: &'e ast::Expr) -> Option<&'e ast::Expr> {
        match &e.kind {
            ExprKind::Number(..) | ExprKind::Ident(_) | ExprKind::Invalid(..) => None,
            ExprKind::Func(..) => Some(e),
            ExprKind::Paren(a) | ExprKind::Neg(a) | ExprKind::Binary(BinOp::Div, a, _) => {
                self.nonlinear_term(a)
            }
            ExprKind::Binary(BinOp::Add | BinOp::Sub, a, b) => {
                self.nonlinear_term(a).or_else(|| self.nonlinear_term(b))
            }
            ExprKind::Binary(BinOp::Mul, ..) | ExprKind::Pow(..) => {
                let inner = match &e.kind {
                    ExprKind::Binary(_, a, b) => {
                        self.nonlinear_term(a).or_else(|| self.nonlinear_term(b))
                    }
                    ExprKind::Pow(a, _) => self.nonlinear_term(a),
                    _ => None,
                };
                inner.or_else(|| (self.degree(e) >= 2).then_some(e))
            }
        }
    }

    /// Mass, centre of mass, inertia, pseudo-inertia and gravity must not mention a coordinate.
    ///
    /// They are constants of a link frame (or of the base frame, for gravity): the chapter's
    /// derivation of M, C and G (eq. 3.46–3.59) differentiates only the frames. One error per
    /// expression, at the first coordinate in it.
    pub(super) fn check_constant(&self, cx: &Ctxt, e: &ast::Expr, what: &str, why: &str) {
        if let Some(ident) = self.first_coordinate(e) {
            cx.error_spanned_by(
                ident,
                format!("{what} must not depend on the coordinate `{ident}`: {why}"),
            );
        }
    }

    /// A radius, direction or point of a constraint or an input, checked constant and lowered:
    /// these describe the hardware (a wheel, a motor's axis, where a thruster is mounted), so
    /// they cannot depend on the motion.
    pub(super) fn lower_hardware_constant(
        &self,
        cx: &Ctxt,
        e: &ast::Expr,
        what: &str,
    ) -> Option<model::Expr> {
        self.check_constant(cx, e, what, "it describes the hardware, not the motion");
        self.lower_constant(cx, e)
    }

    pub(super) fn first_coordinate<'e>(&self, e: &'e ast::Expr) -> Option<&'e Ident> {
        match &e.kind {
            ExprKind::Number(..) | ExprKind::Invalid(..) => None,
            ExprKind::Func(_, a) => self.first_coordinate(a),
            ExprKind::Ident(ident) => {
                matches!(self.resolve(ident), Some(Name::Coordinate(_))).then_some(ident)
            }
            ExprKind::Paren(a) | ExprKind::Neg(a) | ExprKind::Pow(a, _) => self.first_coordinate(a),
            ExprKind::Binary(_, a, b) => {
                self.first_coordinate(a).or_else(|| self.first_coordinate(b))
            }
        }
    }
}

/// What makes an expression unusable as a divisor.
pub(super) enum DivisorFault<'e> {
    /// A sum or difference (the node itself).
    Sum(&'e ast::Expr),
    /// A coordinate.
    Coordinate(&'e Ident),
    /// A literal zero factor.
    Zero,
}
