//! A wheel on a telescopic leg under a pitching body (the sagittal plane of a wheel-legged robot):
//! the wheel's centre moves vertically, so its rolling constraint gains the ground-contact row
//! v_z = 0, which is holonomic (the centre's height is the radius).

use wip_runtime::nalgebra::SVector;
use wip_runtime::reference::{self, ReferenceWorkspace};
use wip_runtime::{Constrained, Model};
use wip_tests::{check_against_multipliers, check_reduced, reduced_rk4_step};

/// Body at (x, z) pitching by φ; the leg slides along the body's −z by s; the wheel spins by θ
/// about the leg's y axis and rolls on the ground. ν = (φ̇, ṡ, θ̇).
#[derive(Model, Clone, Copy, Debug)]
#[model(
    coordinates(x, z, phi, s, theta),
    gravity = [0, 0, -g],
    velocities(phi, s, theta)
)]
#[body(name = body, frame = [trans_x(x), trans_z(z), rot_y(phi)], mass = m_b, com = [0, 0, c], inertia = diag(i_b, i_b, i_b))]
#[body(name = leg, parent = body, frame = [trans_z(-s)], mass = m_l, inertia = diag(i_l, i_l, i_l))]
#[body(name = wheel, parent = leg, frame = [rot_y(theta)], mass = m_w, inertia = diag(i_d, i_w, i_d))]
#[rolling(body = wheel, radius = r)]
#[input(name = tau, torque = [0, 1, 0], body = wheel, reaction = leg)]
struct LeggedWheel {
    m_b: f64,
    c: f64,
    i_b: f64,
    m_l: f64,
    i_l: f64,
    m_w: f64,
    i_w: f64,
    i_d: f64,
    r: f64,
    g: f64,
}

fn robot() -> LeggedWheel {
    LeggedWheel {
        m_b: 4.0,
        c: 0.1,
        i_b: 0.05,
        m_l: 0.5,
        i_l: 0.004,
        m_w: 0.3,
        i_w: 0.001,
        i_d: 0.0006,
        r: 0.06,
        g: 9.81,
    }
}

#[test]
fn the_ground_contact_row_is_holonomic() {
    // Rolling (x_c − r(φ + θ) constant) and ground contact (z − s cos φ = r) both integrate in
    // the plane: two holonomic constraints, none nonholonomic.
    assert_eq!(<LeggedWheel as Constrained<5, 3, 2, 1>>::HOLONOMIC, 2);
    assert_eq!(<LeggedWheel as Constrained<5, 3, 2, 1>>::NONHOLONOMIC, 0);
    let p = robot();
    let q = SVector::<f64, 5>::new(0.3, 0.0, 0.4, 0.25, -1.0);
    let a = p.constraint_matrix(&q);
    // Row by hand: ż − ṡ cos φ + s sin φ φ̇ = 0 and ẋ − ṡ sin φ − (s cos φ + r) φ̇ − r θ̇ = 0,
    // in some order and scale: each hand row must be a multiple of one generated row.
    let (sp, cp) = q[2].sin_cos();
    let hand = [[0.0, 1.0, q[3] * sp, -cp, 0.0], [1.0, 0.0, -(q[3] * cp + p.r), -sp, -p.r]];
    for h in hand {
        let h = SVector::<f64, 5>::from_column_slice(&h);
        let matched = (0..2).any(|i| {
            let row = a.row(i).transpose();
            let k = row.dot(&h) / h.dot(&h);
            (row - h * k).amax() < 1e-14 && k.abs() > 1e-6
        });
        assert!(matched, "no generated row of A = {a} is a multiple of {h}");
    }
}

#[test]
fn reduced_dynamics_hold_their_identities() {
    check_reduced(&robot(), 0x1e9);
    // Rolling and ground contact carry real forces (the wheel's weight among them).
    assert!(check_against_multipliers(&robot(), 0x1ea) > 1e-2);
}

/// RK4 on the reduced dynamics for 10 s, unforced from a leaning, extending start: K + P is conserved and
/// the wheel's contact point (from the reference kinematics, independent of S) stays on the
/// ground without slipping.
#[test]
fn an_unforced_run_keeps_contact_and_energy() {
    let p = robot();
    let (s0, phi0) = (0.25f64, 0.2f64);
    let mut q = SVector::<f64, 5>::new(0.0, s0 * phi0.cos() + p.r, phi0, s0, 0.0);
    let mut nu = SVector::<f64, 3>::new(0.3, 0.2, 1.0);
    let energy = |q: &SVector<f64, 5>, nu: &SVector<f64, 3>| {
        let qd = p.null_space_basis(q) * nu;
        p.kinetic_energy(q, &qd) + p.potential_energy(q)
    };
    let e0 = energy(&q, &nu);
    let mut ws = ReferenceWorkspace::<f64, 5>::new::<LeggedWheel>();
    // 10 s at 1 ms: the ground contact is kept by q̇ = S ν alone (no drift control here).
    let dt = 1e-3;
    let mut worst_height = 0.0f64;
    for _ in 0..10_000 {
        reduced_rk4_step(&p, (&mut q, &mut nu), &SVector::<f64, 1>::zeros(), dt);
        reference::forward_kinematics(&p, &mut ws, &q);
        let centre = ws.link_transform(2).fixed_view::<3, 1>(0, 3).into_owned();
        worst_height = worst_height.max((centre[2] - p.r).abs());
    }
    let drift = (energy(&q, &nu) - e0).abs() / e0.abs();
    assert!(drift < 1e-9, "K + P drifted by {drift:e} (relative)");
    assert!(worst_height < 1e-9, "the wheel left the ground by {worst_height:e} m");
}
