//! The robot as the attribute language would describe it: fixed joints welded, each joint's
//! origin and motion as elementary transforms, every number a constant of the generated code.

use std::collections::BTreeMap;

use proc_macro2::Span;
use syn::Ident;

use super::document::{JointKind, Reader, Robot};
use super::geometry::{matrix_rpy, quarter_turns, snap_angle, Body, Pose};
use super::{rust_name, LimitDecl, UrdfDecl};
use crate::attr::ast::{
    BinOp, ElementaryDecl, Expr, ExprKind, InertiaDecl, LinkDecl, MatrixDecl, TensorDecl,
};
use crate::ctxt::SpanRange;
use crate::model::ElementaryKind;
use crate::sym::rational::Rational;

impl Reader<'_> {
    /// The links and coordinates, fixed joints welded.
    pub(super) fn declare(&self, robot: &Robot) -> Option<UrdfDecl> {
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
