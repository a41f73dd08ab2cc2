//! The unit tests of `wip_models::verify::planar` (models/src/verify/planar.rs): the factors of
//! eqs. 3.66 and 3.63, and the checks of Sect. 3.3.6 able to flag a wrong equation or step.

use wip_models::verify::numeric::rel;
use wip_models::verify::planar::{
    d, eq_3_69, forces_3_65, i_p, k_3_63, k_gen, l_3_68, l_gen, max_rel, p_gen, state, u_3_64,
};
use wip_models::verify::{eq_3_78, samples};
use wip_models::FullWip;
use wip_runtime::nalgebra::Vector4;
use wip_runtime::Constrained;

#[test]
fn eq_3_66_has_the_factor_minus_two_with_half_track_minus_four_with_full() {
    for s in samples(6, 0x5eed_7001) {
        let generated = s.p.reduced_input_matrix(&s.q).row(1).transpose();
        for (d_ch, factor) in [(s.p.d / 2.0, -2.0), (s.p.d, -4.0)] {
            let chapter = forces_3_65(&s.p, d_ch)[1];
            for i in 0..4 {
                assert!(
                    rel(chapter[i] / generated[i], factor) < 1e-12,
                    "{i}: {} / {}",
                    chapter[i],
                    generated[i]
                );
            }
        }
    }
}

#[test]
fn eq_3_63s_wheel_yaw_term_is_twice_the_truth_with_half_track_eight_times_with_full() {
    for s in samples(6, 0x5eed_7002) {
        let p = &s.p;
        // At α = 0 the pendulum adds nothing beyond I_p; v = α̇ = 0, ω = 1.
        let x = Vector4::new(0.0, 0.0, 1.0, 0.0);
        let generated_wheels = k_gen(&s, &x) - 0.5 * i_p(p);
        for (d_ch, factor) in [(p.d / 2.0, 2.0), (p.d, 8.0)] {
            let chapter_wheels = k_3_63(p, d_ch, &x) - 0.5 * i_p(p);
            assert!(
                rel(chapter_wheels / generated_wheels, factor) < 1e-9,
                "{chapter_wheels} / {generated_wheels}"
            );
        }
        // And eq. 3.64 is the generated potential with the opposite sign.
        assert!(rel(u_3_64(p, s.q[3]) / p_gen(&s, s.q[3]), -1.0) < 1e-9);
    }
}

#[test]
fn a_wrong_hand_equation_or_step_is_flagged() {
    let samples = samples(6, 0x5eed_7003);
    // Eq. 3.69 with sin α for cos α: against the generated L and against the chapter's L.
    let wrong = |p: &FullWip, x: &Vector4<f64>| {
        eq_3_69(p, x) - p.m * p.l * x[3] * x[0].cos() + p.m * p.l * x[3] * x[0].sin()
    };
    let vs_model = max_rel(&samples, |s| {
        let (x, _) = state(s);
        (d(&|y: &Vector4<f64>| l_gen(s, y), &x, 1), wrong(&s.p, &x))
    });
    let vs_step = max_rel(&samples, |s| {
        let (x, _) = state(s);
        (d(&|y: &Vector4<f64>| l_3_68(&s.p, s.p.d / 2.0, y), &x, 1), wrong(&s.p, &x))
    });
    assert!(vs_model > 1e-3 && vs_step > 1e-3, "{vs_model} {vs_step}");
    // Eq. 3.78 without the 2 of 2 I_w/r² (one wheel's spin): the inertia row differs.
    let off = max_rel(&samples, |s| {
        let generated = s.p.reduced_mass_matrix(&s.q).row(0).transpose().dot(&s.nud);
        let mut hand = eq_3_78(s).inertia;
        hand[0] -= s.p.i_w / (s.p.r * s.p.r);
        (generated, hand.dot(&s.nud))
    });
    assert!(off > 1e-4, "{off}");
}
