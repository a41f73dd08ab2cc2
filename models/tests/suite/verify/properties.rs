//! The unit tests of `wip_models::verify::properties` (models/src/verify/properties.rs): how a
//! function's dependence on the coordinates is told, and how per-model verdicts make a row.

use wip_models::verify::properties::dependence;
use wip_models::verify::report::{ModelVerdict, Row, Verdict};
use wip_models::verify::Status;
use wip_runtime::nalgebra::{DMatrix, Vector2};

#[test]
fn dependence_tells_periodic_from_aperiodic_coordinates() {
    let qs: Vec<Vector2<f64>> = vec![
        Vector2::new(0.3, -1.0),
        Vector2::new(1.1, 0.4),
        Vector2::new(-2.0, 2.5),
        Vector2::new(0.0, 0.1),
    ];
    // cos q0 · (1 + q1²): periodic in q0, polynomial in q1.
    let d = dependence(&qs, |q| DMatrix::from_element(1, 1, q[0].cos() * (1.0 + q[1] * q[1])));
    assert_eq!((d.depends, d.aperiodic), (vec![0, 1], vec![1]));
    let d = dependence(&qs, |q| DMatrix::from_element(1, 1, (2.0 * q[1]).sin()));
    assert_eq!((d.depends, d.aperiodic), (vec![1], vec![]));
}

#[test]
fn a_property_failing_on_one_model_makes_the_row_differ() {
    let ok = ModelVerdict { model: "a", verdict: Verdict::Holds, measure: 0.0 };
    let bad = ModelVerdict { model: "b", verdict: Verdict::Fails("q = 0".into()), measure: 1.0 };
    assert_eq!(Row::property("P", "c", "m", 0.0, vec![ok.clone()], "").status, Status::Agrees);
    assert_eq!(Row::property("P", "c", "m", 0.0, vec![ok, bad], "").status, Status::Differs);
}
