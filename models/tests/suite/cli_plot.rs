//! The unit tests of `wip_models::cli::plot` (models/src/cli/plot.rs): the axes' ranges, steps
//! and tick labels.

use wip_models::cli::plot::{nice_step, tick, widen};

#[test]
fn ticks_never_read_minus_zero() {
    assert_eq!(tick(-0.0, 0.1), "0.0");
    assert_eq!(tick(-0.00001, 0.1), "0.0");
    assert_eq!(tick(-0.2, 0.1), "-0.2");
    assert_eq!(tick(-0.25, 0.05), "-0.25");
    assert_eq!(tick(1500.0, 500.0), "1500");
    assert_eq!(tick(-0.4, 2.0), "0");
}

#[test]
fn constant_panels_get_a_readable_range() {
    assert_eq!(widen((2.0 - 1e-12, 2.0 + 1e-12)), (1.0, 3.0));
    assert_eq!(widen((-1e-12, 1e-12)), (-1.0, 1.0));
    assert_eq!(widen((0.0, 0.5)), (0.0, 0.5));
}

#[test]
fn steps_are_round() {
    assert_eq!(nice_step(6.0), 1.0);
    assert_eq!(nice_step(12.0), 2.0);
    assert_eq!(nice_step(0.3), 0.05);
}
