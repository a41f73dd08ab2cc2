//! The Unimation PUMA 560, described by its standard Denavit–Hartenberg table, with the kinematic
//! and inertial parameters of Armstrong, Khatib & Burdick (1986) as P. Corke's Robotics Toolbox
//! tabulates them.

use wip_runtime::Model;

/// The PUMA 560 arm: six revolute joints, one standard DH row each (`T_i = rot_z(θ_i) ·
/// trans_z(d_i) · trans_x(a_i) · rot_x(α_i)`, `θ_i = q_i`), gravity `[0, 0, −g]` along −z of the
/// base frame, whose z axis is joint 1.
///
/// | i | a_i (m) | α_i | d_i (m) | θ_i |
/// |---|---|---|---|---|
/// | 1 | 0 | π/2 | 0 | q1 |
/// | 2 | `a2` = 0.4318 | 0 | 0 | q2 |
/// | 3 | `a3` = 0.0203 | −π/2 | `d3` = 0.15005 | q3 |
/// | 4 | 0 | π/2 | `d4` = 0.4318 | q4 |
/// | 5 | 0 | −π/2 | 0 | q5 |
/// | 6 | 0 | 0 | 0 | q6 |
///
/// Inputs (`#[input]`, N·m): `tau_q<i>`, the motor torque of joint i about its axis `z_{i−1}`,
/// on link i with its reaction on link i − 1 (none for joint 1, driven from the base). In frame
/// i that axis is `(0, sin α_i, cos α_i)`: `[0, 1, 0]` for α = π/2, `[0, 0, 1]` for α = 0,
/// `[0, −1, 0]` for α = −π/2. So `B = I`.
///
/// Link i's mass `m_i`, centre of mass `r_i` and inertia tensor `I_i` about its centre of mass
/// are in DH frame i (the frame at the joint after the link), as in the toolbox. Entries that the
/// source gives as zero (the products of inertia, most of the DH offsets, some centre-of-mass
/// coordinates, the mass of link 1) are written as `0` in the description rather than kept as
/// parameters, so the derivation drops them.
///
/// # Source
///
/// The values of [`Default`] are those of `mdl_puma560.m` in P. Corke's Robotics Toolbox for
/// MATLAB (release 10; `roboticstoolbox.models.DH.Puma560` in the Python toolbox has the same
/// dynamic parameters), which takes them from B. Armstrong, O. Khatib and J. Burdick, "The
/// explicit dynamic model and inertial parameters of the PUMA 560 arm", Proc. IEEE ICRA
/// 1986, converted to standard DH frames as described in P. Corke and B. Armstrong-Hélouvry,
/// "A search for consensus among model parameters reported for the PUMA 560 robot", IEEE ICRA
/// 1994, pp. 1608–1613 (with `d3` = 150.05 mm). Joint angles are the toolbox's: `qz` = 0 is the
/// L-shaped pose, `qr = [0, π/2, −π/2, 0, 0, 0]` the arm pointing up.
///
/// # What is not modelled
///
/// This is the rigid-body model only. The toolbox's motor (armature) inertias `Jm` and gear
/// ratios `G`, which add `Jm G²` to each diagonal entry of its `inertia()`, and its viscous and
/// Coulomb friction are not part of it; add them outside if needed. The base height (the Python
/// toolbox's `d1 = 0.672` m) is left out: a translation along joint 1's vertical axis changes no
/// term of M, C or G. Link 1's inertia is the single moment the source identifies, 0.35 kg·m²
/// about joint 1's axis (y in frame 1), with no mass: it is not a physical tensor on its own
/// (`wip_runtime::check_physical` rejects it), but M stays positive definite.
#[derive(Model, Clone, Debug, PartialEq)]
#[model(coordinates(q1, q2, q3, q4, q5, q6), gravity = [0, 0, -g])]
#[body(name = link1, frame = [dh(0, pi / 2, 0, q1)], mass = 0, inertia = diag(0, iyy1, 0))]
#[body(name = link2, parent = link1, frame = [dh(a2, 0, 0, q2)], mass = m2, com = [rx2, ry2, rz2], inertia = diag(ixx2, iyy2, izz2))]
#[body(name = link3, parent = link2, frame = [dh(a3, -pi / 2, d3, q3)], mass = m3, com = [rx3, ry3, rz3], inertia = diag(ixx3, iyy3, izz3))]
#[body(name = link4, parent = link3, frame = [dh(0, pi / 2, d4, q4)], mass = m4, com = [0, ry4, 0], inertia = diag(ixx4, iyy4, izz4))]
#[body(name = link5, parent = link4, frame = [dh(0, -pi / 2, 0, q5)], mass = m5, inertia = diag(ixx5, iyy5, izz5))]
#[body(name = link6, parent = link5, frame = [dh(0, 0, 0, q6)], mass = m6, com = [0, 0, rz6], inertia = diag(ixx6, iyy6, izz6))]
#[input(name = tau_q1, torque = [0, 1, 0], body = link1)]
#[input(name = tau_q2, torque = [0, 0, 1], body = link2, reaction = link1)]
#[input(name = tau_q3, torque = [0, -1, 0], body = link3, reaction = link2)]
#[input(name = tau_q4, torque = [0, 1, 0], body = link4, reaction = link3)]
#[input(name = tau_q5, torque = [0, -1, 0], body = link5, reaction = link4)]
#[input(name = tau_q6, torque = [0, 0, 1], body = link6, reaction = link5)]
pub struct Puma560 {
    /// DH link length a₂ (m).
    pub a2: f64,
    /// DH link length a₃ (m).
    pub a3: f64,
    /// DH link offset d₃ (m).
    pub d3: f64,
    /// DH link offset d₄ (m).
    pub d4: f64,
    /// Inertia of link 1 about joint 1's axis, y of frame 1 (kg·m²).
    pub iyy1: f64,
    /// Mass of link 2 (kg).
    pub m2: f64,
    /// Centre of mass of link 2 in frame 2, x (m).
    pub rx2: f64,
    /// Centre of mass of link 2 in frame 2, y (m).
    pub ry2: f64,
    /// Centre of mass of link 2 in frame 2, z (m).
    pub rz2: f64,
    /// Inertia of link 2 about its centre of mass, xx (kg·m²).
    pub ixx2: f64,
    /// Inertia of link 2 about its centre of mass, yy (kg·m²).
    pub iyy2: f64,
    /// Inertia of link 2 about its centre of mass, zz (kg·m²).
    pub izz2: f64,
    /// Mass of link 3 (kg).
    pub m3: f64,
    /// Centre of mass of link 3 in frame 3, x (m).
    pub rx3: f64,
    /// Centre of mass of link 3 in frame 3, y (m).
    pub ry3: f64,
    /// Centre of mass of link 3 in frame 3, z (m).
    pub rz3: f64,
    /// Inertia of link 3 about its centre of mass, xx (kg·m²).
    pub ixx3: f64,
    /// Inertia of link 3 about its centre of mass, yy (kg·m²).
    pub iyy3: f64,
    /// Inertia of link 3 about its centre of mass, zz (kg·m²).
    pub izz3: f64,
    /// Mass of link 4 (kg).
    pub m4: f64,
    /// Centre of mass of link 4 in frame 4, y (m).
    pub ry4: f64,
    /// Inertia of link 4 about its centre of mass, xx (kg·m²).
    pub ixx4: f64,
    /// Inertia of link 4 about its centre of mass, yy (kg·m²).
    pub iyy4: f64,
    /// Inertia of link 4 about its centre of mass, zz (kg·m²).
    pub izz4: f64,
    /// Mass of link 5 (kg).
    pub m5: f64,
    /// Inertia of link 5 about its centre of mass, xx (kg·m²).
    pub ixx5: f64,
    /// Inertia of link 5 about its centre of mass, yy (kg·m²).
    pub iyy5: f64,
    /// Inertia of link 5 about its centre of mass, zz (kg·m²).
    pub izz5: f64,
    /// Mass of link 6 (kg).
    pub m6: f64,
    /// Centre of mass of link 6 in frame 6, z (m).
    pub rz6: f64,
    /// Inertia of link 6 about its centre of mass, xx (kg·m²).
    pub ixx6: f64,
    /// Inertia of link 6 about its centre of mass, yy (kg·m²).
    pub iyy6: f64,
    /// Inertia of link 6 about its centre of mass, zz (kg·m²).
    pub izz6: f64,
    /// Gravitational acceleration (m/s²).
    pub g: f64,
}

impl Default for Puma560 {
    /// The published parameters (see the type's docs), `g` = 9.81 m/s² as in the toolbox.
    fn default() -> Self {
        Puma560 {
            a2: 0.4318,
            a3: 0.0203,
            d3: 0.15005,
            d4: 0.4318,
            iyy1: 0.35,
            m2: 17.4,
            rx2: -0.3638,
            ry2: 0.006,
            rz2: 0.2275,
            ixx2: 0.13,
            iyy2: 0.524,
            izz2: 0.539,
            m3: 4.8,
            rx3: -0.0203,
            ry3: -0.0141,
            rz3: 0.070,
            ixx3: 0.066,
            iyy3: 0.086,
            izz3: 0.0125,
            m4: 0.82,
            ry4: 0.019,
            ixx4: 1.8e-3,
            iyy4: 1.3e-3,
            izz4: 1.8e-3,
            m5: 0.34,
            ixx5: 0.3e-3,
            iyy5: 0.4e-3,
            izz5: 0.3e-3,
            m6: 0.09,
            rz6: 0.032,
            ixx6: 0.15e-3,
            iyy6: 0.15e-3,
            izz6: 0.04e-3,
            g: 9.81,
        }
    }
}
