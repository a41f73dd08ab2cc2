//! The Ascento-like wheel-legged robot (`wip_models::Ascento`, planar, a four-bar loop per leg):
//! its loops and contacts against the runtime's reference kinematics, the null space against
//! the constraint gradients by central differences, the reduced dynamics' identities and the
//! multiplier solution, unforced and drift-controlled runs, and the `wip simulate` balancing at
//! two commanded heights.

use wip_models::cli::legged::{ascento_heights, ascento_standing};
use wip_models::cli::registry::{find, Request};
use wip_models::cli::scenario::Settings;
use wip_models::Ascento;
use wip_runtime::nalgebra::{SMatrix, SVector, Vector4};
use wip_runtime::reference::{self, ReferenceWorkspace};
use wip_runtime::simulate::{Rk4, Simulation, Termination};
use wip_runtime::{Constrained, ConstrainedPlant, Model};
use wip_tests::{check_against_multipliers, check_reduced, reduced_rk4_step, Rng, SampleVector};

type Q = SVector<f64, 11>;

/// Link indices (declaration order): body 0, crank_l 1, coupler_l 2, rocker_l 3, wheel_l 4,
/// crank_r 5, coupler_r 6, rocker_r 7, wheel_r 8.
const LEGS: [(usize, usize, usize); 2] = [(2, 3, 4), (6, 7, 8)];

/// The eight constraint functions from the reference kinematics (general transforms, nothing of
/// the derive's rows): per leg the loop's gap in world x and z (the coupler's point C minus the
/// rocker's end) and the axle's height minus r, in the order of `POSITION_CONSTRAINTS`; then per
/// wheel x_W − r φ, φ the wheel's absolute pitch (its gradient is the rolling row).
fn constraint_functions(p: &Ascento, q: &Q) -> [f64; 8] {
    let mut ws = ReferenceWorkspace::<f64, 11>::new::<Ascento>();
    reference::forward_kinematics(p, &mut ws, q);
    let mut out = [0.0; 8];
    for (leg, &(coupler, rocker, wheel)) in LEGS.iter().enumerate() {
        let c = ws.link_transform(coupler) * Vector4::new(p.l_k, 0.0, 0.0, 1.0);
        let e = ws.link_transform(rocker) * Vector4::new(0.0, 0.0, -p.l_3, 1.0);
        let w = ws.link_transform(wheel);
        out[3 * leg] = c[0] - e[0];
        out[3 * leg + 1] = c[2] - e[2];
        out[3 * leg + 2] = w[(2, 3)] - p.r;
        let pitch = (-w[(2, 0)]).atan2(w[(0, 0)]);
        let near = q[2] + q[3 + 4 * leg] + q[4 + 4 * leg] + q[6 + 4 * leg];
        let turns = ((near - pitch) / std::f64::consts::TAU).round();
        out[6 + leg] = w[(0, 3)] - p.r * (pitch + turns * std::f64::consts::TAU);
    }
    out
}

#[test]
fn the_loops_and_contacts_are_the_reference_kinematics() {
    let p = Ascento::default();
    assert_eq!(<Ascento as Constrained<11, 3, 8, 4>>::POSITION_CONSTRAINTS.len(), 6);
    assert_eq!(<Ascento as Constrained<11, 3, 8, 4>>::HOLONOMIC, 8);
    assert_eq!(<Ascento as Constrained<11, 3, 8, 4>>::NONHOLONOMIC, 0);
    let mut rng = Rng::new(0xa5c0);
    for _ in 0..20 {
        let q: Q = rng.vector(2.0);
        let phi = p.position_residual(&q);
        let reference = constraint_functions(&p, &q);
        for k in 0..6 {
            assert!((phi[k] - reference[k]).abs() < 1e-14, "φ{k} = {} vs {}", phi[k], reference[k]);
        }
    }
}

/// Every column of S keeps both loops closed and both wheels on the ground and rolling: the
/// gradients of the reference constraint functions by central differences annihilate S.
#[test]
fn the_null_space_keeps_the_loops_closed_and_the_wheels_rolling() {
    let p = Ascento::default();
    let mut rng = Rng::new(0xa5c1);
    let h = 1e-6;
    let (mut worst, mut checked) = (0.0f64, 0);
    while checked < 20 {
        let q: Q = rng.vector(1.5);
        let s = p.null_space_basis(&q);
        // Near the singular set (or past it, NaN) S is large and the differences lose digits.
        if s.amax().is_nan() || s.amax() > 20.0 {
            continue;
        }
        checked += 1;
        let mut gradient = SMatrix::<f64, 8, 11>::zeros();
        for j in 0..11 {
            let mut e = Q::zeros();
            e[j] = h;
            let (plus, minus) =
                (constraint_functions(&p, &(q + e)), constraint_functions(&p, &(q - e)));
            for i in 0..8 {
                gradient[(i, j)] = (plus[i] - minus[i]) / (2.0 * h);
            }
        }
        worst = worst.max((gradient * s).amax() / s.amax());
    }
    assert!(worst < 1e-8, "a column of S opens a loop or moves a contact by {worst:e} per unit");
}

#[test]
fn reduced_dynamics_hold_their_identities() {
    check_reduced(&Ascento::default(), 0xa5c2);
}

#[test]
fn reduced_dynamics_agree_with_the_multiplier_solution() {
    let largest = check_against_multipliers(&Ascento::default(), 0xa5c3);
    assert!(largest > 1.0, "the constraint forces were not exercised (max |λ| = {largest})");
}

/// The standing poses: at the commanded height, loops closed, wheels on the ground, the centre
/// of mass (from the reference kinematics' link frames and each link's centre of mass) straight
/// above the left contact, B̄'s first row zero, and S regular there.
#[test]
fn the_standing_pose_puts_the_centre_of_mass_over_the_contact() {
    let p = Ascento::default();
    let (lower, upper) = ascento_heights(&p);
    let mid = p.null_space_determinant(&ascento_standing(&p, (lower + upper) / 2.0).unwrap()).abs();
    for height in [lower + 0.005, upper - 0.005] {
        let q = ascento_standing(&p, height).unwrap();
        assert!((q[1] - height).abs() < 1e-15);
        assert!(p.position_residual(&q).amax() < 1e-13);
        let mut ws = ReferenceWorkspace::<f64, 11>::new::<Ascento>();
        reference::forward_kinematics(&p, &mut ws, &q);
        let coms = [
            (p.m_b, 0, [0.0, 0.0, p.l_b]),
            (p.m_1, 1, [0.0, 0.0, -p.l_1 / 2.0]),
            (p.m_2, 2, [0.0, 0.0, -p.l_2 / 2.0]),
            (p.m_3, 3, [0.0, 0.0, -p.l_3 / 2.0]),
            (p.m_w, 4, [0.0, 0.0, 0.0]),
            (p.m_1, 5, [0.0, 0.0, -p.l_1 / 2.0]),
            (p.m_2, 6, [0.0, 0.0, -p.l_2 / 2.0]),
            (p.m_3, 7, [0.0, 0.0, -p.l_3 / 2.0]),
            (p.m_w, 8, [0.0, 0.0, 0.0]),
        ];
        let (mut moment, mut mass) = (0.0, 0.0);
        for (m, link, c) in coms {
            let x = ws.link_transform(link) * Vector4::new(c[0], c[1], c[2], 1.0);
            moment += m * x[0];
            mass += m;
        }
        let contact = ws.link_transform(4)[(0, 3)];
        let offset = moment / mass - contact;
        assert!(offset.abs() < 1e-12, "centre of mass {offset:e} m from the contact at {height}");
        let b = p.reduced_input_matrix(&q);
        assert!(b.row(0).amax() < 1e-12, "B̄'s first row {}", b.row(0));
        assert!(b.rank(1e-9) == 2, "B̄ = {b}");
        // det [A; H] scales as a product of lengths (1.4e-6 mid-range): the ends of the range
        // keep it within a factor 2 of that, far from the singular set.
        let det = p.null_space_determinant(&q).abs();
        assert!(det > 0.5 * mid, "det [A; H] = {det:e} at {height}, {mid:e} mid-range");
    }
    assert!(ascento_standing(&p, upper + 0.01).is_err());
}

/// 10 s unforced with gravity off: K conserved, the loops closed and the wheels on the ground
/// (RK4 on the reduced dynamics, 1 ms, no projection).
#[test]
fn an_unforced_run_conserves_energy_and_keeps_the_loops_closed() {
    let p = Ascento { g: 0.0, ..Ascento::default() };
    let mut q = ascento_standing(&Ascento::default(), 0.46).unwrap();
    let mut nu = SVector::<f64, 3>::new(0.05, -0.04, 1.0);
    let energy = |q: &Q, nu: &SVector<f64, 3>| p.kinetic_energy(q, &(p.null_space_basis(q) * nu));
    let e0 = energy(&q, &nu);
    let mut worst_phi = 0.0f64;
    for _ in 0..10_000 {
        reduced_rk4_step(&p, (&mut q, &mut nu), &SVector::<f64, 4>::zeros(), 1e-3);
        worst_phi = worst_phi.max(p.position_residual(&q).amax());
    }
    let drift = (energy(&q, &nu) - e0).abs() / e0;
    assert!(drift < 1e-9, "K drifted by {drift:e} (relative)");
    assert!(worst_phi < 1e-9, "a loop opened or a wheel left the ground by {worst_phi:e} m");
}

/// The driver's drift control (RK4, 10 ms, 10 s, gravity off) from a start whose left loop is
/// open by about 1e-8 m (the knee off by 1e-7 rad, as a pose read from encoders would be):
/// the first step projects it closed, and every recorded pose closes both loops to 1e-10 m.
/// (From a closed start RK4 alone keeps these slow legs within 1e-12 m over 10 s, below any
/// useful tolerance: the legs cannot move faster for long without crossing the singular set.)
#[test]
fn drift_control_closes_an_open_loop_and_keeps_it_closed() {
    let p = Ascento { g: 0.0, ..Ascento::default() };
    let plant: ConstrainedPlant<Ascento, 11, 3, 8, 4> = ConstrainedPlant::new(p.clone());
    let mut start = ascento_standing(&Ascento::default(), 0.46).unwrap();
    start[4] += 1e-7;
    let open = p.position_residual(&start).amax();
    assert!(open > 1e-9, "the start is open by {open:e} m only");
    let nu = SVector::<f64, 3>::new(0.05, -0.04, 1.0);
    let sim = Simulation::new(&plant, start, nu).until(10.0).record_every(0.1);
    let run = sim.run(&mut Rk4::new(1e-2)).unwrap();
    assert_eq!(run.termination, Termination::Completed);
    // The first sample is the open start itself.
    let later = run.samples.iter().skip(1);
    let worst = later.map(|s| p.position_residual(&s.q).amax()).fold(0.0, f64::max);
    assert!(worst < 1e-10, "a recorded pose opens a loop by {worst:e} m");
    assert!(run.drift_corrections > 0, "no step was projected");
    assert!(run.relative_energy_drift() < 1e-6, "K: {:e}", run.relative_energy_drift());
}

/// `wip simulate --model ascento --height H` from its 5.7° tilt, at two heights: after the run
/// the hips are at the commanded height to 1 mm and the body at the standing pitch to 0.1°, the
/// tilt never past 15° from it, and no input at its 16 N·m limit.
#[test]
fn the_controller_holds_two_commanded_heights() {
    let entry = find("ascento").unwrap();
    let (lower, upper) = ascento_heights(&Ascento::default());
    for height in [lower + 0.01, upper - 0.01] {
        let request = Request {
            settings: Settings { height: Some(height), ..Settings::default() },
            ..Request::default()
        };
        let report = (entry.simulate)(&request).unwrap();
        assert_eq!(report.termination, Termination::Completed);
        let standing = ascento_standing(&Ascento::default(), height).unwrap();
        let rows = &report.trajectory.rows;
        let last = rows.last().unwrap();
        assert!((last[2] - height).abs() < 1e-3, "z = {} at {height}", last[2]);
        assert!((last[3] - standing[2]).abs() < 0.1f64.to_radians(), "θ = {}", last[3]);
        let tilt = rows.iter().map(|r| (r[3] - standing[2]).abs()).fold(0.0, f64::max);
        assert!(tilt < 15f64.to_radians(), "tilt {}° at {height}", tilt.to_degrees());
        let peak = rows.iter().flat_map(|r| r[15..19].iter()).fold(0.0f64, |m, u| m.max(u.abs()));
        assert!(peak < 16.0, "peak input {peak} N·m at {height}");
    }
}
