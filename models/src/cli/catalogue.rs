//! `wip params`: every parameter of a model with its default, unit and meaning, as a table or as
//! a TOML file that `wip simulate --params` reads back.
//!
//! The unit and the meaning come from the doc comment of the model struct's field (`/// Wheel
//! radius r (m).` above `pub r: f64,`), read from the model's source file at compile time, so the
//! listing cannot drift from the documentation.

use std::fmt::Write as _;

use wip_runtime::Parameters;

/// One parameter of a model.
#[derive(Clone, Debug, PartialEq)]
pub struct ParameterDoc {
    /// Its name, as `--param NAME=VALUE` takes it.
    pub name: &'static str,
    /// Its value in the model's `Default`.
    pub default: f64,
    /// Its unit, e.g. `kg·m²`; empty if the doc comment states none.
    pub unit: String,
    /// What it is, from the doc comment without the unit.
    pub meaning: String,
}

/// The source file of the model type called `type_name`.
fn source(type_name: &str) -> &'static str {
    match type_name {
        "Pendulum" => include_str!("../pendulum.rs"),
        "PlanarWip" => include_str!("../planar_wip.rs"),
        "CartPole" => include_str!("../cart_pole.rs"),
        "TwoLinkArm" => include_str!("../two_link_arm.rs"),
        "ThreeLinkArm" => include_str!("../three_link_arm.rs"),
        "SpatialChain6" => include_str!("../spatial_chain.rs"),
        "Puma560" => include_str!("../puma560.rs"),
        "MobilePlatform" => include_str!("../mobile_platform.rs"),
        "InclineWip" => include_str!("../incline_wip.rs"),
        "DoublePendulumWip" => include_str!("../double_pendulum_wip.rs"),
        "TelescopingWip" => include_str!("../telescoping_wip.rs"),
        "AsymmetricWip" => include_str!("../asymmetric_wip.rs"),
        "MobileManipulator" => include_str!("../mobile_manipulator.rs"),
        "FullWip" => include_str!("../full_wip.rs"),
        "Upkie" => include_str!("../upkie.rs"),
        "Ascento" => include_str!("../ascento.rs"),
        _ => "",
    }
}

/// The doc comment of each `pub NAME: f64` field of `pub struct TYPE_NAME`, by name.
fn field_docs(type_name: &str) -> Vec<(String, String)> {
    let text = source(type_name);
    let header = format!("pub struct {type_name} {{");
    let Some(start) = text.find(&header) else { return Vec::new() };
    let mut docs = Vec::new();
    let mut doc = String::new();
    for line in text[start + header.len()..].lines().map(str::trim) {
        if line.starts_with('}') {
            break;
        }
        if let Some(d) = line.strip_prefix("///") {
            if !doc.is_empty() {
                doc.push(' ');
            }
            doc.push_str(d.trim());
        } else if let Some(field) = line.strip_prefix("pub ") {
            if let Some((name, _)) = field.split_once(':') {
                docs.push((name.trim().to_string(), std::mem::take(&mut doc)));
            }
        }
    }
    docs
}

/// Splits `Wheel radius r (m).` into `("m", "Wheel radius r")`: the unit is the last
/// parenthesised group.
// pub for the tests in models/tests/suite/cli_catalogue.rs
#[doc(hidden)]
pub fn unit_and_meaning(doc: &str) -> (String, String) {
    let doc = doc.trim().trim_end_matches('.');
    match (doc.rfind('('), doc.rfind(')')) {
        (Some(open), Some(close)) if open < close => {
            let unit = doc[open + 1..close].to_string();
            let meaning = format!("{}{}", doc[..open].trim_end(), &doc[close + 1..]);
            (unit, meaning.trim().to_string())
        }
        _ => (String::new(), doc.to_string()),
    }
}

/// Every parameter of `M` (Rust type `type_name`), in declaration order.
pub fn parameters<M: Parameters + Default>(type_name: &str) -> Vec<ParameterDoc> {
    let model = M::default();
    let docs = field_docs(type_name);
    M::PARAMETERS
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let doc = docs.iter().find(|(n, _)| n == name).map_or("", |(_, d)| d.as_str());
            let (unit, meaning) = unit_and_meaning(doc);
            ParameterDoc { name, default: model.parameter(i), unit, meaning }
        })
        .collect()
}

/// The parameters as an aligned table: name, default, unit, meaning.
pub fn table(model: &str, type_name: &str, parameters: &[ParameterDoc]) -> String {
    let width = |f: &dyn Fn(&ParameterDoc) -> usize, title: &str| {
        parameters.iter().map(f).max().unwrap_or(0).max(title.chars().count())
    };
    let values: Vec<String> = parameters.iter().map(|p| format!("{}", p.default)).collect();
    let (wn, wu) = (width(&|p| p.name.len(), "name"), width(&|p| p.unit.chars().count(), "unit"));
    let wd = values.iter().map(String::len).max().unwrap_or(0).max("default".len());
    let mut out = format!(
        "{model} ({type_name}): {} parameters (set with --param NAME=VALUE or --params FILE)\n\n",
        parameters.len()
    );
    let _ = writeln!(out, "{:<wn$}  {:>wd$}  {:<wu$}  meaning", "name", "default", "unit");
    for (p, value) in parameters.iter().zip(&values) {
        let pad = wu - p.unit.chars().count();
        let _ = writeln!(
            out,
            "{:<wn$}  {value:>wd$}  {}{}  {}",
            p.name,
            p.unit,
            " ".repeat(pad),
            p.meaning
        );
    }
    out
}

/// The parameters as a TOML file of `name = value`, each under a comment with its meaning and
/// unit, which `wip simulate --params FILE.toml` reads back.
pub fn toml(model: &str, type_name: &str, parameters: &[ParameterDoc]) -> String {
    let mut out = format!(
        "# Parameters of {model} ({type_name}), the defaults. Edit, then run\n\
         # wip simulate --model {model} --params FILE.toml\n"
    );
    for p in parameters {
        let unit = if p.unit.is_empty() { String::new() } else { format!(" ({})", p.unit) };
        let _ = write!(out, "\n# {}{unit}\n{} = {:?}\n", p.meaning, p.name, p.default);
    }
    out
}
