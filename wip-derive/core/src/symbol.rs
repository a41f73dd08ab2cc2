//! The keywords of the description language, as constants, so a typo in the engine is a compile
//! error rather than a key that silently never matches.

use core::fmt;

use syn::{Ident, Path};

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
/// The keys `#[input(...)]` accepts.
pub const INPUT_KEYS: &[Symbol] = &[NAME, TORQUE, FORCE, BODY, REACTION, POINT];
/// The keys `#[body(...)]` accepts, in the order the messages list them.
pub const LINK_KEYS: &[Symbol] = &[NAME, PARENT, FRAME, MASS, COM, INERTIA, PSEUDO_INERTIA];

/// The elementary transforms of a `frame = [...]`: keyword, is-rotation, axis (0 = x).
pub const TRANSFORMS: &[(Symbol, bool, usize)] = &[
    (Symbol("rot_x"), true, 0),
    (Symbol("rot_y"), true, 1),
    (Symbol("rot_z"), true, 2),
    (Symbol("trans_x"), false, 0),
    (Symbol("trans_y"), false, 1),
    (Symbol("trans_z"), false, 2),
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
