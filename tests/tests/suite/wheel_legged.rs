//! The Upkie-like wheel-legged robot (`wip_models::Upkie`, planar): its constraints against the
//! runtime's reference kinematics, the reduced dynamics' identities and the multiplier solution,
//! unforced runs that conserve energy and keep the wheels on the ground, and the `wip simulate`
//! balancing at two commanded heights.

use wip_models::cli::legged::upkie_standing;
use wip_models::cli::registry::{find, Request};
use wip_models::cli::scenario::Settings;
use wip_models::Upkie;
use wip_runtime::nalgebra::{SMatrix, SVector};
use wip_runtime::reference::{self, ReferenceWorkspace};
use wip_runtime::simulate::{Rk4, Simulation, Termination};
use wip_runtime::{Constrained, ConstrainedPlant, Error, Model};
use wip_tests::{check_against_multipliers, check_reduced, reduced_rk4_step, Rng, SampleVector};

type Dims = (SVector<f64, 9>, SVector<f64, 5>);

/// The model's link indices (declaration order): body, thigh_l, shank_l, wheel_l, thigh_r,
/// shank_r, wheel_r.
const WHEELS: [usize; 2] = [3, 6];

/// The wheels' constraint functions from the reference kinematics (general rotation matrices,
/// nothing of the derive's constraint rows): per wheel, the centre's height minus r (ground
/// contact) and x_c − r φ, φ the wheel's absolute pitch (rolling: its gradient is the rolling
/// row, since the contact point's forward velocity is ẋ_c − r φ̇).
fn wheel_functions(p: &Upkie, q: &SVector<f64, 9>) -> [f64; 4] {
    let mut ws = ReferenceWorkspace::<f64, 9>::new::<Upkie>();
    reference::forward_kinematics(p, &mut ws, q);
    let mut out = [0.0; 4];
    for (k, &link) in WHEELS.iter().enumerate() {
        let t = ws.link_transform(link);
        // rot_y(φ) maps the frame's x axis to (cos φ, 0, −sin φ).
        let pitch = (-t[(2, 0)]).atan2(t[(0, 0)]);
        out[k] = t[(2, 3)] - p.r;
        out[2 + k] =
            t[(0, 3)] - p.r * unwrap_near(pitch, q[2] + q[3 + 3 * k] + q[4 + 3 * k] + q[5 + 3 * k]);
    }
    out
}

/// `angle` plus the multiple of 2π that brings it nearest `near`.
fn unwrap_near(angle: f64, near: f64) -> f64 {
    let turns = ((near - angle) / std::f64::consts::TAU).round();
    angle + turns * std::f64::consts::TAU
}

/// The hand ground contact of one leg: hip height z minus the leg's drop minus r.
fn hand_height(p: &Upkie, q: &SVector<f64, 9>, leg: usize) -> f64 {
    let (hip, knee) = (q[3 + 3 * leg], q[4 + 3 * leg]);
    q[1] - p.l_t * (q[2] + hip).cos() - p.l_s * (q[2] + hip + knee).cos() - p.r
}

#[test]
fn the_contacts_are_the_hand_wheel_heights() {
    let p = Upkie::default();
    assert_eq!(<Upkie as Constrained<9, 5, 4, 6>>::POSITION_CONSTRAINTS.len(), 2);
    assert_eq!(<Upkie as Constrained<9, 5, 4, 6>>::HOLONOMIC, 4);
    assert_eq!(<Upkie as Constrained<9, 5, 4, 6>>::NONHOLONOMIC, 0);
    let mut rng = Rng::new(0x0b1e);
    for _ in 0..20 {
        let q: SVector<f64, 9> = rng.vector(2.0);
        let phi = p.position_residual(&q);
        let want = [hand_height(&p, &q, 0), hand_height(&p, &q, 1)];
        let reference = wheel_functions(&p, &q);
        for k in 0..2 {
            assert!((phi[k] - want[k]).abs() < 1e-14, "φ{k} = {} vs hand {}", phi[k], want[k]);
            assert!((phi[k] - reference[k]).abs() < 1e-14, "φ{k} vs reference kinematics");
        }
    }
}

/// The null space of A is that of the wheels' constraint gradients taken by central differences
/// of the reference kinematics: every column of S keeps both wheels on the ground and rolling.
#[test]
fn the_null_space_keeps_the_wheels_rolling_on_the_ground() {
    let p = Upkie::default();
    let mut rng = Rng::new(0x5eed);
    let h = 1e-6;
    let mut worst = 0.0f64;
    let mut checked = 0;
    while checked < 20 {
        let q: SVector<f64, 9> = rng.vector(1.5);
        let s = p.null_space_basis(&q);
        if s.amax() > 20.0 {
            continue;
        }
        checked += 1;
        let mut gradient = SMatrix::<f64, 4, 9>::zeros();
        for j in 0..9 {
            let mut e = SVector::<f64, 9>::zeros();
            e[j] = h;
            let (plus, minus) = (wheel_functions(&p, &(q + e)), wheel_functions(&p, &(q - e)));
            for i in 0..4 {
                gradient[(i, j)] = (plus[i] - minus[i]) / (2.0 * h);
            }
        }
        worst = worst.max((gradient * s).amax() / s.amax());
    }
    assert!(worst < 1e-8, "a column of S moves a wheel's contact by {worst:e} per unit");
}

#[test]
fn reduced_dynamics_hold_their_identities() {
    check_reduced(&Upkie::default(), 0x0b1e);
}

#[test]
fn reduced_dynamics_agree_with_the_multiplier_solution() {
    let largest = check_against_multipliers(&Upkie::default(), 0x0b1f);
    assert!(largest > 1.0, "the constraint forces were not exercised (max |λ| = {largest})");
}

/// The singular set: det [A; H] ∝ sin(θ + hip_r + knee_r) vanishes with the right shank
/// vertical, where the checked S(q) is refused; at the standing poses it is regular.
#[test]
fn the_null_space_is_refused_with_the_right_shank_vertical() {
    let p = Upkie::default();
    assert!(<Upkie as Constrained<9, 5, 4, 6>>::NULL_SPACE_SINGULAR.is_some());
    let vertical = SVector::<f64, 9>::from([0.0, 0.4, 0.1, -0.3, 0.2, 0.0, -0.5, 0.4, 0.0]);
    assert!(p.null_space_determinant(&vertical).abs() < 1e-15);
    assert!(matches!(
        p.try_null_space_basis(&vertical, 1e-9),
        Err(Error::SingularNullSpace { .. })
    ));
    for height in [0.25, 0.35] {
        let q = upkie_standing(&p, height).unwrap();
        assert!(p.null_space_determinant(&q).abs() > 1e-4, "at {height} m");
    }
}

/// The standing poses the controller regulates to: at the commanded height, wheels on the
/// ground, the centre of mass (summed by hand) straight above the contact, and no input acting
/// on the rigid rotation about it (B̄'s first row zero), so that standing needs no wheel torque.
#[test]
fn the_standing_pose_puts_the_centre_of_mass_over_the_contact() {
    let p = Upkie::default();
    for height in [0.25, 0.35] {
        let q = upkie_standing(&p, height).unwrap();
        assert!((q[1] - height).abs() < 1e-15);
        assert!(p.position_residual(&q).amax() < 1e-13);
        let (theta, hip, knee) = (q[2], q[3], q[4]);
        let (s1, s2) = ((theta + hip).sin(), (theta + hip + knee).sin());
        let contact = -p.l_t * s1 - p.l_s * s2;
        let moment = p.m_b * p.l_b * theta.sin()
            + 2.0 * p.m_t * (-p.l_t / 2.0 * s1)
            + 2.0 * p.m_s * (-p.l_t * s1 - p.l_s / 2.0 * s2)
            + 2.0 * p.m_w * contact;
        let mass = p.m_b + 2.0 * (p.m_t + p.m_s + p.m_w);
        let offset = moment / mass - contact;
        assert!(offset.abs() < 1e-12, "centre of mass {offset:e} m from the contact at {height}");
        assert!(theta < 0.0 && hip < 0.0 && knee > 0.0, "pose {q}");
        let b = p.reduced_input_matrix(&q);
        assert!(b.row(0).amax() < 1e-12, "B̄'s first row {}", b.row(0));
        assert!(b.rank(1e-9) == 4, "B̄ = {b}");
    }
}

/// 10 s unforced, with gravity off (with gravity the robot falls, and its legs fold through the
/// singular pose): K is conserved and the wheels stay on the ground, by RK4 on the reduced
/// dynamics without projection; the position drift stays at the integrator's error.
#[test]
fn an_unforced_run_conserves_energy_and_keeps_contact() {
    let p = Upkie { g: 0.0, ..Upkie::default() };
    let mut q = upkie_standing(&Upkie::default(), 0.3).unwrap();
    let mut nu = SVector::<f64, 5>::new(0.05, -0.04, 0.06, 0.03, 1.0);
    let energy = |(q, nu): &Dims| p.kinetic_energy(q, &(p.null_space_basis(q) * nu));
    let e0 = energy(&(q, nu));
    let (dt, mut worst_phi) = (1e-3, 0.0f64);
    for _ in 0..10_000 {
        reduced_rk4_step(&p, (&mut q, &mut nu), &SVector::<f64, 6>::zeros(), dt);
        worst_phi = worst_phi.max(p.position_residual(&q).amax());
    }
    let drift = (energy(&(q, nu)) - e0).abs() / e0;
    assert!(drift < 1e-9, "K drifted by {drift:e} (relative)");
    assert!(worst_phi < 1e-9, "a wheel left the ground by {worst_phi:e} m");
    assert!(p.null_space_determinant(&q).abs() > 1e-4, "the run neared the singular pose");
}

/// The simulation driver with drift control at a coarse step (RK4, 10 ms, gravity off, 10 s):
/// every recorded pose keeps the wheels on the ground to 1e-9 m, the run reports the corrections
/// it made, and K stays within the integrator's error.
#[test]
fn drift_control_keeps_the_wheels_on_the_ground() {
    let p = Upkie { g: 0.0, ..Upkie::default() };
    let mut plant: ConstrainedPlant<Upkie, 9, 5, 4, 6> = ConstrainedPlant::new(p.clone());
    // RK4 at 10 ms drifts by 3e-11 m in 10 s here, below the default 1e-10: a tighter tolerance
    // makes the projection act.
    plant.drift_tolerance = Some(1e-12);
    let start = upkie_standing(&Upkie::default(), 0.3).unwrap();
    let nu = SVector::<f64, 5>::new(0.2, -0.3, 0.4, 0.2, 2.0);
    let sim = Simulation::new(&plant, start, nu).until(10.0).record_every(0.1);
    let run = sim.run(&mut Rk4::new(1e-2)).unwrap();
    assert_eq!(run.termination, Termination::Completed);
    let worst = run.samples.iter().map(|s| p.position_residual(&s.q).amax()).fold(0.0, f64::max);
    assert!(worst < 1e-9, "a recorded pose lifts a wheel by {worst:e} m");
    assert!(run.drift_corrections > 0, "no step was projected");
    assert!(run.max_position_residual < 1e-10, "drift per step {:e}", run.max_position_residual);
    assert!(run.relative_energy_drift() < 1e-6, "K: {:e}", run.relative_energy_drift());
}

/// `wip simulate --model upkie --height H` from its 5.7° tilt: after 5 s the hips are at the
/// commanded height to 1 mm and the body at the standing pitch to 0.1°, the tilt never past 15°
/// from it, and no input at its 16 N·m limit.
#[test]
fn the_controller_holds_two_commanded_heights() {
    let entry = find("upkie").unwrap();
    for height in [0.25, 0.35] {
        let request = Request {
            settings: Settings { height: Some(height), ..Settings::default() },
            ..Request::default()
        };
        let report = (entry.simulate)(&request).unwrap();
        assert_eq!(report.termination, Termination::Completed);
        let standing = upkie_standing(&Upkie::default(), height).unwrap();
        let rows = &report.trajectory.rows;
        let last = rows.last().unwrap();
        assert!((last[2] - height).abs() < 1e-3, "z = {} at {height}", last[2]);
        assert!((last[3] - standing[2]).abs() < 0.1f64.to_radians(), "θ = {}", last[3]);
        let tilt = rows.iter().map(|r| (r[3] - standing[2]).abs()).fold(0.0, f64::max);
        assert!(tilt < 15f64.to_radians(), "tilt {}° at {height}", tilt.to_degrees());
        let peak = rows.iter().flat_map(|r| r[15..21].iter()).fold(0.0f64, |m, u| m.max(u.abs()));
        assert!(peak < 16.0, "peak input {peak} N·m at {height}");
    }
}
