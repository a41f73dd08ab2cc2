//! The unit tests of `wip_models::cli::latex` (models/src/cli/latex.rs): how long entries of
//! `wip equations --latex` are split into terms and broken into lines.

use wip_models::cli::latex::{fragment, terms, visible, LINE_BUDGET};

#[test]
fn terms_split_only_between_terms() {
    assert_eq!(
        terms("-a + \\frac{b - c}{2} - \\cos(q_1 + q_2) d"),
        ["-a", " + \\frac{b - c}{2}", " - \\cos(q_1 + q_2) d"]
    );
}

#[test]
fn long_entries_are_broken_and_unicode_is_mapped() {
    let long: Vec<String> = (0..100).map(|i| format!("m_{{{i}}} l")).collect();
    let derived = format!(
        "% X: q = (θ)\n\\begin{{aligned}}\nM_{{11}} &= {} \\\\\n\\end{{aligned}}\nΔ* = ν\n",
        long.join(" + ")
    );
    let out = fragment("--model", "x", "X", &derived);
    assert!(out.is_ascii(), "{out}");
    let lines = out.lines().filter(|l| l.contains('&'));
    assert!(lines.clone().count() > 5, "{out}");
    assert!(lines.clone().all(|l| visible(l) <= LINE_BUDGET + 20), "{out}");
    assert!(out.contains("% \\Delta* = \\nu"), "{out}");
    assert!(out.contains("\\\\\n&\\quad  + m_{"), "continuation lines: {out}");
    assert!(out.contains(" + m_{99} l\n\\end{align*}"), "{out}");
}
