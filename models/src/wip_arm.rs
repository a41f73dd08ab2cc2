//! A 7-DoF arm on the full wheeled inverted pendulum: 13 coordinates, 10 independent velocities.

use wip_runtime::Model;

/// [`crate::FullWip`] carrying a 7-DoF arm (a KUKA-iiwa-like axis pattern z, y, z, y, z, y, z)
/// mounted on top of the pendulum body at height `h` above the axle. Each arm link is a rod along
/// its own z axis from its joint to the next (length `a_i`), with its centre of mass `c_i` up the
/// rod and a diagonal inertia about its centre of mass. Joint torques act between each link and
/// its parent; the wheel motors sit in the pendulum body, as in [`crate::FullWip`].
///
/// Coordinates q = (x, y, θ, α, θ_r, θ_l, q1, …, q7) with the full WIP's conventions (x forward,
/// y left, z up, `d` the full track, tilt α positive leaning forward); independent velocities
/// ν = (v, ω, α̇, q̇1, …, q̇7). With 13 joints this model is past the size where the Lagrangian
/// closed forms are derived: every function comes from the recursions, and the reduced dynamics
/// are composed from the unreduced functions and S, Ṡ (see `EQUATIONS_TEXT`).
#[derive(Model, Clone, Debug, PartialEq)]
#[model(
    include = "descriptions/full_wip.rs",
    coordinates(q1, q2, q3, q4, q5, q6, q7),
    velocities(q1, q2, q3, q4, q5, q6, q7)
)]
#[body(name = pendulum, inertia = diag(i_xx, i_m, i_zz))]
#[body(name = arm1, parent = pendulum, frame = [trans_z(h), rot_z(q1)], mass = m_1, com = [0, 0, c1], inertia = diag(i1_xx, i1_yy, i1_zz))]
#[body(name = arm2, parent = arm1, frame = [trans_z(a1), rot_y(q2)], mass = m_2, com = [0, 0, c2], inertia = diag(i2_xx, i2_yy, i2_zz))]
#[body(name = arm3, parent = arm2, frame = [trans_z(a2), rot_z(q3)], mass = m_3, com = [0, 0, c3], inertia = diag(i3_xx, i3_yy, i3_zz))]
#[body(name = arm4, parent = arm3, frame = [trans_z(a3), rot_y(q4)], mass = m_4, com = [0, 0, c4], inertia = diag(i4_xx, i4_yy, i4_zz))]
#[body(name = arm5, parent = arm4, frame = [trans_z(a4), rot_z(q5)], mass = m_5, com = [0, 0, c5], inertia = diag(i5_xx, i5_yy, i5_zz))]
#[body(name = arm6, parent = arm5, frame = [trans_z(a5), rot_y(q6)], mass = m_6, com = [0, 0, c6], inertia = diag(i6_xx, i6_yy, i6_zz))]
#[body(name = arm7, parent = arm6, frame = [trans_z(a6), rot_z(q7)], mass = m_7, com = [0, 0, c7], inertia = diag(i7_xx, i7_yy, i7_zz))]
#[input(name = tau_1, torque = [0, 0, 1], body = arm1, reaction = pendulum)]
#[input(name = tau_2, torque = [0, 1, 0], body = arm2, reaction = arm1)]
#[input(name = tau_3, torque = [0, 0, 1], body = arm3, reaction = arm2)]
#[input(name = tau_4, torque = [0, 1, 0], body = arm4, reaction = arm3)]
#[input(name = tau_5, torque = [0, 0, 1], body = arm5, reaction = arm4)]
#[input(name = tau_6, torque = [0, 1, 0], body = arm6, reaction = arm5)]
#[input(name = tau_7, torque = [0, 0, 1], body = arm7, reaction = arm6)]
pub struct WipArm {
    /// Chassis mass (kg).
    pub m_p: f64,
    /// Chassis inertia (kg·m²), same about every axis.
    pub i_pz: f64,
    /// Mass of one wheel (kg).
    pub m_w: f64,
    /// Spin inertia of one wheel (kg·m²).
    pub i_w: f64,
    /// Inertia of one wheel about a diameter (kg·m²).
    pub i_wd: f64,
    /// Wheel radius (m).
    pub r: f64,
    /// Full track (m).
    pub d: f64,
    /// Pendulum body mass (kg).
    pub m: f64,
    /// Axle to the body's centre of mass (m).
    pub l: f64,
    /// Body inertia about its centre of mass, roll axis x (kg·m²).
    pub i_xx: f64,
    /// Body inertia about its centre of mass, pitch axis y (kg·m²).
    pub i_m: f64,
    /// Body inertia about its centre of mass, yaw axis z (kg·m²).
    pub i_zz: f64,
    /// Axle to the arm's first joint, along the body's z axis (m).
    pub h: f64,
    /// Length of arm link 1: joint 1 to joint 2 along its z axis (m).
    pub a1: f64,
    /// Mass of arm link 1 (kg).
    pub m_1: f64,
    /// Joint 1 to the centre of mass of link 1, along z (m).
    pub c1: f64,
    /// Inertia of arm link 1 about its centre of mass, xx (kg·m²).
    pub i1_xx: f64,
    /// Inertia of arm link 1 about its centre of mass, yy (kg·m²).
    pub i1_yy: f64,
    /// Inertia of arm link 1 about its centre of mass, zz (kg·m²).
    pub i1_zz: f64,
    /// Length of arm link 2: joint 2 to joint 3 along its z axis (m).
    pub a2: f64,
    /// Mass of arm link 2 (kg).
    pub m_2: f64,
    /// Joint 2 to the centre of mass of link 2, along z (m).
    pub c2: f64,
    /// Inertia of arm link 2 about its centre of mass, xx (kg·m²).
    pub i2_xx: f64,
    /// Inertia of arm link 2 about its centre of mass, yy (kg·m²).
    pub i2_yy: f64,
    /// Inertia of arm link 2 about its centre of mass, zz (kg·m²).
    pub i2_zz: f64,
    /// Length of arm link 3: joint 3 to joint 4 along its z axis (m).
    pub a3: f64,
    /// Mass of arm link 3 (kg).
    pub m_3: f64,
    /// Joint 3 to the centre of mass of link 3, along z (m).
    pub c3: f64,
    /// Inertia of arm link 3 about its centre of mass, xx (kg·m²).
    pub i3_xx: f64,
    /// Inertia of arm link 3 about its centre of mass, yy (kg·m²).
    pub i3_yy: f64,
    /// Inertia of arm link 3 about its centre of mass, zz (kg·m²).
    pub i3_zz: f64,
    /// Length of arm link 4: joint 4 to joint 5 along its z axis (m).
    pub a4: f64,
    /// Mass of arm link 4 (kg).
    pub m_4: f64,
    /// Joint 4 to the centre of mass of link 4, along z (m).
    pub c4: f64,
    /// Inertia of arm link 4 about its centre of mass, xx (kg·m²).
    pub i4_xx: f64,
    /// Inertia of arm link 4 about its centre of mass, yy (kg·m²).
    pub i4_yy: f64,
    /// Inertia of arm link 4 about its centre of mass, zz (kg·m²).
    pub i4_zz: f64,
    /// Length of arm link 5: joint 5 to joint 6 along its z axis (m).
    pub a5: f64,
    /// Mass of arm link 5 (kg).
    pub m_5: f64,
    /// Joint 5 to the centre of mass of link 5, along z (m).
    pub c5: f64,
    /// Inertia of arm link 5 about its centre of mass, xx (kg·m²).
    pub i5_xx: f64,
    /// Inertia of arm link 5 about its centre of mass, yy (kg·m²).
    pub i5_yy: f64,
    /// Inertia of arm link 5 about its centre of mass, zz (kg·m²).
    pub i5_zz: f64,
    /// Length of arm link 6: joint 6 to joint 7 along its z axis (m).
    pub a6: f64,
    /// Mass of arm link 6 (kg).
    pub m_6: f64,
    /// Joint 6 to the centre of mass of link 6, along z (m).
    pub c6: f64,
    /// Inertia of arm link 6 about its centre of mass, xx (kg·m²).
    pub i6_xx: f64,
    /// Inertia of arm link 6 about its centre of mass, yy (kg·m²).
    pub i6_yy: f64,
    /// Inertia of arm link 6 about its centre of mass, zz (kg·m²).
    pub i6_zz: f64,
    /// Mass of arm link 7 (kg).
    pub m_7: f64,
    /// Joint 7 to the centre of mass of link 7, along z (m).
    pub c7: f64,
    /// Inertia of arm link 7 about its centre of mass, xx (kg·m²).
    pub i7_xx: f64,
    /// Inertia of arm link 7 about its centre of mass, yy (kg·m²).
    pub i7_yy: f64,
    /// Inertia of arm link 7 about its centre of mass, zz (kg·m²).
    pub i7_zz: f64,
    /// Gravitational acceleration (m/s²).
    pub g: f64,
}

impl Default for WipArm {
    /// The full WIP's default robot with a 2 kg arm of about 0.6 m reach on top of its body.
    fn default() -> Self {
        WipArm {
            m_p: 1.0,
            i_pz: 0.01,
            m_w: 0.3,
            i_w: 0.00096,
            i_wd: 0.0005,
            r: 0.08,
            d: 0.3,
            m: 5.0,
            l: 0.3,
            i_xx: 0.15,
            i_m: 0.15,
            i_zz: 0.05,
            h: 0.5,
            a1: 0.1,
            m_1: 0.5,
            c1: 0.05,
            i1_xx: 0.0004667,
            i1_yy: 0.0004667,
            i1_zz: 0.0001,
            a2: 0.1,
            m_2: 0.45,
            c2: 0.05,
            i2_xx: 0.00042,
            i2_yy: 0.00042,
            i2_zz: 9e-05,
            a3: 0.09,
            m_3: 0.35,
            c3: 0.045,
            i3_xx: 0.0002712,
            i3_yy: 0.0002712,
            i3_zz: 7e-05,
            a4: 0.09,
            m_4: 0.3,
            c4: 0.045,
            i4_xx: 0.0002325,
            i4_yy: 0.0002325,
            i4_zz: 6e-05,
            a5: 0.08,
            m_5: 0.2,
            c5: 0.04,
            i5_xx: 0.0001267,
            i5_yy: 0.0001267,
            i5_zz: 4e-05,
            a6: 0.06,
            m_6: 0.15,
            c6: 0.03,
            i6_xx: 6e-05,
            i6_yy: 6e-05,
            i6_zz: 3e-05,
            m_7: 0.1,
            c7: 0.02,
            i7_xx: 2.33e-05,
            i7_yy: 2.33e-05,
            i7_zz: 2e-05,
            g: 9.81,
        }
    }
}
