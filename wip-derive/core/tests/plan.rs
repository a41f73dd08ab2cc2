//! The plan stage on its own, without tokens: what it chooses and what it counts, for every model
//! the `models` crate ships.

use wip_derive_core::check::from_derive_input;
use wip_derive_core::dynamics::derive;
use wip_derive_core::plan::{plan, Body, Composition, Form};
use wip_derive_core::schedule::count_ops;

mod common;
use common::models;

/// Every program's reported counts are its own instructions' (plus, for the regressors, the
/// final assembly, which is not an instruction), `coriolis_vector` never costs more than
/// `nonlinear_effects`, and every model gets every function of the `Model` trait.
#[test]
fn counts_are_the_programs_and_every_function_is_planned() {
    let inputs = models();
    assert!(inputs.len() >= 15, "found only {} models", inputs.len());
    for input in &inputs {
        let model = from_derive_input(input).unwrap_or_else(|_| panic!("{} checks", input.ident));
        let d = derive(&model).unwrap_or_else(|_| panic!("{} derives", input.ident));
        let p = plan(&d);
        for name in [
            "mass_matrix",
            "nonlinear_effects",
            "coriolis_matrix",
            "coriolis_vector",
            "gravity",
            "christoffel",
            "forward_dynamics",
            "potential_energy",
            "frame_arguments",
            "pseudo_inertias",
            "constants",
        ] {
            assert!(p.get(name).is_some(), "{}: no plan for {name}", input.ident);
        }
        for f in &p.functions {
            if let Body::Program { instrs, .. } = &f.body {
                if !f.name.contains("regressor") {
                    assert_eq!(count_ops(instrs), f.ops, "{}: {}", input.ident, f.name);
                }
            }
        }
        let cv = p.get("coriolis_vector").expect("planned").ops.cost();
        let nle = p.get("nonlinear_effects").expect("planned").ops.cost();
        assert!(cv <= nle, "{}: C q̇ costs {cv}, C q̇ + G {nle}", input.ident);
    }
}

/// The forms chosen where the answer is known: the closed form for the planar WIP, the
/// recursions for the PUMA 560, and only recursions and compositions past 8 joints.
#[test]
fn forms_follow_the_model_size() {
    let inputs = models();
    let find = |name: &str| {
        let input = inputs.iter().find(|i| i.ident == name).expect("model present");
        let model = from_derive_input(input).expect("checks");
        let d = derive(&model).expect("derives");
        let p = plan(&d);
        (d, p)
    };
    let (_, planar) = find("PlanarWip");
    assert_eq!(planar.get("mass_matrix").map(|f| f.form), Some(Form::Lagrangian));
    let (_, puma) = find("Puma560");
    assert_eq!(puma.get("mass_matrix").map(|f| f.form), Some(Form::CompositeRigidBody));
    assert_eq!(puma.get("coriolis_matrix").map(|f| f.form), Some(Form::CoriolisRecursion));
    let (d, arm) = find("WipArm");
    assert!(d.lagrangian.is_none(), "13 joints are past LAGRANGIAN_MAX_JOINTS");
    assert_eq!(arm.get("christoffel").map(|f| f.form), Some(Form::Composed));
    for f in ["reduced_mass_matrix", "reduced_coriolis_matrix", "reduced_nonlinear_effects"] {
        assert_eq!(arm.get(f).map(|f| f.form), Some(Form::Composed), "{f}");
    }
}

/// The forward dynamics' factorization pattern follows the tree: for the arm on the WIP base
/// (coordinates x, y, θ, α, θ_r, θ_l, q1…q7) the wheels' rows are empty (their spin couples to no
/// other coordinate in M) and an arm joint's row holds only coordinates on its path to the base
/// (base coordinates, the tilt, the arm joints before it), never a wheel: no fill beyond the
/// tree. M's own zeros stay zeros (q7's row lacks q6: a rod symmetric about its own axis).
#[test]
fn forward_dynamics_follows_the_tree() {
    let input = models().into_iter().find(|i| i.ident == "WipArm").expect("present");
    let model = from_derive_input(&input).expect("checks");
    let d = derive(&model).expect("derives");
    let p = plan(&d);
    let Some(Body::Composed(Composition::ForwardDynamics { fill })) =
        p.get("forward_dynamics").map(|f| &f.body)
    else {
        panic!("forward dynamics is composed")
    };
    assert!(fill[4].is_empty() && fill[5].is_empty(), "wheel rows: {:?} {:?}", fill[4], fill[5]);
    for (k, row) in fill.iter().enumerate().skip(6) {
        for &j in row {
            assert!(j < 4 || (6..k).contains(&j), "arm joint {k}'s row holds {j}: {row:?}");
        }
        assert!(row.contains(&3), "arm joint {k}'s row lacks the tilt: {row:?}");
    }
    assert!(!fill[12].contains(&11), "M[q7][q6] is zero for a rod about its own axis");
}
