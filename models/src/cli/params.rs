//! Reading what the user types: numbers, lists, `name=value` assignments, parameter files, and
//! the "did you mean" of unknown names; applying parameters to a model and checking that they
//! describe a physical body.

use std::path::Path;

use wip_runtime::nalgebra::Matrix4;
use wip_runtime::{check_pseudo_inertia, Model, Parameters};

use super::error::CliError;

/// A finite number. `what` names the option in the message.
pub fn parse_number(what: &str, text: &str) -> Result<f64, String> {
    let value: f64 = text
        .trim()
        .parse()
        .map_err(|_| format!("{what}: `{text}` is not a number (write e.g. `0.5` or `1e-3`)"))?;
    if !value.is_finite() {
        return Err(format!("{what}: `{text}` is not finite (NaN and infinities are not allowed)"));
    }
    Ok(value)
}

/// A comma-separated list of finite numbers, `0.1,-0.2,3`.
pub fn parse_list(what: &str, text: &str) -> Result<Vec<f64>, String> {
    if text.trim().is_empty() {
        return Err(format!("{what}: empty list (write e.g. `0,0.1`)"));
    }
    text.split(',').map(|item| parse_number(what, item)).collect()
}

/// `name=value` with a finite value.
pub fn parse_assignment(text: &str) -> Result<(String, f64), String> {
    let Some((name, value)) = text.split_once('=') else {
        return Err(format!("`{text}` is not `name=value` (write e.g. `--param m=5`)"));
    };
    let name = name.trim();
    if name.is_empty() {
        return Err(format!("`{text}` has no parameter name before `=`"));
    }
    Ok((name.to_string(), parse_number(&format!("parameter `{name}`"), value)?))
}

/// Levenshtein distance between `a` and `b`, by characters.
// pub for the tests in models/tests/suite/cli_params.rs
#[doc(hidden)]
pub fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let above = row[j + 1];
            row[j + 1] = (above + 1).min(row[j] + 1).min(diagonal + usize::from(ca != cb));
            diagonal = above;
        }
    }
    row[b.len()]
}

/// The candidate closest to `word`, if it is close enough to be a likely typo: at most a third
/// of the longer word's characters edited (at least one), ignoring case, `-` and `_`.
pub fn did_you_mean<'a>(
    word: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<&'a str> {
    let key = normalize(word);
    candidates
        .into_iter()
        .map(|c| (edit_distance(&key, &normalize(c)), c))
        .filter(|&(d, c)| d <= (key.chars().count().max(c.chars().count()) / 3).max(1))
        .min_by_key(|&(d, _)| d)
        .map(|(_, c)| c)
}

/// Lowercase without `-` and `_`, so `PlanarWip`, `planar_wip` and `planar-wip` are one name.
pub fn normalize(name: &str) -> String {
    name.chars().filter(|c| *c != '-' && *c != '_').flat_map(char::to_lowercase).collect()
}

/// `; did you mean `x`?`, or nothing.
pub fn suggestion<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> String {
    did_you_mean(word, candidates).map_or(String::new(), |c| format!("; did you mean `{c}`?"))
}

/// Where a parameter value came from, for messages.
#[derive(Clone, Debug, PartialEq)]
pub struct Assignment {
    /// The parameter's name as written.
    pub name: String,
    /// Its value.
    pub value: f64,
    /// `--param` or the file's path.
    pub origin: String,
}

/// The largest parameter file read, bytes: a model has tens of parameters, a file of a megabyte
/// is not one of them (and `/dev/zero` never ends).
pub const MAX_PARAMETER_FILE: u64 = 1 << 20;

/// Reads at most [`MAX_PARAMETER_FILE`] bytes of `path` as UTF-8; a longer file is an error.
fn read_bounded(path: &Path) -> std::io::Result<String> {
    use std::io::Read as _;
    let mut text = String::new();
    std::fs::File::open(path)?.take(MAX_PARAMETER_FILE + 1).read_to_string(&mut text)?;
    if text.len() as u64 > MAX_PARAMETER_FILE {
        return Err(std::io::Error::other(format!(
            "longer than {MAX_PARAMETER_FILE} bytes; a parameter file holds `name = number` lines"
        )));
    }
    Ok(text)
}

/// Reads a parameter file: a TOML table or a JSON object of `name = number` (by extension,
/// `.toml` or `.json`).
///
/// # Errors
/// [`CliError::Input`] if the file cannot be read, is not valid TOML or JSON, is not a flat
/// table, or holds a value that is not a finite number.
pub fn read_parameter_file(path: &Path) -> Result<Vec<Assignment>, CliError> {
    let shown = path.display();
    let extension = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let text = read_bounded(path)
        .map_err(|e| CliError::input(format!("cannot read parameter file `{shown}`: {e}")))?;
    let origin = shown.to_string();
    let entries: Vec<(String, Result<f64, &'static str>)> = match extension.as_deref() {
        Some("toml") => {
            let table: toml::Table = text.parse().map_err(|e: toml::de::Error| {
                CliError::input(format!(
                    "parameter file `{shown}` is not valid TOML: {}",
                    e.to_string().trim_end()
                ))
            })?;
            table
                .into_iter()
                .map(|(name, value)| {
                    let number = match value {
                        toml::Value::Float(x) => Ok(x),
                        toml::Value::Integer(i) => Ok(i as f64),
                        toml::Value::String(_) => Err("a string"),
                        toml::Value::Boolean(_) => Err("a boolean"),
                        toml::Value::Datetime(_) => Err("a date"),
                        toml::Value::Array(_) => Err("an array"),
                        toml::Value::Table(_) => Err("a table"),
                    };
                    (name, number)
                })
                .collect()
        }
        Some("json") => {
            let value: serde_json::Value = serde_json::from_str(&text).map_err(|e| {
                CliError::input(format!("parameter file `{shown}` is not valid JSON: {e}"))
            })?;
            let serde_json::Value::Object(object) = value else {
                return Err(CliError::input(format!(
                    "parameter file `{shown}` must hold one JSON object of \"name\": number"
                )));
            };
            object
                .into_iter()
                .map(|(name, value)| {
                    let number = match value {
                        serde_json::Value::Number(n) => n.as_f64().ok_or("not an f64"),
                        serde_json::Value::String(_) => Err("a string"),
                        serde_json::Value::Bool(_) => Err("a boolean"),
                        serde_json::Value::Null => Err("null"),
                        serde_json::Value::Array(_) => Err("an array"),
                        serde_json::Value::Object(_) => Err("an object"),
                    };
                    (name, number)
                })
                .collect()
        }
        _ => {
            return Err(CliError::input(format!(
                "parameter file `{shown}` must end in `.toml` or `.json`"
            )))
        }
    };
    entries
        .into_iter()
        .map(|(name, number)| match number {
            Ok(value) if value.is_finite() => {
                Ok(Assignment { name, value, origin: origin.clone() })
            }
            Ok(_) => Err(CliError::input(format!(
                "parameter `{name}` in `{shown}` is not finite (NaN and infinities are not allowed)"
            ))),
            Err(found) => Err(CliError::input(format!(
                "parameter `{name}` in `{shown}` must be a number, found {found}"
            ))),
        })
        .collect()
}

/// Sets each assignment on `model`, in order.
///
/// # Errors
/// [`CliError::Input`] naming an unknown parameter, with the closest known name.
pub fn apply<M: Parameters>(
    model: &mut M,
    model_name: &str,
    assignments: &[Assignment],
) -> Result<(), CliError> {
    for a in assignments {
        if !model.set_parameter_by_name(&a.name, a.value) {
            return Err(CliError::input(format!(
                "unknown parameter `{}` ({}) for {model_name}{} (its parameters: {})",
                a.name,
                a.origin,
                suggestion(&a.name, M::PARAMETERS.iter().copied()),
                M::PARAMETERS.join(", ")
            )));
        }
    }
    Ok(())
}

/// Checks that `model`'s parameters describe physical bodies, with each rule's reason:
///
/// - every parameter in `positive` (a wheel radius `r`, a track `d`: the dynamics divide by them)
///   is positive;
/// - every link that has a positive mass with the model's default parameters still has one: a
///   zero mass there leaves a body without inertia, a negative one is not a body;
/// - every link's pseudo-inertia passes [`check_pseudo_inertia`] (finite, symmetric, `m ≥ 0`,
///   triangle inequalities), except a link that already fails with the default parameters: such
///   a link is non-physical by the model's design (the PUMA 560's link 1 carries only the one
///   moment its source identifies) and the model's own documentation says so.
///
/// # Errors
/// [`CliError::Input`] naming the rule, the link and the parameters set.
pub fn check_parameters<M, const N: usize>(
    model: &M,
    model_name: &str,
    positive: &[&str],
    assignments: &[Assignment],
) -> Result<(), CliError>
where
    M: Model<N> + Parameters + Default,
{
    let set = set_text(assignments);
    let non_physical = |what: String| {
        Err(CliError::input(format!("non-physical parameters for {model_name}: {what}{set}")))
    };
    for name in positive {
        if let Some(i) = M::PARAMETERS.iter().position(|p| p == name) {
            let value = model.parameter(i);
            if value.is_nan() || value <= 0.0 {
                let role = match *name {
                    "r" => "wheel radius",
                    "d" => "track",
                    _ => "parameter",
                };
                return non_physical(format!("{role} `{name}` must be positive, got {value}"));
            }
        }
    }
    let default = M::default();
    let mut mine = vec![Matrix4::<f64>::zeros(); M::LINKS.len()];
    let mut reference = mine.clone();
    model.pseudo_inertias(&mut mine);
    default.pseudo_inertias(&mut reference);
    for ((link, j), j_default) in M::LINKS.iter().zip(&mine).zip(&reference) {
        let mass = j[(3, 3)];
        if j_default[(3, 3)] > 0.0 && (mass.is_nan() || mass <= 0.0) {
            return non_physical(format!(
                "link `{}` has mass {mass} kg; it must be positive",
                link.name
            ));
        }
        if check_pseudo_inertia(link.name, j_default).is_err() {
            continue;
        }
        if let Err(error) = check_pseudo_inertia(link.name, j) {
            return non_physical(error.to_string());
        }
    }
    Ok(())
}

/// Checks the ranges of the parameters (name and value, finite: the readers refuse NaN) that
/// share one meaning across the
/// models, wherever a model has them, with each rule's reason:
///
/// - `g` (m/s², gravity along −z of the model's world frame) is not negative: a negative `g` turns
///   the world upside down, which the model's frame fixes. For a balancing model (`balancing`) it
///   is positive: without gravity upright is no unstable equilibrium, there is nothing to
///   balance, and the LQR design has no solution;
/// - `l` (m, pivot or axle to the body's centre of mass) is positive: at or below the axle the
///   body is not an inverted pendulum (`l = 0` leaves the tilt without a gravity torque);
/// - `beta` (rad, a slope) is strictly between −90° and 90°: steeper is no slope to drive on.
///
/// # Errors
/// [`CliError::Input`] naming the rule, the value and the parameters set.
pub fn check_ranges(
    parameters: &[(&str, f64)],
    model_name: &str,
    balancing: bool,
    assignments: &[Assignment],
) -> Result<(), CliError> {
    let value = |name: &str| parameters.iter().find(|(p, _)| *p == name).map(|&(_, x)| x);
    let mut problem = None;
    if let Some(g) = value("g") {
        if balancing && g <= 0.0 {
            problem = Some(format!(
                "gravity `g` must be positive for a balancing model, got {g} m/s² (without \
                 gravity there is nothing to balance)"
            ));
        } else if g < 0.0 {
            problem = Some(format!(
                "gravity `g` must not be negative, got {g} m/s² (it acts along −z of the model's \
                 frame)"
            ));
        }
    }
    if let Some(l) = value("l").filter(|l| *l <= 0.0) {
        problem.get_or_insert(format!(
            "`l`, the distance from the pivot to the centre of mass, must be positive, got {l} m"
        ));
    }
    if let Some(beta) = value("beta").filter(|b| b.abs() >= std::f64::consts::FRAC_PI_2) {
        problem.get_or_insert(format!(
            "slope `beta` must be between -90° and 90° (±1.5708 rad), got {beta} rad ({:.1}°)",
            beta.to_degrees()
        ));
    }
    match problem {
        None => Ok(()),
        Some(what) => Err(CliError::input(format!(
            "non-physical parameters for {model_name}: {what}{}",
            set_text(assignments)
        ))),
    }
}

/// ` (parameters set: m = 2)` or ` (default parameters)`, for messages.
fn set_text(assignments: &[Assignment]) -> String {
    if assignments.is_empty() {
        String::from(" (default parameters)")
    } else {
        let list: Vec<String> =
            assignments.iter().map(|a| format!("{} = {}", a.name, a.value)).collect();
        format!(" (parameters set: {})", list.join(", "))
    }
}
