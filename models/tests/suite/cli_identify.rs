//! The unit tests of `wip_models::cli::identify` (models/src/cli/identify.rs): how `wip identify`
//! prints its numbers.

use wip_models::cli::identify::{short, significant};

#[test]
fn significant_digits() {
    for (x, text) in [
        (0.0, "0"),
        (6.9, "6.9000"),
        (-0.012345, "-0.012345"),
        (1500.0, "1500.0"),
        (1e-5, "1.0000e-5"),
        (2.5e7, "2.5000e7"),
    ] {
        assert_eq!(significant(x), text);
    }
    assert_eq!(short(10.0), "10");
    assert_eq!(short(0.02), "0.02");
    assert_eq!(short(9.999999999999998), "10");
    assert_eq!(short(1e-5), "1.0000e-5");
}
