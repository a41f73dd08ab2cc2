//! The unit tests of `wip_models::verify::kinematics` (models/src/verify/kinematics.rs): eq. 3.20's
//! factor, and the checks of Sect. 3.2 able to flag a wrong equation or unit.

use wip_models::verify::kinematics::{
    a_3_5, rows_against_null_space, s_3_8, samples, units, velocity_map, wheel_rate_map,
    wheel_rates_3_20,
};
use wip_models::verify::numeric::{rel, rel_all};
use wip_models::verify::Units;
use wip_runtime::nalgebra::{SMatrix, Vector2};

#[test]
fn eq_3_20_is_off_by_the_factor_2r_over_d_squared_in_its_omega_column() {
    for s in samples(6) {
        let (r, d) = (s.full.r, s.full.d);
        let generated = velocity_map(&s)[(3, 1)];
        let chapter = wheel_rates_3_20(r, d, &Vector2::new(0.0, 1.0))[0];
        assert!(rel(chapter / generated, 2.0 * r / (d * d)) < 1e-12, "{chapter} / {generated}");
        // Its v column is right.
        assert!(
            rel(wheel_rates_3_20(r, d, &Vector2::new(1.0, 0.0))[0], velocity_map(&s)[(3, 0)])
                < 1e-12
        );
    }
}

#[test]
fn a_wrong_hand_row_or_null_space_is_flagged() {
    let samples = samples(6);
    // 3.3 with −d/2 for +d/2 (the other wheel's sign).
    let wrong = rows_against_null_space(&samples, |s| {
        SMatrix::<f64, 1, 5>::from_fn(|_, j| a_3_5(s.full.r, -s.full.d, s.q[2])[(1, j)])
    });
    assert!(wrong > 1e-3, "{wrong}");
    // 3.8 with r for r/2 in the x row.
    let worst = samples
        .iter()
        .map(|s| {
            let mut m = s_3_8(s.full.r, s.full.d, s.q[2]);
            m[(0, 0)] *= 2.0;
            rel_all(&wheel_rate_map(s), &m)
        })
        .fold(0.0, f64::max);
    assert!(worst > 1e-3, "{worst}");
}

#[test]
fn the_unit_test_tells_a_consistent_formula_from_an_inconsistent_one() {
    let (r, d) = (0.1, 0.4);
    // ω d/(2r) is rad/s; ω/d is not.
    assert_eq!(units(|l| SMatrix::<f64, 1, 1>::new(d * l / (2.0 * r * l))), Units::Consistent);
    assert_eq!(units(|l| SMatrix::<f64, 1, 1>::new(1.0 / (d * l))), Units::Inconsistent);
}
