//! The input matrix B(q): each `#[input]`'s generalized force by virtual work.
//!
//! B(q) needs only the kinematics, not the constraints: an unconstrained model is actuated
//! through it as well, and a constrained one's B̄ = SᵀB is formed from it in `constraints`.

use super::constraints::ConstraintError;
use super::kinematics::Kinematics;
use crate::dynamics::lower::LowerExpr;
use crate::model::Model;
use crate::sym::{Poly, Sym};

/// B(q): one column per input, by virtual work. A torque τ (body frame of link b) with its
/// reaction on link r contributes `τ_w · (ω_b − ω_r)` per unit input (world angular Jacobians); a
/// force f at point p of link b contributes `f · (v_b + ω_b × p)` (body-frame Jacobians), less,
/// with a reaction on link r, `f_r · (v_r + ω_r × p_r)`: the same force reversed at the same
/// world point, as a point of r.
pub fn input_matrix(
    sym: &mut Sym,
    model: &Model,
    kin: &Kinematics,
) -> Result<Vec<Vec<Poly>>, ConstraintError> {
    let n = model.coordinates.len();
    let mut cols = Vec::new();
    for input in &model.inputs {
        let internal = || ConstraintError {
            span: input.span,
            message: "internal error in wip-derive: an input broke a checked invariant".into(),
        };
        let dir: Vec<Poly> = input
            .vector
            .iter()
            .map(|e| sym.lower_expr(e))
            .collect::<Option<_>>()
            .ok_or_else(internal)?;
        let point: Vec<Poly> = input
            .point
            .iter()
            .map(|e| sym.lower_expr(e))
            .collect::<Option<_>>()
            .ok_or_else(internal)?;
        let mut col = Vec::with_capacity(n);
        let rb = kin.world[input.link].r.clone();
        // τ_w = R_b τ
        let tw: Vec<Poly> = (0..3)
            .map(|i| {
                let mut acc = Poly::zero();
                for k in 0..3 {
                    let t = sym.mul(&rb[i][k], &dir[k]);
                    acc = sym.add(&acc, &t);
                }
                acc
            })
            .collect();
        // For a force with a reaction: the force and its point in the reaction body's frame,
        // f_r = R_rᵀ R_b f and p_r = R_rᵀ (o_b + R_b p − o_r).
        let reaction_force = match (input.torque, input.reaction) {
            (false, Some(r)) => {
                let (rr, or) = (kin.world[r].r.clone(), kin.world[r].p.clone());
                let ob = kin.world[input.link].p.clone();
                let mut x = ob.to_vec();
                for i in 0..3 {
                    for k in 0..3 {
                        let t = sym.mul(&rb[i][k], &point[k]);
                        x[i] = sym.add(&x[i], &t);
                    }
                    x[i] = sym.sub(&x[i], &or[i]);
                }
                let in_r = |sym: &mut Sym, v: &[Poly]| -> Vec<Poly> {
                    (0..3)
                        .map(|k| {
                            let mut acc = Poly::zero();
                            for i in 0..3 {
                                let t = sym.mul(&rr[i][k], &v[i]);
                                acc = sym.add(&acc, &t);
                            }
                            acc
                        })
                        .collect()
                };
                Some((in_r(sym, &tw), in_r(sym, &x)))
            }
            _ => None,
        };
        for j in 0..n {
            let jb = kin.jacobian_column(sym, input.link, j);
            let mut e = Poly::zero();
            if input.torque {
                for k in 0..3 {
                    let t = sym.mul(&dir[k], &jb[k]);
                    e = sym.add(&e, &t);
                }
                if let Some(r) = input.reaction {
                    let jr = kin.jacobian_column(sym, r, j);
                    let rr = kin.world[r].r.clone();
                    for i in 0..3 {
                        let mut wi = Poly::zero();
                        for k in 0..3 {
                            let t = sym.mul(&rr[i][k], &jr[k]);
                            wi = sym.add(&wi, &t);
                        }
                        let t = sym.mul(&tw[i], &wi);
                        e = sym.sub(&e, &t);
                    }
                }
            } else {
                // v + ω × p
                let w = &jb[..3];
                let cross = [
                    {
                        let a = sym.mul(&w[1], &point[2]);
                        let b = sym.mul(&w[2], &point[1]);
                        sym.sub(&a, &b)
                    },
                    {
                        let a = sym.mul(&w[2], &point[0]);
                        let b = sym.mul(&w[0], &point[2]);
                        sym.sub(&a, &b)
                    },
                    {
                        let a = sym.mul(&w[0], &point[1]);
                        let b = sym.mul(&w[1], &point[0]);
                        sym.sub(&a, &b)
                    },
                ];
                for k in 0..3 {
                    let vk = sym.add(&jb[3 + k], &cross[k]);
                    let t = sym.mul(&dir[k], &vk);
                    e = sym.add(&e, &t);
                }
                // An actuator between two bodies (a linear motor on a slider) pushes its reaction
                // body back at the same world point: subtract f · (velocity of that point as a
                // point of the reaction body), both in the reaction body's frame.
                if let Some((f_r, p_r)) = &reaction_force {
                    let r = input.reaction.expect("reaction_force only with a reaction");
                    let jr = kin.jacobian_column(sym, r, j);
                    let w = &jr[..3];
                    for k in 0..3 {
                        let (a, b) = ((k + 1) % 3, (k + 2) % 3);
                        let t1 = sym.mul(&w[a], &p_r[b]);
                        let t2 = sym.mul(&w[b], &p_r[a]);
                        let cross = sym.sub(&t1, &t2);
                        let vk = sym.add(&jr[3 + k], &cross);
                        let t = sym.mul(&f_r[k], &vk);
                        e = sym.sub(&e, &t);
                    }
                }
            }
            col.push(e);
        }
        // An input must do work on some coordinate (its column of B(q) is not zero): otherwise
        // it can never move the robot, and the user meant another direction, body or reaction.
        if col.iter().all(Poly::is_zero) {
            let name = &model.links[input.link].name;
            let why = match (input.torque, input.reaction) {
                (true, Some(r)) => format!(
                    "no coordinate turns `{name}` relative to `{}` about the torque's direction",
                    model.links[r].name
                ),
                (true, None) => {
                    format!("no coordinate turns `{name}` about the torque's direction")
                }
                (false, _) => format!(
                    "no coordinate moves the point of `{name}` it acts at along the force's direction"
                ),
            };
            let what = if input.torque {
                "point the torque along an axis a coordinate turns the body about (`torque = [0, 1, 0]` \
                 for a `rot_y(q)` in its frame), or apply it to another body"
            } else {
                "point the force along a direction the point can move in (`force = [1, 0, 0]` for a \
                 `trans_x(q)`), or apply it to another body"
            };
            return Err(ConstraintError {
                span: input.span,
                message: format!(
                    "input `{}` does no work: its column of B(q) is zero, since {why}; {what}",
                    input.ident
                ),
            });
        }
        cols.push(col);
    }
    // n × nu
    Ok((0..n).map(|i| cols.iter().map(|c| c[i].clone()).collect()).collect())
}
