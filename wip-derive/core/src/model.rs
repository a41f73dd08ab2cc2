//! The checked model: what stage 2 (`check`) hands to the symbolic stages.
//!
//! Everything here has been validated: names are resolved to indices, links are ordered parents
//! first, expressions only use the operations the symbolic engine accepts (see [`Expr`]), and
//! the spans of the user's tokens are kept so emitted code can point back at them.

use proc_macro2::Span;
use syn::Ident;

use crate::sym::rational::Rational;

/// A checked model description.
#[derive(Clone, Debug)]
pub struct Model {
    /// The struct's name.
    pub ident: Ident,
    /// Span of the `#[model(...)]` attribute, used with `quote_spanned!`.
    pub span: Span,
    /// The struct's fields, in declaration order: the physical parameters.
    pub parameters: Vec<Parameter>,
    /// The generalized coordinates q, in the order written in `coordinates(...)`.
    pub coordinates: Vec<Coordinate>,
    /// The links, topologically ordered: every parent comes before its children; links without a
    /// parent-child relation keep the order in which they were written.
    pub links: Vec<Link>,
    /// The gravity vector g in the base frame; parameter-only expressions.
    pub gravity: [Expr; 3],
    /// Velocity constraints and independent velocities (empty when there are none).
    pub constraints: Constraints,
    /// Inputs (actuators and external forces), in the order written: the columns of B(q). Their
    /// own concept, not part of [`Model::constraints`]: a column comes from the virtual work of a
    /// torque or force, whether or not the model is constrained.
    pub inputs: Vec<Input>,
    /// Files the description was read from (a URDF), relative to the crate's directory: the
    /// generated code includes them so that editing one rebuilds the crate.
    pub sources: Vec<String>,
    /// Position, velocity and effort limits of some coordinates (from a URDF).
    pub limits: Vec<JointLimit>,
}

/// The limits of one coordinate's joint; ±∞ where none is given.
#[derive(Clone, Debug, PartialEq)]
pub struct JointLimit {
    /// Index into [`Model::coordinates`].
    pub coordinate: usize,
    /// Lowest position (rad or m).
    pub lower: f64,
    /// Highest position.
    pub upper: f64,
    /// Largest effort magnitude (N·m or N).
    pub effort: f64,
    /// Largest speed (rad/s or m/s).
    pub velocity: f64,
}

/// Pfaffian velocity constraints `A(q) q̇ = 0` and the independent velocities.
#[derive(Clone, Debug, Default)]
pub struct Constraints {
    /// Constraint declarations, in the order written.
    pub rows: Vec<ConstraintRow>,
    /// The independent (quasi-)velocities ν; empty when there are no constraints.
    pub velocities: Vec<Velocity>,
    /// S(q) written by the user (n rows of k entries), to be checked against A(q).
    pub null_space: Option<Vec<Vec<Expr>>>,
    /// Span of the first constraint attribute.
    pub span: Option<Span>,
}

/// One constraint declaration.
#[allow(clippy::large_enum_variant)] // a few per model: boxing buys nothing
#[derive(Clone, Debug)]
pub enum ConstraintRow {
    /// An explicit row of A(q): one entry per coordinate, may use `sin`/`cos` (no velocities).
    Explicit {
        /// The entries.
        row: Vec<Expr>,
        /// The attribute.
        span: Span,
    },
    /// A position-level constraint: the world coordinates `axes` of `point` (in link `link`'s
    /// frame) equal those of `at` (in link `other`'s frame, or the world's). Its rows of A(q) are
    /// the derivatives of that difference; they integrate by construction.
    Holonomic {
        /// The link carrying the point.
        link: usize,
        /// The point, parameter-only.
        point: [Expr; 3],
        /// The other link; `None`: the world.
        other: Option<usize>,
        /// The other point, parameter-only.
        at: [Expr; 3],
        /// World axes, 0 = x.
        axes: Vec<usize>,
        /// The attribute.
        span: Span,
    },
    /// A wheel (link index) rolling without slipping on the ground plane z = 0: its contact
    /// point, `radius` below the wheel centre (the link origin), has zero velocity.
    Rolling {
        /// The wheel link.
        link: usize,
        /// The wheel radius; parameter-only.
        radius: Expr,
        /// The spin axis in the wheel frame.
        axle: usize,
        /// The attribute.
        span: Span,
    },
}

/// An input: a torque on a body (with its reaction on another) or a force at a point of a body.
#[derive(Clone, Debug)]
pub struct Input {
    /// The input's name.
    pub ident: Ident,
    /// `true` for a torque.
    pub torque: bool,
    /// Direction in the body's frame; parameter-only.
    pub vector: [Expr; 3],
    /// The link it acts on.
    pub link: usize,
    /// For a torque, the link taking the reaction.
    pub reaction: Option<usize>,
    /// For a force, the point of application in the body's frame.
    pub point: [Expr; 3],
    /// The attribute.
    pub span: Span,
}

/// One independent velocity ν_k = Σ_j h_kj q̇_j.
#[derive(Clone, Debug)]
pub struct Velocity {
    /// Its name.
    pub ident: Ident,
    /// Its definition, linear in `Expr::Velocity` terms with parameter-only coefficients; `None`
    /// when `null_space` is given (then the name only labels a column of S).
    pub definition: Option<Expr>,
}

/// One struct field.
#[derive(Clone, Debug)]
pub struct Parameter {
    /// The field's name.
    pub ident: Ident,
    /// The field's scalar type.
    pub ty: ScalarType,
    /// A constant of a URDF file rather than a field: its value, written into the generated code
    /// as a literal. Folded parameters come after the fields.
    pub folded: Option<f64>,
}

impl Parameter {
    /// How expressions print it: the field's name, or the folded number.
    pub fn display_name(&self) -> String {
        match self.folded {
            Some(v) => format!("{v}"),
            None => self.ident.to_string(),
        }
    }
}

/// The scalar types a parameter field may have.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ScalarType {
    /// `f64`
    F64,
    /// `f32`
    F32,
}

/// One generalized coordinate.
#[derive(Clone, Debug)]
pub struct Coordinate {
    /// The coordinate's name as written in `coordinates(...)`.
    pub ident: Ident,
}

/// One rigid link.
#[derive(Clone, Debug)]
pub struct Link {
    /// `name = ...`
    pub name: Ident,
    /// Index into [`Model::links`] of the parent (always smaller than this link's index), or
    /// `None` when the link hangs from the base frame.
    pub parent: Option<usize>,
    /// The elementary transforms from the parent's frame to this link's frame, in order.
    pub frame: Vec<Elementary>,
    /// The link's inertia, in its own frame.
    pub inertia: Inertia,
    /// Span of the `#[link(...)]` attribute.
    pub span: Span,
}

/// Rotation about, or translation along, an axis of the current frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ElementaryKind {
    /// `rot_x`, `rot_y`, `rot_z`
    Rotation,
    /// `trans_x`, `trans_y`, `trans_z`
    Translation,
}

/// One factor `rot_y(alpha)` of a link frame.
#[derive(Clone, Debug)]
pub struct Elementary {
    /// Rotation or translation.
    pub kind: ElementaryKind,
    /// 0 = x, 1 = y, 2 = z.
    pub axis: usize,
    /// The angle (radians) or length (metres). For a rotation, check guarantees the argument is
    /// affine in the coordinates (degree ≤ 1); a translation may be any polynomial in them.
    pub argument: Expr,
}

/// A link's inertia.
#[derive(Clone, Debug)]
pub enum Inertia {
    /// `mass = m, com = [x, y, z], inertia = diag(..) | [[..], [..], [..]]`: mass, centre of mass
    /// in the link frame (zero when `com` is omitted) and the inertia tensor about the centre of
    /// mass, axes parallel to the link frame (zero when `inertia` is omitted). The tensor is the
    /// usual one, off-diagonal entries `−∫ x y dm`; it is stored in full and is symmetric.
    Rigid {
        /// Mass in kg.
        mass: Expr,
        /// Centre of mass in m.
        com: [Expr; 3],
        /// Inertia tensor about the centre of mass in kg·m².
        tensor: [[Expr; 3]; 3],
    },
    /// `pseudo_inertia = [[..]; 4]`: J_i of eq. 3.46 given directly; symmetric.
    Pseudo([[Expr; 4]; 4]),
}

/// A checked expression in parameters, coordinates, numbers and `pi`.
///
/// Invariants established by `check`:
/// - the right-hand side of `Div` and the base of a negative `Pow` contain no coordinates and no
///   sums (they are products and quotients of numbers, parameters, `pi` and integer powers), and
///   are not literally zero;
/// - expressions that must not depend on the state (mass, centre of mass, inertia, gravity)
///   contain no `Coordinate`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Expr {
    /// A numeric literal, exactly.
    Number(Rational),
    /// A struct field, by index into [`Model::parameters`].
    Parameter(usize),
    /// A generalized coordinate, by index into [`Model::coordinates`].
    Coordinate(usize),
    /// π
    Pi,
    /// `-a`
    Neg(Box<Expr>),
    /// `a + b`
    Add(Box<Expr>, Box<Expr>),
    /// `a - b`
    Sub(Box<Expr>, Box<Expr>),
    /// `a * b`
    Mul(Box<Expr>, Box<Expr>),
    /// `a / b`
    Div(Box<Expr>, Box<Expr>),
    /// `a.powi(n)`
    Pow(Box<Expr>, i32),
    /// `sin(a)` (constraint rows and `null_space` only).
    Sin(Box<Expr>),
    /// `cos(a)` (constraint rows and `null_space` only).
    Cos(Box<Expr>),
    /// `dot(q_j)`, the rate of a coordinate (`velocities(...)` only).
    Velocity(usize),
}

impl Expr {
    /// The value when the expression is a number (no parameters, coordinates or `pi`).
    pub fn as_constant(&self) -> Option<Rational> {
        match self {
            Expr::Number(r) => Some(*r),
            Expr::Parameter(_) | Expr::Coordinate(_) | Expr::Pi | Expr::Velocity(_) => None,
            Expr::Sin(_) | Expr::Cos(_) => None,
            Expr::Neg(a) => a.as_constant()?.checked_neg(),
            Expr::Add(a, b) => a.as_constant()?.checked_add(b.as_constant()?),
            Expr::Sub(a, b) => a.as_constant()?.checked_sub(b.as_constant()?),
            Expr::Mul(a, b) => a.as_constant()?.checked_mul(b.as_constant()?),
            Expr::Div(a, b) => a.as_constant()?.checked_div(b.as_constant()?),
            Expr::Pow(a, n) => a.as_constant()?.checked_pow(*n),
        }
    }

    /// `true` if a coordinate occurs anywhere in the expression.
    pub fn mentions_coordinate(&self, j: usize) -> bool {
        match self {
            Expr::Coordinate(i) => *i == j,
            Expr::Number(_) | Expr::Parameter(_) | Expr::Pi => false,
            Expr::Velocity(i) => *i == j,
            Expr::Neg(a) | Expr::Pow(a, _) | Expr::Sin(a) | Expr::Cos(a) => {
                a.mentions_coordinate(j)
            }
            Expr::Add(a, b) | Expr::Sub(a, b) | Expr::Mul(a, b) | Expr::Div(a, b) => {
                a.mentions_coordinate(j) || b.mentions_coordinate(j)
            }
        }
    }

    /// Zero.
    pub fn zero() -> Expr {
        Expr::Number(Rational::ZERO)
    }
}

impl Default for Expr {
    fn default() -> Self {
        Expr::zero()
    }
}
