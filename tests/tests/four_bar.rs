//! A planar four-bar linkage closed by `#[holonomic(...)]`: crank, coupler and rocker as a tree
//! of three revolute joints, the coupler's end held to the rocker's in x and z.

use wip_runtime::nalgebra::{Matrix2, SVector, Vector2};
use wip_runtime::{Constrained, Model};
use wip_tests::{check_reduced, reduced_rk4_step};

/// Ground pivots at the origin and at (d, 0, 0); links of lengths a (crank), b (coupler), c
/// (rocker), uniform rods; joint angles about y.
///
/// S(q) is written by hand: with ν = q̇₁ the engine would divide by det [A; H] = b c
/// sin(q₁ + q₂ − q₃), which depends on the configuration (it divides only by parameters), so it
/// refuses. The cross product of A's two rows is a null vector with no division, nonzero away
/// from the linkage's singular poses; ν = w is then q̇₁ / (−b c sin(q₁ + q₂ − q₃)).
#[derive(Model, Clone, Copy, Debug)]
#[model(
    coordinates(q1, q2, q3),
    gravity = [0, 0, -g],
    velocities(w),
    null_space = [[-b * c * sin(q1 + q2 - q3)], [a * c * sin(q1 - q3) + b * c * sin(q1 + q2 - q3)], [-a * b * sin(q2)]]
)]
#[body(name = crank, frame = [rot_y(q1)], mass = m1, com = [a / 2, 0, 0], inertia = diag(0, m1 * a * a / 12, m1 * a * a / 12))]
#[body(name = coupler, parent = crank, frame = [trans_x(a), rot_y(q2)], mass = m2, com = [b / 2, 0, 0], inertia = diag(0, m2 * b * b / 12, m2 * b * b / 12))]
#[body(name = rocker, frame = [trans_x(d), rot_y(q3)], mass = m3, com = [c / 2, 0, 0], inertia = diag(0, m3 * c * c / 12, m3 * c * c / 12))]
#[holonomic(body = coupler, point = [b, 0, 0], to = rocker, at = [c, 0, 0], axes = [x, z])]
struct FourBar {
    a: f64,
    b: f64,
    c: f64,
    d: f64,
    m1: f64,
    m2: f64,
    m3: f64,
    g: f64,
}

const LINKAGE: FourBar =
    FourBar { a: 0.3, b: 0.8, c: 0.6, d: 0.7, m1: 0.5, m2: 1.2, m3: 0.9, g: 9.81 };

/// The loop's gap φ(q) = coupler end − rocker end, (x, z), by hand: rot_y(q) turns x towards −z.
fn gap(p: &FourBar, q: &SVector<f64, 3>) -> Vector2<f64> {
    let (s1, c1) = q[0].sin_cos();
    let (s12, c12) = (q[0] + q[1]).sin_cos();
    let (s3, c3) = q[2].sin_cos();
    Vector2::new(p.a * c1 + p.b * c12 - p.d - p.c * c3, -p.a * s1 - p.b * s12 + p.c * s3)
}

/// q₂, q₃ closing the loop for a given q₁ (Newton from a guess on the assembly branch wanted).
fn close(p: &FourBar, q1: f64, guess: (f64, f64)) -> SVector<f64, 3> {
    let mut q = SVector::<f64, 3>::new(q1, guess.0, guess.1);
    for _ in 0..50 {
        let (s12, c12) = (q[0] + q[1]).sin_cos();
        let (s3, c3) = q[2].sin_cos();
        let jac = Matrix2::new(-p.b * s12, p.c * s3, -p.b * c12, p.c * c3);
        let step = jac.lu().solve(&gap(p, &q)).expect("regular away from singular poses");
        q[1] -= step[0];
        q[2] -= step[1];
    }
    q
}

#[test]
fn closure_rows_are_the_gap_derivatives() {
    let p = LINKAGE;
    assert_eq!(<FourBar as Constrained<3, 1, 2, 0>>::HOLONOMIC, 2);
    let q = SVector::<f64, 3>::new(0.4, -1.1, 0.9);
    let a = p.constraint_matrix(&q);
    let h = 1e-6;
    for j in 0..3 {
        let mut e = SVector::<f64, 3>::zeros();
        e[j] = h;
        let d = (gap(&p, &(q + e)) - gap(&p, &(q - e))) / (2.0 * h);
        assert!(
            (a[(0, j)] - d[0]).abs() < 1e-8 && (a[(1, j)] - d[1]).abs() < 1e-8,
            "column {j}: A = {a}, ∂φ = {d}"
        );
    }
}

#[test]
fn reduced_dynamics_hold_their_identities() {
    check_reduced(&LINKAGE, 0x4ba);
}

/// RK4 on the reduced dynamics from a closed pose: K + P is conserved and the loop stays closed
/// (no drift control: the drift is the integrator's).
#[test]
fn an_unforced_run_keeps_the_loop_closed() {
    let p = LINKAGE;
    let mut q = close(&p, 0.5, (-1.0, 1.0));
    assert!(gap(&p, &q).amax() < 1e-14, "the start closes the loop");
    let mut nu = SVector::<f64, 1>::new(2.0);
    let energy = |q: &SVector<f64, 3>, nu: &SVector<f64, 1>| {
        let qd = p.null_space_basis(q) * nu;
        p.kinetic_energy(q, &qd) + p.potential_energy(q)
    };
    let e0 = energy(&q, &nu);
    let (dt, mut worst_gap) = (2e-4, 0.0f64);
    for _ in 0..2500 {
        reduced_rk4_step(&p, (&mut q, &mut nu), &SVector::<f64, 0>::zeros(), dt);
        worst_gap = worst_gap.max(gap(&p, &q).amax());
    }
    let drift = (energy(&q, &nu) - e0).abs() / e0.abs();
    assert!(drift < 1e-8, "K + P drifted by {drift:e}");
    assert!(worst_gap < 1e-9, "the loop opened by {worst_gap:e} m");
}
