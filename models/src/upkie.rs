//! An Upkie-like wheel-legged robot in the sagittal plane: a body on two serial hip–knee legs,
//! each ending in a wheel that rolls on the ground.

use wip_runtime::Model;

/// An Upkie-like wheel-legged robot (after the open-source Upkie of Caron et al.), **planar**:
/// everything moves in the sagittal plane (x forward, z up), every joint turns about y. A 3-D
/// model with independent legs would put the two contact points off one axle, and two wheels
/// that do not share an axle cannot turn without slipping, so its heading would be locked; in
/// the plane the two legs are independent and the question does not arise.
///
/// Coordinates q = (x, z, θ, hip_l, knee_l, spin_l, hip_r, knee_r, spin_r):
/// - `x`, `z`: the hip axis (the body frame's origin) in the world, m;
/// - `theta`: the body's pitch, rad, positive leaning forward (the body's z axis turns towards
///   +x), as the WIP models' tilt;
/// - `hip_*`: the thigh against the body, `knee_*`: the shank against the thigh, rad; at zero
///   the leg hangs straight down the body's −z axis, and a positive angle swings the link below
///   the joint backwards (towards −x), so a knee bent forward has hip < 0 < knee;
/// - `spin_*`: the wheel against the shank, rad, positive rolling forward.
///
/// Constraints: each wheel keeps contact with the ground (`#[holonomic]`: the axle, the
/// shank's end, stays at height r) and rolls without slipping (`#[constraint]`: the contact
/// point's forward velocity ẋ_c − r ω = 0, with x_c = x − l_t sin(θ + hip) − l_s sin(θ + hip +
/// knee) the axle's x and ω = θ̇ + hip' + knee' + spin' the wheel's absolute spin rate): 4 rows,
/// all holonomic in the plane, 5 independent velocities ν = (θ', hip_l', knee_l', hip_r',
/// spin_l'). These are the rows `#[rolling(body = wheel_l, radius = r)]` generates (the same
/// A(q) up to the rows' combination), stated by hand because the rolling rows, derived through
/// the wheel's own spinning frame, carry sin² + cos² of the spin angles that the engine does
/// not cancel: with them this model expands in 20 s to 53 MB of tokens, and its Lie brackets,
/// evaluated through that cancellation, come out as 4 nonholonomic constraints instead of 4
/// holonomic ones.
///
/// The dependent rates (of z, x, knee_r and spin_r) are solved from the rows, which divides by
/// det [A; H] ∝ r l_s sin(θ + hip_r + knee_r) (`NULL_SPACE_SINGULAR`): the right knee cannot set
/// the right wheel's height where the right shank is vertical. The nominal poses keep it away
/// (knees bent forward, the shank 20°–55° from vertical).
///
/// Inputs, N·m, each a motor torque about y with its reaction on the link it is mounted on:
/// `tau_hip_*` on the thigh (reaction on the body), `tau_knee_*` on the shank (reaction on the
/// thigh), `tau_wheel_*` on the wheel (reaction on the shank).
///
/// Links are uniform: thigh and shank are rods (centre of mass at mid-length, pitch inertia
/// m l²/12), the wheel a disc (diametral inertia half the spin inertia); the body's tensor is
/// isotropic, of which the planar motion sees only I_yy.
#[derive(Model, Clone, Debug, PartialEq)]
#[model(
    coordinates(x, z, theta, hip_l, knee_l, spin_l, hip_r, knee_r, spin_r),
    gravity = [0, 0, -g],
    velocities(theta, hip_l, knee_l, hip_r, spin_l)
)]
#[body(name = body, frame = [trans_x(x), trans_z(z), rot_y(theta)], mass = m_b, com = [0, 0, l_b], inertia = diag(i_b, i_b, i_b))]
#[body(name = thigh_l, parent = body, frame = [rot_y(hip_l)], mass = m_t, com = [0, 0, -l_t / 2], inertia = diag(m_t * l_t * l_t / 12, m_t * l_t * l_t / 12, 0))]
#[body(name = shank_l, parent = thigh_l, frame = [trans_z(-l_t), rot_y(knee_l)], mass = m_s, com = [0, 0, -l_s / 2], inertia = diag(m_s * l_s * l_s / 12, m_s * l_s * l_s / 12, 0))]
#[body(name = wheel_l, parent = shank_l, frame = [trans_z(-l_s), rot_y(spin_l)], mass = m_w, inertia = diag(i_w / 2, i_w, i_w / 2))]
#[body(name = thigh_r, parent = body, frame = [rot_y(hip_r)], mass = m_t, com = [0, 0, -l_t / 2], inertia = diag(m_t * l_t * l_t / 12, m_t * l_t * l_t / 12, 0))]
#[body(name = shank_r, parent = thigh_r, frame = [trans_z(-l_t), rot_y(knee_r)], mass = m_s, com = [0, 0, -l_s / 2], inertia = diag(m_s * l_s * l_s / 12, m_s * l_s * l_s / 12, 0))]
#[body(name = wheel_r, parent = shank_r, frame = [trans_z(-l_s), rot_y(spin_r)], mass = m_w, inertia = diag(i_w / 2, i_w, i_w / 2))]
#[holonomic(body = shank_l, point = [0, 0, -l_s], at = [0, 0, r], axes = [z])]
#[holonomic(body = shank_r, point = [0, 0, -l_s], at = [0, 0, r], axes = [z])]
#[constraint(row = [1, 0, -l_t * cos(theta + hip_l) - l_s * cos(theta + hip_l + knee_l) - r, -l_t * cos(theta + hip_l) - l_s * cos(theta + hip_l + knee_l) - r, -l_s * cos(theta + hip_l + knee_l) - r, -r, 0, 0, 0])]
#[constraint(row = [1, 0, -l_t * cos(theta + hip_r) - l_s * cos(theta + hip_r + knee_r) - r, 0, 0, 0, -l_t * cos(theta + hip_r) - l_s * cos(theta + hip_r + knee_r) - r, -l_s * cos(theta + hip_r + knee_r) - r, -r])]
#[input(name = tau_hip_l, torque = [0, 1, 0], body = thigh_l, reaction = body)]
#[input(name = tau_knee_l, torque = [0, 1, 0], body = shank_l, reaction = thigh_l)]
#[input(name = tau_wheel_l, torque = [0, 1, 0], body = wheel_l, reaction = shank_l)]
#[input(name = tau_hip_r, torque = [0, 1, 0], body = thigh_r, reaction = body)]
#[input(name = tau_knee_r, torque = [0, 1, 0], body = shank_r, reaction = thigh_r)]
#[input(name = tau_wheel_r, torque = [0, 1, 0], body = wheel_r, reaction = shank_r)]
pub struct Upkie {
    /// Body mass, battery and electronics included (kg).
    pub m_b: f64,
    /// Hip axis to the body's centre of mass, along the body's z axis (m).
    pub l_b: f64,
    /// Body inertia about its centre of mass (kg·m²), same about every axis.
    pub i_b: f64,
    /// Mass of one thigh, the knee motor included (kg).
    pub m_t: f64,
    /// Thigh length, hip to knee (m).
    pub l_t: f64,
    /// Mass of one shank, the wheel motor included (kg).
    pub m_s: f64,
    /// Shank length, knee to wheel axle (m).
    pub l_s: f64,
    /// Mass of one wheel (kg).
    pub m_w: f64,
    /// Spin inertia of one wheel (kg·m²).
    pub i_w: f64,
    /// Wheel radius r (m).
    pub r: f64,
    /// Gravitational acceleration (m/s²).
    pub g: f64,
}

impl Default for Upkie {
    /// Upkie-like figures: a 5 kg body, 0.17 m thigh and shank, 6 cm wheels (about 6.9 kg in
    /// all); standing at full extension its hips are 0.40 m above the ground.
    fn default() -> Self {
        Upkie {
            m_b: 5.0,
            l_b: 0.1,
            i_b: 0.05,
            m_t: 0.4,
            l_t: 0.17,
            m_s: 0.3,
            l_s: 0.17,
            m_w: 0.3,
            i_w: 0.3 * 0.06 * 0.06 / 2.0,
            r: 0.06,
            g: 9.81,
        }
    }
}
