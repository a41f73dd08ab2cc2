//! The unit tests of `wip_models::verify::assumptions` (models/src/verify/assumptions.rs): the
//! chapter variants against the chapter's equations, and what dropping the motor reaction costs.

use wip_models::verify::assumptions::{assumption_cost, rows};
use wip_models::verify::Status;
use wip_models::FullWip;
use wip_runtime::nalgebra::SVector;
use wip_runtime::Constrained;

#[test]
fn the_chapter_variants_give_the_chapters_equations_to_1e12() {
    let rows = rows(8);
    for item in
        ["3.78 (no reaction)", "3.80 (no reaction)", "3.67 (no reaction)", "3.78, 3.80 (ω = 0)"]
    {
        let r = rows.iter().find(|r| r.item == item).unwrap();
        assert_eq!(r.status, Status::Agrees, "{item}: {r:?}");
        assert!(r.difference <= 1e-12, "{item}: {}", r.difference);
    }
    // While turning the yaw terms are the whole difference.
    let r = rows.iter().find(|r| r.item == "3.78, 3.80 (ω ≠ 0)").unwrap();
    assert_eq!(r.status, Status::Differs);
    assert!(r.difference > 1e-3 && r.residual <= 1e-12, "{r:?}");
    // The physical model does not give 3.67: its row is (−1, −1, 0, 0).
    let b = FullWip::default().reduced_input_matrix(&SVector::<f64, 6>::zeros());
    assert_eq!((b[(2, 0)], b[(2, 1)]), (-1.0, -1.0));
}

#[test]
fn dropping_the_reaction_changes_the_tilt_trajectory() {
    let c = assumption_cost().unwrap();
    assert!(c.completed, "{c:?}");
    assert!(c.max_tilt_difference > 0.1 && c.max_tilt_difference < 10.0, "{c:?}");
    assert!((c.final_position.0 - c.final_position.1).abs() > 1e-3, "{c:?}");
    assert!(c.final_position.0.is_finite() && c.final_position.1.is_finite());
}
