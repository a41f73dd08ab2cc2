//! Snapshots of models that exist only as the output of a `macro_rules!` macro, and the errors
//! the functions return.

use wip_snapshot::{expand_source, expand_tokens, Snapshot};

/// A family of pendulums: the macro emits the model and, with `stringify!` of the same tokens,
/// the text `wip-snapshot` needs, since no file holds the struct as written.
macro_rules! pendulum {
    ($name:ident, $source:ident, $axis:ident) => {
        pendulum!(@emit $source,
            #[derive(wip_runtime::Model)]
            #[model(coordinates(alpha), gravity = [0, 0, -g])]
            #[body(name = bob, frame = [$axis(alpha)], mass = m, com = [0, 0, l])]
            pub struct $name {
                pub m: f64,
                pub l: f64,
                pub g: f64,
            }
        );
    };
    (@emit $source:ident, $($item:tt)*) => {
        $($item)*
        const $source: &str = stringify!($($item)*);
    };
}

pendulum!(PendulumY, PENDULUM_Y, rot_y);
pendulum!(PendulumX, PENDULUM_X, rot_x);

#[test]
fn a_model_made_by_macro_rules_expands_from_its_stringified_tokens() {
    let code = expand_source(PENDULUM_Y, None).expect("expands");
    assert!(code.contains("impl ::wip_runtime::Model<1> for PendulumY"), "{code}");
    // The text is the compiled model's: its equations are in the code.
    let equations = <PendulumY as wip_runtime::Model<1>>::EQUATIONS_TEXT;
    let plan = Snapshot::plan().of_source(PENDULUM_Y, Some("PendulumY")).expect("expands");
    assert!(plan.ends_with(&format!("--- equations ---\n{equations}\n")), "{plan}");
    let other = expand_source(PENDULUM_X, None).expect("expands");
    assert_ne!(code.replace("PendulumY", "PendulumX"), other);
}

#[test]
fn tokens_expand_like_text() {
    let tokens: proc_macro2::TokenStream = PENDULUM_Y.parse().expect("tokens");
    assert_eq!(expand_tokens(tokens), expand_source(PENDULUM_Y, None));
}

#[test]
fn past_the_size_bound_the_plan_is_shown() {
    let code = expand_source(PENDULUM_Y, None).expect("expands");
    let bounded = Snapshot::code().max_code_bytes(code.len());
    assert_eq!(bounded.of_source(PENDULUM_Y, None).as_ref(), Ok(&code));
    let smaller = Snapshot::code().max_code_bytes(code.len() - 1);
    let plan = smaller.of_source(PENDULUM_Y, None).expect("expands");
    assert_eq!(Snapshot::plan().of_source(PENDULUM_Y, None).as_ref(), Ok(&plan));
    assert!(plan.starts_with("--- plan ---\nconstants: "), "{plan}");
    let digest = Snapshot::plan().max_equation_bytes(10).of_source(PENDULUM_Y, None).unwrap();
    assert!(digest.contains("bytes; fnv1a64 "), "{digest}");
}

#[test]
fn errors_say_what_is_wrong() {
    let two = format!("{PENDULUM_Y}\n{PENDULUM_X}");
    let err = expand_source(&two, None).unwrap_err();
    assert!(err.contains("several models in the source (`PendulumY`, `PendulumX`)"), "{err}");
    let err = expand_source(&two, Some("Pendulum")).unwrap_err();
    assert!(err.contains("no model `Pendulum` in the source"), "{err}");
    let err = expand_source("pendulum!(P, S, rot_y);", None).unwrap_err();
    assert!(err.contains("macro_rules!"), "{err}");
    let broken = PENDULUM_Y.replace("mass = m", "mass = m_x");
    let err = expand_source(&broken, None).unwrap_err();
    assert!(err.contains("`PendulumY` has errors:\nunknown parameter `m_x`"), "{err}");
}

/// The numbers next to the snapshots: M = m l² for both pendulums.
#[test]
fn the_macro_made_models_compute() {
    use wip_runtime::nalgebra::Vector1;
    use wip_runtime::Model;
    let q = Vector1::new(0.3_f64);
    let y = PendulumY { m: 2.0, l: 0.5, g: 9.81 };
    let x = PendulumX { m: 2.0, l: 0.5, g: 9.81 };
    assert!((y.mass_matrix(&q)[(0, 0)] - 0.5).abs() < 1e-12);
    assert!((x.mass_matrix(&q)[(0, 0)] - 0.5).abs() < 1e-12);
}
