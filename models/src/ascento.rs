//! An Ascento-like wheel-legged robot in the sagittal plane: a body on two four-bar legs, each
//! ending in a wheel that rolls on the ground; a loop closure per leg.

use wip_runtime::Model;

/// An Ascento-like wheel-legged robot (after the Ascento of Klemm et al., ETH Zürich),
/// **planar** like [`crate::Upkie`]: everything moves in the sagittal plane (x forward, z up),
/// every joint turns about y.
///
/// Each leg is a four-bar linkage, stated as a tree and closed by a loop constraint: the
/// **crank** (the driven upper link, length l_1) turns about the hip axis A, the body frame's
/// origin; the **coupler** hangs from the crank's end B and carries the wheel at its lower end,
/// l_2 below B and l_w behind it (so that with the crank swung 45° forward the wheel is under
/// the hip); the **rocker** (length l_3) turns about a second pivot D on the body, d ahead of
/// A, and its end meets the coupler at C, l_k ahead of B along the coupler's x axis. With
/// l_3 = l_1 and d = l_k the linkage would be a parallelogram (the coupler keeps the body's
/// attitude); the default links are a little off it (l_3 < l_1), so the loop's solution is not
/// the trivial knee = −hip.
///
/// Coordinates q = (x, z, θ, hip_l, knee_l, rock_l, spin_l, hip_r, knee_r, rock_r, spin_r):
/// - `x`, `z`: the hip axis A in the world, m;
/// - `theta`: the body's pitch, rad, positive leaning forward (the body's z axis turns towards
///   +x), as the WIP models' tilt;
/// - `hip_*`: the crank against the body, `knee_*`: the coupler against the crank, `rock_*`:
///   the rocker against the body, rad; at zero crank and rocker hang straight down the body's
///   −z axis and the coupler's x axis is the body's, and a positive angle turns a link's lower
///   end backwards (towards −x), so the legs stand with hip < 0 (the wheel ahead of the hip);
/// - `spin_*`: the wheel against the coupler, rad, positive rolling forward.
///
/// Constraints, 8 rows, all holonomic in the plane: per leg the loop (`#[holonomic]`, the
/// coupler's point C on the rocker's end, in x and z: 2 rows), the ground contact (the axle W,
/// at (−l_w, 0, −l_2) in the coupler's frame, at height r: 1 row) and rolling without slipping
/// (`#[constraint]`: ẋ_W − r ω = 0, with x_W = x − l_1 sin(θ + hip) − l_w cos κ − l_2 sin κ the
/// axle's x, κ = θ + hip + knee the coupler's pitch and ω = κ̇ + spin' the wheel's absolute spin
/// rate; the row `#[rolling]` would give, up to the rows' combination, stated by hand for the
/// reason given on [`crate::Upkie`]). 3 independent velocities ν = (θ', hip_l', spin_l'): the
/// body's pitch, the left leg's stroke and the left wheel; the right leg follows the left (both
/// wheels on the ground set the same height) and the right wheel rolls with x.
///
/// The dependent rates are solved block by block (the left loop, then the height z, then x,
/// then the right leg's loop with its contact, then the right wheel), each block dividing by its
/// own determinant; their product is, up to sign, det [A; H] (`NULL_SPACE_SINGULAR`), zero where a
/// loop folds (the coupler's arm BC in line with the rocker) or where the right crank cannot
/// change the right wheel's height. The nominal poses keep well away from both.
///
/// Inputs, N·m, each a motor torque about y with its reaction on the link it is mounted on:
/// `tau_hip_*` on the crank (reaction on the body), `tau_wheel_*` on the wheel (reaction on the
/// coupler). The four-bar has one motor per leg: the knee and the rocker are passive joints.
///
/// Links are uniform rods (centre of mass at mid-length, pitch inertia m l²/12, the coupler's
/// arm to C massless), the wheel a disc (diametral inertia half the spin inertia); the body's
/// tensor is isotropic, of which the planar motion sees only I_yy.
#[derive(Model, Clone, Debug, PartialEq)]
#[model(
    coordinates(x, z, theta, hip_l, knee_l, rock_l, spin_l, hip_r, knee_r, rock_r, spin_r),
    gravity = [0, 0, -g],
    velocities(theta, hip_l, spin_l)
)]
#[body(name = body, frame = [trans_x(x), trans_z(z), rot_y(theta)], mass = m_b, com = [0, 0, l_b], inertia = diag(i_b, i_b, i_b))]
#[body(name = crank_l, parent = body, frame = [rot_y(hip_l)], mass = m_1, com = [0, 0, -l_1 / 2], inertia = diag(m_1 * l_1 * l_1 / 12, m_1 * l_1 * l_1 / 12, 0))]
#[body(name = coupler_l, parent = crank_l, frame = [trans_z(-l_1), rot_y(knee_l)], mass = m_2, com = [0, 0, -l_2 / 2], inertia = diag(m_2 * l_2 * l_2 / 12, m_2 * l_2 * l_2 / 12, 0))]
#[body(name = rocker_l, parent = body, frame = [trans_x(d), rot_y(rock_l)], mass = m_3, com = [0, 0, -l_3 / 2], inertia = diag(m_3 * l_3 * l_3 / 12, m_3 * l_3 * l_3 / 12, 0))]
#[body(name = wheel_l, parent = coupler_l, frame = [trans_x(-l_w), trans_z(-l_2), rot_y(spin_l)], mass = m_w, inertia = diag(i_w / 2, i_w, i_w / 2))]
#[body(name = crank_r, parent = body, frame = [rot_y(hip_r)], mass = m_1, com = [0, 0, -l_1 / 2], inertia = diag(m_1 * l_1 * l_1 / 12, m_1 * l_1 * l_1 / 12, 0))]
#[body(name = coupler_r, parent = crank_r, frame = [trans_z(-l_1), rot_y(knee_r)], mass = m_2, com = [0, 0, -l_2 / 2], inertia = diag(m_2 * l_2 * l_2 / 12, m_2 * l_2 * l_2 / 12, 0))]
#[body(name = rocker_r, parent = body, frame = [trans_x(d), rot_y(rock_r)], mass = m_3, com = [0, 0, -l_3 / 2], inertia = diag(m_3 * l_3 * l_3 / 12, m_3 * l_3 * l_3 / 12, 0))]
#[body(name = wheel_r, parent = coupler_r, frame = [trans_x(-l_w), trans_z(-l_2), rot_y(spin_r)], mass = m_w, inertia = diag(i_w / 2, i_w, i_w / 2))]
#[holonomic(body = coupler_l, point = [l_k, 0, 0], to = rocker_l, at = [0, 0, -l_3], axes = [x, z])]
#[holonomic(body = coupler_l, point = [-l_w, 0, -l_2], at = [0, 0, r], axes = [z])]
#[holonomic(body = coupler_r, point = [l_k, 0, 0], to = rocker_r, at = [0, 0, -l_3], axes = [x, z])]
#[holonomic(body = coupler_r, point = [-l_w, 0, -l_2], at = [0, 0, r], axes = [z])]
#[constraint(row = [1, 0, -l_1 * cos(theta + hip_l) + l_w * sin(theta + hip_l + knee_l) - l_2 * cos(theta + hip_l + knee_l) - r, -l_1 * cos(theta + hip_l) + l_w * sin(theta + hip_l + knee_l) - l_2 * cos(theta + hip_l + knee_l) - r, l_w * sin(theta + hip_l + knee_l) - l_2 * cos(theta + hip_l + knee_l) - r, 0, -r, 0, 0, 0, 0])]
#[constraint(row = [1, 0, -l_1 * cos(theta + hip_r) + l_w * sin(theta + hip_r + knee_r) - l_2 * cos(theta + hip_r + knee_r) - r, 0, 0, 0, 0, -l_1 * cos(theta + hip_r) + l_w * sin(theta + hip_r + knee_r) - l_2 * cos(theta + hip_r + knee_r) - r, l_w * sin(theta + hip_r + knee_r) - l_2 * cos(theta + hip_r + knee_r) - r, 0, -r])]
#[input(name = tau_hip_l, torque = [0, 1, 0], body = crank_l, reaction = body)]
#[input(name = tau_wheel_l, torque = [0, 1, 0], body = wheel_l, reaction = coupler_l)]
#[input(name = tau_hip_r, torque = [0, 1, 0], body = crank_r, reaction = body)]
#[input(name = tau_wheel_r, torque = [0, 1, 0], body = wheel_r, reaction = coupler_r)]
pub struct Ascento {
    /// Body mass, battery and electronics included (kg).
    pub m_b: f64,
    /// Hip axis to the body's centre of mass, along the body's z axis (m).
    pub l_b: f64,
    /// Body inertia about its centre of mass (kg·m²), same about every axis.
    pub i_b: f64,
    /// Mass of one crank (kg).
    pub m_1: f64,
    /// Crank length, hip A to the coupler's joint B (m).
    pub l_1: f64,
    /// Mass of one coupler (kg).
    pub m_2: f64,
    /// The wheel axle below the coupler's joint B, along the coupler's −z axis (m).
    pub l_2: f64,
    /// The wheel axle behind B, along the coupler's −x axis (m).
    pub l_w: f64,
    /// The coupler's arm: B to the rocker's joint C, along the coupler's x axis (m).
    pub l_k: f64,
    /// Mass of one rocker (kg).
    pub m_3: f64,
    /// Rocker length, the body pivot D to C (m).
    pub l_3: f64,
    /// The rocker's body pivot D ahead of the hip A, along the body's x axis (m).
    pub d: f64,
    /// Mass of one wheel, its motor included (kg).
    pub m_w: f64,
    /// Spin inertia of one wheel (kg·m²).
    pub i_w: f64,
    /// Wheel radius r (m).
    pub r: f64,
    /// Gravitational acceleration (m/s²).
    pub g: f64,
}

impl Default for Ascento {
    /// Ascento-like figures: a 6 kg body, 0.25 m cranks, 0.15 m couplers, 0.1 m wheels (about
    /// 9.2 kg in all); the hips stand 0.43 m to 0.50 m above the ground
    /// ([`crate::cli::legged::ascento_heights`]).
    fn default() -> Self {
        Ascento {
            m_b: 6.0,
            l_b: 0.15,
            i_b: 0.06,
            m_1: 0.3,
            l_1: 0.25,
            m_2: 0.5,
            l_2: 0.15,
            l_w: 0.175,
            l_k: 0.05,
            m_3: 0.2,
            l_3: 0.24,
            d: 0.05,
            m_w: 0.6,
            i_w: 0.6 * 0.1 * 0.1 / 2.0,
            r: 0.1,
            g: 9.81,
        }
    }
}
