//! The keywords of the description language, as constants, so a typo in the engine is a compile
//! error rather than a key that silently never matches.

use core::fmt;

use syn::{Ident, Path};

use crate::model::ElementaryKind;

/// An attribute keyword.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Symbol(pub &'static str);

/// `#[model(...)]`
pub const MODEL: Symbol = Symbol("model");
/// `#[body(...)]`: one rigid link.
///
/// Not `link`: rustc has a built-in `#[link]` attribute, and a derive helper of the same name is
/// ambiguous at every use (error E0659, and the `ambiguous_derive_helpers` future-incompatibility
/// warning on the declaration, rust-lang/rust#151276).
pub const LINK: Symbol = Symbol("body");

/// `coordinates(x, alpha)` in `#[model]`
pub const COORDINATES: Symbol = Symbol("coordinates");
/// `gravity = [0, 0, -g]` in `#[model]`
pub const GRAVITY: Symbol = Symbol("gravity");

/// `name = platform` in `#[body]`
pub const NAME: Symbol = Symbol("name");
/// `parent = platform` in `#[body]`
pub const PARENT: Symbol = Symbol("parent");
/// `frame = [rot_y(alpha)]` in `#[body]`
pub const FRAME: Symbol = Symbol("frame");
/// `mass = m` in `#[body]`
pub const MASS: Symbol = Symbol("mass");
/// `com = [0, 0, l]` in `#[body]`
pub const COM: Symbol = Symbol("com");
/// `inertia = diag(..)` or `inertia = [[..]; 3]` in `#[body]`
pub const INERTIA: Symbol = Symbol("inertia");
/// `pseudo_inertia = [[..]; 4]` in `#[body]`
pub const PSEUDO_INERTIA: Symbol = Symbol("pseudo_inertia");

/// `diag(a, b, c)` after `inertia =`
pub const DIAG: Symbol = Symbol("diag");
/// `e.powi(n)` in expressions
pub const POWI: Symbol = Symbol("powi");
/// π in expressions
pub const PI: Symbol = Symbol("pi");

/// `urdf = "robot.urdf"` in `#[model]`: the links, joints and inertias come from a URDF file.
pub const URDF: Symbol = Symbol("urdf");
/// `include = "descriptions/full_wip.rs"` in `#[model]`: another model's attributes, which this
/// one's change and extend.
pub const INCLUDE: Symbol = Symbol("include");
/// `base = [trans_x(x), rot_z(psi)]` in `#[model]`: the URDF root's frame in the world.
pub const BASE: Symbol = Symbol("base");

/// `velocities(theta_r, theta_l)` or `velocities(v = .., omega = .., ..)` in `#[model]`
pub const VELOCITIES: Symbol = Symbol("velocities");
/// `null_space = [[..], ..]` in `#[model]`
pub const NULL_SPACE: Symbol = Symbol("null_space");

/// `#[constraint(row = [..])]`: one Pfaffian row of A(q).
pub const CONSTRAINT: Symbol = Symbol("constraint");
/// `row = [..]` in `#[constraint]`
pub const ROW: Symbol = Symbol("row");
/// `#[rolling(body = wheel, radius = r)]`: a wheel rolling without slipping on the ground.
pub const ROLLING: Symbol = Symbol("rolling");
/// `body = wheel` in `#[rolling]` and `#[input]`
pub const BODY: Symbol = Symbol("body");
/// `radius = r` in `#[rolling]`
pub const RADIUS: Symbol = Symbol("radius");
/// `axle = y` in `#[rolling]`
pub const AXLE: Symbol = Symbol("axle");
/// `#[holonomic(body = foot, point = [..], to = body, at = [..], axes = [x, z])]`: a
/// position-level constraint φ(q) = 0 between a point of a body and a point of another body or
/// of the world.
pub const HOLONOMIC: Symbol = Symbol("holonomic");
/// `to = link` in `#[holonomic]`
pub const TO: Symbol = Symbol("to");
/// `at = [..]` in `#[holonomic]`
pub const AT: Symbol = Symbol("at");
/// `axes = [x, z]` in `#[holonomic]`
pub const AXES: Symbol = Symbol("axes");
/// `#[input(...)]`: an actuator or an external force.
pub const INPUT: Symbol = Symbol("input");
/// `torque = [..]` in `#[input]`
pub const TORQUE: Symbol = Symbol("torque");
/// `force = [..]` in `#[input]`
pub const FORCE: Symbol = Symbol("force");
/// `reaction = body` in `#[input]`
pub const REACTION: Symbol = Symbol("reaction");
/// `point = [..]` in `#[input]`
pub const POINT: Symbol = Symbol("point");

/// The keys `#[model(...)]` accepts, in the order the messages list them.
pub const MODEL_KEYS: &[Symbol] =
    &[COORDINATES, GRAVITY, VELOCITIES, NULL_SPACE, URDF, BASE, INCLUDE];
/// The keys `#[constraint(...)]` accepts.
pub const CONSTRAINT_KEYS: &[Symbol] = &[ROW];
/// The keys `#[rolling(...)]` accepts.
pub const ROLLING_KEYS: &[Symbol] = &[BODY, RADIUS, AXLE];
/// The keys `#[holonomic(...)]` accepts.
pub const HOLONOMIC_KEYS: &[Symbol] = &[BODY, POINT, TO, AT, AXES];
/// The keys `#[input(...)]` accepts.
pub const INPUT_KEYS: &[Symbol] = &[NAME, TORQUE, FORCE, BODY, REACTION, POINT];
/// The keys `#[body(...)]` accepts, in the order the messages list them.
pub const LINK_KEYS: &[Symbol] = &[NAME, PARENT, FRAME, MASS, COM, INERTIA, PSEUDO_INERTIA];

/// One elementary transform keyword of a `frame = [...]`.
pub struct Transform {
    /// `rot_y`, `trans_x`, …
    pub keyword: Symbol,
    /// A rotation about `axis` or a translation along it.
    pub kind: ElementaryKind,
    /// 0 = x, 1 = y, 2 = z.
    pub axis: usize,
}

const fn transform(keyword: &'static str, kind: ElementaryKind, axis: usize) -> Transform {
    Transform { keyword: Symbol(keyword), kind, axis }
}

/// The elementary transforms of a `frame = [...]`.
pub const TRANSFORMS: &[Transform] = &[
    transform("rot_x", ElementaryKind::Rotation, 0),
    transform("rot_y", ElementaryKind::Rotation, 1),
    transform("rot_z", ElementaryKind::Rotation, 2),
    transform("trans_x", ElementaryKind::Translation, 0),
    transform("trans_y", ElementaryKind::Translation, 1),
    transform("trans_z", ElementaryKind::Translation, 2),
];

impl PartialEq<Symbol> for Ident {
    fn eq(&self, word: &Symbol) -> bool {
        self == word.0
    }
}

impl PartialEq<Symbol> for &Ident {
    fn eq(&self, word: &Symbol) -> bool {
        *self == word.0
    }
}

impl PartialEq<Symbol> for Path {
    fn eq(&self, word: &Symbol) -> bool {
        self.is_ident(word.0)
    }
}

impl PartialEq<Symbol> for &Path {
    fn eq(&self, word: &Symbol) -> bool {
        self.is_ident(word.0)
    }
}

impl fmt::Display for Symbol {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.0)
    }
}
