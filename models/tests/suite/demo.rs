//! The demo's conclusions (`wip` without arguments), checked through the library functions it
//! prints from rather than by parsing its text.

use wip_models::cli::agreement::AGREEMENT_TOLERANCE;
use wip_models::cli::demo::{balance, energy_check, verification, SETTLED_TILT_DEGREES};
use wip_runtime::simulate::Termination;

/// The LQR (linearized upright, α, v, ω, α̇ regulated, wheel torques saturated at 1 N·m) brings
/// the full WIP back from 10°: |α| < 0.5° from some time before 3 s to the end of the 5 s run,
/// without falling, and the torque never exceeds its limit (which the first instants reach).
#[test]
fn lqr_recovers_the_full_wip_from_ten_degrees() {
    let b = balance(10.0, 5.0).unwrap();
    println!("{b:?}");
    assert_eq!(b.termination, Termination::Completed);
    assert!((b.initial_tilt - 10.0).abs() < 1e-12);
    let settled = b.settling_time.expect("settles");
    assert!(settled < 3.0, "settling time {settled} s");
    assert!(b.final_tilt.abs() < SETTLED_TILT_DEGREES);
    assert!(b.peak_torque <= b.torque_limit + 1e-12, "peak torque {}", b.peak_torque);
    assert!(b.peak_torque >= b.torque_limit - 1e-9, "the limit is active at the start");
}

/// Ten unforced seconds at rtol = atol = 1e-12: K + P is conserved to 1e-9 relative, the
/// velocities satisfy A(q) q̇ = 0 to 1e-9, and the integrated holonomic constraint
/// θ − r/d (θ_r − θ_l) stays put to 1e-9 rad, although the body falls and swings through.
#[test]
fn unforced_full_wip_conserves_energy_and_constraints() {
    let e = energy_check().unwrap();
    println!("{e:?}");
    assert_eq!(e.termination, Termination::Completed);
    assert!(e.relative_drift < 1e-9, "energy drift {:e}", e.relative_drift);
    assert!(e.constraint_residual < 1e-9, "constraint residual {:e}", e.constraint_residual);
    assert!(e.holonomic_drift < 1e-9, "holonomic drift {:e}", e.holonomic_drift);
}

/// The verification status the demo prints: no unexplained difference from the chapter, and
/// every registered model's generated M and C q̇ + G agree with CRBA and RNEA.
#[test]
fn verification_status_is_clean() {
    let v = verification(50, 5);
    assert_eq!(v.unexplained, 0, "{}", v.chapter_summary);
    assert!(v.chapter_summary.contains("0 unexplained"), "{}", v.chapter_summary);
    for (name, a) in &v.agreements {
        assert!(a.agrees(), "{name}: {a:?}");
    }
    let (_, worst) = v.worst().unwrap();
    assert!(worst < AGREEMENT_TOLERANCE);
}
