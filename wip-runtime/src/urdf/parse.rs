//! Stage 1: URDF text → [`Description`], every element checked where it is written, so that each
//! error names its line. Nothing here decides coordinates or merges links; see `assemble`.

use nalgebra::{Matrix3, Vector3};
use roxmltree::{Document, Node};
use std::collections::BTreeMap;

use super::error::UrdfError;
use super::pose::{rotation_rpy, Pose};
use crate::spatial::SpatialInertia;
use crate::PHYSICAL_TOLERANCE;

/// Angles this close (rad) to a multiple of π/2 are that multiple: `1.57079632679` is π/2.
const ANGLE_SNAP: f64 = 1e-6;
/// Axis components this small (after normalizing) are zero: `0 1e-12 1` is the z axis.
const AXIS_SNAP: f64 = 1e-9;

/// A URDF joint type (`<joint type="...">`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum JointKind {
    Revolute,
    Continuous,
    Prismatic,
    Fixed,
    Floating,
    Planar,
}

impl JointKind {
    /// Revolute, continuous or prismatic: one coordinate along or about the axis.
    pub(super) fn is_single(self) -> bool {
        matches!(self, Self::Revolute | Self::Continuous | Self::Prismatic)
    }
}

/// Where an element is written, for errors raised after parsing.
#[derive(Clone, Debug)]
pub(super) struct Place {
    pub line: u32,
    pub column: u32,
    pub element: String,
}

impl Place {
    pub(super) fn error(&self, message: String) -> UrdfError {
        UrdfError::Document {
            path: None,
            line: self.line,
            column: self.column,
            element: self.element.clone(),
            message,
        }
    }
}

/// A `<link>`: its name and its inertia in the link frame.
#[derive(Clone, Debug)]
pub(super) struct LinkDecl {
    pub name: String,
    pub inertia: SpatialInertia<f64>,
}

/// `<limit lower upper effort velocity>`, each attribute optional.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct LimitDecl {
    pub lower: Option<f64>,
    pub upper: Option<f64>,
    pub effort: Option<f64>,
    pub velocity: Option<f64>,
}

/// `<mimic joint multiplier offset>`: `q = multiplier · q_joint + offset`.
#[derive(Clone, Copy, Debug)]
pub(super) struct MimicDecl {
    /// Index into [`Description::joints`].
    pub joint: usize,
    pub multiplier: f64,
    pub offset: f64,
}

/// A `<joint>`, names resolved to indices.
#[derive(Clone, Debug)]
pub(super) struct JointDecl {
    pub name: String,
    pub kind: JointKind,
    /// Indices into [`Description::links`].
    pub parent: usize,
    pub child: usize,
    /// The joint frame in the parent link frame.
    pub origin: Pose,
    /// Unit axis in the joint frame, snapped; `(1, 0, 0)` if not written, unused by fixed and
    /// floating joints.
    pub axis: Vector3<f64>,
    /// `None` if there is no `<limit>` element.
    pub limit: Option<LimitDecl>,
    pub mimic: Option<MimicDecl>,
    pub place: Place,
}

/// A parsed URDF: links and joints in file order, the tree checked.
#[derive(Clone, Debug)]
pub(super) struct Description {
    pub name: String,
    pub links: Vec<LinkDecl>,
    pub joints: Vec<JointDecl>,
    pub root: usize,
    /// Per link, its child joints in file order.
    pub children: Vec<Vec<usize>>,
}

/// The reader of one document: turns node positions into errors.
struct Reader<'a, 'input> {
    doc: &'a Document<'input>,
}

impl<'a, 'input> Reader<'a, 'input> {
    fn place(&self, node: Node<'a, 'input>) -> Place {
        let pos = self.doc.text_pos_at(node.range().start);
        Place { line: pos.row, column: pos.col, element: describe(node) }
    }

    fn error(&self, node: Node<'a, 'input>, message: String) -> UrdfError {
        self.place(node).error(message)
    }

    /// A required attribute.
    fn attribute(&self, node: Node<'a, 'input>, name: &str) -> Result<&'a str, UrdfError> {
        node.attribute(name).ok_or_else(|| {
            self.error(node, format!("missing attribute `{name}`: write `{name}=\"…\"`"))
        })
    }

    /// One finite number.
    fn number(&self, node: Node<'a, 'input>, name: &str, text: &str) -> Result<f64, UrdfError> {
        let value: f64 = text.trim().parse().map_err(|_| {
            self.error(node, format!("`{name}=\"{text}\"` is not a number: write a decimal number"))
        })?;
        if !value.is_finite() {
            return Err(self.error(
                node,
                format!("`{name}=\"{text}\"` is not finite: write a finite decimal number"),
            ));
        }
        Ok(value)
    }

    /// An optional numeric attribute.
    fn optional_number(
        &self,
        node: Node<'a, 'input>,
        name: &str,
    ) -> Result<Option<f64>, UrdfError> {
        node.attribute(name).map(|text| self.number(node, name, text)).transpose()
    }

    /// A numeric attribute with a default.
    fn number_or(
        &self,
        node: Node<'a, 'input>,
        name: &str,
        default: f64,
    ) -> Result<f64, UrdfError> {
        Ok(self.optional_number(node, name)?.unwrap_or(default))
    }

    /// Three finite numbers separated by white space, `default` if the attribute is absent.
    fn triple(
        &self,
        node: Node<'a, 'input>,
        name: &str,
        default: Vector3<f64>,
    ) -> Result<Vector3<f64>, UrdfError> {
        let Some(text) = node.attribute(name) else { return Ok(default) };
        let parts: Vec<&str> = text.split_whitespace().collect();
        if parts.len() != 3 {
            return Err(self.error(
                node,
                format!("`{name}=\"{text}\"` must hold three numbers separated by spaces"),
            ));
        }
        let mut v = Vector3::zeros();
        for (k, part) in parts.iter().enumerate() {
            v[k] = self.number(node, name, part)?;
        }
        Ok(v)
    }

    /// `<origin xyz rpy>`: `Trans(xyz) · Rz(yaw) · Ry(pitch) · Rx(roll)`, identity if absent, each
    /// angle snapped to a multiple of π/2 if within [`ANGLE_SNAP`].
    fn origin(&self, parent: Node<'a, 'input>) -> Result<Pose, UrdfError> {
        let Some(node) = child(parent, "origin") else { return Ok(Pose::identity()) };
        let xyz = self.triple(node, "xyz", Vector3::zeros())?;
        let rpy = self.triple(node, "rpy", Vector3::zeros())?.map(snap_angle);
        Ok(Pose { rotation: rotation_rpy(rpy), translation: xyz })
    }

    /// `<inertial>`: the inertia of a link in its frame, checked physical.
    fn inertial(&self, link: Node<'a, 'input>) -> Result<SpatialInertia<f64>, UrdfError> {
        // No `<inertial>`: a massless link (a frame), as in Pinocchio and urdfdom.
        let Some(node) = child(link, "inertial") else { return Ok(SpatialInertia::zeros()) };
        let com = self.origin(node)?;
        let mass_node = child(node, "mass")
            .ok_or_else(|| self.error(node, "missing `<mass value=\"…\"/>`".to_string()))?;
        let mass = self.number(mass_node, "value", self.attribute(mass_node, "value")?)?;
        // A negative mass has no physical meaning and makes M indefinite.
        if mass < 0.0 {
            return Err(
                self.error(mass_node, format!("mass {mass} kg is negative: write a mass ≥ 0"))
            );
        }
        let inertia_node = child(node, "inertia").ok_or_else(|| {
            self.error(
                node,
                "missing `<inertia ixx=\"…\" ixy=\"…\" ixz=\"…\" iyy=\"…\" iyz=\"…\" izz=\"…\"/>`"
                    .to_string(),
            )
        })?;
        let mut entries = [0.0; 6];
        for (k, name) in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"].iter().enumerate() {
            entries[k] = self.number(inertia_node, name, self.attribute(inertia_node, name)?)?;
        }
        let [ixx, ixy, ixz, iyy, iyz, izz] = entries;
        let inertia_com = Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz);
        self.check_inertia(inertia_node, &inertia_com)?;
        // The COM frame's axes in the link frame: I = R I_urdf Rᵀ about the COM, in link axes;
        // then about the link origin, I_O = I_C − m c× c× (parallel axes), h = m c.
        let c = com.translation;
        let rotational_com = com.rotation * inertia_com * com.rotation.transpose();
        let cx = c.cross_matrix();
        Ok(SpatialInertia {
            mass,
            first_moment: c * mass,
            rotational: rotational_com - cx * cx * mass,
        })
    }

    /// The principal moments `λ` of the inertia about the centre of mass must be those of a body:
    /// `λ ≥ 0` (positive semi-definite) and `λ_a + λ_b ≥ λ_c` (the triangle inequality, as each
    /// `λ_a + λ_b − λ_c = 2 ∫ r_c² dm`). Either violation makes some motion have negative kinetic
    /// energy. Rounding-level violations, below [`PHYSICAL_TOLERANCE`] relative to the largest
    /// entry, are boundary cases (a rod, a point mass) and pass.
    fn check_inertia(
        &self,
        node: Node<'a, 'input>,
        inertia: &Matrix3<f64>,
    ) -> Result<(), UrdfError> {
        let tolerance = PHYSICAL_TOLERANCE * inertia.amax();
        let mut moments: Vec<f64> = inertia.symmetric_eigenvalues().iter().copied().collect();
        moments.sort_by(f64::total_cmp);
        let (small, middle, large) = (moments[0], moments[1], moments[2]);
        if small < -tolerance {
            return Err(self.error(
                node,
                format!(
                    "inertia is not positive semi-definite (principal moment {small:e} kg m^2 < 0): \
                     write the inertia about the centre of mass, in the `<inertial><origin>` frame"
                ),
            ));
        }
        if small + middle < large - tolerance {
            return Err(self.error(
                node,
                format!(
                    "inertia violates the triangle inequality: principal moments {small:e} + \
                     {middle:e} < {large:e} kg m^2, which no body has"
                ),
            ));
        }
        Ok(())
    }

    /// `<axis xyz>` of a joint: normalized, components below [`AXIS_SNAP`] zeroed, renormalized.
    fn axis(&self, joint: Node<'a, 'input>) -> Result<Vector3<f64>, UrdfError> {
        let Some(node) = child(joint, "axis") else { return Ok(Vector3::x()) };
        let axis = self.triple(node, "xyz", Vector3::x())?;
        let norm = axis.norm();
        // A zero axis names no direction; the test is exact since any other length is scaled away.
        if norm == 0.0 || !norm.is_finite() {
            return Err(self.error(
                node,
                format!(
                    "axis `{}` has zero length: write a direction, e.g. `xyz=\"0 0 1\"`",
                    node.attribute("xyz").unwrap_or_default()
                ),
            ));
        }
        let snapped = (axis / norm).map(|c| if c.abs() < AXIS_SNAP { 0.0 } else { c });
        Ok(snapped / snapped.norm())
    }

    fn limit(&self, joint: Node<'a, 'input>) -> Result<Option<LimitDecl>, UrdfError> {
        let Some(node) = child(joint, "limit") else { return Ok(None) };
        Ok(Some(LimitDecl {
            lower: self.optional_number(node, "lower")?,
            upper: self.optional_number(node, "upper")?,
            effort: self.optional_number(node, "effort")?,
            velocity: self.optional_number(node, "velocity")?,
        }))
    }
}

/// `1.57079632679` → π/2: within [`ANGLE_SNAP`] of `k π/2`, the angle is `k · (π/2)`.
pub(super) fn snap_angle(angle: f64) -> f64 {
    let quarter = core::f64::consts::FRAC_PI_2;
    let k = (angle / quarter).round();
    if (angle - k * quarter).abs() < ANGLE_SNAP {
        k * quarter
    } else {
        angle
    }
}

/// The first child element called `tag`.
fn child<'a, 'input>(node: Node<'a, 'input>, tag: &str) -> Option<Node<'a, 'input>> {
    node.children().find(|c| c.is_element() && c.tag_name().name() == tag)
}

/// `<joint name="elbow">`, or `<origin> in <joint name="elbow">` for an unnamed element.
fn describe(node: Node<'_, '_>) -> String {
    let tag = node.tag_name().name();
    if let Some(name) = node.attribute("name") {
        return format!("<{tag} name=\"{name}\">");
    }
    match node.parent_element() {
        Some(parent) if parent.parent_element().is_some() => {
            format!("<{tag}> in {}", describe(parent))
        }
        _ => format!("<{tag}>"),
    }
}

/// Parses and checks a URDF document.
pub(super) fn parse(text: &str) -> Result<Description, UrdfError> {
    let doc = Document::parse(text).map_err(|error| {
        let pos = error.pos();
        UrdfError::Document {
            path: None,
            line: pos.row,
            column: pos.col,
            element: "document".to_string(),
            message: format!("malformed XML: {error}"),
        }
    })?;
    let reader = Reader { doc: &doc };
    let robot = doc.root_element();
    if robot.tag_name().name() != "robot" {
        return Err(reader.error(
            robot,
            "the root element must be `<robot name=\"…\">`, the URDF top level".to_string(),
        ));
    }
    let name = robot.attribute("name").unwrap_or_default().to_string();

    // Links: `<link name="…">` directly under `<robot>`, names unique.
    let mut links = Vec::new();
    let mut link_index = BTreeMap::new();
    let mut link_nodes = Vec::new();
    for node in robot.children().filter(|n| n.is_element() && n.tag_name().name() == "link") {
        let link_name = reader.attribute(node, "name")?;
        if link_index.insert(link_name, links.len()).is_some() {
            return Err(reader.error(
                node,
                format!("a second link named `{link_name}`: give every link its own name"),
            ));
        }
        links.push(LinkDecl { name: link_name.to_string(), inertia: reader.inertial(node)? });
        link_nodes.push(node);
    }
    if links.is_empty() {
        return Err(reader.error(robot, "no `<link>`: a robot needs at least one link".to_string()));
    }

    // Joints, first pass: everything but mimic, which may name a joint written later.
    let mut joints: Vec<JointDecl> = Vec::new();
    let mut joint_nodes = Vec::new();
    let mut joint_index = BTreeMap::new();
    let mut parent_joint: Vec<Option<usize>> = vec![None; links.len()];
    for node in robot.children().filter(|n| n.is_element() && n.tag_name().name() == "joint") {
        let joint_name = reader.attribute(node, "name")?;
        if joint_name.is_empty() {
            return Err(reader.error(node, "empty joint name: write `name=\"…\"`".to_string()));
        }
        if joint_index.insert(joint_name, joints.len()).is_some() {
            return Err(reader.error(
                node,
                format!("a second joint named `{joint_name}`: give every joint its own name"),
            ));
        }
        let type_text = reader.attribute(node, "type")?;
        let kind = match type_text {
            "revolute" => JointKind::Revolute,
            "continuous" => JointKind::Continuous,
            "prismatic" => JointKind::Prismatic,
            "fixed" => JointKind::Fixed,
            "floating" => JointKind::Floating,
            "planar" => JointKind::Planar,
            other => {
                return Err(reader.error(
                    node,
                    format!(
                        "unknown joint type `{other}`: write one of `revolute`, `continuous`, \
                         `prismatic`, `fixed`, `floating`, `planar`"
                    ),
                ))
            }
        };
        let link_of = |role: &str| -> Result<usize, UrdfError> {
            let element = child(node, role)
                .ok_or_else(|| reader.error(node, format!("missing `<{role} link=\"…\"/>`")))?;
            let link = reader.attribute(element, "link")?;
            link_index.get(link).copied().ok_or_else(|| {
                reader.error(
                    element,
                    format!("no link named `{link}`: write the name of a `<link>` of this robot"),
                )
            })
        };
        let (parent, child_link) = (link_of("parent")?, link_of("child")?);
        // A link with two parent joints would close a loop or have two poses; URDF is a tree.
        if let Some(first) = parent_joint[child_link] {
            return Err(reader.error(
                node,
                format!(
                    "link `{}` already has parent joint `{}`: a link has at most one parent \
                     (URDF describes trees; close loops with constraints instead)",
                    links[child_link].name, joints[first].name
                ),
            ));
        }
        parent_joint[child_link] = Some(joints.len());
        // Fixed and floating joints have no axis; urdfdom ignores it there too (TIAGo writes
        // `<axis xyz="0 0 0"/>` on fixed joints).
        let axis = match kind {
            JointKind::Fixed | JointKind::Floating => Vector3::x(),
            _ => reader.axis(node)?,
        };
        joints.push(JointDecl {
            name: joint_name.to_string(),
            kind,
            parent,
            child: child_link,
            origin: reader.origin(node)?,
            axis,
            limit: reader.limit(node)?,
            mimic: None,
            place: reader.place(node),
        });
        joint_nodes.push(node);
    }

    // Mimic, second pass: `q = multiplier · q_joint + offset` needs the named joint to have one
    // coordinate of its own, so mimicking is allowed from and to 1-coordinate joints only, and
    // never of a mimic (chains would make the order of substitution matter).
    for (j, node) in joint_nodes.iter().enumerate() {
        let Some(mimic) = child(*node, "mimic") else { continue };
        if !joints[j].kind.is_single() {
            return Err(reader.error(
                mimic,
                "only revolute, continuous and prismatic joints can mimic: remove `<mimic>`"
                    .to_string(),
            ));
        }
        let target = reader.attribute(mimic, "joint")?;
        let Some(&k) = joint_index.get(target) else {
            return Err(reader.error(
                mimic,
                format!("no joint named `{target}` to mimic: write the name of a `<joint>`"),
            ));
        };
        if !joints[k].kind.is_single() {
            return Err(reader.error(
                mimic,
                format!(
                    "joint `{target}` has no single coordinate to mimic: mimic a revolute, \
                     continuous or prismatic joint"
                ),
            ));
        }
        if child(joint_nodes[k], "mimic").is_some() {
            return Err(reader.error(
                mimic,
                format!(
                    "joint `{target}` is itself a mimic: mimic the joint it follows, with the \
                     multipliers and offsets composed"
                ),
            ));
        }
        joints[j].mimic = Some(MimicDecl {
            joint: k,
            multiplier: reader.number_or(mimic, "multiplier", 1.0)?,
            offset: reader.number_or(mimic, "offset", 0.0)?,
        });
    }

    // The root is the one link that is no joint's child; with one parent per link, the links
    // then form a tree exactly when every link is reachable from the root.
    let roots: Vec<usize> = (0..links.len()).filter(|&l| parent_joint[l].is_none()).collect();
    let root = match roots.as_slice() {
        [root] => *root,
        [] => {
            return Err(reader.error(
                robot,
                "every link is some joint's child, so the joints form a loop and there is no \
                 root link: URDF describes trees"
                    .to_string(),
            ))
        }
        [_, second, ..] => {
            let names: Vec<&str> = roots.iter().map(|&l| links[l].name.as_str()).collect();
            return Err(reader.error(
                link_nodes[*second],
                format!(
                    "several root links ({}): connect every link but one to a parent with a \
                     `<joint>`",
                    names.join(", ")
                ),
            ));
        }
    };
    let mut children = vec![Vec::new(); links.len()];
    for (j, joint) in joints.iter().enumerate() {
        children[joint.parent].push(j);
    }
    let mut reached = vec![false; links.len()];
    let mut stack = vec![root];
    while let Some(link) = stack.pop() {
        reached[link] = true;
        stack.extend(children[link].iter().map(|&j| joints[j].child));
    }
    if let Some(lost) = (0..links.len()).find(|&l| !reached[l]) {
        let j = parent_joint[lost].unwrap_or_default();
        return Err(reader.error(
            joint_nodes[j],
            format!(
                "link `{}` is on a loop of joints not connected to the root `{}`: URDF \
                 describes trees",
                links[lost].name, links[root].name
            ),
        ));
    }
    Ok(Description { name, links, joints, root, children })
}
