//! The XML: links, joints and their numbers, checked element by element, and the tree.

use std::collections::BTreeMap;

use syn::LitStr;

use super::geometry::{mul, rpy_matrix, snap_angle, snap_axis, transpose, Body, Pose};
use crate::ctxt::Ctxt;

/// A joint as the file gives it, numbers in f64.
pub(super) struct RawJoint {
    pub(super) name: String,
    pub(super) kind: JointKind,
    pub(super) parent: usize,
    pub(super) child: usize,
    pub(super) origin: Pose,
    pub(super) axis: [f64; 3],
    pub(super) mimic: Option<(String, f64, f64)>,
    pub(super) limit: [f64; 4],
    pub(super) at: String,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(super) enum JointKind {
    Revolute,
    Continuous,
    Prismatic,
    Fixed,
    Floating,
    Planar,
}

pub(super) struct Robot {
    pub(super) links: Vec<(String, Body)>,
    pub(super) joints: Vec<RawJoint>,
    pub(super) root: usize,
}

pub(super) struct Reader<'a> {
    pub(super) cx: &'a Ctxt,
    pub(super) lit: &'a LitStr,
    pub(super) file: String,
}

impl Reader<'_> {
    pub(super) fn error(&self, at: &str, message: impl std::fmt::Display) {
        self.cx.error_spanned_by(self.lit, format!("{}:{at}: {message}", self.file));
    }

    pub(super) fn position(doc: &roxmltree::Document, node: roxmltree::Node) -> String {
        let pos = doc.text_pos_at(node.range().start);
        format!("{}:{}", pos.row, pos.col)
    }

    pub(super) fn parse(&self, text: &str) -> Option<Robot> {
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
}

fn parse_finite(text: &str) -> Option<f64> {
    text.trim().parse::<f64>().ok().filter(|v| v.is_finite())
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn non_physical_tensors_are_named() {
        assert!(non_physical(&[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]).is_none());
        assert!(non_physical(&[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 3.0]]).is_some());
        assert!(non_physical(&[[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]).is_some());
    }
}
