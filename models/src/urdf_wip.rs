//! The full wheeled inverted pendulum read from a URDF file: the URDF workflow.

use wip_runtime::Model;

/// [`FullWip`](crate::FullWip) with its default parameters, read from `models/urdf/full_wip.urdf`:
/// the file gives the links, joints, inertias and effort limits; the attributes add what URDF
/// cannot say: where the root link (the chassis) sits in the world (`base`, with the base's
/// coordinates x, y, θ), the rolling constraints, the inputs and the independent velocities.
///
/// Coordinates q = (x, y, θ, α, θ_r, θ_l), the URDF's joints `alpha`, `theta_r`, `theta_l`
/// after the base's, in the order the file lists them; ν = (v, ω, α̇) as in `FullWip`, with
/// r = 0.08 m and the full track d = 0.3 m. The motors sit in the pendulum body (the reaction of
/// each wheel torque acts on it). Every number is folded into the generated code, so the struct
/// has no fields; the tests check that it derives the same M, C, G, A(q) and S(q) as `FullWip`.
#[derive(Model, Clone, Copy, Debug, Default, PartialEq)]
#[model(
    urdf = "urdf/full_wip.urdf",
    coordinates(x, y, theta),
    base = [trans_x(x), trans_y(y), trans_z(0.08), rot_z(theta)],
    velocities(v = 0.04 * (dot(theta_r) + dot(theta_l)), omega = 0.08 / 0.3 * (dot(theta_r) - dot(theta_l)), alpha_dot = dot(alpha))
)]
#[rolling(body = wheel_r, radius = 0.08)]
#[rolling(body = wheel_l, radius = 0.08)]
#[input(name = tau_r, torque = [0, 1, 0], body = wheel_r, reaction = pendulum)]
#[input(name = tau_l, torque = [0, 1, 0], body = wheel_l, reaction = pendulum)]
pub struct UrdfWip {}
