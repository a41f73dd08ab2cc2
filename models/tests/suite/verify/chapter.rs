//! The unit tests of `wip_models::verify` (models/src/verify/mod.rs, formerly its `tests`
//! module): the whole-chapter report's conclusions, asserted: coverage of every numbered
//! equation, each known chapter error found with its factor or terms and located where it enters,
//! and the checks themselves able to fail (a wrong hand equation, a wrong correction, an
//! inconsistent unit).

use wip_models::verify::report::{Row, Status, Units, Verdict, SECTIONS};
use wip_models::verify::{
    chapter, chapter_json, counts, render_chapter, render_chapter_markdown, section,
};

/// The report on 8 samples, built once for all the tests of this file.
fn report() -> &'static [Row] {
    static REPORT: std::sync::OnceLock<Vec<Row>> = std::sync::OnceLock::new();
    REPORT.get_or_init(|| chapter(8))
}

fn find<'a>(rows: &'a [Row], item: &str) -> &'a Row {
    rows.iter().find(|r| r.item == item).unwrap_or_else(|| panic!("no row {item}"))
}

#[test]
fn every_numbered_equation_remark_and_property_has_a_row() {
    let rows = report();
    let covered = |n: u32| {
        rows.iter().any(|r| {
            let head = r.item.split([' ', '(']).next().unwrap_or("");
            let range: Vec<u32> = head
                .split('–')
                .filter_map(|part| part.strip_prefix("3.").and_then(|x| x.parse().ok()))
                .collect();
            match range.as_slice() {
                [a] => *a == n,
                [a, b] => (*a..=*b).contains(&n),
                _ => false,
            }
        })
    };
    let missing: Vec<u32> = (1..=107).filter(|&n| !covered(n)).collect();
    // 3.61 and 3.62 are the rows of Property 3.13 and Remark 3.14.
    assert_eq!(missing, vec![61, 62], "equations without a row");
    for item in (4..=19).map(|k| format!("Property 3.{k}")).filter(|p| p != "Property 3.14") {
        assert!(rows.iter().any(|r| r.item == item), "{item}");
    }
    for item in ["Remark 3.1", "Remark 3.2", "Remark 3.3", "Remark 3.14"] {
        assert!(rows.iter().any(|r| r.item == item), "{item}");
    }
    let c = counts(rows);
    assert_eq!(c.unexplained, 0, "every difference must be explained:\n{}", render_chapter(rows));
    assert!(c.differ >= 30 && c.agree >= 70 && c.definitions >= 10, "{c:?}");
    // Every difference says where it enters; every agreement has no such claim.
    for r in rows {
        match r.status {
            // A property's findings are its per-model verdicts, each with its counterexample.
            Status::Differs => {
                assert!(
                    !r.enters.is_empty() && (!r.finding.is_empty() || !r.models.is_empty()),
                    "{}",
                    r.item
                )
            }
            Status::Agrees => assert!(r.enters.is_empty(), "{}", r.item),
            _ => {}
        }
    }
    assert!(render_chapter(rows).contains("chapter coverage: "));
}

#[test]
fn kinematic_errors_are_found_where_they_are_made() {
    let rows = report();
    for item in
        ["3.2", "3.3", "3.4", "3.5", "3.6", "3.8", "3.10", "3.11", "3.13", "3.14", "3.16", "3.22"]
    {
        assert_eq!(find(rows, item).status, Status::Agrees, "{item}");
    }
    let r320 = find(rows, "3.20");
    assert_eq!(
        (r320.status, r320.units, r320.enters),
        (Status::Differs, Units::Inconsistent, "3.20")
    );
    assert!(r320.difference > 0.1, "a real difference, not rounding: {}", r320.difference);
    let r321 = find(rows, "3.21 (φ̇_r, φ̇_l)");
    assert_eq!((r321.status, r321.enters), (Status::Differs, "3.20"), "inherited from 3.20");
    assert_eq!(find(rows, "3.3").units, Units::Consistent);
    assert_eq!(find(rows, "3.21 (ẋ, ẏ, θ̇)").status, Status::Agrees);
}

#[test]
fn energy_and_lagrange_errors_are_located() {
    let rows = report();
    for (item, enters) in [
        ("3.63", "3.63"),
        ("3.64", "3.64"),
        ("3.66", "3.66"),
        ("3.67", "3.67"),
        ("3.65–3.67 (LHS)", "3.65–3.66"),
        ("3.68 ← 3.63, 3.64", "3.68"),
        ("3.72", "3.63"),
        ("3.77", "3.63"),
        ("3.77 ← 3.68", "3.77"),
        ("3.46", "3.46"),
        ("3.49", "3.49"),
        ("3.55", "3.55"),
    ] {
        let r = find(rows, item);
        assert_eq!(r.status, Status::Differs, "{item}: {r:?}");
        assert_eq!(r.enters, enters, "{item}");
    }
    for item in [
        "3.63 (ω = 0)",
        "3.65",
        "3.69",
        "3.69 ← 3.68",
        "3.70",
        "3.75",
        "3.76",
        "3.78–3.80 ← 3.65–3.77",
        "3.45",
        "3.48",
        "3.57",
        "3.59",
    ] {
        assert_eq!(find(rows, item).status, Status::Agrees, "{item}");
    }
}

#[test]
fn newton_euler_errors_are_located() {
    let rows = report();
    for (item, enters) in [
        ("3.81", "3.81"),
        ("3.83", "3.83"),
        ("3.85", "3.85"),
        ("3.89", "3.89"),
        ("3.91", "3.91"),
        ("3.105", "3.85"),
    ] {
        let r = find(rows, item);
        assert_eq!((r.status, r.enters), (Status::Differs, enters), "{item}");
    }
    assert_eq!(find(rows, "3.81").units, Units::Inconsistent, "F_l in a moment balance");
    assert_eq!(find(rows, "3.85").units, Units::Consistent);
    // The algebra of the chain is right; the step 3.96 → 3.97 in particular.
    for item in [
        "3.87",
        "3.92",
        "3.96",
        "3.96 ← 3.94, 3.95",
        "3.97 ← 3.96, 3.89",
        "3.104",
        "3.105 ← 3.85, 3.87",
    ] {
        assert_eq!(find(rows, item).status, Status::Agrees, "{item}");
    }
    assert!(
        find(rows, "3.107").enters.contains("3.88"),
        "the motor reaction belongs to the platform's 3.88"
    );
    assert_eq!(find(rows, "3.4 (closing)").status, Status::Differs, "3.97 is not 3.79");
}

#[test]
fn properties_have_per_model_verdicts_with_counterexamples() {
    let rows = report();
    let verdict = |item: &str, model: &str| {
        find(rows, item)
            .models
            .iter()
            .find(|m| m.model == model)
            .unwrap_or_else(|| panic!("{item} {model}"))
            .verdict
            .clone()
    };
    for item in [
        "Property 3.4",
        "Property 3.7",
        "Property 3.8",
        "Property 3.9",
        "Property 3.13",
        "Remark 3.14",
        "Property 3.15",
        "Property 3.16",
        "Property 3.18",
    ] {
        let r = find(rows, item);
        assert_eq!(r.status, Status::Agrees, "{item}");
        assert_eq!(
            r.models.len(),
            if matches!(item, "Property 3.4" | "Property 3.15") { 18 } else { 14 },
            "{item}"
        );
    }
    assert!(
        matches!(verdict("Property 3.5", "telescoping-wip"), Verdict::Fails(_)),
        "M grows with the slider"
    );
    assert_eq!(verdict("Property 3.5", "full-wip"), Verdict::Holds);
    assert!(matches!(verdict("Property 3.12", "telescoping-wip"), Verdict::Fails(_)));
    assert_eq!(verdict("Property 3.12", "puma560"), Verdict::Holds);
    assert!(
        matches!(verdict("Property 3.17", "incline-wip"), Verdict::HoldsIf(_)),
        "P unbounded below downhill"
    );
    assert_eq!(verdict("Property 3.17", "planar-wip"), Verdict::Holds);
    assert!(
        matches!(verdict("Property 3.10", "planar-wip"), Verdict::HoldsIf(_)),
        "the ½ of k_c is exceeded"
    );
    assert!(matches!(verdict("Property 3.19", "planar-wip, wheel torque only"), Verdict::Fails(_)));
    assert_eq!(verdict("Property 3.19", "puma560"), Verdict::Holds);
}

#[test]
fn a_difference_counts_only_when_its_correction_removes_it() {
    // A comparison that differs with a correction that does not remove the difference.
    let r = Row::compared("3.2", "x", "claim", "model", 1e-9, 0.5, 0.2, "wrong correction", "x");
    assert_eq!(r.status, Status::Unexplained);
    let r = Row::compared("3.2", "x", "claim", "model", 1e-9, 0.5, 1e-12, "right correction", "x");
    assert_eq!(r.status, Status::Differs);
    let r = Row::compared("3.2", "x", "claim", "model", 1e-9, 1e-12, 1e-12, "", "x");
    assert_eq!((r.status, r.enters), (Status::Agrees, ""));
    // An agreeing formula with inconsistent units is a difference.
    assert_eq!(r.with_units(Units::Inconsistent).status, Status::Differs);
}

#[test]
fn markdown_and_json_carry_every_row_and_a_section_can_be_selected() {
    let rows = report();
    let md = render_chapter_markdown(rows);
    // One table line per row, plus the two header lines per section.
    let table_lines = md.lines().filter(|l| l.starts_with("| ")).count();
    assert_eq!(table_lines, rows.len() + SECTIONS.len(), "{md}");
    assert!(md.contains("| 3.20 | DIFFERS |"), "{md}");
    let json = chapter_json(rows);
    assert_eq!(json["rows"].as_array().map(Vec::len), Some(rows.len()));
    assert_eq!(json["counts"]["unexplained"], 0);
    let r320 = json["rows"].as_array().unwrap().iter().find(|r| r["item"] == "3.20").unwrap();
    assert_eq!(
        (r320["status"].as_str(), r320["units"].as_str(), r320["enters"].as_str()),
        (Some("differs"), Some("inconsistent"), Some("3.20"))
    );
    let kinematics = section(rows, "3.2");
    assert!(kinematics.iter().all(|r| r.section == "3.2") && kinematics.len() >= 22);
}
