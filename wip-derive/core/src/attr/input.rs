//! `#[input(...)]`: an actuator or external force, one column of the input matrix B(q).
//!
//! Inputs are their own concept, not a kind of constraint: an input's column of B(q) is the
//! generalized force of a unit torque or force by virtual work (δW = τ · δθ, or f · δp at its
//! point), which depends only on the kinematics. A model without any constraint has inputs too
//! (a cart pushed by a force, a pendulum driven at its pivot), and a constrained model's inputs
//! enter its reduced dynamics only afterwards, through B̄ = SᵀB.

use syn::Attribute;

use super::ast::{Expr, InputDecl};
use super::expr::parse_vector3;
use super::{attr_span, entries, ident_value, value_of, Keys};
use crate::ctxt::Ctxt;
use crate::symbol::{BODY, FORCE, INPUT, INPUT_KEYS, NAME, POINT, REACTION, TORQUE};

/// `#[input(name = tau, torque = [0, 1, 0], body = wheel, reaction = pendulum)]` or
/// `#[input(name = d, force = [1, 0, 0], body = chassis, point = [0, -d / 2, 0])]`; a force may
/// have a `reaction` too (an actuator between two bodies, pushing the reaction body back at the
/// same point).
pub fn parse_input(cx: &Ctxt, attr: &Attribute, out: &mut Vec<InputDecl>) {
    let mut keys = Keys::default();
    let (mut name, mut body, mut reaction, mut point) = (None, None, None, None);
    let mut vector: Option<(bool, [Expr; 3])> = None;
    let Some(list) = entries(cx, attr, "#[input(name = tau, torque = [0, 1, 0], body = wheel)]")
    else {
        return;
    };
    for entry in &list {
        let Some((key, word)) = keys.key_of(cx, entry, INPUT, INPUT_KEYS) else {
            continue;
        };
        let Some(value) = value_of(cx, entry, key, "..") else { continue };
        match word {
            // `name = tau_r`
            NAME => name = ident_value(cx, key, value, "tau_r"),
            // `torque = [tx, ty, tz]` in the body's frame
            TORQUE | FORCE => {
                if vector.is_some() {
                    cx.error_spanned_by(key, "an input is either a `torque = [..]` or a `force = [..]`, not both: declare two inputs");
                } else if let Some(v) = parse_vector3(cx, key, value, "[0, 1, 0]") {
                    vector = Some((word == TORQUE, v));
                }
            }
            // `body = wheel_r`
            BODY => body = ident_value(cx, key, value, "wheel_r"),
            // `reaction = pendulum`
            REACTION => reaction = ident_value(cx, key, value, "pendulum"),
            // `point = [x, y, z]` in the body's frame
            POINT => point = parse_vector3(cx, key, value, "[0, 0, 0]"),
            _ => {}
        }
    }
    if !keys.seen(NAME) {
        cx.error_spanned_by(
            attr,
            "`#[input(...)]` needs `name = ..`: the input's name, like `name = tau_r`",
        );
    }
    if !keys.seen(BODY) {
        cx.error_spanned_by(attr, "`#[input(...)]` needs `body = ..`: the link the input acts on");
    }
    if !keys.seen(TORQUE) && !keys.seen(FORCE) {
        cx.error_spanned_by(attr, "`#[input(...)]` needs `torque = [..]` or `force = [..]`: its direction in the body's frame");
    }
    if let Some((true, _)) = &vector {
        if point.is_some() {
            cx.error_spanned_by(
                attr,
                "`point = [..]` is for forces: a torque acts on the whole body, remove `point`",
            );
        }
    }
    if let (Some(name), Some(body), Some((torque, vector))) = (name, body, vector) {
        out.push(InputDecl { name, torque, vector, body, reaction, point, span: attr_span(attr) });
    }
}
