//! Expressions: `syn::Expr` → [`ast::Expr`](super::ast::Expr), and the vectors and matrices
//! built from them.
//!
//! Only numbers, names, unary `-`, `+ - * /`, parentheses and `.powi(n)` are accepted; everything
//! else is reported with what to write instead and kept as [`ExprKind::Invalid`], whose parsable
//! parts are still kept so their unknown names get reported too.

use quote::ToTokens;
use syn::{BinOp as SynBinOp, Ident, Lit, UnOp};

use super::ast::{BinOp, Expr, ExprKind, Func, MatrixDecl};
use crate::ctxt::{Ctxt, SpanRange};
use crate::sym::rational::Rational;
use crate::symbol::{DIAG, POWI, TRANSFORMS};

const SUPPORTED: &str =
    "expressions may use numbers, parameters, coordinates, `pi`, `+`, `-`, `*`, `/`, parentheses and `.powi(n)`";

const TRIGONOMETRIC: &[&str] = &["sin", "cos", "tan", "sin_cos"];

/// Which expressions an attribute takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Grammar {
    /// Parameters, coordinates and arithmetic: masses, lengths, frames' arguments.
    Parameters,
    /// Also `sin(a)`, `cos(a)` and `dot(q)`: constraint rows, `null_space`, `velocities`.
    State,
}

/// Parses an expression that may also use `sin(a)`, `cos(a)` and `dot(q)`.
pub fn parse_state_expr(cx: &Ctxt, e: &syn::Expr) -> Expr {
    parse_in(cx, e, Grammar::State)
}

/// Parses one scalar expression, recording an error for every unsupported part.
pub fn parse_expr(cx: &Ctxt, e: &syn::Expr) -> Expr {
    parse_in(cx, e, Grammar::Parameters)
}

fn parse_in(cx: &Ctxt, e: &syn::Expr, grammar: Grammar) -> Expr {
    let parse_expr = |cx: &Ctxt, e: &syn::Expr| parse_in(cx, e, grammar);
    let span = SpanRange::of(e);
    let kind = match e {
        // `2`, `0.25`, `1e-3`
        syn::Expr::Lit(lit) => parse_literal(cx, &lit.lit),
        // `m_p`, `alpha`, `pi`
        syn::Expr::Path(syn::ExprPath { qself: None, path, .. }) if path.get_ident().is_some() => {
            match path.get_ident() {
                Some(ident) => ExprKind::Ident(ident.clone()),
                None => invalid_unsupported(cx, e),
            }
        }
        // `(a)`
        syn::Expr::Paren(p) => ExprKind::Paren(Box::new(parse_expr(cx, &p.expr))),
        // an invisible group, from a `macro_rules!` expansion
        syn::Expr::Group(g) => return parse_expr(cx, &g.expr),
        // `-a`
        syn::Expr::Unary(u) => {
            let operand = parse_expr(cx, &u.expr);
            match u.op {
                UnOp::Neg(_) => ExprKind::Neg(Box::new(operand)),
                _ => {
                    let op = u.op.to_token_stream().to_string();
                    cx.error_spanned_by(
                        u.op,
                        format!("unary `{op}` is not supported: {SUPPORTED}"),
                    );
                    ExprKind::Invalid(format!("{op}{operand}"), vec![operand])
                }
            }
        }
        // `a + b`, `a - b`, `a * b`, `a / b`
        syn::Expr::Binary(b) => parse_binary(cx, b, grammar),
        // `a.powi(n)`; rejects other methods, like `q.sin()`
        syn::Expr::MethodCall(m) => parse_method_call(cx, m, grammar),
        // rejects `sin(q)`, `sqrt(m)`, `rot_y(q)`
        syn::Expr::Call(c) => parse_call(cx, c, grammar),
        // rejects `std::f64::consts::PI`, `f64::MAX`
        syn::Expr::Path(p) => {
            let text = path_text(&p.path);
            let last = p.path.segments.last().map(|s| s.ident.to_string());
            if last.as_deref() == Some("PI") {
                cx.error_spanned_by(e, format!("write `pi` instead of `{text}`"));
            } else {
                cx.error_spanned_by(
                    e,
                    format!(
                        "paths are not supported in expressions: write a parameter or a \
                         coordinate by its name, without `::`, instead of `{text}`"
                    ),
                );
            }
            ExprKind::Invalid(text, Vec::new())
        }
        // rejects `m as f64`
        syn::Expr::Cast(c) => {
            let operand = parse_expr(cx, &c.expr);
            cx.error_spanned_by(
                e,
                format!(
                    "casts are not supported: write `{operand}` alone, numbers and parameters \
                     already have the scalar type"
                ),
            );
            ExprKind::Invalid(format!("{operand} as ..."), vec![operand])
        }
        // rejects `self.m`
        syn::Expr::Field(f) => {
            let member = f.member.to_token_stream().to_string();
            let is_self = matches!(&*f.base, syn::Expr::Path(p) if p.path.is_ident("self"));
            if is_self {
                cx.error_spanned_by(
                    e,
                    format!("write `{member}` instead of `self.{member}`: parameters are named without `self.`"),
                );
            } else {
                cx.error_spanned_by(e, format!("field access is not supported: {SUPPORTED}"));
            }
            let base = if is_self { "self" } else { "..." };
            ExprKind::Invalid(format!("{base}.{member}"), Vec::new())
        }
        // rejects `[a, b]`, `[0; 3]`, `(a, b)` where one value is expected
        syn::Expr::Array(_) | syn::Expr::Repeat(_) | syn::Expr::Tuple(_) => {
            cx.error_spanned_by(e, "expected a single number or expression here, found a list");
            ExprKind::Invalid("[...]".to_owned(), Vec::new())
        }
        // rejects everything else: blocks, closures, macros, `if`, indexing, ...
        _ => invalid_unsupported(cx, e),
    };
    Expr { kind, span }
}

fn invalid_unsupported(cx: &Ctxt, e: &syn::Expr) -> ExprKind {
    cx.error_spanned_by(e, format!("unsupported expression: {SUPPORTED}"));
    ExprKind::Invalid(e.to_token_stream().to_string(), Vec::new())
}

fn parse_literal(cx: &Ctxt, lit: &Lit) -> ExprKind {
    let digits = match lit {
        Lit::Int(i) => i.base10_digits(),
        Lit::Float(f) => f.base10_digits(),
        // Context-free on purpose: the same literal may stand where a coordinate is allowed (a
        // frame) or where only constants are (a mass), so the message offers neither; it says
        // what to write for the literal itself.
        _ => {
            let text = lit.to_token_stream().to_string();
            let message = match lit {
                Lit::Str(s) => {
                    let value = s.value();
                    let value = value.trim();
                    let unquoted = Rational::parse_decimal(value).is_some()
                        || syn::parse_str::<Ident>(value).is_ok();
                    if unquoted {
                        format!("expected a number or a name, found the string {text}: write `{value}` without quotes")
                    } else {
                        format!("expected a number or a name, found the string {text}: write the value without quotes, like `0.5` or `m`")
                    }
                }
                Lit::Bool(_) => format!(
                    "expected a number or a name, found `{text}`: write a number, like `1` or `0`"
                ),
                _ => format!(
                    "expected a number or a name, found `{text}`: write a number, like `0.5`, or a name, like `m`"
                ),
            };
            cx.error_spanned_by(lit, message);
            return ExprKind::Invalid(text, Vec::new());
        }
    };
    let text = lit.to_token_stream().to_string();
    match Rational::parse_decimal(digits) {
        Some(value) => ExprKind::Number(value, text),
        None => {
            cx.error_spanned_by(
                lit,
                format!("number `{text}` has too many digits to be represented exactly: round it"),
            );
            ExprKind::Invalid(text, Vec::new())
        }
    }
}

fn parse_binary(cx: &Ctxt, b: &syn::ExprBinary, grammar: Grammar) -> ExprKind {
    let lhs = parse_in(cx, &b.left, grammar);
    let rhs = parse_in(cx, &b.right, grammar);
    let op = match b.op {
        SynBinOp::Add(_) => Some(BinOp::Add),
        SynBinOp::Sub(_) => Some(BinOp::Sub),
        SynBinOp::Mul(_) => Some(BinOp::Mul),
        SynBinOp::Div(_) => Some(BinOp::Div),
        _ => None,
    };
    if let Some(op) = op {
        return ExprKind::Binary(op, Box::new(lhs), Box::new(rhs));
    }
    let symbol = match b.op {
        SynBinOp::BitXor(_) => "^",
        SynBinOp::Rem(_) => "%",
        SynBinOp::And(_) => "&&",
        SynBinOp::Or(_) => "||",
        SynBinOp::BitAnd(_) => "&",
        SynBinOp::BitOr(_) => "|",
        SynBinOp::Shl(_) => "<<",
        SynBinOp::Shr(_) => ">>",
        SynBinOp::Eq(_) => "==",
        SynBinOp::Lt(_) => "<",
        SynBinOp::Le(_) => "<=",
        SynBinOp::Ne(_) => "!=",
        SynBinOp::Ge(_) => ">=",
        SynBinOp::Gt(_) => ">",
        _ => "",
    };
    let message = match b.op {
        // `l ^ 2`: Rust's `^` is exclusive or, and binds more loosely than `*`, so
        // `m * l ^ 2` means `(m * l) ^ 2`; suggest what was most likely meant.
        SynBinOp::BitXor(_) => match integer_literal(&b.right) {
            Some(n) => format!(
                "`^` is not a power in Rust: write `{}`",
                powi_suggestion(&lhs, &n.to_string())
            ),
            None => format!(
                "`^` is not a power in Rust, and only integer powers are supported: write `{}` \
                 with an integer literal `n`",
                powi_suggestion(&lhs, "n")
            ),
        },
        SynBinOp::Rem(_) => format!("`%` (remainder) is not supported: {SUPPORTED}"),
        _ if symbol.is_empty() => format!("this operator is not supported: {SUPPORTED}"),
        _ => format!("operator `{symbol}` is not supported: {SUPPORTED}"),
    };
    let text = format!("{lhs} {symbol} {rhs}");
    cx.error_spanned_by(b, message);
    ExprKind::Invalid(text, vec![lhs, rhs])
}

/// `base.powi(n)`, keeping the operators in front of the last operand outside.
fn powi_suggestion(lhs: &Expr, n: &str) -> String {
    fn power_of(e: &Expr, n: &str) -> String {
        match &e.kind {
            ExprKind::Neg(a) => format!("-{}", power_of(a, n)),
            ExprKind::Binary(..) => format!("({e}).powi({n})"),
            _ => format!("{e}.powi({n})"),
        }
    }
    match &lhs.kind {
        ExprKind::Binary(op, a, b) => {
            let op = match op {
                BinOp::Add => "+",
                BinOp::Sub => "-",
                BinOp::Mul => "*",
                BinOp::Div => "/",
            };
            format!("{a} {op} {}", power_of(b, n))
        }
        _ => power_of(lhs, n),
    }
}

fn parse_method_call(cx: &Ctxt, m: &syn::ExprMethodCall, grammar: Grammar) -> ExprKind {
    let receiver = parse_in(cx, &m.receiver, grammar);
    let method = m.method.to_string();
    if m.method == POWI && m.turbofish.is_none() && m.args.len() == 1 {
        let exponent = &m.args[0];
        return match integer_literal(exponent) {
            Some(n) => match i32::try_from(n) {
                Ok(n) => ExprKind::Pow(Box::new(receiver), n),
                Err(_) => {
                    cx.error_spanned_by(exponent, format!("exponent `{n}` is too large"));
                    ExprKind::Invalid(format!("{receiver}.powi({n})"), vec![receiver])
                }
            },
            None => {
                cx.error_spanned_by(
                    exponent,
                    format!("the exponent of `powi` must be an integer literal, like `{receiver}.powi(2)`"),
                );
                ExprKind::Invalid(format!("{receiver}.powi(...)"), vec![receiver])
            }
        };
    }
    let args: Vec<Expr> = m.args.iter().map(|a| parse_in(cx, a, grammar)).collect();
    let text = format!("{receiver}.{method}({})", join(&args));
    let message = if TRIGONOMETRIC.contains(&method.as_str()) {
        trigonometric_message(&text)
    } else if matches!(method.as_str(), "powf" | "pow") {
        match m.args.first().and_then(integer_valued_literal) {
            Some(n) if m.args.len() == 1 => format!("write `{receiver}.powi({n})`: powers are written with `powi`"),
            _ => format!("only integer powers are supported: write `{receiver}.powi(n)` with an integer literal `n`"),
        }
    } else if m.method == POWI {
        format!("write `{receiver}.powi(n)` with one integer literal `n`")
    } else {
        format!(
            "method `{method}` is not supported, only `.powi(n)` is: add a parameter field for \
             `{text}` and use it instead"
        )
    };
    cx.error_spanned_by(m, message);
    let mut parts = vec![receiver];
    parts.extend(args);
    ExprKind::Invalid(text, parts)
}

fn parse_call(cx: &Ctxt, c: &syn::ExprCall, grammar: Grammar) -> ExprKind {
    let args: Vec<Expr> = c.args.iter().map(|a| parse_in(cx, a, grammar)).collect();
    let (name, func) = match &*c.func {
        syn::Expr::Path(p) if p.qself.is_none() => {
            (p.path.segments.last().map(|s| s.ident.to_string()), path_text(&p.path))
        }
        other => (None, other.to_token_stream().to_string()),
    };
    // `sin(a)`, `cos(a)`, `dot(q)` in state expressions
    if grammar == Grammar::State && func == name.clone().unwrap_or_default() {
        let f = match name.as_deref() {
            Some("sin") => Some(Func::Sin),
            Some("cos") => Some(Func::Cos),
            Some("dot") => Some(Func::Dot),
            _ => None,
        };
        if let Some(f) = f {
            if args.len() == 1 {
                let arg = args.into_iter().next().expect("one argument");
                return ExprKind::Func(f, Box::new(arg));
            }
            let text = format!("{func}({})", join(&args));
            cx.error_spanned_by(
                c,
                format!("`{func}` takes one argument, like `{func}(theta)`: found `{text}`"),
            );
            return ExprKind::Invalid(text, args);
        }
    }
    let text = format!("{func}({})", join(&args));
    let name = name.unwrap_or_default();
    let message = if TRIGONOMETRIC.contains(&name.as_str()) {
        trigonometric_message(&text)
    } else if TRANSFORMS.iter().any(|t| t.keyword.0 == name) {
        format!("`{text}` is a transform: write it in `frame = [...]`, not inside an expression")
    } else if name == DIAG.0 {
        "`diag(...)` is only allowed as `inertia = diag(i_xx, i_yy, i_zz)`".to_owned()
    } else {
        format!("function calls are not supported: add a parameter field for `{text}` and use it instead")
    };
    cx.error_spanned_by(c, message);
    ExprKind::Invalid(text, args)
}

fn trigonometric_message(text: &str) -> String {
    format!(
        "trigonometric functions come from the frame: use `rot_x(...)`, `rot_y(...)` or \
         `rot_z(...)` in `frame = [...]` instead of `{text}`"
    )
}

/// The value of an integer literal, possibly negated or parenthesized.
fn integer_literal(e: &syn::Expr) -> Option<i128> {
    match e {
        syn::Expr::Lit(syn::ExprLit { lit: Lit::Int(i), .. }) => i.base10_parse().ok(),
        syn::Expr::Unary(syn::ExprUnary { op: UnOp::Neg(_), expr, .. }) => {
            integer_literal(expr)?.checked_neg()
        }
        syn::Expr::Paren(p) => integer_literal(&p.expr),
        syn::Expr::Group(g) => integer_literal(&g.expr),
        _ => None,
    }
}

/// The value of an integer or integer-valued float literal (`2`, `2.0`), for `powf(2.0)`.
fn integer_valued_literal(e: &syn::Expr) -> Option<i128> {
    if let Some(n) = integer_literal(e) {
        return Some(n);
    }
    match e {
        syn::Expr::Lit(syn::ExprLit { lit: Lit::Float(f), .. }) => {
            let r = Rational::parse_decimal(f.base10_digits())?;
            r.is_integer().then(|| r.numer())
        }
        syn::Expr::Unary(syn::ExprUnary { op: UnOp::Neg(_), expr, .. }) => {
            integer_valued_literal(expr)?.checked_neg()
        }
        _ => None,
    }
}

fn join(args: &[Expr]) -> String {
    args.iter().map(ToString::to_string).collect::<Vec<_>>().join(", ")
}

/// `a::b::c`, printed the same inside and outside the compiler.
pub fn path_text(path: &syn::Path) -> String {
    let segments: Vec<String> = path.segments.iter().map(|s| s.ident.to_string()).collect();
    let prefix = if path.leading_colon.is_some() { "::" } else { "" };
    format!("{prefix}{}", segments.join("::"))
}

/// `[x, y, z]` after `key =`; `example` is shown when the shape is wrong.
pub fn parse_vector3(
    cx: &Ctxt,
    key: &Ident,
    value: &syn::Expr,
    example: &str,
) -> Option<[Expr; 3]> {
    let syn::Expr::Array(array) = value else {
        cx.error_spanned_by(
            value,
            format!("expected `{key} = {example}`, three entries in brackets"),
        );
        return None;
    };
    let entries: Vec<Expr> = array.elems.iter().map(|e| parse_expr(cx, e)).collect();
    let found = entries.len();
    let entries: Result<[Expr; 3], _> = entries.try_into();
    if entries.is_err() {
        cx.error_spanned_by(
            value,
            format!("`{key}` needs 3 entries, like `{key} = {example}`, found {found}"),
        );
    }
    entries.ok()
}

/// `[[..], [..], ..]`, `N` rows of `N` entries, after `key =`.
pub fn parse_matrix<const N: usize>(
    cx: &Ctxt,
    key: &Ident,
    value: &syn::Expr,
) -> Option<MatrixDecl<N>> {
    let shape = format!("{N} rows of {N} entries, like `[[a, b, ..], [c, d, ..], ..]`");
    let syn::Expr::Array(array) = value else {
        cx.error_spanned_by(value, format!("expected `{key} = [...]` with {shape}"));
        return None;
    };
    if array.elems.len() != N {
        cx.error_spanned_by(
            value,
            format!("`{key}` needs {shape}, found {} rows", array.elems.len()),
        );
        return None;
    }
    let mut rows = Vec::with_capacity(N);
    for (i, row) in array.elems.iter().enumerate() {
        let syn::Expr::Array(row_array) = row else {
            cx.error_spanned_by(
                row,
                format!("row {} of `{key}` must be a list of {N} entries in brackets", i + 1),
            );
            rows.push(None);
            continue;
        };
        let entries: Vec<Expr> = row_array.elems.iter().map(|e| parse_expr(cx, e)).collect();
        let found = entries.len();
        let entries: Result<[Expr; N], _> = entries.try_into();
        if entries.is_err() {
            cx.error_spanned_by(
                row,
                format!("row {} of `{key}` needs {N} entries, found {found}", i + 1),
            );
        }
        rows.push(entries.ok());
    }
    let rows: Option<Vec<[Expr; N]>> = rows.into_iter().collect();
    let entries: [[Expr; N]; N] = rows?.try_into().ok()?;
    Some(MatrixDecl { entries, span: SpanRange::of(value) })
}
