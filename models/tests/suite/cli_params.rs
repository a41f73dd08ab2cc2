//! The unit tests of `wip_models::cli::params` (models/src/cli/params.rs): parsing numbers, lists
//! and assignments, and the suggestions for a mistyped name.

use wip_models::cli::params::{
    did_you_mean, edit_distance, parse_assignment, parse_list, parse_number,
};

#[test]
fn suggestions_find_typos_and_nothing_else() {
    let names = ["planar-wip", "pendulum", "full-wip", "cart-pole"];
    assert_eq!(did_you_mean("planar-wp", names), Some("planar-wip"));
    assert_eq!(did_you_mean("PlanarWip", names), Some("planar-wip"));
    assert_eq!(did_you_mean("pendulm", names), Some("pendulum"));
    assert_eq!(did_you_mean("quadcopter", names), None);
    assert_eq!(edit_distance("kitten", "sitting"), 3);
}

#[test]
fn numbers_and_assignments() {
    assert_eq!(parse_assignment("m = 2.5"), Ok(("m".into(), 2.5)));
    assert!(parse_assignment("m").is_err());
    assert!(parse_assignment("m=nan").unwrap_err().contains("not finite"));
    assert!(parse_number("--duration", "inf").is_err());
    assert_eq!(parse_list("--q0", "0,-1.5, 2"), Ok(vec![0.0, -1.5, 2.0]));
    assert!(parse_list("--q0", "0,,1").is_err());
}
