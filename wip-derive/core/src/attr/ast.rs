//! Stage 1 output: the description as written, names not yet resolved, every value with the span
//! of the user's tokens.
//!
//! A value that could not be parsed is either absent (`None`) or an [`ExprKind::Invalid`]
//! expression; in both cases an error has already been recorded, so `check` may skip it without
//! a message of its own.

use core::fmt;

use proc_macro2::Span;
use syn::Ident;

use crate::ctxt::SpanRange;
use crate::model::{ElementaryKind, ScalarType};
use crate::sym::rational::Rational;

/// The whole `#[derive(Model)]` input.
pub struct ModelDecl {
    /// The struct's name.
    pub ident: Ident,
    /// Span of the first `#[model(...)]` attribute (the struct's name when it is missing).
    pub span: Span,
    /// The struct's fields, in order.
    pub parameters: Vec<ParameterDecl>,
    /// `coordinates(...)` as written, duplicates included; `None` when missing.
    pub coordinates: Option<Vec<Ident>>,
    /// `gravity = [..]`; `None` when missing or malformed.
    pub gravity: Option<[Expr; 3]>,
    /// The `#[body(...)]` attributes, in the order written.
    pub links: Vec<LinkDecl>,
    /// Velocity constraints and the choice of independent velocities.
    pub constraints: ConstraintsDecl,
    /// `#[input(...)]`s, in the order of B(q)'s columns: an included description's first, each
    /// replaced in its place by the struct's input of the same name, then the struct's others.
    pub inputs: Vec<InputDecl>,
    /// The files read (`urdf = ..`, `include = ..`), as the generated code includes them.
    pub sources: Vec<String>,
    /// Joint limits from the URDF.
    pub limits: Vec<super::urdf::LimitDecl>,
}

/// `#[rolling]`, `#[constraint]`, `#[holonomic]`, `velocities(...)` and `null_space = [...]`.
#[derive(Default)]
pub struct ConstraintsDecl {
    /// Constraint rows, in the order written.
    pub rows: Vec<RowDecl>,
    /// `velocities(...)` in `#[model]`.
    pub velocities: Option<Vec<VelocityDecl>>,
    /// `null_space = [[..], ..]` in `#[model]`: S(q) given by the user, one row per coordinate.
    pub null_space: Option<(Vec<Vec<Expr>>, SpanRange)>,
    /// Span of the first constraint attribute (for errors about the set as a whole).
    pub first: Option<Span>,
}

/// One constraint declaration.
#[allow(clippy::large_enum_variant)] // a few per model, short-lived: boxing buys nothing
pub enum RowDecl {
    /// `#[constraint(row = [a_1, .., a_n])]`: one row of A(q).
    Explicit {
        /// The entries, one per coordinate.
        row: Vec<Expr>,
        /// The whole attribute.
        span: Span,
    },
    /// `#[holonomic(body = a, point = [..], to = b, at = [..], axes = [x, z])]`: the world
    /// coordinates `axes` of `point` (in `body`'s frame) equal those of `at` (in `to`'s frame,
    /// or the world's when `to` is absent).
    Holonomic {
        /// The body carrying the point.
        body: Ident,
        /// The point in its frame (origin when absent).
        point: Option<[Expr; 3]>,
        /// The other body; `None`: the world.
        to: Option<Ident>,
        /// The point of the other body (or of the world), origin when absent.
        at: Option<[Expr; 3]>,
        /// World axes constrained (0 = x, 1 = y, 2 = z), in the order written.
        axes: Vec<usize>,
        /// The whole attribute.
        span: Span,
    },
    /// `#[rolling(body = wheel, radius = r, axle = y)]`
    Rolling {
        /// The wheel link.
        body: Ident,
        /// Its radius.
        radius: Expr,
        /// The spin axis in the wheel's frame (0, 1, 2).
        axle: usize,
        /// The whole attribute.
        span: Span,
    },
}

/// `#[input(name = tau_r, torque = [0, 1, 0], body = wheel_r, reaction = pendulum)]` or
/// `#[input(name = d_r, force = [1, 0, 0], body = chassis, point = [0, -d / 2, 0])]`.
pub struct InputDecl {
    /// The input's name.
    pub name: Ident,
    /// `true` for a torque, `false` for a force.
    pub torque: bool,
    /// The torque or force direction in `body`'s frame.
    pub vector: [Expr; 3],
    /// The body it acts on.
    pub body: Ident,
    /// For a torque: the body that takes the reaction (the motor's stator), if any.
    pub reaction: Option<Ident>,
    /// For a force: the point of application in `body`'s frame (origin when absent).
    pub point: Option<[Expr; 3]>,
    /// The whole attribute.
    pub span: Span,
}

/// One entry of `velocities(...)`: `theta_r` (that coordinate's rate) or `v = expr in dot(q)`.
pub struct VelocityDecl {
    /// The velocity's name.
    pub name: Ident,
    /// Its definition; `None` for a bare coordinate name.
    pub definition: Option<Expr>,
}

/// One field.
pub struct ParameterDecl {
    /// The field's name.
    pub ident: Ident,
    /// `None` when the type is not `f64` or `f32`.
    pub ty: Option<ScalarType>,
    /// A number of a URDF file, folded into the generated code: not a field.
    pub folded: Option<f64>,
}

/// One `#[body(...)]`.
pub struct LinkDecl {
    /// Span of `[body(...)]`, kept in `model::Link::span`.
    pub span: Span,
    /// `name = ...`
    pub name: Option<Ident>,
    /// `parent = ...`
    pub parent: Option<Ident>,
    /// `frame = [...]`; `None` when missing or malformed.
    pub frame: Option<Vec<ElementaryDecl>>,
    /// `mass`, `com`, `inertia` or `pseudo_inertia`; `None` when missing or conflicting.
    pub inertia: Option<InertiaDecl>,
    /// On a body that names a URDF link: the inertial keys given, each replacing the file's.
    pub replaced: Option<PartialInertia>,
}

/// The inertial keys of a `#[body]` that changes a URDF link: each given one replaces the file's.
#[derive(Default)]
pub struct PartialInertia {
    /// `mass = ...`
    pub mass: Option<Expr>,
    /// `com = [..]`
    pub com: Option<[Expr; 3]>,
    /// `inertia = ..`
    pub tensor: Option<TensorDecl>,
    /// `pseudo_inertia = [..]`: replaces all three.
    pub pseudo: Option<MatrixDecl<4>>,
}

/// One factor `rot_y(alpha)` of a frame.
pub struct ElementaryDecl {
    /// `rot_y`
    pub transform: Ident,
    /// Rotation or translation.
    pub kind: ElementaryKind,
    /// 0 = x, 1 = y, 2 = z.
    pub axis: usize,
    /// `alpha`
    pub argument: Expr,
}

/// The inertial description of one link.
#[allow(clippy::large_enum_variant)] // one short-lived value per link: boxing buys nothing
pub enum InertiaDecl {
    /// `mass = .., com = [..], inertia = ..`
    Rigid {
        /// `mass = ...`
        mass: Expr,
        /// `com = [x, y, z]`, zero when absent.
        com: Option<[Expr; 3]>,
        /// `inertia = ...`, zero when absent.
        tensor: Option<TensorDecl>,
    },
    /// `pseudo_inertia = [[..]; 4]`
    Pseudo(MatrixDecl<4>),
}

/// The value of `inertia = ...`.
#[allow(clippy::large_enum_variant)] // one short-lived value per link: boxing buys nothing
pub enum TensorDecl {
    /// `diag(ixx, iyy, izz)`
    Diag {
        /// The three moments.
        entries: [Expr; 3],
        /// The whole `diag(...)`.
        span: SpanRange,
    },
    /// `[[ixx, ixy, ixz], [iyx, iyy, iyz], [izx, izy, izz]]`
    Full(MatrixDecl<3>),
}

/// A square matrix written as nested arrays.
pub struct MatrixDecl<const N: usize> {
    /// Row-major entries.
    pub entries: [[Expr; N]; N],
    /// The whole outer array.
    pub span: SpanRange,
}

/// A scalar expression as written.
#[derive(Clone, Debug)]
pub struct Expr {
    /// What it is.
    pub kind: ExprKind,
    /// Its tokens, first to last.
    pub span: SpanRange,
}

/// The shapes of [`Expr`].
#[derive(Clone, Debug)]
pub enum ExprKind {
    /// An integer or float literal: its exact value and its text.
    Number(Rational, String),
    /// A name: a parameter, a coordinate or `pi`, resolved by `check`.
    Ident(Ident),
    /// `(a)`
    Paren(Box<Expr>),
    /// `-a`
    Neg(Box<Expr>),
    /// `a + b`, `a - b`, `a * b`, `a / b`
    Binary(BinOp, Box<Expr>, Box<Expr>),
    /// `a.powi(n)`
    Pow(Box<Expr>, i32),
    /// `sin(a)`, `cos(a)`, `dot(q)`: only in constraint rows, `null_space` and `velocities`.
    Func(Func, Box<Expr>),
    /// Something not supported, already reported: its text, and the sub-expressions that could
    /// be parsed (so their unknown names are reported too).
    Invalid(String, Vec<Expr>),
}

/// The functions of state expressions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Func {
    /// `sin(a)`
    Sin,
    /// `cos(a)`
    Cos,
    /// `dot(q)`: the rate of coordinate `q`.
    Dot,
}

/// The binary operators expressions may use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BinOp {
    /// `+`
    Add,
    /// `-`
    Sub,
    /// `*`
    Mul,
    /// `/`
    Div,
}

impl Expr {
    /// The expression with surrounding parentheses removed.
    pub fn unparen(&self) -> &Expr {
        match &self.kind {
            ExprKind::Paren(inner) => inner.unparen(),
            _ => self,
        }
    }
}

impl fmt::Display for Expr {
    /// Prints the expression the way it was written (modulo spacing), for messages.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.kind {
            ExprKind::Number(_, text) => f.write_str(text),
            ExprKind::Ident(ident) => write!(f, "{ident}"),
            ExprKind::Paren(a) => write!(f, "({a})"),
            ExprKind::Neg(a) => write!(f, "-{a}"),
            ExprKind::Binary(op, a, b) => {
                let op = match op {
                    BinOp::Add => "+",
                    BinOp::Sub => "-",
                    BinOp::Mul => "*",
                    BinOp::Div => "/",
                };
                write!(f, "{a} {op} {b}")
            }
            ExprKind::Pow(a, n) => write!(f, "{a}.powi({n})"),
            ExprKind::Func(Func::Sin, a) => write!(f, "sin({a})"),
            ExprKind::Func(Func::Cos, a) => write!(f, "cos({a})"),
            ExprKind::Func(Func::Dot, a) => write!(f, "dot({a})"),
            ExprKind::Invalid(text, _) => f.write_str(text),
        }
    }
}
