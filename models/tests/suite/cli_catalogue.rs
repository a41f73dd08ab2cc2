//! The unit tests of `wip_models::cli::catalogue` (models/src/cli/catalogue.rs): each parameter's
//! unit and meaning, read from its doc comment.

use wip_models::cli::catalogue::unit_and_meaning;

#[test]
fn units_come_from_the_last_parenthesis() {
    assert_eq!(unit_and_meaning("Wheel radius r (m)."), ("m".into(), "Wheel radius r".into()));
    assert_eq!(
        unit_and_meaning("Chassis inertia (kg·m²), same about every axis."),
        ("kg·m²".into(), "Chassis inertia, same about every axis".into())
    );
    assert_eq!(unit_and_meaning("No unit."), (String::new(), "No unit".into()));
}

#[test]
fn every_parameter_of_every_model_has_a_unit_and_a_meaning() {
    for e in wip_models::cli::registry::MODELS {
        for p in (e.parameter_docs)() {
            assert!(!p.unit.is_empty() && !p.meaning.is_empty(), "{}: {p:?}", e.name);
        }
    }
}
