//! Inputs as declared: the bodies they act on resolved, their directions and points constant
//! (what needs the kinematics, that each input does work, is checked in `dynamics::inputs`).
//!
//! Inputs are checked on their own, not with the constraints: an input's column of B(q) comes
//! from the virtual work of its torque or force, whether or not the model has constraints, and
//! an unconstrained model has inputs too. Nothing here reads a constraint, and nothing in
//! `constraints` reads an input.

use crate::attr::ast;
use crate::ctxt::Ctxt;
use crate::model::{self, Input, Link};

use super::links::link_index;
use super::scope::Scope;

/// Resolves the inputs, in the order of B(q)'s columns.
///
/// Rules, and why:
/// - the body and the reaction body are links of the model;
/// - directions and points are constants (they describe the hardware);
/// - a torque's reaction is on another body than the one it drives;
/// - each name is declared once, since it names a column of B(q) and an entry of `INPUTS`.
pub(super) fn check_inputs(
    cx: &Ctxt,
    scope: &Scope,
    decls: &[ast::InputDecl],
    links: &[Link],
) -> Option<Vec<Input>> {
    let mut complete = true;
    let mut inputs = Vec::new();
    for input in decls {
        let link = link_index(cx, links, &input.body);
        let reaction = input.reaction.as_ref().map(|r| link_index(cx, links, r));
        // A motor's torque acts on its rotor and, reversed, on its stator: a reaction on the
        // driven body itself cancels the torque, so the input would do no work at all.
        if let Some(r) = input.reaction.as_ref().filter(|r| **r == input.body) {
            cx.error_spanned_by(
                r,
                format!(
                    "the reaction of input `{}` is on `{r}`, the body it drives, so the torque \
                     cancels itself: name the body the motor is mounted on (`reaction = chassis`), \
                     or remove `reaction` for a torque from outside the robot",
                    input.name
                ),
            );
            complete = false;
        }
        let vector = input
            .vector
            .each_ref()
            .map(|e| scope.lower_hardware_constant(cx, e, "an input direction"));
        let point = input.point.as_ref().map(|p| {
            p.each_ref().map(|e| scope.lower_hardware_constant(cx, e, "a point of application"))
        });
        if inputs.iter().any(|i: &Input| i.ident == input.name) {
            cx.error_spanned_by(
                &input.name,
                format!("input `{}` is declared twice: rename one", input.name),
            );
        }
        let [vx, vy, vz] = vector;
        let point = match point {
            Some([a, b, c]) => [a, b, c],
            None => {
                [Some(model::Expr::zero()), Some(model::Expr::zero()), Some(model::Expr::zero())]
            }
        };
        let [px, py, pz] = point;
        match (link, reaction, vx, vy, vz, px, py, pz) {
            (Some(link), reaction, Some(vx), Some(vy), Some(vz), Some(px), Some(py), Some(pz))
                if reaction.is_none_or(|r| r.is_some()) =>
            {
                inputs.push(Input {
                    ident: input.name.clone(),
                    torque: input.torque,
                    vector: [vx, vy, vz],
                    link,
                    reaction: reaction.flatten(),
                    point: [px, py, pz],
                    span: input.span,
                })
            }
            _ => complete = false,
        }
    }
    complete.then_some(inputs)
}
