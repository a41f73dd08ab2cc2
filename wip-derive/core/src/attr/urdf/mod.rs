//! `#[model(urdf = "robot.urdf")]`: a URDF file, read at compile time into the same declaration
//! the attributes give (links, coordinates, constants), so every later stage applies unchanged.
//!
//! # Semantics
//!
//! The runtime's loader (`wip_runtime::urdf`) follows the same rules on its own path, and the
//! tests hold the two to each other:
//!
//! - The root is the one link that is no joint's child; links are visited depth first from it, a
//!   link's child joints in the order their `<joint>` elements appear in the file. Coordinates are
//!   ordered as the visit meets their joints, after the coordinates of `coordinates(...)`.
//! - A joint's transform is `Trans(xyz) · Rz(yaw) Ry(pitch) Rx(roll) · Motion(q)`: revolute and
//!   continuous rotate about the axis, prismatic translates along it; fixed joints weld the child
//!   to the parent, whose inertia absorbs the child's exactly; floating gives six coordinates
//!   `<j>_x, <j>_y, <j>_z, <j>_rz, <j>_ry, <j>_rx` (`Trans(x, y, z) · Rz Ry Rx`), planar three,
//!   `<j>_x, <j>_y, <j>_rz`, in the plane normal to the axis. A `mimic` joint has no coordinate:
//!   its value is `multiplier · q + offset`.
//! - An axis along ±x, ±y or ±z is one elementary transform; any other axis `a` is aligned with z
//!   first, by `R_a = Rz(φ) Ry(θ)`, `θ = acos a_z`, `φ = atan2(a_y, a_x)`: the motion is
//!   `R_a · Rz(q) · R_aᵀ` (planar: `R_a · Trans(x, y, 0) · Rz(rz) · R_aᵀ`).
//! - An rpy angle within 1e-6 rad of a multiple of π/2 is that multiple (URDF files write
//!   `1.57079632679` for π/2); an axis is normalised and components below 1e-9 dropped.
//! - Every other number becomes a constant of the generated code (a literal, not a field), so
//!   long chains do not multiply decimals exactly; 0 and ±1 stay exact, and snapped angles are
//!   exact multiples of π/2.
//! - `<inertial>` gives the mass, the centre-of-mass frame (origin xyz, rpy) and the tensor about
//!   the centre of mass in that frame; a link without one is massless.
//! - The root link is fixed to the world unless `base = [...]` gives its frame.
//!
//! # Stages
//!
//! `document` reads the XML into links and joints with their numbers, checking the tree and
//! each element; `declare` welds fixed joints and writes the links, frames and inertias as the
//! attribute language would ([`crate::attr::ast`]); `geometry` holds the rigid-body arithmetic
//! both use (the three private modules of this one).
//!
//! # Errors
//!
//! Every problem with the file is a compile error at the `urdf = "..."` literal, naming the file,
//! line and column, and the element.

mod declare;
mod document;
mod geometry;

use std::path::{Path, PathBuf};

use syn::{Ident, LitStr};

use super::ast::LinkDecl;
use crate::ctxt::Ctxt;
use document::Reader;

/// What a URDF file contributes to the declaration.
pub struct UrdfDecl {
    /// The path as written, relative to the crate's directory (for rebuild tracking).
    pub path: String,
    /// The links that remain after welding fixed joints, root first.
    pub links: Vec<LinkDecl>,
    /// The coordinates of the movable joints, in visiting order.
    pub coordinates: Vec<Ident>,
    /// The numbers, as constants: their names and values.
    pub constants: Vec<(Ident, f64)>,
    /// Joint limits, one per coordinate that has any.
    pub limits: Vec<LimitDecl>,
}

/// `<limit lower upper effort velocity>` of one coordinate's joint (±∞ where not given).
pub struct LimitDecl {
    /// The coordinate.
    pub coordinate: Ident,
    /// Lower position limit (rad or m).
    pub lower: f64,
    /// Upper position limit.
    pub upper: f64,
    /// Effort limit (N·m or N).
    pub effort: f64,
    /// Velocity limit (rad/s or m/s).
    pub velocity: f64,
}

/// Reads `lit`'s file: relative to `crate_dir` (`CARGO_MANIFEST_DIR` when `None`), or, when it
/// is not there, to the directory of the source file that names it; errors are recorded at `lit`.
pub fn read(cx: &Ctxt, lit: &LitStr, crate_dir: Option<&Path>) -> Option<UrdfDecl> {
    let written = lit.value();
    let (found, text) = read_beside(cx, lit, crate_dir, "URDF file", "urdf/robot.urdf")?;
    let reader = Reader { cx, lit, file: display_name(&written, &found) };
    let robot = reader.parse(&text)?;
    let mut decl = reader.declare(&robot)?;
    decl.path = tracked_path(&written, &found, crate_dir);
    Some(decl)
}

/// The text of the file `lit` names (see [`read`] for where it is looked up), and where it was
/// found; `what` and `example` word the error.
pub(crate) fn read_beside(
    cx: &Ctxt,
    lit: &LitStr,
    crate_dir: Option<&Path>,
    what: &str,
    example: &str,
) -> Option<(PathBuf, String)> {
    let written = lit.value();
    let dir = match crate_dir {
        Some(dir) => dir.to_path_buf(),
        None => std::env::var_os("CARGO_MANIFEST_DIR").map(PathBuf::from).unwrap_or_default(),
    };
    let in_crate = dir.join(&written);
    match std::fs::read_to_string(&in_crate) {
        Ok(text) => Some((in_crate, text)),
        Err(error) => {
            let beside = lit.span().local_file().and_then(|f| Some(f.parent()?.join(&written)));
            if let Some((path, Ok(text))) = beside.map(|p| (p.clone(), std::fs::read_to_string(p)))
            {
                return Some((path, text));
            }
            cx.error_spanned_by(
                lit,
                format!(
                    "cannot read the {what} `{written}`: {error}; the path is relative to the \
                     crate's directory (the one with its Cargo.toml), like `\"{example}\"`"
                ),
            );
            None
        }
    }
}

/// How the generated code names a file it includes for rebuild tracking: as written when it is
/// in the crate's directory (then `concat!(env!("CARGO_MANIFEST_DIR"), ..)` finds it), else the
/// path it was found at.
pub(crate) fn tracked_path(written: &str, found: &Path, crate_dir: Option<&Path>) -> String {
    let dir = match crate_dir {
        Some(dir) => dir.to_path_buf(),
        None => std::env::var_os("CARGO_MANIFEST_DIR").map(PathBuf::from).unwrap_or_default(),
    };
    if found == dir.join(written) {
        written.to_owned()
    } else {
        found.display().to_string()
    }
}

fn display_name(written: &str, full: &Path) -> String {
    if written.is_empty() {
        full.display().to_string()
    } else {
        written.to_owned()
    }
}

/// A URDF name as a Rust identifier: characters outside `[A-Za-z0-9_]` become `_`, a leading
/// digit gets `j_` before it, a keyword `_` after it.
pub fn rust_name(name: &str) -> Option<String> {
    if name.is_empty() {
        return None;
    }
    let mut out: String =
        name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '_' { c } else { '_' }).collect();
    if out.starts_with(|c: char| c.is_ascii_digit()) {
        out.insert_str(0, "j_");
    }
    if KEYWORDS.contains(&out.as_str()) || out == "_" {
        out.push('_');
    }
    Some(out)
}

const KEYWORDS: &[&str] = &[
    "as", "break", "const", "continue", "crate", "else", "enum", "extern", "false", "fn", "for",
    "if", "impl", "in", "let", "loop", "match", "mod", "move", "mut", "pub", "ref", "return",
    "self", "Self", "static", "struct", "super", "trait", "true", "type", "unsafe", "use", "where",
    "while", "async", "await", "dyn", "abstract", "become", "box", "do", "final", "macro",
    "override", "priv", "typeof", "unsized", "virtual", "yield", "try", "gen",
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_become_identifiers() {
        assert_eq!(rust_name("shoulder_pan_joint").as_deref(), Some("shoulder_pan_joint"));
        assert_eq!(rust_name("arm-link.1").as_deref(), Some("arm_link_1"));
        assert_eq!(rust_name("3dof").as_deref(), Some("j_3dof"));
        assert_eq!(rust_name("type").as_deref(), Some("type_"));
        assert_eq!(rust_name(""), None);
    }
}
