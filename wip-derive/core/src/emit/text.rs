//! The derived equations as text and LaTeX (`EQUATIONS_TEXT`, `EQUATIONS_LATEX`), the constraint
//! classification and the regrouping rules in words: what `wip equations` prints.

use crate::dynamics::regressor::{LinearForm, Regressor};
use crate::dynamics::Derived;
use crate::model::{Model, Parameter};
use crate::plan::Plan;
use crate::sym::print::Names;
use crate::sym::Poly;

/// The derived equations as text and LaTeX.
// The loops spell out the chapter's subscripts (M[j][k], G[k]).
#[allow(clippy::needless_range_loop)]
pub fn equations(model: &Model, d: &Derived, plan: &Plan) -> (String, String) {
    let params: Vec<String> = model.parameters.iter().map(Parameter::display_name).collect();
    let values: Vec<Option<f64>> = model.parameters.iter().map(|p| p.folded).collect();
    let coords: Vec<String> = model.coordinates.iter().map(|c| c.ident.to_string()).collect();
    let names = Names { params: &params, coords: &coords, values: &values };
    let sym = &d.sym;
    let mut text = String::new();
    let mut latex = String::new();
    let n = d.n;
    // The Lagrangian closed forms where they were derived; otherwise the recursions' results,
    // each in terms of the recursion's intermediates.
    let (mass_matrix, coriolis_vector) = match &d.lagrangian {
        Some(l) => (&l.mass_matrix, &l.coriolis_vector),
        None => (&d.recursive.mass_matrix, &d.recursive.coriolis_vector),
    };
    text.push_str(&format!("{}: q = ({})\n", model.ident, coords.join(", ")));
    latex.push_str(&format!(
        "% {}: q = ({})\n\\begin{{aligned}}\n",
        model.ident,
        coords.join(", ")
    ));
    let mut line = |label_t: String, label_l: String, p: &Poly| {
        text.push_str(&format!("{label_t} = {}\n", sym.to_text(p, &names)));
        latex.push_str(&format!("{label_l} &= {} \\\\\n", sym.to_latex(p, &names)));
    };
    for j in 0..n {
        for k in j..n {
            line(
                format!("M[{}][{}]", j + 1, k + 1),
                format!("M_{{{}{}}}", j + 1, k + 1),
                &mass_matrix[j][k],
            );
        }
    }
    for k in 0..n {
        line(
            format!("(C qd)[{}]", k + 1),
            format!("(C\\dot q)_{{{}}}", k + 1),
            &coriolis_vector[k],
        );
    }
    for k in 0..n {
        line(format!("G[{}]", k + 1), format!("G_{{{}}}", k + 1), &d.gravity[k]);
    }
    line("P".into(), "P".into(), &d.potential_energy);
    // Only the intermediates these equations use: the recursive forms' own intermediates live in
    // the same context but are not part of the closed forms printed here.
    let mut printed: Vec<&Poly> = Vec::new();
    for j in 0..n {
        printed.extend(&mass_matrix[j][j..]);
    }
    printed.extend(coriolis_vector);
    printed.extend(&d.gravity);
    printed.push(&d.potential_energy);
    for i in used_intermediates(sym, &printed) {
        line(format!("v{i}"), format!("v_{{{i}}}"), &sym.vars()[i].def);
    }
    latex.push_str("\\end{aligned}\n");
    text.push_str(&format!("constants: {}\n", plan.constant_count));
    for (f, c) in plan.operation_counts() {
        let form = match plan.get(f) {
            Some(p) => format!(" ({})", p.form.describe()),
            None => String::new(),
        };
        text.push_str(&format!(
            "{f}{form}: {} mul, {} add, {} div, {} sin_cos\n",
            c.mul, c.add, c.div, c.trig
        ));
    }
    (text, latex)
}

/// The constraint classification in words (Remark 3.1).
pub fn classification_text(
    model: &Model,
    d: &Derived,
    c: &crate::dynamics::constraints::ConstrainedDynamics,
) -> String {
    let params: Vec<String> = model.parameters.iter().map(Parameter::display_name).collect();
    let values: Vec<Option<f64>> = model.parameters.iter().map(|p| p.folded).collect();
    let coords: Vec<String> = model.coordinates.iter().map(|c| c.ident.to_string()).collect();
    let names = Names { params: &params, coords: &coords, values: &values };
    let sym = &d.sym;
    let n = d.n;
    let vec_text =
        |v: &[Poly]| v.iter().map(|p| sym.to_text(p, &names)).collect::<Vec<_>>().join(", ");
    let mut t = String::new();
    t.push_str(&format!("A(q), {} x {n}:\n", c.constraint_matrix.len()));
    for (i, row) in c.constraint_matrix.iter().enumerate() {
        // Where the row came from, and whether it states a position (holonomic by declaration).
        let from = match &model.constraints.rows[c.row_origin[i]] {
            crate::model::ConstraintRow::Explicit { .. } => "#[constraint]".to_string(),
            crate::model::ConstraintRow::Rolling { link, .. } => {
                format!("#[rolling] {}", model.links[*link].name)
            }
            crate::model::ConstraintRow::Holonomic { link, .. } => {
                format!("#[holonomic] {}", model.links[*link].name)
            }
        };
        let position = c.positions.iter().position(|p| p.row == i);
        let how = match position {
            Some(k) => format!("{from}, position-level: the gradient of phi{}", k + 1),
            None => from,
        };
        t.push_str(&format!("  [{}]  ({how})\n", vec_text(row)));
    }
    t.push_str("distribution Δ = span(columns of S):\n");
    for f in &c.fields {
        let how = match f.bracket_of {
            None => "column of S".to_string(),
            Some((i, j)) => format!("[{}, {}]", c.fields[i].label, c.fields[j].label),
        };
        t.push_str(&format!("  {} = {how} = ({})\n", f.label, vec_text(&f.components)));
    }
    t.push_str(&format!(
        "dim Δ* = {} of {n} ({}): {} holonomic, {} nonholonomic constraint(s)\n",
        c.closure_dimension, c.closure_stop, c.holonomic, c.nonholonomic
    ));
    for h in &c.integrated {
        t.push_str(&format!(
            "holonomic: ({}) · dq = 0 integrates to {} = {} (choosing the constant zero)\n",
            vec_text(&h.form),
            coords[h.solved_for],
            sym.to_text(&h.solution, &names)
        ));
    }
    if c.holonomic > c.integrated.len() {
        t.push_str("holonomic constraint(s) not integrated in closed form\n");
    }
    if !c.positions.is_empty() {
        t.push_str(&format!(
            "position constraints phi(q) = 0 ({}; their gradients are rows of A; the runtime \
             projects q back onto them against drift):\n",
            c.positions.len()
        ));
        for (i, p) in c.positions.iter().enumerate() {
            t.push_str(&format!(
                "  phi{} = {} ({})\n",
                i + 1,
                sym.to_text(&p.residual, &names),
                p.description
            ));
        }
    }
    if let Some(det) = &c.singular_where {
        t.push_str(&format!(
            "S(q) divides by det [A; H] = {}: singular where it vanishes\n",
            sym.to_text(det, &names)
        ));
    }
    let mut shown: Vec<&Poly> = c.null_space.iter().flatten().collect();
    shown.extend(c.fields.iter().flat_map(|f| f.components.iter()));
    shown.extend(c.positions.iter().map(|p| &p.residual));
    shown.extend(c.singular_where.iter());
    for v in used_intermediates(sym, &shown) {
        t.push_str(&format!("  where v{v} = {}\n", sym.to_text(&sym.vars()[v].def, &names)));
    }
    t
}

/// det [A; H] as text, for `NULL_SPACE_SINGULAR`.
pub fn determinant_text(model: &Model, d: &Derived, det: &Poly) -> String {
    let params: Vec<String> = model.parameters.iter().map(Parameter::display_name).collect();
    let values: Vec<Option<f64>> = model.parameters.iter().map(|p| p.folded).collect();
    let coords: Vec<String> = model.coordinates.iter().map(|c| c.ident.to_string()).collect();
    let names = Names { params: &params, coords: &coords, values: &values };
    d.sym.to_text(det, &names)
}

/// The regrouping of one linear form in words, for the equations text.
pub fn regrouping_text(
    title: &str,
    (sym, names): (&crate::sym::Sym, &Names<'_>),
    r: &Regressor,
    f: &LinearForm,
    base_names: &[String],
) -> String {
    let mut t = format!(
        "{title}: {} x {} standard, {} base; {}\n",
        f.g.len(),
        r.standard.len(),
        f.base.len(),
        if f.full_rank() {
            "full column rank at the random samples".to_string()
        } else {
            let cols: Vec<&str> = f.dependent.iter().map(|&p| r.names[p].as_str()).collect();
            format!(
                "NOT of full column rank at the random samples: the column(s) of {} depend on \
                 earlier ones with coefficients that could not be expressed exactly, so they \
                 are kept as they are",
                cols.join(", ")
            )
        }
    );
    if !f.unidentifiable.is_empty() {
        let zero: Vec<&str> = f.unidentifiable.iter().map(|&p| r.names[p].as_str()).collect();
        t.push_str(&format!("  unidentifiable (zero column): {}\n", zero.join(", ")));
    }
    for (i, b) in base_names.iter().enumerate() {
        t.push_str(&format!("  b{} = {b}\n", i + 1));
    }
    // A rule divided by a parameter sum names it as an intermediate; say what it is.
    let coefficients: Vec<&Poly> =
        f.base.iter().flat_map(|b| b.columns.iter().map(|(_, k)| k)).collect();
    for v in used_intermediates(sym, &coefficients) {
        t.push_str(&format!("  where v{v} = {}\n", sym.to_text(&sym.vars()[v].def, names)));
    }
    t
}

/// Indices of the intermediates `polys` depend on, directly or through other intermediates, in
/// definition order.
fn used_intermediates(sym: &crate::sym::Sym, polys: &[&Poly]) -> Vec<usize> {
    let mut used = vec![false; sym.vars().len()];
    let mut stack: Vec<&Poly> = polys.to_vec();
    while let Some(p) = stack.pop() {
        for (m, _) in p.terms() {
            for &(a, _) in m.iter() {
                let a = match sym.atom(a).atom {
                    crate::sym::Atom::Reciprocal(b) => b,
                    _ => a,
                };
                if let crate::sym::Atom::Var(v) = sym.atom(a).atom {
                    if !used[v as usize] {
                        used[v as usize] = true;
                        stack.push(&sym.vars()[v as usize].def);
                    }
                }
            }
        }
    }
    (0..used.len()).filter(|&i| used[i]).collect()
}

/// Each parameter combination as text, `link.m + (l1)*fore.m`.
pub fn combination_names(
    sym: &crate::sym::Sym,
    names: &Names<'_>,
    r: &Regressor,
    combinations: &[crate::dynamics::regressor::BaseParameter],
) -> Vec<String> {
    combinations
        .iter()
        .map(|b| {
            let parts: Vec<String> = b
                .columns
                .iter()
                .map(|(p, c)| {
                    let ct = sym.to_text(c, names);
                    if ct == "1" {
                        r.names[*p].clone()
                    } else {
                        format!("({ct})*{}", r.names[*p])
                    }
                })
                .collect();
            parts.join(" + ")
        })
        .collect()
}
