//! A planar four-bar linkage closed by `#[holonomic(...)]`: crank, coupler and rocker as a tree
//! of three revolute joints, the coupler's end held to the rocker's in x and z.

use wip_runtime::nalgebra::{Matrix2, SVector, Vector2};
use wip_runtime::simulate::{ConstrainedPlant, Rk4, Simulation, Termination};
use wip_runtime::{close_positions, project_positions, Constrained, Error, Model};
use wip_tests::{check_against_multipliers, check_reduced, reduced_rk4_step};

/// Ground pivots at the origin and at (d, 0, 0); links of lengths a (crank), b (coupler), c
/// (rocker), uniform rods; joint angles about y.
///
/// S(q) is written by hand here, as a null vector that needs no division: the cross product of
/// A's two rows, nonzero away from the linkage's singular poses; ν = w is then
/// q̇₁ / (−b c sin(q₁ + q₂ − q₃)). [`FourBarCrank`] is the same linkage with S(q) derived for
/// ν = q̇₁, which divides by that determinant; the tests compare the two.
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

/// The same linkage with S(q) derived: ν = q̇₁ (the crank's rate), so the engine solves the
/// loop's two rows for q̇₂, q̇₃ and divides by det [A; H] = −b c sin(q₁ + q₂ − q₃), which vanishes
/// where the coupler and the rocker line up (the linkage's change points).
#[derive(Model, Clone, Copy, Debug)]
#[model(coordinates(q1, q2, q3), gravity = [0, 0, -g], velocities(q1))]
#[body(name = crank, frame = [rot_y(q1)], mass = m1, com = [a / 2, 0, 0], inertia = diag(0, m1 * a * a / 12, m1 * a * a / 12))]
#[body(name = coupler, parent = crank, frame = [trans_x(a), rot_y(q2)], mass = m2, com = [b / 2, 0, 0], inertia = diag(0, m2 * b * b / 12, m2 * b * b / 12))]
#[body(name = rocker, frame = [trans_x(d), rot_y(q3)], mass = m3, com = [c / 2, 0, 0], inertia = diag(0, m3 * c * c / 12, m3 * c * c / 12))]
#[holonomic(body = coupler, point = [b, 0, 0], to = rocker, at = [c, 0, 0], axes = [x, z])]
struct FourBarCrank {
    a: f64,
    b: f64,
    c: f64,
    d: f64,
    m1: f64,
    m2: f64,
    m3: f64,
    g: f64,
}

const CRANK: FourBarCrank =
    FourBarCrank { a: 0.3, b: 0.8, c: 0.6, d: 0.7, m1: 0.5, m2: 1.2, m3: 0.9, g: 9.81 };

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
    assert!(check_against_multipliers(&LINKAGE, 0x4bc) > 1e-2);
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

/// The derived S(q) is the hand null vector scaled to ν = q̇₁, at closed poses and off them (S is
/// defined wherever det [A; H] ≠ 0, closed or not).
#[test]
fn the_derived_null_space_divides_by_the_loop_determinant() {
    let mut worst = 0.0f64;
    for (i, q1) in [-2.5f64, -1.0, 0.2, 0.5, 1.7, 3.0].into_iter().enumerate() {
        let closed = close(&LINKAGE, q1, (-1.0, 1.0));
        let open = closed + SVector::<f64, 3>::new(0.0, 0.05 * i as f64, -0.03);
        for q in [closed, open] {
            let hand = LINKAGE.null_space_basis(&q);
            let derived = CRANK.null_space_basis(&q);
            let want = hand / hand[0];
            worst = worst.max((derived - want).amax() / want.amax());
        }
    }
    assert!(worst < 1e-13, "S(q) differs from the hand null vector by {worst:e} (relative)");
}

#[test]
fn derived_reduced_dynamics_hold_their_identities() {
    check_reduced(&CRANK, 0x4bb);
    assert!(check_against_multipliers(&CRANK, 0x4bd) > 1e-2);
}

/// Both descriptions are one linkage: with ν_hand = q̇₁ / S_hand[0] the reduced equations agree
/// after scaling (M̄ by S₀², C̄ν + Ḡ by S₀), at closed poses.
#[test]
fn both_descriptions_give_one_motion() {
    for q1 in [-2.0f64, 0.3, 1.1, 2.4] {
        let q = close(&LINKAGE, q1, (-1.0, 1.0));
        let s0 = LINKAGE.null_space_basis(&q)[0];
        let (mb_hand, mb) = (LINKAGE.reduced_mass_matrix(&q)[0], CRANK.reduced_mass_matrix(&q)[0]);
        assert!((mb_hand - mb * s0 * s0).abs() < 1e-12 * mb_hand.abs(), "M̄ at q1 = {q1}");
        let w = 1.3;
        let h_hand = LINKAGE.reduced_nonlinear_effects(&q, &SVector::<f64, 1>::new(w / s0))[0];
        let h = CRANK.reduced_nonlinear_effects(&q, &SVector::<f64, 1>::new(w))[0];
        // ν_hand = w / S₀ is not constant along the motion, so C̄ν differs by the rate of 1/S₀:
        // compare the accelerations q̈₁ instead, which are one physical quantity.
        let sd_hand = LINKAGE.null_space_basis_rate(&q, &(LINKAGE.null_space_basis(&q) * (w / s0)));
        let qdd1_hand = s0 * (-h_hand / mb_hand) + sd_hand[0] * (w / s0);
        let qdd1 = -h / mb;
        assert!((qdd1_hand - qdd1).abs() < 1e-10 * qdd1.abs().max(1.0), "q̈₁ at q1 = {q1}");
    }
}

/// The generated φ(q) is the hand gap (x, z) and its Jacobian the gap's derivatives, at open
/// poses; `POSITION_CONSTRAINTS` names both axes.
#[test]
fn the_generated_residual_is_the_loop_gap() {
    assert_eq!(<FourBarCrank as Constrained<3, 1, 2, 0>>::POSITION_CONSTRAINTS.len(), 2);
    for q in [SVector::<f64, 3>::new(0.4, -1.1, 0.9), SVector::<f64, 3>::new(-2.0, 0.3, 2.5)] {
        let phi = CRANK.position_residual(&q);
        let want = gap(&LINKAGE, &q);
        assert!((phi[0] - want[0]).abs() < 1e-15 && (phi[1] - want[1]).abs() < 1e-15, "{phi}");
        let j = CRANK.position_jacobian(&q);
        let a = CRANK.constraint_matrix(&q);
        assert!((&j - a).amax() < 1e-15, "∂φ/∂q = {j} is not A = {a}");
    }
}

/// At the change point (coupler and rocker in line, q₁ + q₂ − q₃ = 0) S(q) does not exist: the
/// checked call says so instead of returning infinities.
#[test]
fn the_null_space_is_refused_at_the_change_point() {
    let expression = <FourBarCrank as Constrained<3, 1, 2, 0>>::NULL_SPACE_SINGULAR;
    assert!(expression.is_some_and(|e| e.contains("sin")), "{expression:?}");
    let q = SVector::<f64, 3>::new(0.3, 0.4, 0.7);
    assert!(CRANK.null_space_determinant(&q).abs() < 1e-15);
    match CRANK.try_null_space_basis(&q, 1e-9) {
        Err(Error::SingularNullSpace { determinant, .. }) => assert!(determinant.abs() < 1e-9),
        other => panic!("expected SingularNullSpace, got {other:?}"),
    }
    let away = close(&LINKAGE, 0.5, (-1.0, 1.0));
    assert!(CRANK.try_null_space_basis(&away, 1e-9).is_ok());
}

/// 10 s unforced with ν = q̇₁ and a coarse step (RK4, 10 ms): without drift control the gap
/// grows with the integrator's error (4e-8 m here, above the 1e-9 bound) but stays bounded;
/// projecting q after every step keeps it below 1e-9, and K + P within the integrator's error
/// either way (3e-7 relative).
#[test]
fn drift_control_keeps_the_loop_closed_for_ten_seconds() {
    let energy = |q: &SVector<f64, 3>, nu: &SVector<f64, 1>| {
        let qd = CRANK.null_space_basis(q) * nu;
        CRANK.kinetic_energy(q, &qd) + CRANK.potential_energy(q)
    };
    let start = close(&LINKAGE, 0.5, (-1.0, 1.0));
    let run = |project: bool| {
        let (mut q, mut nu) = (start, SVector::<f64, 1>::new(2.0));
        let e0 = energy(&q, &nu);
        let (dt, mut worst_gap, mut worst_energy) = (1e-2, 0.0f64, 0.0f64);
        for _ in 0..1000 {
            reduced_rk4_step(&CRANK, (&mut q, &mut nu), &SVector::<f64, 0>::zeros(), dt);
            if project {
                project_positions(&CRANK, &mut q, 1e-12, 10).expect("projection converges");
            }
            worst_gap = worst_gap.max(CRANK.position_residual(&q).amax());
            worst_energy = worst_energy.max((energy(&q, &nu) - e0).abs() / e0.abs());
        }
        (worst_gap, worst_energy)
    };
    let (free_gap, free_energy) = run(false);
    let (held_gap, held_energy) = run(true);
    assert!(free_gap < 1e-6, "without projection the loop opened by {free_gap:e} m");
    assert!(held_gap < 1e-9, "with projection the loop opened by {held_gap:e} m");
    assert!(held_gap < free_gap / 100.0, "projection did little: {held_gap:e} vs {free_gap:e}");
    assert!(free_energy < 1e-5 && held_energy < 1e-5, "K + P: {free_energy:e}, {held_energy:e}");
}

/// The simulation driver applies drift control for a constrained plant: 10 s at 10 ms steps,
/// every recorded pose closes the loop to 1e-9, and the run reports the drift it corrected.
#[test]
fn the_driver_corrects_drift_and_reports_it() {
    let plant: ConstrainedPlant<FourBarCrank, 3, 1, 2, 0> = ConstrainedPlant::new(CRANK);
    let start = close(&LINKAGE, 0.5, (-1.0, 1.0));
    let sim =
        Simulation::new(&plant, start, SVector::<f64, 1>::new(2.0)).until(10.0).record_every(0.1);
    let run = sim.run(&mut Rk4::new(1e-2)).unwrap();
    assert_eq!(run.termination, Termination::Completed);
    let worst = run.samples.iter().map(|s| gap(&LINKAGE, &s.q).amax()).fold(0.0, f64::max);
    assert!(worst < 1e-9, "a recorded pose opens the loop by {worst:e} m");
    assert!(run.drift_corrections > 0 && run.max_position_residual > 1e-10, "{run:?}");
    assert!(run.max_position_residual < 1e-6, "drift per step {:e}", run.max_position_residual);
}

/// The reduced coordinate q₁ gives the pose: `close_positions` moving only q₂, q₃ from a guess
/// on the branch wanted lands on the hand Newton solution (the test's own `close`), with q₁
/// untouched; asking fewer coordinates than constraints to close the loop is an `Err`.
#[test]
fn the_crank_angle_gives_the_pose() {
    for q1 in [-2.0f64, -0.4, 0.5, 1.9] {
        let want = close(&LINKAGE, q1, (-1.0, 1.0));
        let mut q = SVector::<f64, 3>::new(q1, -1.0, 1.0);
        let residual = close_positions(&CRANK, &mut q, &[1, 2], 1e-13, 30).unwrap();
        assert!(residual <= 1e-13 && q[0] == q1, "q1 = {q1}: {q}");
        assert!((q - want).amax() < 1e-10, "q1 = {q1}: {q} vs {want}");
    }
    // The rocker (q₃) alone cannot close two rows.
    let mut q = SVector::<f64, 3>::new(0.5, -1.0, 1.0);
    assert!(matches!(
        close_positions(&CRANK, &mut q, &[2], 1e-13, 30),
        Err(Error::InvalidArgument { what: "dependent", .. })
    ));
}
