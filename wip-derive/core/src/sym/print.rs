//! Rendering polynomials as text and LaTeX for the derived equations a user can read.

use super::{Angle, Atom, AtomId, Mono, Poly, Rational, Sym};

/// Names used when rendering.
#[derive(Clone, Copy, Debug)]
pub struct Names<'a> {
    /// Parameter names, by field index.
    pub params: &'a [String],
    /// Coordinate names.
    pub coords: &'a [String],
    /// Values of parameters that are numbers (a URDF's folded constants), by index; empty or
    /// `None` for fields. Where a term's parameter-only factors are all numbers, they print as
    /// one number (6 significant digits), and terms that differ only there are merged.
    pub values: &'a [Option<f64>],
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Style {
    Text,
    Latex,
}

/// `v > 0` to 6 significant digits, trailing zeros dropped: `0.0123457`, `1.5`, `2.5e-07`.
fn significant(v: f64) -> String {
    let exponent = v.log10().floor() as i32;
    if (-4..6).contains(&exponent) {
        let decimals = usize::try_from(5 - exponent).unwrap_or(0);
        let t = format!("{v:.decimals$}");
        if t.contains('.') {
            t.trim_end_matches('0').trim_end_matches('.').to_owned()
        } else {
            t
        }
    } else {
        format!("{v:.5e}")
    }
}

fn latex_ident(name: &str) -> String {
    const GREEK: [&str; 24] = [
        "alpha", "beta", "gamma", "delta", "epsilon", "zeta", "eta", "theta", "iota", "kappa",
        "lambda", "mu", "nu", "xi", "omicron", "pi", "rho", "sigma", "tau", "upsilon", "phi",
        "chi", "psi", "omega",
    ];
    let (head, tail) = match name.split_once('_') {
        Some((h, t)) => (h, Some(t)),
        None => (name, None),
    };
    let head = if GREEK.contains(&head) { format!("\\{head}") } else { head.to_string() };
    match tail {
        Some(t) => format!("{head}_{{{}}}", t.replace('_', ",")),
        None => head,
    }
}

impl Sym {
    /// `p` as plain text, e.g. `m_p + 2*m_w + m + 2*i_w/r^2`.
    pub fn to_text(&self, p: &Poly, names: &Names<'_>) -> String {
        self.render(p, names, Style::Text)
    }

    /// `p` as LaTeX.
    pub fn to_latex(&self, p: &Poly, names: &Names<'_>) -> String {
        self.render(p, names, Style::Latex)
    }

    fn render(&self, p: &Poly, names: &Names<'_>, style: Style) -> String {
        if p.is_zero() {
            return "0".into();
        }
        if names.values.iter().any(Option::is_some) {
            return self.render_numeric(p, names, style);
        }
        let mut out = String::new();
        for (i, (m, c)) in p.terms().iter().enumerate() {
            let neg = c.is_negative();
            if i == 0 {
                if neg {
                    out.push('-');
                }
            } else {
                out.push_str(if neg { " - " } else { " + " });
            }
            out.push_str(&self.render_term(m, c.abs(), names, style));
        }
        out
    }

    /// [`Self::render`] with the numbers' factors evaluated (see [`Names::values`]).
    fn render_numeric(&self, p: &Poly, names: &Names<'_>, style: Style) -> String {
        let params: Vec<f64> = (0..names.params.len())
            .map(|i| names.values.get(i).copied().flatten().unwrap_or(f64::NAN))
            .collect();
        let env = super::eval::Env { params: &params, q: &[], qd: &[] };
        let mut value_of: std::collections::HashMap<AtomId, Option<f64>> = Default::default();
        let mut groups: std::collections::BTreeMap<Mono, f64> = Default::default();
        for (m, c) in p.terms() {
            let mut rest = Mono::new();
            let mut value = c.to_f64();
            for &(a, e) in m {
                let v = *value_of.entry(a).or_insert_with(|| {
                    let info = self.atom(a);
                    // Parameter-only atoms read no state; a field reads NaN and stays symbolic.
                    let v = info.is_parameter_only().then(|| self.eval(&self.atom_poly(a), &env));
                    v.filter(|v| v.is_finite())
                });
                match v {
                    Some(v) => value *= v.powi(e),
                    None => rest.push((a, e)),
                }
            }
            *groups.entry(rest).or_insert(0.0) += value;
        }
        // Rounding leaves ~1e-17 where the numbers cancel: not worth a term of its own.
        let largest = groups.values().fold(0.0f64, |a, v| a.max(v.abs()));
        let mut out = String::new();
        for (m, v) in groups.into_iter().filter(|(_, v)| v.abs() > 1e-14 * largest) {
            out.push_str(match (out.is_empty(), v < 0.0) {
                (true, true) => "-",
                (true, false) => "",
                (false, true) => " - ",
                (false, false) => " + ",
            });
            let number = significant(v.abs());
            if m.is_empty() {
                out.push_str(&number);
            } else {
                let rest = self.render_term(&m, Rational::ONE, names, style);
                let sep = if style == Style::Text { "*" } else { " " };
                if v.abs() == 1.0 {
                    out.push_str(&rest);
                } else {
                    out.push_str(&format!("{number}{sep}{rest}"));
                }
            }
        }
        if out.is_empty() {
            out.push('0');
        }
        out
    }

    fn render_term(&self, m: &Mono, c: Rational, names: &Names<'_>, style: Style) -> String {
        let reciprocal_of = |a: AtomId| match self.atom(a).atom {
            Atom::Reciprocal(b) => Some(b),
            _ => None,
        };
        let num: Vec<_> = m
            .iter()
            .filter(|&&(a, e)| e > 0 && reciprocal_of(a).is_none())
            .map(|&(a, e)| self.render_power(a, e, names, style))
            .collect();
        let den: Vec<_> = m
            .iter()
            .filter_map(|&(a, e)| match reciprocal_of(a) {
                Some(b) => Some((b, e)),
                None => (e < 0).then_some((a, -e)),
            })
            .map(|(a, e)| self.render_power(a, e, names, style))
            .collect();
        let mut numer = Vec::new();
        if c.numer() != 1 || num.is_empty() {
            numer.push(c.numer().to_string());
        }
        numer.extend(num);
        let mut denom = Vec::new();
        if c.denom() != 1 {
            denom.push(c.denom().to_string());
        }
        denom.extend(den);
        let (sep, n) = match style {
            Style::Text => ("*", numer.join("*")),
            Style::Latex => (" ", numer.join(" ")),
        };
        if denom.is_empty() {
            return n;
        }
        let d = denom.join(sep);
        match style {
            Style::Text if denom.len() > 1 => format!("{n}/({d})"),
            Style::Text => format!("{n}/{d}"),
            Style::Latex => format!("\\frac{{{n}}}{{{d}}}"),
        }
    }

    fn render_power(&self, a: AtomId, e: i32, names: &Names<'_>, style: Style) -> String {
        let base = self.render_atom(a, names, style);
        if e == 1 {
            return base;
        }
        match (style, &self.atom(a).atom) {
            (Style::Latex, Atom::Sin(_) | Atom::Cos(_)) => {
                let (f, rest) = base.split_at(4);
                format!("{f}^{{{e}}}{rest}")
            }
            (Style::Latex, _) => format!("{base}^{{{e}}}"),
            (Style::Text, _) => format!("{base}^{e}"),
        }
    }

    fn render_angle(&self, a: &Angle, names: &Names<'_>, style: Style) -> String {
        match a {
            Angle::Coordinate { coord, coeff, scale } => {
                let q = match style {
                    Style::Text => names.coords[*coord].clone(),
                    Style::Latex => latex_ident(&names.coords[*coord]),
                };
                let mut m = scale.clone();
                let poly = Poly::from_canonical(vec![(std::mem::take(&mut m), *coeff)]);
                let k = self.render(&poly, names, style);
                match (k.as_str(), style) {
                    ("1", _) => q,
                    (_, Style::Text) => format!("{k}*{q}"),
                    (_, Style::Latex) => format!("{k} {q}"),
                }
            }
            Angle::Constant(p) => self.render(p, names, style),
        }
    }

    fn render_atom(&self, a: AtomId, names: &Names<'_>, style: Style) -> String {
        match (&self.atom(a).atom, style) {
            (Atom::Param(i), Style::Text) => names.params[*i].clone(),
            (Atom::Param(i), Style::Latex) => latex_ident(&names.params[*i]),
            (Atom::Pi, Style::Text) => "pi".into(),
            (Atom::Pi, Style::Latex) => "\\pi".into(),
            (Atom::Coord(j), Style::Text) => names.coords[*j].clone(),
            (Atom::Coord(j), Style::Latex) => latex_ident(&names.coords[*j]),
            (Atom::Vel(j), Style::Text) => format!("d{}", names.coords[*j]),
            (Atom::Vel(j), Style::Latex) => format!("\\dot{{{}}}", latex_ident(&names.coords[*j])),
            (Atom::Sin(ang), Style::Text) => {
                format!("sin({})", self.render_angle(ang, names, style))
            }
            (Atom::Cos(ang), Style::Text) => {
                format!("cos({})", self.render_angle(ang, names, style))
            }
            (Atom::Sin(ang), Style::Latex) => {
                format!("\\sin({})", self.render_angle(ang, names, style))
            }
            (Atom::Cos(ang), Style::Latex) => {
                format!("\\cos({})", self.render_angle(ang, names, style))
            }
            (Atom::Var(v), Style::Text) => format!("v{v}"),
            (Atom::Var(v), Style::Latex) => format!("v_{{{v}}}"),
            // Only reached for a reciprocal standing alone; in a term it is a denominator.
            (Atom::Reciprocal(b), Style::Text) => {
                format!("1/{}", self.render_atom(*b, names, style))
            }
            (Atom::Reciprocal(b), Style::Latex) => {
                format!("\\frac{{1}}{{{}}}", self.render_atom(*b, names, style))
            }
        }
    }
}
