//! Stage 2: [`Description`] (+ base) → [`Assembly`], the tree the numerical algorithms run on:
//! fixed joints welded away, multi-coordinate joints split into 1-DoF joints about general axes,
//! coordinates named and ordered, mimic joints mapped to the coordinate they follow.

use std::collections::BTreeMap;

use nalgebra::Vector3;

use super::error::UrdfError;
use super::parse::{Description, JointKind, Place};
use super::pose::Pose;
use super::JointLimits;
use crate::spatial::SpatialInertia;
use crate::ElementaryKind;

/// One 1-DoF joint of the full tree and the body after it.
#[derive(Clone, Debug)]
pub(super) struct Primitive {
    /// The primitive whose body this one is attached to; `None` for the world.
    pub parent: Option<usize>,
    /// The joint frame in the parent body frame.
    pub placement: Pose,
    pub kind: ElementaryKind,
    /// Unit axis in the joint frame (the same in the frame after the motion).
    pub axis: Vector3<f64>,
    /// The inertia of the body after the joint, in its frame: the links welded to it.
    pub inertia: SpatialInertia<f64>,
}

/// Where a full coordinate (one per primitive) takes its value from: `q_full = multiplier ·
/// q[coordinate] + offset`.
#[derive(Clone, Copy, Debug)]
pub(super) struct Reduction {
    pub coordinate: usize,
    pub multiplier: f64,
    pub offset: f64,
}

/// The full tree and its map to the coordinates.
#[derive(Clone, Debug)]
pub(super) struct Assembly {
    /// In traversal order: every parent before its children.
    pub primitives: Vec<Primitive>,
    /// One per primitive.
    pub reductions: Vec<Reduction>,
    pub coordinates: Vec<String>,
    pub limits: Vec<JointLimits>,
    /// Link names in traversal order.
    pub links: Vec<String>,
    /// Per link (same order): the primitive whose body carries it (`None`: the world) and the
    /// link frame in that body's frame.
    pub link_frames: Vec<(Option<usize>, Pose)>,
}

/// Rust's strict, reserved and edition-2024 keywords: a coordinate becomes a field or argument
/// name of generated code, so `type` is written `type_`.
const RUST_KEYWORDS: &[&str] = &[
    "as", "break", "const", "continue", "crate", "else", "enum", "extern", "false", "fn", "for",
    "if", "impl", "in", "let", "loop", "match", "mod", "move", "mut", "pub", "ref", "return",
    "self", "Self", "static", "struct", "super", "trait", "true", "type", "unsafe", "use", "where",
    "while", "async", "await", "dyn", "abstract", "become", "box", "do", "final", "macro",
    "override", "priv", "typeof", "unsized", "virtual", "yield", "try", "gen",
];

/// A URDF name as a Rust identifier: every character outside `[A-Za-z0-9_]` becomes `_`, a
/// leading digit gets `j_` in front, a keyword gets `_` behind.
pub(super) fn coordinate_name(name: &str) -> String {
    let mut s: String =
        name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '_' { c } else { '_' }).collect();
    if s.starts_with(|c: char| c.is_ascii_digit()) {
        s.insert_str(0, "j_");
    }
    if RUST_KEYWORDS.contains(&s.as_str()) {
        s.push('_');
    }
    s
}

/// Whether `name` is an identifier the coordinate rules could produce (for base names).
fn is_identifier(name: &str) -> bool {
    !name.is_empty()
        && !name.starts_with(|c: char| c.is_ascii_digit())
        && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        && !RUST_KEYWORDS.contains(&name)
        && name != "_"
}

/// Where a full coordinate comes from, before coordinates are numbered.
enum Source {
    Own { name: String, limits: JointLimits, place: Option<Place> },
    Mimic { joint: usize, multiplier: f64, offset: f64 },
}

struct Builder<'d> {
    description: &'d Description,
    primitives: Vec<Primitive>,
    sources: Vec<Source>,
    /// Per URDF joint with one coordinate: its primitive.
    joint_primitive: BTreeMap<usize, usize>,
    links: Vec<String>,
    link_frames: Vec<(Option<usize>, Pose)>,
}

impl Builder<'_> {
    fn push(
        &mut self,
        parent: Option<usize>,
        placement: Pose,
        kind: ElementaryKind,
        axis: Vector3<f64>,
        source: Source,
    ) -> usize {
        self.primitives.push(Primitive {
            parent,
            placement,
            kind,
            axis,
            inertia: SpatialInertia::zeros(),
        });
        self.sources.push(source);
        self.primitives.len() - 1
    }

    /// Puts `link`'s inertia on `body` with the link frame at `frame` in the body frame, and
    /// records the link.
    fn attach(&mut self, link: usize, body: Option<usize>, frame: Pose) {
        let inertia = &self.description.links[link].inertia;
        if let Some(b) = body {
            // Welding is exact: the body's inertia is the sum of its links' inertias, each moved
            // into the body frame (mass sum, first moments, parallel axes in one step).
            self.primitives[b].inertia += frame.plucker().transpose_apply_inertia(inertia);
        }
        self.links.push(self.description.links[link].name.clone());
        self.link_frames.push((body, frame));
    }

    /// Depth-first pre-order from `link`, child joints in file order.
    fn visit(&mut self, link: usize, body: Option<usize>, frame: Pose) {
        let description = self.description;
        for &j in &description.children[link] {
            let joint = &description.joints[j];
            let placement = frame.then(&joint.origin);
            let own = |suffix: &str, limits: JointLimits| Source::Own {
                name: coordinate_name(&format!("{}{suffix}", joint.name)),
                limits,
                place: Some(joint.place.clone()),
            };
            let (child_body, child_frame) = match joint.kind {
                // Welded: no coordinate, the child is part of the parent's body.
                JointKind::Fixed => (body, placement),
                JointKind::Revolute | JointKind::Continuous | JointKind::Prismatic => {
                    let kind = if joint.kind == JointKind::Prismatic {
                        ElementaryKind::Translation
                    } else {
                        ElementaryKind::Rotation
                    };
                    let source = match joint.mimic {
                        Some(m) => Source::Mimic {
                            joint: m.joint,
                            multiplier: m.multiplier,
                            offset: m.offset,
                        },
                        None => own("", single_limits(joint.kind, joint.limit)),
                    };
                    let p = self.push(body, placement, kind, joint.axis, source);
                    self.joint_primitive.insert(j, p);
                    (Some(p), Pose::identity())
                }
                // Trans(x, y, z) · Rz(rz) · Ry(ry) · Rx(rx): six 1-DoF joints in that order, each
                // about or along the axes of the frame the previous ones leave.
                JointKind::Floating => {
                    let steps = [
                        ("_x", ElementaryKind::Translation, Vector3::x()),
                        ("_y", ElementaryKind::Translation, Vector3::y()),
                        ("_z", ElementaryKind::Translation, Vector3::z()),
                        ("_rz", ElementaryKind::Rotation, Vector3::z()),
                        ("_ry", ElementaryKind::Rotation, Vector3::y()),
                        ("_rx", ElementaryKind::Rotation, Vector3::x()),
                    ];
                    (Some(self.chain(body, placement, &steps, &own)), Pose::identity())
                }
                // R_a · Trans(x, y, 0) · Rz(rz) · R_aᵀ = Trans(x R_a e_x + y R_a e_y) ·
                // Rot(a, rz), since R_a Rz R_aᵀ is the rotation about R_a e_z = a: three 1-DoF
                // joints along R_a e_x, R_a e_y and about a, with no constant rotation left.
                JointKind::Planar => {
                    let a = joint.axis;
                    let theta = a.z.clamp(-1.0, 1.0).acos();
                    let phi = if a.x == 0.0 && a.y == 0.0 { 0.0 } else { a.y.atan2(a.x) };
                    let r_a = super::pose::rotation_about(&Vector3::z(), phi)
                        * super::pose::rotation_about(&Vector3::y(), theta);
                    let steps = [
                        ("_x", ElementaryKind::Translation, r_a.column(0).into_owned()),
                        ("_y", ElementaryKind::Translation, r_a.column(1).into_owned()),
                        ("_rz", ElementaryKind::Rotation, a),
                    ];
                    (Some(self.chain(body, placement, &steps, &own)), Pose::identity())
                }
            };
            self.attach(joint.child, child_body, child_frame);
            self.visit(joint.child, child_body, child_frame);
        }
    }

    /// A chain of unlimited 1-DoF joints, the first at `placement`, the others right after the
    /// previous one; returns the last.
    fn chain(
        &mut self,
        body: Option<usize>,
        placement: Pose,
        steps: &[(&str, ElementaryKind, Vector3<f64>)],
        own: &dyn Fn(&str, JointLimits) -> Source,
    ) -> usize {
        let mut parent = body;
        let mut at = placement;
        for (suffix, kind, axis) in steps {
            parent = Some(self.push(parent, at, *kind, *axis, own(suffix, JointLimits::UNLIMITED)));
            at = Pose::identity();
        }
        parent.unwrap_or_default()
    }
}

/// Limits of a revolute, continuous or prismatic joint (module docs, item i).
fn single_limits(kind: JointKind, limit: Option<super::parse::LimitDecl>) -> JointLimits {
    let Some(limit) = limit else { return JointLimits::UNLIMITED };
    let (lower, upper) = match kind {
        JointKind::Continuous => (f64::NEG_INFINITY, f64::INFINITY),
        _ => (limit.lower.unwrap_or(0.0), limit.upper.unwrap_or(0.0)),
    };
    JointLimits {
        lower,
        upper,
        effort: limit.effort.unwrap_or(f64::INFINITY),
        velocity: limit.velocity.unwrap_or(f64::INFINITY),
    }
}

/// Builds the tree of `description` behind the elementary joints of `base`.
pub(super) fn assemble(
    description: &Description,
    base: &[(ElementaryKind, usize, String)],
) -> Result<Assembly, UrdfError> {
    let mut builder = Builder {
        description,
        primitives: Vec::new(),
        sources: Vec::new(),
        joint_primitive: BTreeMap::new(),
        links: Vec::new(),
        link_frames: Vec::new(),
    };
    let mut body = None;
    for (kind, axis, name) in base {
        if *axis > 2 {
            return Err(UrdfError::Base {
                message: format!("axis index {axis} of `{name}` is not 0 (x), 1 (y) or 2 (z)"),
            });
        }
        if !is_identifier(name) {
            return Err(UrdfError::Base {
                message: format!(
                    "`{name}` is not a coordinate name: write letters, digits and `_`, not a \
                     leading digit nor a Rust keyword"
                ),
            });
        }
        let mut unit = Vector3::zeros();
        unit[*axis] = 1.0;
        let source =
            Source::Own { name: name.clone(), limits: JointLimits::UNLIMITED, place: None };
        body = Some(builder.push(body, Pose::identity(), *kind, unit, source));
    }
    builder.attach(description.root, body, Pose::identity());
    builder.visit(description.root, body, Pose::identity());

    // Number the own coordinates in traversal order, then point every mimic at its leader.
    let mut coordinates: Vec<String> = Vec::new();
    let mut limits = Vec::new();
    let mut number = vec![usize::MAX; builder.sources.len()];
    for (p, source) in builder.sources.iter().enumerate() {
        let Source::Own { name, limits: l, place } = source else { continue };
        // Two coordinates with one name could not both be fields or arguments of generated code.
        if let Some(first) = coordinates.iter().position(|c| c == name) {
            let message = format!(
                "coordinate name `{name}` is already taken by coordinate {first}: rename one of \
                 the joints (names are sanitized to Rust identifiers, module docs item d)"
            );
            // A clash with a base coordinate is the base's fault: the URDF alone was accepted.
            return Err(match place {
                Some(place) if first >= base.len() => place.error(message),
                _ => UrdfError::Base { message },
            });
        }
        number[p] = coordinates.len();
        coordinates.push(name.clone());
        limits.push(*l);
    }
    let reductions = builder
        .sources
        .iter()
        .enumerate()
        .map(|(p, source)| match source {
            Source::Own { .. } => Reduction { coordinate: number[p], multiplier: 1.0, offset: 0.0 },
            Source::Mimic { joint, multiplier, offset } => Reduction {
                coordinate: number[builder.joint_primitive[joint]],
                multiplier: *multiplier,
                offset: *offset,
            },
        })
        .collect();
    Ok(Assembly {
        primitives: builder.primitives,
        reductions,
        coordinates,
        limits,
        links: builder.links,
        link_frames: builder.link_frames,
    })
}
