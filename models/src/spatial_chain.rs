//! A 6-link spatial chain with every parameter symbolic: the expansion-time benchmark.

use wip_runtime::Model;

/// Six revolute joints about z, y, y, x, y, z (an anthropomorphic arm's axis pattern), each
/// preceded by symbolic offsets along x and z; every link has a symbolic mass, centre of mass and
/// full inertia tensor (about its centre of mass). Gravity `[0, 0, −g]`. Coordinates `q0 … q5`
/// (rad). This model exists to keep the derivation fast on a real robot's worth of symbols.
///
/// Inputs (`#[input]`, N·m): `tau_q<i>`, the torque of joint i about its own axis in link i's
/// frame, on link i with its reaction on link i − 1 (none for joint 0, driven from the ground),
/// so `B = I`.
#[derive(Model, Clone, Debug, PartialEq)]
#[model(coordinates(q0, q1, q2, q3, q4, q5), gravity = [0, 0, -g])]
#[body(name = l0, frame = [trans_x(a0), trans_z(d0), rot_z(q0)], mass = m0, com = [cx0, cy0, cz0], inertia = [[ixx0, ixy0, ixz0], [ixy0, iyy0, iyz0], [ixz0, iyz0, izz0]])]
#[body(name = l1, parent = l0, frame = [trans_x(a1), trans_z(d1), rot_y(q1)], mass = m1, com = [cx1, cy1, cz1], inertia = [[ixx1, ixy1, ixz1], [ixy1, iyy1, iyz1], [ixz1, iyz1, izz1]])]
#[body(name = l2, parent = l1, frame = [trans_x(a2), trans_z(d2), rot_y(q2)], mass = m2, com = [cx2, cy2, cz2], inertia = [[ixx2, ixy2, ixz2], [ixy2, iyy2, iyz2], [ixz2, iyz2, izz2]])]
#[body(name = l3, parent = l2, frame = [trans_x(a3), trans_z(d3), rot_x(q3)], mass = m3, com = [cx3, cy3, cz3], inertia = [[ixx3, ixy3, ixz3], [ixy3, iyy3, iyz3], [ixz3, iyz3, izz3]])]
#[body(name = l4, parent = l3, frame = [trans_x(a4), trans_z(d4), rot_y(q4)], mass = m4, com = [cx4, cy4, cz4], inertia = [[ixx4, ixy4, ixz4], [ixy4, iyy4, iyz4], [ixz4, iyz4, izz4]])]
#[body(name = l5, parent = l4, frame = [trans_x(a5), trans_z(d5), rot_z(q5)], mass = m5, com = [cx5, cy5, cz5], inertia = [[ixx5, ixy5, ixz5], [ixy5, iyy5, iyz5], [ixz5, iyz5, izz5]])]
#[input(name = tau_q0, torque = [0, 0, 1], body = l0)]
#[input(name = tau_q1, torque = [0, 1, 0], body = l1, reaction = l0)]
#[input(name = tau_q2, torque = [0, 1, 0], body = l2, reaction = l1)]
#[input(name = tau_q3, torque = [1, 0, 0], body = l3, reaction = l2)]
#[input(name = tau_q4, torque = [0, 1, 0], body = l4, reaction = l3)]
#[input(name = tau_q5, torque = [0, 0, 1], body = l5, reaction = l4)]
pub struct SpatialChain6 {
    /// Offset along x before joint 0 (m).
    pub a0: f64,
    /// Offset along z before joint 0 (m).
    pub d0: f64,
    /// Mass of link 0 (kg).
    pub m0: f64,
    /// Centre of mass of link 0, x (m).
    pub cx0: f64,
    /// Centre of mass of link 0, y (m).
    pub cy0: f64,
    /// Centre of mass of link 0, z (m).
    pub cz0: f64,
    /// Inertia of link 0 about its centre of mass, xx (kg·m²).
    pub ixx0: f64,
    /// Inertia of link 0 about its centre of mass, yy (kg·m²).
    pub iyy0: f64,
    /// Inertia of link 0 about its centre of mass, zz (kg·m²).
    pub izz0: f64,
    /// Inertia of link 0 about its centre of mass, xy (kg·m²).
    pub ixy0: f64,
    /// Inertia of link 0 about its centre of mass, xz (kg·m²).
    pub ixz0: f64,
    /// Inertia of link 0 about its centre of mass, yz (kg·m²).
    pub iyz0: f64,
    /// Offset along x before joint 1 (m).
    pub a1: f64,
    /// Offset along z before joint 1 (m).
    pub d1: f64,
    /// Mass of link 1 (kg).
    pub m1: f64,
    /// Centre of mass of link 1, x (m).
    pub cx1: f64,
    /// Centre of mass of link 1, y (m).
    pub cy1: f64,
    /// Centre of mass of link 1, z (m).
    pub cz1: f64,
    /// Inertia of link 1 about its centre of mass, xx (kg·m²).
    pub ixx1: f64,
    /// Inertia of link 1 about its centre of mass, yy (kg·m²).
    pub iyy1: f64,
    /// Inertia of link 1 about its centre of mass, zz (kg·m²).
    pub izz1: f64,
    /// Inertia of link 1 about its centre of mass, xy (kg·m²).
    pub ixy1: f64,
    /// Inertia of link 1 about its centre of mass, xz (kg·m²).
    pub ixz1: f64,
    /// Inertia of link 1 about its centre of mass, yz (kg·m²).
    pub iyz1: f64,
    /// Offset along x before joint 2 (m).
    pub a2: f64,
    /// Offset along z before joint 2 (m).
    pub d2: f64,
    /// Mass of link 2 (kg).
    pub m2: f64,
    /// Centre of mass of link 2, x (m).
    pub cx2: f64,
    /// Centre of mass of link 2, y (m).
    pub cy2: f64,
    /// Centre of mass of link 2, z (m).
    pub cz2: f64,
    /// Inertia of link 2 about its centre of mass, xx (kg·m²).
    pub ixx2: f64,
    /// Inertia of link 2 about its centre of mass, yy (kg·m²).
    pub iyy2: f64,
    /// Inertia of link 2 about its centre of mass, zz (kg·m²).
    pub izz2: f64,
    /// Inertia of link 2 about its centre of mass, xy (kg·m²).
    pub ixy2: f64,
    /// Inertia of link 2 about its centre of mass, xz (kg·m²).
    pub ixz2: f64,
    /// Inertia of link 2 about its centre of mass, yz (kg·m²).
    pub iyz2: f64,
    /// Offset along x before joint 3 (m).
    pub a3: f64,
    /// Offset along z before joint 3 (m).
    pub d3: f64,
    /// Mass of link 3 (kg).
    pub m3: f64,
    /// Centre of mass of link 3, x (m).
    pub cx3: f64,
    /// Centre of mass of link 3, y (m).
    pub cy3: f64,
    /// Centre of mass of link 3, z (m).
    pub cz3: f64,
    /// Inertia of link 3 about its centre of mass, xx (kg·m²).
    pub ixx3: f64,
    /// Inertia of link 3 about its centre of mass, yy (kg·m²).
    pub iyy3: f64,
    /// Inertia of link 3 about its centre of mass, zz (kg·m²).
    pub izz3: f64,
    /// Inertia of link 3 about its centre of mass, xy (kg·m²).
    pub ixy3: f64,
    /// Inertia of link 3 about its centre of mass, xz (kg·m²).
    pub ixz3: f64,
    /// Inertia of link 3 about its centre of mass, yz (kg·m²).
    pub iyz3: f64,
    /// Offset along x before joint 4 (m).
    pub a4: f64,
    /// Offset along z before joint 4 (m).
    pub d4: f64,
    /// Mass of link 4 (kg).
    pub m4: f64,
    /// Centre of mass of link 4, x (m).
    pub cx4: f64,
    /// Centre of mass of link 4, y (m).
    pub cy4: f64,
    /// Centre of mass of link 4, z (m).
    pub cz4: f64,
    /// Inertia of link 4 about its centre of mass, xx (kg·m²).
    pub ixx4: f64,
    /// Inertia of link 4 about its centre of mass, yy (kg·m²).
    pub iyy4: f64,
    /// Inertia of link 4 about its centre of mass, zz (kg·m²).
    pub izz4: f64,
    /// Inertia of link 4 about its centre of mass, xy (kg·m²).
    pub ixy4: f64,
    /// Inertia of link 4 about its centre of mass, xz (kg·m²).
    pub ixz4: f64,
    /// Inertia of link 4 about its centre of mass, yz (kg·m²).
    pub iyz4: f64,
    /// Offset along x before joint 5 (m).
    pub a5: f64,
    /// Offset along z before joint 5 (m).
    pub d5: f64,
    /// Mass of link 5 (kg).
    pub m5: f64,
    /// Centre of mass of link 5, x (m).
    pub cx5: f64,
    /// Centre of mass of link 5, y (m).
    pub cy5: f64,
    /// Centre of mass of link 5, z (m).
    pub cz5: f64,
    /// Inertia of link 5 about its centre of mass, xx (kg·m²).
    pub ixx5: f64,
    /// Inertia of link 5 about its centre of mass, yy (kg·m²).
    pub iyy5: f64,
    /// Inertia of link 5 about its centre of mass, zz (kg·m²).
    pub izz5: f64,
    /// Inertia of link 5 about its centre of mass, xy (kg·m²).
    pub ixy5: f64,
    /// Inertia of link 5 about its centre of mass, xz (kg·m²).
    pub ixz5: f64,
    /// Inertia of link 5 about its centre of mass, yz (kg·m²).
    pub iyz5: f64,
    /// Gravitational acceleration (m/s²).
    pub g: f64,
}

impl Default for SpatialChain6 {
    /// Links of 1 kg to 0.5 kg, 0.3 m apart, with slightly off-axis centres of mass and small
    /// products of inertia, so no term of the dynamics vanishes by symmetry.
    fn default() -> Self {
        SpatialChain6 {
            a0: 0.00,
            d0: 0.3,
            m0: 1.0,
            cx0: 0.02,
            cy0: -0.01,
            cz0: 0.12,
            ixx0: 0.012,
            iyy0: 0.011,
            izz0: 0.008,
            ixy0: 0.0005,
            ixz0: -0.0003,
            iyz0: 0.0002,
            a1: 0.05,
            d1: 0.3,
            m1: 0.9,
            cx1: 0.02,
            cy1: -0.01,
            cz1: 0.12,
            ixx1: 0.012,
            iyy1: 0.011,
            izz1: 0.008,
            ixy1: 0.0005,
            ixz1: -0.0003,
            iyz1: 0.0002,
            a2: 0.00,
            d2: 0.3,
            m2: 0.8,
            cx2: 0.02,
            cy2: -0.01,
            cz2: 0.12,
            ixx2: 0.012,
            iyy2: 0.011,
            izz2: 0.008,
            ixy2: 0.0005,
            ixz2: -0.0003,
            iyz2: 0.0002,
            a3: 0.05,
            d3: 0.3,
            m3: 0.7,
            cx3: 0.02,
            cy3: -0.01,
            cz3: 0.12,
            ixx3: 0.012,
            iyy3: 0.011,
            izz3: 0.008,
            ixy3: 0.0005,
            ixz3: -0.0003,
            iyz3: 0.0002,
            a4: 0.00,
            d4: 0.3,
            m4: 0.6,
            cx4: 0.02,
            cy4: -0.01,
            cz4: 0.12,
            ixx4: 0.012,
            iyy4: 0.011,
            izz4: 0.008,
            ixy4: 0.0005,
            ixz4: -0.0003,
            iyz4: 0.0002,
            a5: 0.05,
            d5: 0.3,
            m5: 0.5,
            cx5: 0.02,
            cy5: -0.01,
            cz5: 0.12,
            ixx5: 0.012,
            iyy5: 0.011,
            izz5: 0.008,
            ixy5: 0.0005,
            ixz5: -0.0003,
            iyz5: 0.0002,
            g: 9.81,
        }
    }
}
