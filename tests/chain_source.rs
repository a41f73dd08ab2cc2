// Source of an n-link spatial chain in the pattern of `models/src/spatial_chain.rs`: joints about
// z, y, y, x, y, z, repeating; before each joint symbolic offsets along x and z; every link a
// symbolic mass, centre of mass and full inertia tensor about its centre of mass; gravity
// [0, 0, −g]. Every number is a struct field (12 per link, and g), set in `Default` to physical
// values that depend on the link's index only, so the same n always gives the same model.
//
// Included by `tests/build.rs` (the examples' chains), `tests/derived/build.rs` (the chain the
// test suite checks) and `tests/examples/chain_source.rs` (the budgets script's crates), so all
// declare the same model.

/// `#[derive(wip_runtime::Model)] pub struct <name> { … }` and its `Default`, for `n` links.
pub fn chain_source(name: &str, n: usize) -> String {
    use std::fmt::Write as _;
    const AXES: [&str; 6] = ["z", "y", "y", "x", "y", "z"];
    let mut out = String::new();
    let coordinates: Vec<String> = (0..n).map(|j| format!("q{j}")).collect();
    let _ = writeln!(out, "/// A {n}-link spatial chain, every parameter a field.");
    let _ = writeln!(out, "#[derive(wip_runtime::Model, Clone, Debug, PartialEq)]");
    let _ = writeln!(
        out,
        "#[model(coordinates({}), gravity = [0, 0, -g])]",
        coordinates.join(", ")
    );
    let mut fields: Vec<(String, f64)> = Vec::new();
    for l in 0..n {
        let parent = if l == 0 { String::new() } else { format!("parent = l{}, ", l - 1) };
        let _ = writeln!(
            out,
            "#[body(name = l{l}, {parent}frame = [trans_x(a{l}), trans_z(d{l}), rot_{}(q{l})], \
             mass = m{l}, com = [cx{l}, cy{l}, cz{l}], inertia = [[ixx{l}, ixy{l}, ixz{l}], \
             [ixy{l}, iyy{l}, iyz{l}], [ixz{l}, iyz{l}, izz{l}]])]",
            AXES[l % 6]
        );
        // Smooth functions of the index: distinct links, positive masses, and inertias whose
        // principal moments satisfy the triangle inequality (diagonal ≥ 0.02, off-diagonal ≤
        // 0.004 in magnitude).
        let x = l as f64;
        let s = |k: f64| (k * x + 0.3).sin();
        fields.extend([
            (format!("a{l}"), 0.1 + 0.05 * s(1.3)),
            (format!("d{l}"), 0.12 + 0.04 * s(0.7)),
            (format!("m{l}"), 1.0 + 0.4 * s(0.9)),
            (format!("cx{l}"), 0.05 + 0.02 * s(1.1)),
            (format!("cy{l}"), 0.01 * s(2.3)),
            (format!("cz{l}"), 0.02 * s(1.7)),
            (format!("ixx{l}"), 0.03 + 0.01 * s(0.5)),
            (format!("iyy{l}"), 0.035 + 0.01 * s(0.8)),
            (format!("izz{l}"), 0.04 + 0.01 * s(1.9)),
            (format!("ixy{l}"), 0.003 * s(2.9)),
            (format!("ixz{l}"), 0.002 * s(3.1)),
            (format!("iyz{l}"), 0.004 * s(0.4)),
        ]);
    }
    fields.push(("g".into(), 9.81));
    let _ = writeln!(out, "pub struct {name} {{");
    for (f, _) in &fields {
        let _ = writeln!(out, "    /// A parameter (SI units).\n    pub {f}: f64,");
    }
    let _ = writeln!(out, "}}\n");
    let _ = writeln!(out, "impl Default for {name} {{\n    fn default() -> Self {{\n        {name} {{");
    for (f, v) in &fields {
        let _ = writeln!(out, "            {f}: {v:?},");
    }
    let _ = writeln!(out, "        }}\n    }}\n}}");
    out
}
