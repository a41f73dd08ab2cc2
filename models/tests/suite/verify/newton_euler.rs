//! The unit tests of `wip_models::verify::newton_euler` (models/src/verify/newton_euler.rs): the
//! moment arm of eq. 3.89, the term eq. 3.85 misses, and the checks of Sect. 3.4 able to flag a
//! wrong equation or unit.

use wip_models::verify::newton_euler::{homogeneity, imbalance, quantities, Terms, Q};
use wip_models::verify::numeric::EXACT;
use wip_models::verify::Units;

#[test]
fn eq_3_89s_moment_arm_is_half_the_track() {
    // Solve the true yaw balance for the arm a in a (F_l − F_r): the generated forces say d/2.
    for q in quantities(8) {
        let lhs = (q.i_p + q.di) * q.thdd()
            + q.di_slope * q.ad * q.thd()
            + q.m * q.l * q.alpha.sin() * q.v * q.thd();
        let arm = lhs / (q.f_l - q.f_r);
        assert!((arm / q.d - 0.5).abs() < 1e-9, "arm / d = {}", arm / q.d);
    }
}

#[test]
fn eq_3_85_misses_exactly_the_centripetal_term() {
    let chain = |q: &Q| -> f64 {
        -q.m * q.l * q.alpha.cos() * q.add + q.m * q.l * q.ad * q.ad * q.alpha.sin()
            - q.m * q.vd
            - q.f_p
    };
    for q in quantities(8) {
        let missing = q.m * q.l * q.alpha.sin() * q.w * q.w;
        assert!(
            (chain(&q) + missing).abs() < 1e-9 * missing.abs().max(1.0),
            "{} vs {}",
            chain(&q),
            -missing
        );
    }
}

#[test]
fn a_wrong_hand_equation_and_a_wrong_unit_are_flagged() {
    let qs = quantities(6);
    // Eq. 3.102 with I_w / r for 2 I_w / r.
    let wrong: Terms = |q| vec![q.i_w / q.r * q.vd, -(q.tau_l + q.tau_r), (q.h_l + q.h_r) * q.r];
    assert!(imbalance(&qs, wrong) > 1e-3);
    let right: Terms =
        |q| vec![2.0 * q.i_w / q.r * q.vd, -(q.tau_l + q.tau_r), (q.h_l + q.h_r) * q.r];
    assert!(imbalance(&qs, right) < EXACT);
    // A force added to a torque is inconsistent; a torque is not.
    assert_eq!(homogeneity(&qs[0], |q| vec![q.i_w * q.th_l, -q.f_l]), Units::Inconsistent);
    assert_eq!(homogeneity(&qs[0], |q| vec![q.i_w * q.th_l, -q.tau_l]), Units::Consistent);
}
