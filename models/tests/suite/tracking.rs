//! The LQR of the full WIP tracks a forward-velocity and a yaw-rate command (issue 4): the design
//! is the demo's (linearized upright at rest, regulating α, v, ω, α̇ with the wheel torques), the
//! reference x_ref = (…, α = 0, v = v_ref, ω = ω_ref, α̇ = 0) switches on at t = 1 s.

use wip_models::FullWip;
use wip_runtime::control::lqr_subset;
use wip_runtime::linearize::linearize;
use wip_runtime::nalgebra::{Matrix2, Matrix4, SMatrix, SVector, Vector3, Vector4, Vector6};
use wip_runtime::simulate::ConstrainedPlant;
use wip_runtime::simulate::{Dopri5, Simulation, Termination};

#[test]
fn lqr_tracks_forward_velocity_and_yaw_rate_commands() {
    let plant = ConstrainedPlant::<_, 6, 3, 3, 4>::new(FullWip::default());
    let lin =
        linearize::<_, 6, 3, 4, 9>(&plant, &Vector6::zeros(), &Vector3::zeros(), &Vector4::zeros())
            .expect("linearizes");
    let b2: SMatrix<f64, 9, 2> = lin.b.fixed_columns::<2>(0).into_owned();
    let q_weights = Matrix4::from_diagonal(&Vector4::new(100.0, 10.0, 10.0, 1.0));
    let design =
        lqr_subset(&lin.a, &b2, [3, 6, 7, 8], &q_weights, &Matrix2::identity()).expect("LQR");
    let k = design.gain;
    let (v_ref, w_ref) = (0.5, 0.3);
    let controller = move |t: f64, q: &SVector<f64, 6>, nu: &SVector<f64, 3>| -> SVector<f64, 4> {
        let mut x = SVector::<f64, 9>::zeros();
        x.fixed_rows_mut::<6>(0).copy_from(q);
        x.fixed_rows_mut::<3>(6).copy_from(nu);
        let mut x_ref = SVector::<f64, 9>::zeros();
        if t >= 1.0 {
            x_ref[6] = v_ref;
            x_ref[7] = w_ref;
        }
        let u = -(k * (x - x_ref));
        let limit = 2.0;
        Vector4::new(u[0].clamp(-limit, limit), u[1].clamp(-limit, limit), 0.0, 0.0)
    };
    let mut q0 = Vector6::zeros();
    q0[3] = 5f64.to_radians();
    let run = Simulation::new(&plant, q0, Vector3::zeros())
        .controller(&controller)
        .until(10.0)
        .record_every(0.05)
        .run(&mut Dopri5::new(1e-8, 1e-8))
        .expect("runs");
    assert_eq!(run.termination, Termination::Completed);
    let late: Vec<_> = run.samples.iter().filter(|s| s.t >= 7.0).collect();
    assert!(!late.is_empty());
    for s in late {
        assert!((s.v[0] - v_ref).abs() < 0.05 * v_ref, "v = {} at t = {}", s.v[0], s.t);
        assert!((s.v[1] - w_ref).abs() < 0.05 * w_ref, "ω = {} at t = {}", s.v[1], s.t);
        assert!(s.q[3].abs() < 2f64.to_radians(), "tilt {} at t = {}", s.q[3], s.t);
    }
}
