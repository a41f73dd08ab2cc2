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
//! # Errors
//!
//! Every problem with the file is a compile error at the `urdf = "..."` literal, naming the file,
//! line and column, and the element.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use proc_macro2::Span;
use syn::{Ident, LitStr};

use super::ast::{
    BinOp, ElementaryDecl, Expr, ExprKind, InertiaDecl, LinkDecl, MatrixDecl, TensorDecl,
};
use crate::ctxt::{Ctxt, SpanRange};
use crate::model::ElementaryKind;
use crate::sym::rational::Rational;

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

/// Within this distance (rad) of a multiple of π/2, an rpy angle is that multiple.
const SNAP_ANGLE: f64 = 1e-6;
/// Axis components smaller than this (after normalising) are zero.
const SNAP_AXIS: f64 = 1e-9;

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

/// A joint as the file gives it, numbers in f64.
struct RawJoint {
    name: String,
    kind: JointKind,
    parent: usize,
    child: usize,
    origin: Pose,
    axis: [f64; 3],
    mimic: Option<(String, f64, f64)>,
    limit: [f64; 4],
    at: String,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum JointKind {
    Revolute,
    Continuous,
    Prismatic,
    Fixed,
    Floating,
    Planar,
}

/// A rigid transform: rotation (row-major) and translation.
#[derive(Clone, Copy, Debug)]
struct Pose {
    rotation: [[f64; 3]; 3],
    translation: [f64; 3],
    /// The snapped rpy as written, when the rotation is exactly `Rz Ry Rx` of them (no welded
    /// ancestor composed in): kept so the frame uses the file's angles, not a decomposition.
    rpy: Option<[f64; 3]>,
}

/// Mass, centre of mass and tensor about it, in some link's axes.
#[derive(Clone, Copy, Debug, Default)]
struct Body {
    mass: f64,
    com: [f64; 3],
    tensor: [[f64; 3]; 3],
}

struct Robot {
    links: Vec<(String, Body)>,
    joints: Vec<RawJoint>,
    root: usize,
}

struct Reader<'a> {
    cx: &'a Ctxt,
    lit: &'a LitStr,
    file: String,
}

impl Reader<'_> {
    fn error(&self, at: &str, message: impl std::fmt::Display) {
        self.cx.error_spanned_by(self.lit, format!("{}:{at}: {message}", self.file));
    }

    fn position(doc: &roxmltree::Document, node: roxmltree::Node) -> String {
        let pos = doc.text_pos_at(node.range().start);
        format!("{}:{}", pos.row, pos.col)
    }

    fn parse(&self, text: &str) -> Option<Robot> {
        let doc = match roxmltree::Document::parse(text) {
            Ok(doc) => doc,
            Err(error) => {
                let pos = error.pos();
                self.error(
                    &format!("{}:{}", pos.row, pos.col),
                    format!("the file is not well-formed XML: {error}"),
                );
                return None;
            }
        };
        let robot = doc.root_element();
        if !robot.has_tag_name("robot") {
            self.error(
                &Self::position(&doc, robot),
                format!(
                    "the top element is `<{}>`: a URDF file has one `<robot name=\"..\">`",
                    robot.tag_name().name()
                ),
            );
            return None;
        }
        let mut ok = true;
        let mut links: Vec<(String, Body)> = Vec::new();
        let mut index: BTreeMap<String, usize> = BTreeMap::new();
        for node in robot.children().filter(|n| n.has_tag_name("link")) {
            let at = Self::position(&doc, node);
            let Some(name) = node.attribute("name") else {
                self.error(&at, "`<link>` without `name=\"..\"`: name every link");
                ok = false;
                continue;
            };
            if index.insert(name.to_owned(), links.len()).is_some() {
                self.error(
                    &at,
                    format!("`<link name=\"{name}\">` is defined twice: rename or remove one"),
                );
                ok = false;
                continue;
            }
            let body = match node.children().find(|n| n.has_tag_name("inertial")) {
                Some(inertial) => self.inertial(&doc, inertial, name).unwrap_or_else(|| {
                    ok = false;
                    Body::default()
                }),
                None => Body::default(),
            };
            links.push((name.to_owned(), body));
        }
        if links.is_empty() {
            self.error(&Self::position(&doc, robot), "the robot has no `<link>`: add at least one");
            return None;
        }
        let mut joints = Vec::new();
        for node in robot.children().filter(|n| n.has_tag_name("joint")) {
            match self.joint(&doc, node, &index) {
                Some(joint) => joints.push(joint),
                None => ok = false,
            }
        }
        if !ok {
            return None;
        }
        let root = self.tree(&links, &joints)?;
        self.check_mimics(&joints).then_some(Robot { links, joints, root })
    }

    fn inertial(
        &self,
        doc: &roxmltree::Document,
        node: roxmltree::Node,
        link: &str,
    ) -> Option<Body> {
        let at = Self::position(doc, node);
        let what = format!("`<inertial>` of link `{link}`");
        let pose = match node.children().find(|n| n.has_tag_name("origin")) {
            Some(origin) => self.origin(doc, origin)?,
            None => Pose::identity(),
        };
        let mass = match node.children().find(|n| n.has_tag_name("mass")) {
            Some(m) => self.number(doc, m, "value", None)?,
            None => {
                self.error(&at, format!("{what} has no `<mass value=\"..\"/>`: add it (kg)"));
                return None;
            }
        };
        if mass < 0.0 {
            self.error(&at, format!("{what} has negative mass {mass}: a mass must be ≥ 0"));
            return None;
        }
        let tensor = match node.children().find(|n| n.has_tag_name("inertia")) {
            Some(i) => {
                let get = |key| self.number(doc, i, key, None);
                let (xx, xy, xz) = (get("ixx")?, get("ixy")?, get("ixz")?);
                let (yy, yz, zz) = (get("iyy")?, get("iyz")?, get("izz")?);
                [[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]
            }
            None => {
                self.error(&at, format!("{what} has no `<inertia ixx=\"..\" ixy=\"..\" ixz=\"..\" iyy=\"..\" iyz=\"..\" izz=\"..\"/>`: add it (kg·m², about the centre of mass)"));
                return None;
            }
        };
        if let Some(reason) = non_physical(&tensor) {
            self.error(
                &at,
                format!(
                    "{what}: {reason}, so no rigid body has it: check the signs (URDF's ixy is \
                     −∫xy dm) and the units (kg·m²)"
                ),
            );
            return None;
        }
        let r = pose.rotation;
        Some(Body { mass, com: pose.translation, tensor: mul(&mul(&r, &tensor), &transpose(&r)) })
    }

    fn joint(
        &self,
        doc: &roxmltree::Document,
        node: roxmltree::Node,
        index: &BTreeMap<String, usize>,
    ) -> Option<RawJoint> {
        let at = Self::position(doc, node);
        let Some(name) = node.attribute("name") else {
            self.error(&at, "`<joint>` without `name=\"..\"`: name every joint");
            return None;
        };
        let what = format!("`<joint name=\"{name}\">`");
        let kind = match node.attribute("type") {
            Some("revolute") => JointKind::Revolute,
            Some("continuous") => JointKind::Continuous,
            Some("prismatic") => JointKind::Prismatic,
            Some("fixed") => JointKind::Fixed,
            Some("floating") => JointKind::Floating,
            Some("planar") => JointKind::Planar,
            Some(other) => {
                self.error(
                    &at,
                    format!(
                        "{what} has type \"{other}\": URDF joints are \"revolute\", \"continuous\", \
                         \"prismatic\", \"fixed\", \"floating\" or \"planar\""
                    ),
                );
                return None;
            }
            None => {
                self.error(&at, format!("{what} has no `type=\"..\"`: write `type=\"revolute\"` (or continuous, prismatic, fixed, floating, planar)"));
                return None;
            }
        };
        let link_of = |tag: &str| -> Option<usize> {
            let Some(element) = node.children().find(|n| n.has_tag_name(tag)) else {
                self.error(
                    &at,
                    format!("{what} has no `<{tag} link=\"..\"/>`: name its {tag} link"),
                );
                return None;
            };
            let link = element.attribute("link").unwrap_or("");
            match index.get(link) {
                Some(&i) => Some(i),
                None => {
                    self.error(
                        &Self::position(doc, element),
                        format!("{what}: its {tag} `{link}` is not a `<link>` of this file: add the link or fix the name"),
                    );
                    None
                }
            }
        };
        let (parent, child) = (link_of("parent"), link_of("child"));
        let origin = match node.children().find(|n| n.has_tag_name("origin")) {
            Some(origin) => self.origin(doc, origin),
            None => Some(Pose::identity()),
        };
        let axis = match node.children().find(|n| n.has_tag_name("axis")) {
            Some(axis) if kind != JointKind::Fixed && kind != JointKind::Floating => {
                let a = self.triple(doc, axis, "xyz", [1.0, 0.0, 0.0]);
                a.and_then(|a| match snap_axis(a) {
                    Some(a) => Some(a),
                    None => {
                        self.error(
                            &Self::position(doc, axis),
                            format!("{what} has an axis of zero length: write a direction, like `<axis xyz=\"0 0 1\"/>`"),
                        );
                        None
                    }
                })
            }
            _ => Some([1.0, 0.0, 0.0]),
        };
        let mimic = match node.children().find(|n| n.has_tag_name("mimic")) {
            Some(m) => {
                let Some(of) = m.attribute("joint") else {
                    self.error(
                        &Self::position(doc, m),
                        format!("{what}: `<mimic>` needs `joint=\"..\"`, the joint it follows"),
                    );
                    return None;
                };
                let multiplier = self.number(doc, m, "multiplier", Some(1.0));
                let offset = self.number(doc, m, "offset", Some(0.0));
                Some((of.to_owned(), multiplier?, offset?))
            }
            None => None,
        };
        let inf = f64::INFINITY;
        let limit = match node.children().find(|n| n.has_tag_name("limit")) {
            Some(l) => {
                let get = |key, default| self.number(doc, l, key, Some(default));
                // The URDF specification's defaults: lower = upper = 0 when `<limit>` is there.
                let (lo, hi) = if kind == JointKind::Continuous {
                    (-inf, inf)
                } else {
                    (get("lower", 0.0)?, get("upper", 0.0)?)
                };
                [lo, hi, get("effort", inf)?, get("velocity", inf)?]
            }
            None => [-inf, inf, inf, inf],
        };
        Some(RawJoint {
            name: name.to_owned(),
            kind,
            parent: parent?,
            child: child?,
            origin: origin?,
            axis: axis?,
            mimic,
            limit,
            at,
        })
    }

    /// `<origin xyz=".." rpy=".."/>`.
    fn origin(&self, doc: &roxmltree::Document, node: roxmltree::Node) -> Option<Pose> {
        let xyz = self.triple(doc, node, "xyz", [0.0; 3]);
        let rpy = self.triple(doc, node, "rpy", [0.0; 3]);
        let rpy = rpy?.map(snap_angle);
        Some(Pose { rotation: rpy_matrix(rpy), translation: xyz?, rpy: Some(rpy) })
    }

    /// Three numbers in one attribute, `default` when it is absent.
    fn triple(
        &self,
        doc: &roxmltree::Document,
        node: roxmltree::Node,
        key: &str,
        default: [f64; 3],
    ) -> Option<[f64; 3]> {
        let Some(text) = node.attribute(key) else { return Some(default) };
        let values: Vec<Option<f64>> = text.split_whitespace().map(parse_finite).collect();
        match values.as_slice() {
            [Some(x), Some(y), Some(z)] => Some([*x, *y, *z]),
            _ => {
                self.error(
                    &Self::position(doc, node),
                    format!(
                        "`{key}=\"{text}\"` of `<{}>` must be three finite numbers, like `{key}=\"0 0 0.1\"`",
                        node.tag_name().name()
                    ),
                );
                None
            }
        }
    }

    /// One number in an attribute, `default` when absent (`None`: required).
    fn number(
        &self,
        doc: &roxmltree::Document,
        node: roxmltree::Node,
        key: &str,
        default: Option<f64>,
    ) -> Option<f64> {
        let tag = node.tag_name().name();
        match node.attribute(key) {
            Some(text) => parse_finite(text).or_else(|| {
                self.error(
                    &Self::position(doc, node),
                    format!("`{key}=\"{text}\"` of `<{tag}>` must be a finite number, like `{key}=\"0.5\"`"),
                );
                None
            }),
            None if default.is_some() => default,
            None => {
                self.error(&Self::position(doc, node), format!("`<{tag}>` needs `{key}=\"..\"`"));
                None
            }
        }
    }

    /// The root, after checking each link has at most one parent and every link is reached.
    fn tree(&self, links: &[(String, Body)], joints: &[RawJoint]) -> Option<usize> {
        let mut parent_joint: Vec<Option<usize>> = vec![None; links.len()];
        let mut ok = true;
        for (j, joint) in joints.iter().enumerate() {
            match parent_joint[joint.child] {
                Some(first) => {
                    self.error(
                        &joint.at,
                        format!(
                            "link `{}` is the child of two joints, `{}` and `{}`: a URDF describes a \
                             tree (close loops with constraints instead); remove one joint",
                            links[joint.child].0, joints[first].name, joint.name
                        ),
                    );
                    ok = false;
                }
                None => parent_joint[joint.child] = Some(j),
            }
        }
        if !ok {
            return None;
        }
        let roots: Vec<usize> = (0..links.len()).filter(|&l| parent_joint[l].is_none()).collect();
        let root = match roots.as_slice() {
            [root] => *root,
            [] => {
                self.error(&joints[0].at, "every link is some joint's child, so the joints form a loop: a URDF describes a tree with one root link");
                return None;
            }
            _ => {
                let names: Vec<&str> = roots.iter().map(|&l| links[l].0.as_str()).collect();
                self.error(
                    "1:1",
                    format!(
                        "the links {} are not connected: a URDF has one root link, connect the others to it with joints",
                        names.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ")
                    ),
                );
                return None;
            }
        };
        // A link not reached from the root sits on a loop of parent joints.
        let mut reached = vec![false; links.len()];
        let mut stack = vec![root];
        while let Some(l) = stack.pop() {
            reached[l] = true;
            stack.extend(
                joints.iter().filter(|j| j.parent == l && !reached[j.child]).map(|j| j.child),
            );
        }
        if let Some(l) = (0..links.len()).find(|&l| !reached[l]) {
            let j = parent_joint[l].expect("unreached links have a parent");
            self.error(
                &joints[j].at,
                format!("link `{}` is on a loop of joints: a URDF describes a tree; remove a joint of the loop", links[l].0),
            );
            return None;
        }
        Some(root)
    }

    fn check_mimics(&self, joints: &[RawJoint]) -> bool {
        let mut ok = true;
        for joint in joints {
            let Some((of, _, _)) = &joint.mimic else { continue };
            let target = joints.iter().find(|j| &j.name == of);
            let fault = match target {
                None => Some(format!("follows `{of}`, which is not a joint of this file")),
                Some(t) if t.mimic.is_some() => Some(format!(
                    "follows `{of}`, itself a mimic joint: follow the joint `{of}` follows"
                )),
                Some(t)
                    if !matches!(
                        t.kind,
                        JointKind::Revolute | JointKind::Continuous | JointKind::Prismatic
                    ) =>
                {
                    Some(format!("follows `{of}`, which has no single coordinate"))
                }
                Some(_)
                    if !matches!(
                        joint.kind,
                        JointKind::Revolute | JointKind::Continuous | JointKind::Prismatic
                    ) =>
                {
                    Some("is a mimic but not revolute, continuous or prismatic".to_owned())
                }
                Some(_) => None,
            };
            if let Some(fault) = fault {
                self.error(&joint.at, format!("`<joint name=\"{}\">` {fault}", joint.name));
                ok = false;
            }
        }
        ok
    }

    /// The links and coordinates, fixed joints welded.
    fn declare(&self, robot: &Robot) -> Option<UrdfDecl> {
        let span = self.lit.span();
        let mut out = Declare { span, constants: Vec::new(), by_value: BTreeMap::new() };
        let mut links: Vec<LinkDecl> = Vec::new();
        let mut coordinates: Vec<Ident> = Vec::new();
        let mut limits = Vec::new();
        // Link names and coordinate names are separate name spaces.
        let mut link_names: BTreeMap<String, String> = BTreeMap::new();
        let mut names: BTreeMap<String, String> = BTreeMap::new();
        // Per URDF link: the declared link it is welded into, and its pose in that link's frame.
        let mut welded: Vec<Option<(usize, Pose)>> = vec![None; robot.links.len()];
        let mut bodies: Vec<Body> = Vec::new();
        let mut coordinate_of: BTreeMap<&str, Ident> = BTreeMap::new();
        let mut ok = true;

        let root_name = self.ident(&robot.links[robot.root].0, span, "link", &mut link_names)?;
        links.push(LinkDecl {
            span,
            name: Some(root_name),
            parent: None,
            frame: Some(Vec::new()),
            inertia: None,
            replaced: None,
        });
        bodies.push(robot.links[robot.root].1);
        welded[robot.root] = Some((0, Pose::identity()));

        // Depth first, children in file order.
        let mut stack: Vec<usize> = children(robot, robot.root).into_iter().rev().collect();
        let mut deferred_mimics = Vec::new();
        while let Some(j) = stack.pop() {
            let joint = &robot.joints[j];
            let (parent_decl, parent_pose) =
                welded[joint.parent].expect("parents are visited first");
            let pose = parent_pose.compose(&joint.origin);
            if joint.kind == JointKind::Fixed {
                welded[joint.child] = Some((parent_decl, pose));
                let body = robot.links[joint.child].1.moved(&pose);
                bodies[parent_decl] = bodies[parent_decl].merged(&body);
            } else {
                let mut frame = out.pose_frame(&pose);
                let motion = match joint.mimic {
                    Some(_) => {
                        deferred_mimics.push((j, links.len()));
                        Vec::new()
                    }
                    None => {
                        let mut qs = Vec::new();
                        let suffixes: &[&str] = match joint.kind {
                            JointKind::Floating => &["_x", "_y", "_z", "_rz", "_ry", "_rx"],
                            JointKind::Planar => &["_x", "_y", "_rz"],
                            _ => &[""],
                        };
                        for suffix in suffixes {
                            let name = format!("{}{suffix}", joint.name);
                            match self.ident(&name, span, "joint", &mut names) {
                                Some(q) => qs.push(q),
                                None => ok = false,
                            }
                        }
                        if qs.len() != suffixes.len() {
                            continue;
                        }
                        if suffixes.len() == 1 {
                            coordinate_of.insert(&joint.name, qs[0].clone());
                            let [lower, upper, effort, velocity] = joint.limit;
                            if joint.limit.iter().any(|v| v.is_finite()) {
                                limits.push(LimitDecl {
                                    coordinate: qs[0].clone(),
                                    lower,
                                    upper,
                                    effort,
                                    velocity,
                                });
                            }
                        }
                        coordinates.extend(qs.iter().cloned());
                        let args: Vec<Expr> = qs.iter().map(|q| out.ident_expr(q)).collect();
                        out.motion(joint.kind, joint.axis, &args)
                    }
                };
                frame.extend(motion);
                let Some(name) =
                    self.ident(&robot.links[joint.child].0, span, "link", &mut link_names)
                else {
                    ok = false;
                    continue;
                };
                let parent_name = links[parent_decl].name.clone();
                welded[joint.child] = Some((links.len(), Pose::identity()));
                links.push(LinkDecl {
                    span,
                    name: Some(name),
                    parent: parent_name,
                    frame: Some(frame),
                    inertia: None,
                    replaced: None,
                });
                bodies.push(robot.links[joint.child].1);
            }
            stack.extend(children(robot, joint.child).into_iter().rev());
        }
        for (j, link) in deferred_mimics {
            let joint = &robot.joints[j];
            let (of, multiplier, offset) = joint.mimic.clone().expect("deferred joints are mimics");
            let q = coordinate_of.get(of.as_str()).cloned()?;
            let mut argument = out.ident_expr(&q);
            if multiplier != 1.0 {
                let m = out.number(multiplier);
                argument = binary(BinOp::Mul, m, argument, span);
            }
            if offset != 0.0 {
                let o = out.number(offset);
                argument = binary(BinOp::Add, argument, o, span);
            }
            let motion = out.motion(joint.kind, joint.axis, &[argument]);
            links[link].frame.as_mut().expect("URDF links have frames").extend(motion);
        }
        for (link, body) in links.iter_mut().zip(&bodies) {
            link.inertia = Some(out.inertia(body));
        }
        ok.then_some(UrdfDecl {
            path: self.lit.value(),
            links,
            coordinates,
            constants: out.constants,
            limits,
        })
    }

    /// A Rust identifier for a URDF name (see [`rust_name`]); two names giving the same one are an
    /// error.
    fn ident(
        &self,
        name: &str,
        span: Span,
        what: &str,
        names: &mut BTreeMap<String, String>,
    ) -> Option<Ident> {
        let Some(rust) = rust_name(name) else {
            self.error("1:1", format!("a {what} has an empty name: name it"));
            return None;
        };
        if let Some(first) = names.get(&rust) {
            if first != name {
                self.error(
                    "1:1",
                    format!(
                        "the names `{first}` and `{name}` both become `{rust}` in Rust: rename one"
                    ),
                );
                return None;
            }
        }
        names.insert(rust.clone(), name.to_owned());
        Some(Ident::new(&rust, span))
    }
}

fn children(robot: &Robot, link: usize) -> Vec<usize> {
    (0..robot.joints.len()).filter(|&j| robot.joints[j].parent == link).collect()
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

/// Builds declaration expressions, turning numbers into shared constants.
struct Declare {
    span: Span,
    constants: Vec<(Ident, f64)>,
    /// |value| bits → index into `constants`.
    by_value: BTreeMap<u64, usize>,
}

impl Declare {
    fn range(&self) -> SpanRange {
        SpanRange::single(self.span)
    }

    fn expr(&self, kind: ExprKind) -> Expr {
        Expr { kind, span: self.range() }
    }

    fn ident_expr(&self, ident: &Ident) -> Expr {
        self.expr(ExprKind::Ident(ident.clone()))
    }

    fn exact(&self, value: Rational) -> Expr {
        self.expr(ExprKind::Number(value, value.to_string()))
    }

    /// A number: 0 and ±1 exactly, anything else a constant (negated when negative).
    fn number(&mut self, value: f64) -> Expr {
        if value == 0.0 {
            return self.exact(Rational::ZERO);
        }
        let magnitude = if value.abs() == 1.0 {
            self.exact(Rational::int(1))
        } else {
            let next = self.constants.len();
            let i = *self.by_value.entry(value.abs().to_bits()).or_insert(next);
            if i == next {
                self.constants.push((Ident::new(&format!("__wip_k{i}"), self.span), value.abs()));
            }
            self.ident_expr(&self.constants[i].0.clone())
        };
        if value < 0.0 {
            self.expr(ExprKind::Neg(Box::new(magnitude)))
        } else {
            magnitude
        }
    }

    /// An angle: a snapped multiple of π/2 exactly, anything else a constant.
    fn angle(&mut self, value: f64) -> Expr {
        if let Some(k) = quarter_turns(value) {
            let k = i128::from(k);
            let half = Rational::new(k, 2).expect("a nonzero denominator");
            let pi = self.ident_expr(&Ident::new("pi", self.span));
            return binary(BinOp::Mul, self.exact(half), pi, self.span);
        }
        self.number(value)
    }

    fn elementary(&self, kind: ElementaryKind, axis: usize, argument: Expr) -> ElementaryDecl {
        let word = match (kind, axis) {
            (ElementaryKind::Rotation, 0) => "rot_x",
            (ElementaryKind::Rotation, 1) => "rot_y",
            (ElementaryKind::Rotation, _) => "rot_z",
            (ElementaryKind::Translation, 0) => "trans_x",
            (ElementaryKind::Translation, 1) => "trans_y",
            (ElementaryKind::Translation, _) => "trans_z",
        };
        ElementaryDecl { transform: Ident::new(word, self.span), kind, axis, argument }
    }

    /// `Trans(p) · Rz Ry Rx` of a pose, zero factors left out.
    fn pose_frame(&mut self, pose: &Pose) -> Vec<ElementaryDecl> {
        let mut frame = Vec::new();
        for (axis, &t) in pose.translation.iter().enumerate() {
            if t != 0.0 {
                let a = self.number(t);
                frame.push(self.elementary(ElementaryKind::Translation, axis, a));
            }
        }
        let [roll, pitch, yaw] =
            pose.rpy.unwrap_or_else(|| matrix_rpy(&pose.rotation).map(snap_angle));
        for (axis, angle) in [(2, yaw), (1, pitch), (0, roll)] {
            if angle != 0.0 {
                let a = self.angle(angle);
                frame.push(self.elementary(ElementaryKind::Rotation, axis, a));
            }
        }
        frame
    }

    /// A joint's motion about (along) `axis`, by `args` (one, or the floating/planar sets).
    fn motion(&mut self, kind: JointKind, axis: [f64; 3], args: &[Expr]) -> Vec<ElementaryDecl> {
        use ElementaryKind::{Rotation, Translation};
        if kind == JointKind::Floating {
            let kinds = [
                (Translation, 0),
                (Translation, 1),
                (Translation, 2),
                (Rotation, 2),
                (Rotation, 1),
                (Rotation, 0),
            ];
            return kinds
                .iter()
                .zip(args)
                .map(|(&(k, a), q)| self.elementary(k, a, q.clone()))
                .collect();
        }
        let along = match kind {
            JointKind::Prismatic => Translation,
            _ => Rotation,
        };
        // Along ±x, ±y or ±z: one factor (a planar joint's in-plane axes are those of R_a).
        if let Some(k) = (0..3).find(|&k| axis[k].abs() == 1.0 && kind != JointKind::Planar) {
            let q = if axis[k] < 0.0 {
                self.expr(ExprKind::Neg(Box::new(args[0].clone())))
            } else {
                args[0].clone()
            };
            return vec![self.elementary(along, k, q)];
        }
        let theta = axis[2].clamp(-1.0, 1.0).acos();
        let phi = if axis[0] == 0.0 && axis[1] == 0.0 { 0.0 } else { axis[1].atan2(axis[0]) };
        let mut frame = Vec::new();
        let (phi_e, theta_e) = (self.angle(phi), self.angle(theta));
        let neg = |e: &Expr| Expr { kind: ExprKind::Neg(Box::new(e.clone())), span: e.span };
        if phi != 0.0 {
            frame.push(self.elementary(Rotation, 2, phi_e.clone()));
        }
        if theta != 0.0 {
            frame.push(self.elementary(Rotation, 1, theta_e.clone()));
        }
        if kind == JointKind::Planar {
            frame.push(self.elementary(Translation, 0, args[0].clone()));
            frame.push(self.elementary(Translation, 1, args[1].clone()));
            frame.push(self.elementary(Rotation, 2, args[2].clone()));
        } else {
            frame.push(self.elementary(along, 2, args[0].clone()));
        }
        if theta != 0.0 {
            frame.push(self.elementary(Rotation, 1, neg(&theta_e)));
        }
        if phi != 0.0 {
            frame.push(self.elementary(Rotation, 2, neg(&phi_e)));
        }
        frame
    }

    fn inertia(&mut self, body: &Body) -> InertiaDecl {
        let mass = self.number(body.mass);
        let com = body.com.map(|c| self.number(c));
        // Rotating and welding round each triangle differently: the mean is the symmetric tensor.
        let t = &body.tensor;
        let tensor = [0, 1, 2].map(|r| [0, 1, 2].map(|c| self.number((t[r][c] + t[c][r]) / 2.0)));
        InertiaDecl::Rigid {
            mass,
            com: Some(com),
            tensor: Some(TensorDecl::Full(MatrixDecl { entries: tensor, span: self.range() })),
        }
    }
}

fn binary(op: BinOp, a: Expr, b: Expr, span: Span) -> Expr {
    Expr { kind: ExprKind::Binary(op, Box::new(a), Box::new(b)), span: SpanRange::single(span) }
}

fn parse_finite(text: &str) -> Option<f64> {
    text.trim().parse::<f64>().ok().filter(|v| v.is_finite())
}

/// The multiple of π/2 within [`SNAP_ANGLE`], or the angle itself.
fn snap_angle(angle: f64) -> f64 {
    let quarter = (angle / std::f64::consts::FRAC_PI_2).round();
    if (angle - quarter * std::f64::consts::FRAC_PI_2).abs() < SNAP_ANGLE {
        // Exact for the π/2 multiples: `angle` and `Declare::angle` recognise the same value.
        quarter * std::f64::consts::FRAC_PI_2
    } else {
        angle
    }
}

/// Normalised, components below [`SNAP_AXIS`] dropped; `None` for a zero vector.
fn snap_axis(a: [f64; 3]) -> Option<[f64; 3]> {
    let norm = |a: [f64; 3]| (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    let n = norm(a);
    if n == 0.0 {
        return None;
    }
    let a = a.map(|c| if (c / n).abs() < SNAP_AXIS { 0.0 } else { c / n });
    let n = norm(a);
    let a = a.map(|c| c / n);
    // An axis along a coordinate axis is exactly that axis.
    Some(match (0..3).find(|&k| a[k].abs() > 1.0 - 1e-15) {
        Some(k) => {
            let mut e = [0.0; 3];
            e[k] = a[k].signum();
            e
        }
        None => a,
    })
}

/// Why a tensor about the centre of mass cannot be a body's, if it cannot.
fn non_physical(i: &[[f64; 3]; 3]) -> Option<String> {
    // The runtime's `PHYSICAL_TOLERANCE`: thin rods and point masses sit on the boundary.
    let scale = i.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    let tol = 1e-9 * scale;
    for (k, axis) in ["xx", "yy", "zz"].iter().enumerate() {
        if i[k][k] < -tol {
            return Some(format!("i{axis} = {} is negative", i[k][k]));
        }
    }
    // Σ = tr(I)/2·E − I = ∫ r rᵀ dm must be positive semidefinite (the triangle inequality and
    // more): every principal minor ≥ 0.
    let half = (i[0][0] + i[1][1] + i[2][2]) / 2.0;
    let mut s = [[0.0; 3]; 3];
    for r in 0..3 {
        for c in 0..3 {
            s[r][c] = if r == c { half } else { 0.0 } - i[r][c];
        }
    }
    let minors2 = [(0, 1), (0, 2), (1, 2)].map(|(a, b)| s[a][a] * s[b][b] - s[a][b] * s[a][b]);
    let det = s[0][0] * (s[1][1] * s[2][2] - s[1][2] * s[2][1])
        - s[0][1] * (s[1][0] * s[2][2] - s[1][2] * s[2][0])
        + s[0][2] * (s[1][0] * s[2][1] - s[1][1] * s[2][0]);
    let bad = (0..3).any(|k| s[k][k] < -tol)
        || minors2.iter().any(|&m| m < -tol * scale)
        || det < -tol * scale * scale;
    // `bad` is decided with the runtime's tolerance; a zero tensor (a point mass) passes.
    bad.then(|| "the moments of inertia violate the triangle inequality (or the products are too large for the moments)".to_owned())
}

impl Pose {
    fn identity() -> Pose {
        Pose { rotation: IDENTITY, translation: [0.0; 3], rpy: Some([0.0; 3]) }
    }

    /// `self · other`.
    fn compose(&self, other: &Pose) -> Pose {
        let rotation = mul(&self.rotation, &other.rotation);
        let moved = apply(&self.rotation, &other.translation);
        let translation = [0, 1, 2].map(|k| self.translation[k] + moved[k]);
        let rpy = if self.rotation == IDENTITY { other.rpy } else { None };
        Pose { rotation, translation, rpy }
    }
}

impl Body {
    /// This body seen from a frame in which its own frame has pose `pose`.
    fn moved(&self, pose: &Pose) -> Body {
        let r = pose.rotation;
        let c = apply(&r, &self.com);
        Body {
            mass: self.mass,
            com: [0, 1, 2].map(|k| c[k] + pose.translation[k]),
            tensor: mul(&mul(&r, &self.tensor), &transpose(&r)),
        }
    }

    /// Two bodies in the same axes, welded: masses add, centres of mass average, and the tensors
    /// about the common centre add by the parallel-axis theorem.
    fn merged(&self, other: &Body) -> Body {
        let mass = self.mass + other.mass;
        if mass == 0.0 {
            return Body::default();
        }
        let com = [0, 1, 2].map(|k| (self.mass * self.com[k] + other.mass * other.com[k]) / mass);
        let shifted = |b: &Body| {
            let d = [0, 1, 2].map(|k| b.com[k] - com[k]);
            let d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            let mut t = b.tensor;
            for r in 0..3 {
                for c in 0..3 {
                    t[r][c] += b.mass * (if r == c { d2 } else { 0.0 } - d[r] * d[c]);
                }
            }
            t
        };
        let (a, b) = (shifted(self), shifted(other));
        let mut tensor = [[0.0; 3]; 3];
        for r in 0..3 {
            for c in 0..3 {
                tensor[r][c] = a[r][c] + b[r][c];
            }
        }
        Body { mass, com, tensor }
    }
}

const IDENTITY: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

fn mul(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut out = [[0.0; 3]; 3];
    for r in 0..3 {
        for c in 0..3 {
            out[r][c] = (0..3).map(|k| a[r][k] * b[k][c]).sum();
        }
    }
    out
}

fn transpose(a: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    [0, 1, 2].map(|r| [0, 1, 2].map(|c| a[c][r]))
}

fn apply(a: &[[f64; 3]; 3], v: &[f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|r| (0..3).map(|k| a[r][k] * v[k]).sum())
}

/// `Rz(yaw) Ry(pitch) Rx(roll)` of `[roll, pitch, yaw]`, with exact entries at multiples of π/2.
fn rpy_matrix([roll, pitch, yaw]: [f64; 3]) -> [[f64; 3]; 3] {
    let (sr, cr) = sin_cos(roll);
    let (sp, cp) = sin_cos(pitch);
    let (sy, cy) = sin_cos(yaw);
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

/// sin and cos, exact at multiples of π/2 (as the symbolic engine evaluates them).
fn sin_cos(angle: f64) -> (f64, f64) {
    if let Some(k) = quarter_turns(angle) {
        match k.rem_euclid(4) {
            0 => (0.0, 1.0),
            1 => (1.0, 0.0),
            2 => (0.0, -1.0),
            _ => (-1.0, 0.0),
        }
    } else {
        angle.sin_cos()
    }
}

/// `k` when `angle` is exactly `k · π/2` (as [`snap_angle`] leaves a snapped angle).
fn quarter_turns(angle: f64) -> Option<i64> {
    let k = (angle / std::f64::consts::FRAC_PI_2).round();
    (k.abs() < 1e6 && angle == k * std::f64::consts::FRAC_PI_2).then_some(k as i64)
}

/// `[roll, pitch, yaw]` with `r = Rz(yaw) Ry(pitch) Rx(roll)`.
fn matrix_rpy(r: &[[f64; 3]; 3]) -> [f64; 3] {
    let pitch = (-r[2][0]).atan2((r[0][0] * r[0][0] + r[1][0] * r[1][0]).sqrt());
    if (r[0][0] * r[0][0] + r[1][0] * r[1][0]).sqrt() > 1e-12 {
        [r[2][1].atan2(r[2][2]), pitch, r[1][0].atan2(r[0][0])]
    } else {
        // Gimbal lock: only roll − yaw (or roll + yaw) is defined; put it all in roll.
        [(-r[1][2]).atan2(r[1][1]), pitch, 0.0]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> bool {
        a.iter().flatten().zip(b.iter().flatten()).all(|(x, y)| (x - y).abs() < 1e-12)
    }

    #[test]
    fn rpy_round_trips_through_the_matrix() {
        for rpy in [[0.3, -0.4, 1.2], [0.0, std::f64::consts::FRAC_PI_2, 0.7], [2.0, 0.1, -3.0]] {
            let r = rpy_matrix(rpy);
            assert!(close(&rpy_matrix(matrix_rpy(&r)), &r), "{rpy:?}");
        }
    }

    #[test]
    fn snapping_keeps_other_angles() {
        assert_eq!(snap_angle(1.57079632679), std::f64::consts::FRAC_PI_2);
        assert_eq!(snap_angle(-3.14159265359), -std::f64::consts::PI);
        assert_eq!(snap_angle(0.5235987755982988), 0.5235987755982988);
        assert_eq!(snap_axis([0.0, 0.0, -2.0]), Some([0.0, 0.0, -1.0]));
        assert_eq!(snap_axis([0.0, 0.0, 0.0]), None);
        let a = snap_axis([0.0, 0.6, 0.8]).unwrap();
        assert!((a[1] - 0.6).abs() < 1e-15 && (a[2] - 0.8).abs() < 1e-15);
    }

    #[test]
    fn names_become_identifiers() {
        assert_eq!(rust_name("shoulder_pan_joint").as_deref(), Some("shoulder_pan_joint"));
        assert_eq!(rust_name("arm-link.1").as_deref(), Some("arm_link_1"));
        assert_eq!(rust_name("3dof").as_deref(), Some("j_3dof"));
        assert_eq!(rust_name("type").as_deref(), Some("type_"));
        assert_eq!(rust_name(""), None);
    }

    #[test]
    fn welding_adds_the_parallel_axis_terms() {
        // Two unit point masses at x = ±1: mass 2 at the origin, I_yy = I_zz = 2.
        let a = Body { mass: 1.0, com: [1.0, 0.0, 0.0], tensor: [[0.0; 3]; 3] };
        let b = Body { mass: 1.0, com: [-1.0, 0.0, 0.0], tensor: [[0.0; 3]; 3] };
        let m = a.merged(&b);
        assert_eq!(m.mass, 2.0);
        assert_eq!(m.com, [0.0; 3]);
        assert!(close(&m.tensor, &[[0.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 2.0]]));
    }

    #[test]
    fn non_physical_tensors_are_named() {
        assert!(non_physical(&[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]).is_none());
        assert!(non_physical(&[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 3.0]]).is_some());
        assert!(non_physical(&[[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]).is_some());
    }
}
