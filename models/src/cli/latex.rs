//! `wip equations --latex` and `--latex-document`: the derive's LaTeX (`EQUATIONS_LATEX`, one
//! `label &= expr \\` line per entry inside `aligned`) made into input that pdflatex compiles.
//!
//! Every entry becomes its own `align*`, broken at top-level `+` and `-` signs into lines of at
//! most [`LINE_BUDGET`] source characters, so entries of any length fit the page and page breaks
//! fall between lines. Everything that is not an equation (the model's name, the constraint
//! classification) becomes a LaTeX comment, and Unicode becomes LaTeX macros, so the output is
//! plain ASCII.

use std::fmt::Write as _;

/// Typeset characters per line (as [`visible`] counts them): a text width of `article` at 10 pt,
/// less the label and the indent.
pub const LINE_BUDGET: usize = 50;

/// A fragment to `\input` into a document that loads `amsmath`; `option` is how the model was
/// named (`--model` or `--urdf`), `name` its name or file.
pub fn fragment(option: &str, name: &str, type_name: &str, derived: &str) -> String {
    let mut out = format!(
        "% wip equations {option} {} ({type_name})\n\
         % Needs \\usepackage{{amsmath}}; ASCII only, so no input encoding is needed.\n",
        comment(name)
    );
    out.push_str(&body(derived));
    out
}

/// A standalone document: `pdflatex FILE.tex` compiles it unchanged.
pub fn document(option: &str, name: &str, type_name: &str, derived: &str) -> String {
    format!(
        "% wip equations {option} {} ({type_name}) --latex-document\n\
         \\documentclass[10pt]{{article}}\n\
         \\usepackage{{amsmath}}\n\
         \\begin{{document}}\n\
         \\section*{{Equations of motion of \\texttt{{{}}} (\\texttt{{{}}})}}\n\
         $M(q)\\,\\ddot q + C(q,\\dot q)\\,\\dot q + G(q) = \\tau$, with $P$ the potential \
         energy and $v_i$ the shared intermediates.\n\n{}\\end{{document}}\n",
        comment(name),
        text(name),
        text(type_name),
        body(derived)
    )
}

/// The equations as `align*` environments, everything else as comments.
fn body(derived: &str) -> String {
    let mut out = String::from("\\begingroup\n\\allowdisplaybreaks\n");
    let mut inside = false;
    for line in derived.lines() {
        let trimmed = line.trim();
        match trimmed {
            "\\begin{aligned}" => inside = true,
            "\\end{aligned}" => inside = false,
            "" => out.push_str("%\n"),
            _ if inside => match trimmed.split_once("&=") {
                Some((label, expr)) => {
                    let expr = expr.trim().trim_end_matches("\\\\").trim();
                    out.push_str(&entry(&math(label.trim()), &math(expr)));
                }
                None => {
                    let _ = writeln!(out, "% {}", comment(trimmed));
                }
            },
            _ => {
                let text = trimmed.trim_start_matches('%').trim_start();
                let _ = writeln!(out, "% {}", comment(text));
            }
        }
    }
    out.push_str("\\endgroup\n");
    out
}

/// One entry, `label = expr`, as an `align*` broken into lines.
fn entry(label: &str, expr: &str) -> String {
    let mut out = format!("\\begin{{align*}}\n{label} &= ");
    let mut width = 0;
    for (i, term) in terms(expr).iter().enumerate() {
        let w = visible(term);
        if i > 0 && width + w > LINE_BUDGET {
            out.push_str("\\\\\n&\\quad ");
            width = 0;
        }
        out.push_str(term);
        width += w;
    }
    out.push_str("\n\\end{align*}\n");
    out
}

/// About how many characters `term` typesets: markup (braces, `^`, `_`, spaces) counts
/// nothing, a macro (`\alpha`, `\sin`) two, so line breaks follow what the reader sees.
// pub for the tests in models/tests/suite/cli_latex.rs
#[doc(hidden)]
pub fn visible(term: &str) -> usize {
    let mut count = 0;
    let mut chars = term.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\\' => {
                let mut name = String::new();
                while let Some(c) = chars.next_if(char::is_ascii_alphabetic) {
                    name.push(c);
                }
                // `\frac` and `\dot` typeset nothing of their own.
                count += if matches!(name.as_str(), "frac" | "dot") { 0 } else { 2 };
            }
            '{' | '}' | '^' | '_' | ' ' => {}
            _ => count += 1,
        }
    }
    count
}

/// `expr` split before every `+` and `-` between terms (outside braces and parentheses), each
/// piece keeping its sign: `a + b (c - d)` gives `a`, ` + b (c - d)`.
// pub for the tests in models/tests/suite/cli_latex.rs
#[doc(hidden)]
pub fn terms(expr: &str) -> Vec<&str> {
    let bytes = expr.as_bytes();
    let mut pieces = Vec::new();
    let mut depth = 0i32;
    let mut start = 0;
    for (i, &b) in bytes.iter().enumerate() {
        match b {
            b'{' | b'(' | b'[' => depth += 1,
            b'}' | b')' | b']' => depth -= 1,
            b'+' | b'-'
                if depth == 0
                    && i > start + 1
                    && bytes[i - 1] == b' '
                    && bytes.get(i + 1) == Some(&b' ') =>
            {
                pieces.push(&expr[start..i - 1]);
                start = i - 1;
            }
            _ => {}
        }
    }
    pieces.push(&expr[start..]);
    pieces
}

/// Unicode in math mode as LaTeX macros.
fn math(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match unicode(c) {
            Some(m) => {
                out.push_str(m);
                // A macro name ends at the next letter otherwise: `\theta x`, not `\thetax`.
                out.push(' ');
            }
            None if c.is_ascii() => out.push(c),
            None => {
                let _ = write!(out, "\\text{{U+{:04X}}}", c as u32);
            }
        }
    }
    out
}

/// A comment line's text: ASCII, Unicode spelled as LaTeX macros.
fn comment(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match unicode(c) {
            Some(m) => out.push_str(m),
            None if c.is_ascii() => out.push(c),
            None => {
                let _ = write!(out, "U+{:04X}", c as u32);
            }
        }
    }
    out
}

/// Plain text (a model's name) with LaTeX's special characters escaped.
fn text(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '_' | '&' | '%' | '$' | '#' | '{' | '}' => {
                out.push('\\');
                out.push(c);
            }
            c if c.is_ascii() => out.push(c),
            c => match unicode(c) {
                Some(m) => {
                    let _ = write!(out, "${m}$");
                }
                None => out.push('?'),
            },
        }
    }
    out
}

/// The LaTeX math macro for a Unicode character the equations and classification use.
fn unicode(c: char) -> Option<&'static str> {
    Some(match c {
        'α' => "\\alpha",
        'β' => "\\beta",
        'γ' => "\\gamma",
        'δ' => "\\delta",
        'ε' => "\\epsilon",
        'ζ' => "\\zeta",
        'η' => "\\eta",
        'θ' => "\\theta",
        'ι' => "\\iota",
        'κ' => "\\kappa",
        'λ' => "\\lambda",
        'μ' => "\\mu",
        'ν' => "\\nu",
        'ξ' => "\\xi",
        'π' => "\\pi",
        'ρ' => "\\rho",
        'σ' => "\\sigma",
        'τ' => "\\tau",
        'υ' => "\\upsilon",
        'φ' => "\\phi",
        'χ' => "\\chi",
        'ψ' => "\\psi",
        'ω' => "\\omega",
        'Γ' => "\\Gamma",
        'Δ' => "\\Delta",
        'Θ' => "\\Theta",
        'Λ' => "\\Lambda",
        'Ξ' => "\\Xi",
        'Π' => "\\Pi",
        'Σ' => "\\Sigma",
        'Φ' => "\\Phi",
        'Ψ' => "\\Psi",
        'Ω' => "\\Omega",
        '·' | '⋅' => "\\cdot",
        '×' => "\\times",
        '−' => "-",
        '≤' => "\\le",
        '≥' => "\\ge",
        '≠' => "\\ne",
        '≈' => "\\approx",
        '→' => "\\to",
        '∂' => "\\partial",
        '∈' => "\\in",
        '∞' => "\\infty",
        '°' => "^\\circ",
        '²' => "^2",
        '³' => "^3",
        '⁻' => "^-",
        '¹' => "^1",
        '…' => "\\dots",
        '\u{0307}' => "\\dot{}",
        _ => return None,
    })
}
