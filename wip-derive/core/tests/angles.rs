//! Where the generated functions take their sines and cosines from one batch
//! (`wip_runtime::__private::sin_cos_all`, from `emit::program::BATCHED_ANGLES` angles of the
//! inputs) and where from one inlined `sin_cos` each. The values are the same to the bit
//! (`wip-runtime`'s `trig` tests); this checks the choice in the emitted tokens.

include!("../../../tests/chain_source.rs");

/// The tokens of the `fn name` item in `code` up to the next `fn`.
fn function<'a>(code: &'a str, name: &str) -> &'a str {
    let start = code.find(&format!("fn {name} <")).unwrap_or_else(|| panic!("no fn {name}"));
    let rest = &code[start + 3..];
    &code[start..start + 3 + rest.find(" fn ").unwrap_or(rest.len())]
}

fn expanded(links: usize) -> String {
    let source = chain_source(&format!("Chain{links}"), links);
    let inputs = wip_derive_core::inspect::models_in_source(&source).expect("parses");
    wip_derive_core::expand(&inputs[0]).to_string()
}

/// `(batches, single calls)` in a function's body.
fn trig_calls(code: &str, name: &str) -> (usize, usize) {
    let body = function(code, name);
    (body.matches("sin_cos_all").count(), body.matches("sin_cos ::").count())
}

/// The first joint of these chains turns about the vertical, so no function depends on its
/// angle: an n-link chain's functions take the sines and cosines of n − 1 angles.
#[test]
fn eight_angles_are_one_batch_seven_are_not() {
    assert_eq!(wip_derive_core::emit::program::BATCHED_ANGLES, 8);
    let nine = expanded(9);
    for name in ["mass_matrix_with", "gravity_with", "nonlinear_effects_with"] {
        assert_eq!(trig_calls(&nine, name), (1, 0), "{name}");
    }
    let eight = expanded(8);
    for name in ["mass_matrix_with", "gravity_with", "nonlinear_effects_with"] {
        assert_eq!(trig_calls(&eight, name), (0, 7), "{name}");
    }
}
