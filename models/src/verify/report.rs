//! The whole-chapter report: one [`Row`] per numbered equation, remark or property of Chapter 3,
//! grouped by section, each compared with something independent of the chapter (the generated
//! model from `#[derive(Model)]`, or the runtime's numerical reference algorithms).
//!
//! A row is one of
//! - a **definition** (it introduces a symbol and claims nothing; listed so the coverage shows),
//! - **not checkable** (a statement with nothing numerical in it, e.g. the principle of virtual
//!   work, or a quantity no model defines), with the reason,
//! - **agrees** (largest relative difference over the samples within the row's tolerance),
//! - **differs** (beyond the tolerance) with the terms or factor, the corrected form, the
//!   equation where the error enters, and the residual of the corrected form, which must be
//!   within the tolerance for the explanation to count,
//! - **unexplained** (differs, and the corrected form offered does not remove the difference).
//!
//! Intermediate equations are checked twice where the chapter derives them: against the model
//! (is it right?) and against the chapter's own previous equation (does it follow?), so an error
//! is located where it is made.

use std::fmt::Write as _;

/// What a row found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// A definition: introduces symbols, claims nothing checkable.
    Definition,
    /// A statement with nothing to evaluate (reason in [`Row::finding`]).
    NotCheckable,
    /// Agrees with the independent side within [`Row::tolerance`].
    Agrees,
    /// Differs; the corrected form in [`Row::finding`] agrees within the tolerance.
    Differs,
    /// Differs, and the corrected form offered does not account for the whole difference.
    Unexplained,
}

/// Dimensional consistency of a hand-written equation, tested by evaluating it in metres and
/// again in millimetres (every length and speed × 1000) and converting the result back: a
/// dimensionally consistent equation gives the same physical answer in both.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Units {
    /// Not tested (no hand formula with lengths in it, or a statement).
    NotTested,
    /// Same answer in both unit systems.
    Consistent,
    /// The answer depends on the unit of length: a dimensionally inconsistent term.
    Inconsistent,
}

/// One model's verdict on a property of Sect. 3.3.5.
#[derive(Clone, Debug, PartialEq)]
pub enum Verdict {
    /// Holds at every sample (and, for bounds, over the whole configuration space, as the note says).
    Holds,
    /// Holds only under the stated condition.
    HoldsIf(String),
    /// Fails; the string is the counterexample.
    Fails(String),
}

/// A property's verdict on one model.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelVerdict {
    /// The model's name on the command line.
    pub model: &'static str,
    /// The verdict.
    pub verdict: Verdict,
    /// The largest violation measured (relative), or the bound found.
    pub measure: f64,
}

/// One row of the report.
#[derive(Clone, Debug)]
pub struct Row {
    /// Chapter section, e.g. `"3.2"`.
    pub section: &'static str,
    /// The equation, remark or property, e.g. `"3.20"`, `"Property 3.5"`.
    pub item: &'static str,
    /// What the chapter claims, in short.
    pub claim: &'static str,
    /// What it is compared with (empty for definitions).
    pub against: &'static str,
    /// The conclusion.
    pub status: Status,
    /// Largest relative difference over the samples (NaN when nothing was evaluated).
    pub difference: f64,
    /// Largest relative difference of the corrected form (NaN when it agrees or nothing was evaluated).
    pub residual: f64,
    /// The tolerance used.
    pub tolerance: f64,
    /// The unit test's result.
    pub units: Units,
    /// For a difference: the terms or factor, the corrected form; for a statement: why it cannot
    /// be checked; for an agreement: notes (e.g. which track convention makes it right).
    pub finding: String,
    /// The equation where the error enters (empty when it agrees).
    pub enters: &'static str,
    /// Per-model verdicts (properties only).
    pub models: Vec<ModelVerdict>,
}

impl Row {
    /// A definition.
    pub fn definition(section: &'static str, item: &'static str, claim: &'static str) -> Row {
        Row::blank(section, item, claim, Status::Definition, String::new())
    }

    /// A statement that cannot be evaluated, with the reason.
    pub fn not_checkable(
        section: &'static str,
        item: &'static str,
        claim: &'static str,
        reason: impl Into<String>,
    ) -> Row {
        Row::blank(section, item, claim, Status::NotCheckable, reason.into())
    }

    fn blank(
        section: &'static str,
        item: &'static str,
        claim: &'static str,
        status: Status,
        finding: String,
    ) -> Row {
        Row {
            section,
            item,
            claim,
            against: "",
            status,
            difference: f64::NAN,
            residual: f64::NAN,
            tolerance: f64::NAN,
            units: Units::NotTested,
            finding,
            enters: "",
            models: Vec::new(),
        }
    }

    /// A comparison: `difference` of the chapter's form and `residual` of the corrected form
    /// (pass the same value as `difference` when no correction is offered), both relative, against
    /// `tolerance`. `finding` and `enters` are kept only when it differs, except that a finding
    /// on an agreeing row is kept as a note.
    #[allow(clippy::too_many_arguments)] // one row's fields, each named at the call site
    pub fn compared(
        section: &'static str,
        item: &'static str,
        claim: &'static str,
        against: &'static str,
        tolerance: f64,
        difference: f64,
        residual: f64,
        finding: impl Into<String>,
        enters: &'static str,
    ) -> Row {
        let status = if difference <= tolerance {
            Status::Agrees
        } else if residual <= tolerance {
            Status::Differs
        } else {
            Status::Unexplained
        };
        Row {
            section,
            item,
            claim,
            against,
            status,
            difference,
            residual: if status == Status::Agrees { f64::NAN } else { residual },
            tolerance,
            units: Units::NotTested,
            finding: finding.into(),
            enters: if status == Status::Agrees { "" } else { enters },
            models: Vec::new(),
        }
    }

    /// The same row with a unit test's result; an inconsistent unit makes an agreeing row differ.
    pub fn with_units(mut self, units: Units) -> Row {
        self.units = units;
        if units == Units::Inconsistent && self.status == Status::Agrees {
            self.status = Status::Differs;
        }
        self
    }

    /// A property row from its per-model verdicts: agrees when it holds on every model, differs
    /// when it fails or needs a condition on some (the chapter states it without one).
    pub fn property(
        item: &'static str,
        claim: &'static str,
        against: &'static str,
        tolerance: f64,
        models: Vec<ModelVerdict>,
        finding: impl Into<String>,
    ) -> Row {
        let all_hold = models.iter().all(|m| m.verdict == Verdict::Holds);
        Row {
            section: "3.3.5",
            item,
            claim,
            against,
            status: if all_hold { Status::Agrees } else { Status::Differs },
            // The per-model measures are not all relative differences (bounds, ratios): they
            // are printed per model, not as the row's difference.
            difference: f64::NAN,
            residual: f64::NAN,
            tolerance,
            units: Units::NotTested,
            finding: finding.into(),
            enters: if all_hold { "" } else { item },
            models,
        }
    }
}

/// The sections in the chapter's order, with their titles.
pub const SECTIONS: &[(&str, &str)] = &[
    ("3.2", "Kinematics of the WIP systems (eqs. 3.1–3.22, Remark 3.1)"),
    ("3.3.1", "Lagrange–Euler equations (eqs. 3.23–3.42, Remarks 3.2, 3.3)"),
    ("3.3.2–3.3.4", "Kinetic and potential energy, Lagrangian equations (eqs. 3.43–3.60)"),
    (
        "3.3.5",
        "Properties of mechanical dynamics (Properties 3.4–3.19, Remark 3.14, eqs. 3.61, 3.62)",
    ),
    ("3.3.6", "Dynamics of the WIP, Lagrange (eqs. 3.63–3.80)"),
    ("3.4", "Newton–Euler approach (eqs. 3.81–3.107)"),
    (
        "assumptions",
        "The chapter's assumptions as a switch (PlanarWipChapter, FullWipChapter: no motor reaction on the body, no yaw)",
    ),
];

/// `Sect. 3.2` for a chapter section; the id itself for the report's own sections
/// (`assumptions`).
fn heading(id: &str) -> String {
    if id.starts_with(|c: char| c.is_ascii_digit()) {
        format!("Sect. {id}")
    } else {
        format!("[{id}]")
    }
}

/// Row counts by status.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counts {
    /// Rows that agree.
    pub agree: usize,
    /// Rows that differ, with the difference explained.
    pub differ: usize,
    /// Rows that differ, unexplained.
    pub unexplained: usize,
    /// Statements that cannot be checked.
    pub not_checkable: usize,
    /// Definitions.
    pub definitions: usize,
}

/// Counts the rows by status.
pub fn counts(rows: &[Row]) -> Counts {
    let mut c = Counts::default();
    for r in rows {
        match r.status {
            Status::Agrees => c.agree += 1,
            Status::Differs => c.differ += 1,
            Status::Unexplained => c.unexplained += 1,
            Status::NotCheckable => c.not_checkable += 1,
            Status::Definition => c.definitions += 1,
        }
    }
    c
}

fn status_word(s: Status) -> &'static str {
    match s {
        Status::Definition => "definition",
        Status::NotCheckable => "not checkable",
        Status::Agrees => "agrees",
        Status::Differs => "DIFFERS",
        Status::Unexplained => "DIFFERS, UNEXPLAINED",
    }
}

/// The report as text, section by section, then the counts.
pub fn render_chapter(rows: &[Row]) -> String {
    let mut out = String::from(
        "Chapter 3, equation by equation: each checkable claim against the generated model \
         (#[derive(Model)]) or the runtime's CRBA/RNEA\n\
         difference = max relative |chapter − independent| over the samples; residual = the same \
         for the corrected form; \"enters\" = the equation where the error is made\n",
    );
    for (section, title) in SECTIONS {
        let section_rows: Vec<&Row> = rows.iter().filter(|r| r.section == *section).collect();
        if section_rows.is_empty() {
            continue;
        }
        let _ = writeln!(out, "\n{} {title}", heading(section));
        for r in section_rows {
            let _ = write!(out, "  {:<14} {:<22} {}", r.item, status_word(r.status), r.claim);
            if !r.against.is_empty() {
                let _ = write!(out, "  [vs {}", r.against);
                if r.difference.is_finite() {
                    let _ = write!(out, "; diff {:.1e}, tol {:.0e}", r.difference, r.tolerance);
                } else if r.tolerance.is_finite() {
                    let _ = write!(out, "; tol {:.0e}", r.tolerance);
                }
                if r.residual.is_finite() {
                    let _ = write!(out, "; corrected {:.1e}", r.residual);
                }
                out.push(']');
            }
            match r.units {
                Units::NotTested => {}
                Units::Consistent => out.push_str(" [units ok]"),
                Units::Inconsistent => out.push_str(" [UNITS INCONSISTENT]"),
            }
            out.push('\n');
            if !r.finding.is_empty() {
                let _ = writeln!(out, "{:>18}{}", "", r.finding);
            }
            if !r.enters.is_empty() {
                let _ = writeln!(out, "{:>18}error enters at: {}", "", r.enters);
            }
            for m in &r.models {
                let v = match &m.verdict {
                    Verdict::Fails(c) => format!("FAILS: {c}"),
                    other => verdict_text(other),
                };
                let _ = writeln!(out, "{:>20}{:<20} {v} ({:.1e})", "", m.model, m.measure);
            }
        }
    }
    let c = counts(rows);
    let _ = writeln!(
        out,
        "\nchapter coverage: {} rows: {} agree, {} differ (explained), {} unexplained, {} not checkable, {} definitions",
        rows.len(),
        c.agree,
        c.differ,
        c.unexplained,
        c.not_checkable,
        c.definitions
    );
    out
}

fn verdict_text(v: &Verdict) -> String {
    match v {
        Verdict::Holds => "holds".to_string(),
        Verdict::HoldsIf(c) => format!("holds only if {c}"),
        Verdict::Fails(c) => format!("fails: {c}"),
    }
}

/// The rows of one section (`"3.2"`, `"3.3.5"`, …), for a report of that section alone.
pub fn section<'a>(rows: &'a [Row], section: &str) -> Vec<&'a Row> {
    rows.iter().filter(|r| r.section == section).collect()
}

/// The report as Markdown: one table per section (item, verdict, claim, difference, corrected,
/// enters, finding), the per-model verdicts of a property as a list under its table.
pub fn render_chapter_markdown(rows: &[Row]) -> String {
    let cell = |s: &str| s.replace('|', "\\|").replace('\n', " ");
    let number = |x: f64| if x.is_finite() { format!("{x:.1e}") } else { String::new() };
    let mut out = String::from("# Chapter 3, equation by equation\n");
    for (id, title) in SECTIONS {
        let mine = section(rows, id);
        if mine.is_empty() {
            continue;
        }
        let _ = writeln!(out, "\n## {} {title}\n", heading(id));
        out.push_str(
            "| item | verdict | claim | against | difference | corrected | enters | finding |\n",
        );
        out.push_str("|---|---|---|---|---|---|---|---|\n");
        for r in &mine {
            let _ = writeln!(
                out,
                "| {} | {} | {} | {} | {} | {} | {} | {} |",
                cell(r.item),
                status_word(r.status),
                cell(r.claim),
                cell(r.against),
                number(r.difference),
                number(r.residual),
                cell(r.enters),
                cell(&r.finding)
            );
        }
        for r in mine.iter().filter(|r| !r.models.is_empty()) {
            let _ = writeln!(out, "\n{}:\n", r.item);
            for m in &r.models {
                let _ = writeln!(
                    out,
                    "- {}: {} ({:.1e})",
                    m.model,
                    cell(&verdict_text(&m.verdict)),
                    m.measure
                );
            }
        }
    }
    let c = counts(rows);
    let _ = writeln!(
        out,
        "\n{} rows: {} agree, {} differ (explained), {} unexplained, {} not checkable, {} definitions",
        rows.len(),
        c.agree,
        c.differ,
        c.unexplained,
        c.not_checkable,
        c.definitions
    );
    out
}

/// The report as JSON for tools: `{"rows": [...], "counts": {...}}`, every field of [`Row`]
/// (non-finite numbers as null).
pub fn chapter_json(rows: &[Row]) -> serde_json::Value {
    use serde_json::{json, Value};
    let number = |x: f64| if x.is_finite() { json!(x) } else { Value::Null };
    let units = |u: Units| match u {
        Units::NotTested => Value::Null,
        Units::Consistent => json!("consistent"),
        Units::Inconsistent => json!("inconsistent"),
    };
    let rows_json: Vec<Value> = rows
        .iter()
        .map(|r| {
            json!({
                "section": r.section,
                "item": r.item,
                "claim": r.claim,
                "against": r.against,
                "status": status_word(r.status).to_lowercase(),
                "difference": number(r.difference),
                "residual": number(r.residual),
                "tolerance": number(r.tolerance),
                "units": units(r.units),
                "finding": r.finding,
                "enters": r.enters,
                "models": r.models.iter().map(|m| json!({
                    "model": m.model,
                    "verdict": match &m.verdict {
                        Verdict::Holds => "holds",
                        Verdict::HoldsIf(_) => "holds if",
                        Verdict::Fails(_) => "fails",
                    },
                    "detail": verdict_text(&m.verdict),
                    "measure": number(m.measure),
                })).collect::<Vec<_>>(),
            })
        })
        .collect();
    let c = counts(rows);
    json!({
        "rows": rows_json,
        "counts": {
            "agree": c.agree,
            "differ": c.differ,
            "unexplained": c.unexplained,
            "not_checkable": c.not_checkable,
            "definitions": c.definitions,
        },
    })
}
