//! The `wip` command: the demo, `list`, `simulate`, `equations`, `check`, `verify` and
//! `identify`.
//!
//! Exit status: 0 on success, 1 when a run ends early (the robot falls, the state diverges, the
//! integrator fails), an output cannot be written or a model `check` derives has errors, 2 for
//! bad input (unknown names, malformed files, non-physical parameters, states of the wrong
//! length, non-finite numbers, a file that is neither a URDF nor a Rust source).

pub mod agreement;
pub mod catalogue;
pub mod demo;
pub mod error;
pub mod identify;
pub mod inspect;
pub mod latex;
pub mod legged;
pub mod output;
pub mod params;
pub mod plot;
pub mod progress;
pub mod registry;
pub mod scenario;

use std::ffi::OsString;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, CommandFactory, FromArgMatches, Parser, Subcommand};
use wip_runtime::simulate::Termination;

use self::agreement::AGREEMENT_TOLERANCE;
use self::error::CliError;
use self::output::{remove_temporary_files_on_signal, Output};
use self::params::{parse_assignment, parse_list, parse_number, read_parameter_file, Assignment};
use self::registry::{find, Entry, Report, Request, MODELS};
use self::scenario::{ControllerKind, IntegratorKind, Push, Settings, MAX_SAMPLES, MAX_STEPS};

/// Closed-form multibody dynamics of wheeled inverted pendulums and their relatives: simulate,
/// print the derived equations, verify them, identify their parameters; derive a URDF's.
///
/// Without a subcommand, runs the demo: the full WIP balancing from a 10° tilt under LQR, an
/// unforced energy and constraint check, and the verification status.
#[derive(Debug, Parser)]
#[command(
    name = "wip",
    version,
    after_help = "Exit status: 0 success, 1 the run ended early \
    (fell, diverged, failed), an output could not be written or (`check`) a model does not \
    derive, 2 bad input."
)]
pub struct Cli {
    /// What to do (default: the demo).
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// The demo (what `wip` without arguments runs).
    Demo,
    /// Every model, one line each: name, coordinates / degrees of freedom, description, inputs.
    List,
    /// Simulate a model and print a summary; write the run as CSV and SVG on request.
    Simulate(Box<SimulateArgs>),
    /// Print a model's derived equations (M, C q̇, G, P; constraint classification if any), or a
    /// URDF file's, derived now (`--urdf FILE`).
    Equations(EquationsArgs),
    /// Whether a URDF file or a Rust source derives, and what its generated code costs.
    ///
    /// Derives at run time, as `#[derive(Model)]` would: for each model, every error with its
    /// file:line:column (exit status 1), or the time the expansion takes, the size of the
    /// generated tokens and, per generated function, the form chosen, the program's length and
    /// its operations per call. Prints only; writes nothing.
    Check(CheckArgs),
    /// Every parameter of a model with its default, unit and meaning; `--toml` writes them as a
    /// file that `simulate --params` reads back.
    Params(ParamsArgs),
    /// The chapter verification report, then every model's generated dynamics against the
    /// numerical reference (CRBA for M, RNEA for C q̇ + G).
    Verify(VerifyArgs),
    /// Identify the planar WIP's base parameters by least squares from a simulated, noisy
    /// experiment (LQR balancing plus a multisine torque), and compare them with the truth.
    Identify(IdentifyArgs),
}

/// `wip simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// The model (`wip list`).
    #[arg(long, short, value_name = "NAME", value_parser = find)]
    pub model: &'static Entry,
    /// Set a parameter (repeatable; applied after --params).
    #[arg(long = "param", value_name = "NAME=VALUE", value_parser = parse_assignment)]
    pub param: Vec<(String, f64)>,
    /// Read parameters from a file: a TOML table or JSON object of name = number.
    #[arg(long = "params", value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// Initial configuration q, one value per coordinate (rad or m).
    #[arg(long, value_name = "A,B,..", allow_hyphen_values = true, value_parser = numbers("--q0"))]
    pub q0: Option<Numbers>,
    /// Initial velocities ν, one per velocity (the independent ones for constrained models).
    #[arg(long, value_name = "A,B,..", allow_hyphen_values = true, value_parser = numbers("--v0"))]
    pub v0: Option<Numbers>,
    /// Feedback: lqr, pd or none (default: lqr for the balancing models, none for the others).
    #[arg(long, value_name = "KIND", value_parser = controller)]
    pub controller: Option<ControllerKind>,
    /// Final time, s.
    #[arg(long, value_name = "T", default_value = "5", value_parser = positive("--duration"), allow_hyphen_values = true)]
    pub duration: f64,
    /// Integrator: dopri (adaptive), rk4 or midpoint (fixed step; midpoint only for
    /// unconstrained models).
    #[arg(long, value_name = "KIND", default_value = "dopri", value_parser = integrator)]
    pub integrator: IntegratorKind,
    /// Fixed step of rk4 and midpoint, s (default 1e-3).
    #[arg(long, value_name = "H", value_parser = positive("--step"), allow_hyphen_values = true)]
    pub step: Option<f64>,
    /// Relative tolerance of dopri (default 1e-9).
    #[arg(long, value_name = "X", value_parser = number("--rtol"), allow_hyphen_values = true)]
    pub rtol: Option<f64>,
    /// Absolute tolerance of dopri (default 1e-9).
    #[arg(long, value_name = "Y", value_parser = number("--atol"), allow_hyphen_values = true)]
    pub atol: Option<f64>,
    /// Limit on each controlled input (N·m or N; default per model, see `wip list`).
    #[arg(long, value_name = "X", value_parser = positive("--torque-limit"), allow_hyphen_values = true)]
    pub torque_limit: Option<f64>,
    /// A push on [START, START + DURATION) s of VALUE: a force on the wheels or cart (N), a
    /// torque on the first joint (N·m) for the arms and the pendulum.
    #[arg(long, value_name = "START,DURATION,VALUE", allow_hyphen_values = true, value_parser = push)]
    pub push: Option<Push>,
    /// The body height a wheel-legged robot balances at, m: the hip axis above the ground
    /// (`upkie`: default 0.30, from 0.196 to 0.359; `ascento`: default 0.46, from 0.43 to 0.50,
    /// with the default links).
    #[arg(long, value_name = "H", value_parser = positive("--height"), allow_hyphen_values = true)]
    pub height: Option<f64>,
    /// Record a sample every DT seconds.
    #[arg(long, value_name = "DT", default_value = "0.01", value_parser = positive("--record-every"), allow_hyphen_values = true)]
    pub record_every: f64,
    /// Write the run as CSV: t, q…, ν…, u…, energy (and the constraint residual).
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Plot the run, as SVG or PNG by the file's extension: one quantity per panel with its
    /// unit (angles, positions, velocities, input torques and forces, the disturbance).
    #[arg(long, value_name = "FILE.svg|FILE.png")]
    pub plot: Option<PathBuf>,
}

/// `wip equations`.
#[derive(Debug, Args)]
pub struct EquationsArgs {
    /// The model (default: full-wip).
    #[arg(long, short, value_name = "NAME", value_parser = find, conflicts_with = "urdf")]
    pub model: Option<&'static Entry>,
    /// A URDF file instead of a model: its equations derived now by the derive's engine, as
    /// `#[model(urdf = "FILE")]` would derive them, with each generated function's form and
    /// operations per call (`wip check FILE` adds program lengths, code size and time).
    #[arg(long, value_name = "FILE")]
    pub urdf: Option<PathBuf>,
    /// The URDF's base and gravity.
    #[command(flatten)]
    pub options: inspect::UrdfOptions,
    /// LaTeX instead of plain text: a fragment to `\input` into a document that loads amsmath.
    #[arg(long, conflicts_with = "latex_document")]
    pub latex: bool,
    /// LaTeX as a standalone document that pdflatex compiles.
    #[arg(long)]
    pub latex_document: bool,
}

/// `wip check`.
#[derive(Debug, Args)]
#[command(after_help = "Exit status: 0 every model derives, 1 one does not (its errors on \
    standard error), 2 bad input (no such file, neither a URDF nor a Rust source, bad option).")]
pub struct CheckArgs {
    /// A URDF file, or a Rust source file (`*.rs`) with `#[derive(Model)]` structs at its top
    /// level.
    #[arg(value_name = "FILE")]
    pub file: PathBuf,
    /// The URDF's base and gravity.
    #[command(flatten)]
    pub options: inspect::UrdfOptions,
}

/// `wip params`.
#[derive(Debug, Args)]
pub struct ParamsArgs {
    /// The model (`wip list`).
    #[arg(long, short, value_name = "NAME", value_parser = find)]
    pub model: &'static Entry,
    /// A TOML file of `name = default`, each under its meaning and unit, instead of the table.
    #[arg(long)]
    pub toml: bool,
}

/// `wip verify`.
#[derive(Debug, Args)]
pub struct VerifyArgs {
    /// Random states per model for the reference comparison.
    #[arg(long, value_name = "N", default_value = "50")]
    pub samples: usize,
    /// The chapter report alone, as Markdown: one table per section.
    #[arg(long, conflicts_with = "json")]
    pub markdown: bool,
    /// The chapter report alone, as JSON: `{"rows": [...], "counts": {...}}`.
    #[arg(long)]
    pub json: bool,
    /// One section of the chapter report only (`3.2`, `3.3.1`, `3.3.2–3.3.4`, `3.3.5`, `3.3.6`,
    /// `3.4`, or `assumptions`: the chapter's assumptions as model variants).
    #[arg(long, value_name = "SECTION")]
    pub section: Option<String>,
}

/// `wip identify`.
#[derive(Debug, Args)]
pub struct IdentifyArgs {
    /// Length of the experiment, s.
    #[arg(long, value_name = "T", default_value = "10", value_parser = positive("--duration"), allow_hyphen_values = true)]
    pub duration: f64,
    /// Number of samples (q, q̇, q̈, u), evenly spaced over the run; two equations each
    /// (6 to 1000000).
    #[arg(long, value_name = "K", default_value = "1000", value_parser = sample_count, allow_hyphen_values = true)]
    pub samples: usize,
    /// Standard deviation of the noise on the measured wheel torque u, N·m.
    #[arg(long, value_name = "SIGMA", default_value = "0.02", value_parser = non_negative("--noise"), allow_hyphen_values = true)]
    pub noise: f64,
    /// Standard deviation of the noise on each measured acceleration (ẍ in m/s², α̈ in rad/s²).
    #[arg(long, value_name = "SIGMA", default_value = "0.01", value_parser = non_negative("--acceleration-noise"), allow_hyphen_values = true)]
    pub acceleration_noise: f64,
    /// RMS of the multisine added to the balancing torque, N·m.
    #[arg(long, value_name = "RMS", default_value = "1", value_parser = non_negative("--excitation"), allow_hyphen_values = true)]
    pub excitation: f64,
    /// Seed of the measurement noise.
    #[arg(long, value_name = "N", default_value = "1", allow_hyphen_values = true)]
    pub seed: u64,
}

/// A comma-separated list of numbers, as one option value.
#[derive(Clone, Debug, PartialEq)]
pub struct Numbers(pub Vec<f64>);

fn numbers(
    option: &'static str,
) -> impl Fn(&str) -> Result<Numbers, String> + Clone + Send + Sync + 'static {
    move |text| parse_list(option, text).map(Numbers)
}

fn number(
    option: &'static str,
) -> impl Fn(&str) -> Result<f64, String> + Clone + Send + Sync + 'static {
    move |text| parse_number(option, text)
}

fn positive(
    option: &'static str,
) -> impl Fn(&str) -> Result<f64, String> + Clone + Send + Sync + 'static {
    move |text| {
        let x = parse_number(option, text)?;
        if x > 0.0 {
            Ok(x)
        } else {
            Err(format!("{option}: must be positive, got {x}"))
        }
    }
}

fn non_negative(
    option: &'static str,
) -> impl Fn(&str) -> Result<f64, String> + Clone + Send + Sync + 'static {
    move |text| {
        let x = parse_number(option, text)?;
        if x >= 0.0 {
            Ok(x)
        } else {
            Err(format!("{option}: must be at least 0, got {x}"))
        }
    }
}

fn sample_count(text: &str) -> Result<usize, String> {
    let (least, most) = (crate::identify::BASE_PARAMETERS, crate::identify::MAX_SAMPLES);
    match text.trim().parse::<usize>() {
        Ok(k) if (least..=most).contains(&k) => Ok(k),
        _ => Err(format!(
            "--samples: `{text}` is not a whole number from {least} (one per base parameter) \
             to {most}"
        )),
    }
}

fn choice<T: Copy>(
    what: &str,
    text: &str,
    names: [&'static str; 3],
    values: [T; 3],
) -> Result<T, String> {
    let key = text.trim().to_lowercase();
    match names.iter().position(|n| *n == key) {
        Some(i) => Ok(values[i]),
        None => Err(format!(
            "unknown {what} `{text}`{} (expected {})",
            params::suggestion(text, names),
            names.join(", ")
        )),
    }
}

fn controller(text: &str) -> Result<ControllerKind, String> {
    let kinds = [ControllerKind::Lqr, ControllerKind::Pd, ControllerKind::None];
    choice("controller", text, ControllerKind::NAMES, kinds)
}

fn integrator(text: &str) -> Result<IntegratorKind, String> {
    let kinds = [IntegratorKind::Dopri, IntegratorKind::Rk4, IntegratorKind::Midpoint];
    choice("integrator", text, IntegratorKind::NAMES, kinds)
}

fn push(text: &str) -> Result<Push, String> {
    let values = parse_list("--push", text)?;
    let [start, duration, value] = values[..] else {
        return Err(format!(
            "--push takes START,DURATION,VALUE (three numbers), got {} value(s)",
            values.len()
        ));
    };
    if start < 0.0 || duration <= 0.0 {
        return Err(format!("--push {text}: need START ≥ 0 and DURATION > 0"));
    }
    Ok(Push { start, duration, value })
}

/// The width of the longest model name, for aligned columns.
fn name_width() -> usize {
    MODELS.iter().map(|e| e.name.len()).max().unwrap_or(0)
}

/// The models for `simulate --help`: each name with its one-line description.
fn models_help() -> String {
    let mut text = String::from("Models (`wip list`):\n");
    for e in MODELS {
        let _ = writeln!(text, "  {:<width$} {}", e.name, e.description, width = name_width());
    }
    text.push_str(
        "\nA run of a balancing model stops when its tilt, modulo 2π, leaves its envelope: ±90° \
         from upright (on incline-wip, where the body meets the slope). A wheeled model started \
         outside it is refused (exit status 2); the pendulum and the cart-pole released hanging \
         run unchecked. The summary says when and why a run stopped (fell over, diverged \
         numerically, step limit), the CSV and the plot hold what was computed up to there, and \
         the exit status is 1.\n\nOutputs: `-` is standard output; a regular file is replaced \
         atomically, a device or pipe written in place, a symbolic link followed; two outputs \
         that are one file, or an output that is the --params file, are refused.",
    );
    text
}

/// Runs the command on `args` (the first one is the program name) and returns its exit status.
pub fn main_with(args: impl IntoIterator<Item = impl Into<OsString> + Clone>) -> ExitCode {
    let command = Cli::command().mut_subcommand("simulate", |c| c.after_long_help(models_help()));
    let cli = match command.try_get_matches_from(args).and_then(|m| Cli::from_arg_matches(&m)) {
        Ok(cli) => cli,
        Err(e) => {
            // `--help` and `--version` are printed to standard output, usage errors to standard
            // error; either can fail (`wip --help > /dev/full`).
            if let Err(io) = e.print() {
                let to = if e.use_stderr() { "standard error" } else { "standard output" };
                note(&format!("error: cannot write {to}: {io}\n"));
                return ExitCode::from(error::EXIT_FAILED);
            }
            return ExitCode::from(e.exit_code().clamp(0, 255) as u8);
        }
    };
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            note(&format!("error: {e}\n"));
            e.exit_code()
        }
    }
}

/// Writes `text` to standard output.
///
/// # Errors
/// [`CliError::Failed`] with the OS error when it cannot be written: a full disk, or a reader
/// that has gone away (`wip list | head -1`), since output that was not delivered is not a
/// success.
fn emit(text: &str) -> Result<(), CliError> {
    output::write_stdout(text.as_bytes())
}

/// Writes `text` to standard error. Unlike `eprint!`, a standard error that cannot be written
/// (`2> /dev/full`) is no panic: there is nowhere left to report it, and the exit status still
/// tells.
fn note(text: &str) {
    let _ = std::io::stderr().lock().write_all(text.as_bytes());
}

/// Runs the command on the process's arguments.
pub fn main() -> ExitCode {
    main_with(std::env::args_os())
}

/// Runs a parsed command.
///
/// # Errors
/// Whatever the subcommand reports; a run that ends early is `Ok` with exit status 1 after its
/// summary and outputs.
pub fn run(cli: Cli) -> Result<ExitCode, CliError> {
    match cli.command.unwrap_or(Command::Demo) {
        Command::Demo => {
            emit(&demo::demo()?)?;
            Ok(ExitCode::SUCCESS)
        }
        Command::List => {
            emit(&list())?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Simulate(args) => simulate(&args),
        Command::Equations(args) => equations(&args),
        Command::Check(args) => check(&args),
        Command::Params(args) => {
            let e = args.model;
            let parameters = (e.parameter_docs)();
            let render = if args.toml { catalogue::toml } else { catalogue::table };
            emit(&render(e.name, e.type_name, &parameters))?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Verify(args) => verify(&args),
        Command::Identify(args) => {
            emit(&identify::run(&args)?)?;
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// `wip list`.
pub fn list() -> String {
    let width = name_width();
    let mut out = format!("{:<width$} {:<7} description\n", "model", "q / ν");
    for e in MODELS {
        let dims = format!("{} / {}", e.coordinates, e.velocities);
        let _ = writeln!(out, "{:<width$} {dims:<7} {}", e.name, e.description);
    }
    out
}

/// `wip equations`: a model's compiled equations, or a URDF's, derived now.
fn equations(args: &EquationsArgs) -> Result<ExitCode, CliError> {
    let text = if let Some(path) = &args.urdf {
        let source = inspect::read_urdf(path, &args.options)?;
        let latex = (args.latex || args.latex_document).then_some(args.latex_document);
        inspect::equations(&source, latex)?
    } else {
        args.options.refuse("--urdf FILE")?;
        let entry = match args.model {
            Some(entry) => entry,
            None => find("full-wip").map_err(CliError::Failed)?,
        };
        let (name, type_name) = (entry.name, entry.type_name);
        if args.latex {
            latex::fragment("--model", name, type_name, &(entry.equations)(true))
        } else if args.latex_document {
            latex::document("--model", name, type_name, &(entry.equations)(true))
        } else {
            format!("{name} ({type_name})\n\n{}", (entry.equations)(false))
        }
    };
    emit(&text)?;
    Ok(ExitCode::SUCCESS)
}

/// `wip check`: the report of every model that derives on standard output, then the errors of
/// those that do not (exit status 1).
fn check(args: &CheckArgs) -> Result<ExitCode, CliError> {
    let source = inspect::read_any(&args.file, &args.options)?;
    let (expansions, errors) = inspect::expand_all(&source);
    let reports: Vec<String> =
        expansions.iter().map(|e| inspect::report(&source.shown, e)).collect();
    emit(&reports.join("\n"))?;
    if errors.is_empty() {
        Ok(ExitCode::SUCCESS)
    } else {
        Err(CliError::failed(format!(
            "{}: {}",
            source.shown,
            errors.join(&format!("\n{}: ", source.shown))
        )))
    }
}

/// Most random states per model `wip verify` compares (about a minute on one core).
const MAX_VERIFY_SAMPLES: usize = 100_000;

/// `wip verify`: prints both reports; exit status 1 if anything disagrees. With `--markdown`,
/// `--json` or `--section`, the chapter report alone (of one section), exit status 1 if one of
/// its rows differs unexplained.
fn verify(args: &VerifyArgs) -> Result<ExitCode, CliError> {
    let samples = args.samples;
    if samples == 0 || samples > MAX_VERIFY_SAMPLES {
        return Err(CliError::input(format!(
            "--samples {samples}: give 1 to {MAX_VERIFY_SAMPLES} random states per model"
        )));
    }
    let sections = crate::verify::report::SECTIONS;
    if let Some(id) = &args.section {
        if !sections.iter().any(|(s, _)| s == id) {
            let valid: Vec<&str> = sections.iter().map(|(s, _)| *s).collect();
            return Err(CliError::input(format!(
                "--section {id}: no such section; give one of {}",
                valid.join(", ")
            )));
        }
    }
    let rows = crate::verify::chapter(40);
    if args.markdown || args.json || args.section.is_some() {
        let rows: Vec<crate::verify::Row> = match &args.section {
            Some(id) => crate::verify::section(&rows, id).into_iter().cloned().collect(),
            None => rows,
        };
        let text = if args.json {
            let json = serde_json::to_string_pretty(&crate::verify::chapter_json(&rows))
                .map_err(|e| CliError::failed(format!("cannot write the JSON report: {e}")))?;
            format!("{json}\n")
        } else if args.markdown {
            crate::verify::render_chapter_markdown(&rows)
        } else {
            crate::verify::render_chapter(&rows)
        };
        emit(&text)?;
        let unexplained = crate::verify::counts(&rows).unexplained;
        return Ok(if unexplained == 0 {
            ExitCode::SUCCESS
        } else {
            ExitCode::from(error::EXIT_FAILED)
        });
    }
    let mut out = crate::verify::render_chapter(&rows);
    out.push('\n');
    let lines = crate::verify::chapter_report(200);
    out.push_str(&crate::verify::render(&lines));
    let _ = writeln!(
        out,
        "\nGenerated dynamics against the numerical reference (CRBA for M, RNEA for C q̇ + G), \
         {samples} seeded states per model (q in [−π, π], q̇ in [−2, 2]); max relative error, \
         tolerance {AGREEMENT_TOLERANCE:e}\n"
    );
    // `q̇` has a combining dot, which `{:>10}` would count as a character: pad by hand.
    let _ = writeln!(
        out,
        "{:<width$} {:>9} {:>9}̇ + G {:>9}  verdict",
        "model",
        "M",
        "C q",
        "A S",
        width = name_width()
    );
    let mut all = true;
    for e in MODELS {
        let a = (e.agreement)(samples);
        all &= a.agrees();
        let null_space = a.null_space.map_or("-".to_string(), |x| format!("{x:.1e}"));
        let verdict = match &a.error {
            Some(error) => format!("cannot compare: {error}"),
            None if a.agrees() => "agrees".into(),
            None => "DISAGREES".into(),
        };
        let _ = writeln!(
            out,
            "{:<width$} {:>9.1e} {:>13.1e} {:>9}  {verdict}",
            e.name,
            a.mass_matrix,
            a.bias,
            null_space,
            width = name_width()
        );
    }
    let unexplained =
        lines.iter().filter(|l| l.verdict == crate::verify::Verdict::Unexplained).count()
            + crate::verify::counts(&rows).unexplained;
    let _ = writeln!(
        out,
        "\n{}",
        if all && unexplained == 0 {
            "every model agrees with the reference; every chapter difference is explained"
        } else {
            "FAILED: see the lines above"
        }
    );
    emit(&out)?;
    Ok(if all && unexplained == 0 { ExitCode::SUCCESS } else { ExitCode::from(error::EXIT_FAILED) })
}

/// `wip simulate`.
fn simulate(args: &SimulateArgs) -> Result<ExitCode, CliError> {
    // The name matters for a file (its viewer goes by it), not for `-`, a device or a pipe,
    // which get SVG.
    let png = match &args.plot {
        Some(path) => {
            let special =
                path.as_os_str() == "-" || std::fs::metadata(path).is_ok_and(|m| !m.is_file());
            let extension = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
            match extension.as_deref() {
                _ if special => false,
                Some("svg") => false,
                Some("png") => true,
                _ => {
                    return Err(CliError::input(format!(
                        "--plot {}: name the file `*.svg` or `*.png` (or `-` for SVG on \
                         standard output)",
                        path.display()
                    )))
                }
            }
        }
        None => false,
    };
    check_sizes(args)?;
    remove_temporary_files_on_signal()?;
    let csv = args.csv.as_deref().map(|p| Output::prepare("--csv", p)).transpose()?;
    let plot = args.plot.as_deref().map(|p| Output::prepare("--plot", p)).transpose()?;
    if let (Some(csv), Some(plot)) = (&csv, &plot) {
        csv.check_distinct(plot)?;
    }
    if let Some(input) = &args.params {
        for output in csv.iter().chain(&plot) {
            output.check_not_input("--params", input)?;
        }
    }
    // With an output on standard output, everything else goes to standard error.
    let to_stdout = csv.iter().chain(&plot).any(Output::is_stdout);
    let say = |text: &str| {
        if to_stdout {
            note(text);
            Ok(())
        } else {
            emit(text)
        }
    };
    let mut assignments: Vec<Assignment> = match &args.params {
        Some(path) => read_parameter_file(path)?,
        None => Vec::new(),
    };
    assignments.extend(args.param.iter().map(|(name, value)| Assignment {
        name: name.clone(),
        value: *value,
        origin: "--param".into(),
    }));
    let request = Request {
        assignments,
        q0: args.q0.clone().map(|n| n.0),
        v0: args.v0.clone().map(|n| n.0),
        settings: Settings {
            controller: args.controller,
            integrator: args.integrator,
            duration: args.duration,
            record_every: args.record_every,
            step: args.step,
            rtol: args.rtol,
            atol: args.atol,
            torque_limit: args.torque_limit,
            push: args.push,
            height: args.height,
            progress: true,
        },
    };
    let report = (args.model.simulate)(&request)?;
    for warning in &report.warnings {
        note(&format!("warning: {warning}\n"));
    }
    say(&summary(args.model, &report))?;
    let mut written = Vec::new();
    let partial = report.termination != Termination::Completed;
    let rows = report.trajectory.rows.len();
    let until = report.trajectory.rows.last().map_or(0.0, |r| r[0]);
    let shown = |output: &Output| {
        if output.is_stdout() {
            "standard output".to_string()
        } else {
            output.path().display().to_string()
        }
    };
    if let Some(output) = csv {
        let name = shown(&output);
        output.write(report.trajectory.to_csv(&csv_comments(args, &report)).as_bytes())?;
        written.push(format!("{name} ({rows} rows)"));
    }
    if let Some(output) = plot {
        let reason = match report.termination {
            Termination::Completed => None,
            Termination::Stopped { .. } if report.diverged => Some("diverged numerically"),
            Termination::Stopped { reason, .. } => Some(reason),
            Termination::Diverged { .. } => Some("diverged numerically"),
            Termination::StepLimit { .. } => Some("step limit"),
            Termination::Failed { .. } => Some("integrator failed"),
        };
        let stop = reason.map(|why| (until, why));
        let image = if png {
            report.trajectory.to_png(stop)
        } else {
            report.trajectory.to_svg(stop).map(String::into_bytes)
        }
        .map_err(|e| CliError::failed(format!("cannot draw the plot: {e}")))?;
        let name = shown(&output);
        output.write(&image)?;
        written.push(name);
    }
    if let Some(ended) = ending(args.model, &report) {
        note(&format!("error: {ended}; the run stopped there\n"));
        if !written.is_empty() {
            note(&format!(
                "wrote the {rows} samples computed up to t = {until:.4} s, complete: {}\n",
                written.join(", ")
            ));
        }
    } else if !written.is_empty() {
        say(&format!("wrote {}\n", written.join(", ")))?;
    }
    Ok(if partial { ExitCode::from(error::EXIT_FAILED) } else { ExitCode::SUCCESS })
}

/// Why a run ended early, in words; `None` if it completed.
fn ending(entry: &Entry, report: &Report) -> Option<String> {
    let name = entry.name;
    Some(match report.termination {
        Termination::Completed => return None,
        Termination::Stopped { t, .. } if report.diverged => format!(
            "{name} diverged numerically at t = {t:.4} s (the state left its envelope at a speed \
             no fall reaches: the step is too long for this system; lower --step, or use \
             --integrator dopri)"
        ),
        Termination::Stopped { t, reason } => {
            let fall = report.fall.as_deref().unwrap_or("the tilt left its envelope");
            format!("{name} {reason} at t = {t:.4} s ({fall})")
        }
        Termination::Diverged { t } => format!(
            "{name} diverged numerically at t = {t:.4} s (a state component exceeded 1e8: lower \
             --step, or use --integrator dopri)"
        ),
        Termination::StepLimit { t } => format!(
            "{name} reached the step limit ({MAX_STEPS:e} integrator steps) at t = {t:.4} s: the \
             system is stiff for these tolerances; loosen --rtol and --atol, or shorten \
             --duration"
        ),
        Termination::Failed { t, error } => {
            format!("{name}: the integrator failed at t = {t:.4} s: {error}")
        }
    })
}

/// The CSV's comment lines: what was run and how, so that the file says where it came from.
fn csv_comments(args: &SimulateArgs, report: &Report) -> Vec<String> {
    let mut lines = vec![format!("wip simulate --model {}", args.model.name)];
    let set: Vec<String> =
        args.params.iter().map(|p| format!("--params {}", p.display())).collect();
    let assigned: Vec<String> = args.param.iter().map(|(n, v)| format!("{n}={v}")).collect();
    if !set.is_empty() || !assigned.is_empty() {
        let mut all = set;
        all.extend(assigned.into_iter().map(|a| format!("--param {a}")));
        lines.push(format!("parameters: {}", all.join(" ")));
    }
    lines.push(format!("controller: {}", report.controller));
    lines.push(format!("integrator: {}", report.integrator));
    lines.push(format!("record interval: {} s", report.record_every));
    lines.push(format!("duration: {} s", args.duration));
    lines.push(format!(
        "ended: {}",
        ending(args.model, report).unwrap_or_else(|| "completed".into())
    ));
    lines
}

/// `x > 0` rounded up to two significant digits, for advice in messages (`0.000999` → `0.001`).
fn round_up(x: f64) -> f64 {
    let unit = 10f64.powf(x.log10().floor() - 1.0);
    let digits = (x / unit).ceil();
    // Divide by the inverse unit where it is exact, so `10 × 1e-4` prints as `0.001`.
    if unit < 1.0 {
        digits / (1.0 / unit).round()
    } else {
        digits * unit
    }
}

/// Refuses, before anything is allocated or run, settings whose sizes exceed the limits: the
/// number of recorded samples ([`MAX_SAMPLES`]); the fixed step count is checked with the
/// integrator's other options.
fn check_sizes(args: &SimulateArgs) -> Result<(), CliError> {
    let samples = (args.duration / args.record_every).ceil() + 1.0;
    if samples > MAX_SAMPLES {
        return Err(CliError::input(format!(
            "--record-every {} over --duration {} would record {samples:.0} samples, more than \
             the limit of {MAX_SAMPLES:e}; raise --record-every to at least {} s or shorten \
             --duration",
            args.record_every,
            args.duration,
            round_up(args.duration / (MAX_SAMPLES - 1.0))
        )));
    }
    Ok(())
}

/// The summary `wip simulate` prints.
fn summary(entry: &Entry, report: &Report) -> String {
    let t = &report.trajectory;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{} ({}): {}; {}",
        entry.name, entry.type_name, report.controller, report.integrator
    );
    let (Some(first), Some(last)) = (t.rows.first(), t.rows.last()) else {
        return out;
    };
    let nq = t.coordinates.len();
    let nv = t.velocities.len();
    let nu = t.inputs.len();
    let state = |row: &[f64]| {
        let q: Vec<String> = (0..nq)
            .map(|i| {
                if t.angles[i] {
                    format!("{} = {:.3}°", t.coordinates[i], row[1 + i].to_degrees())
                } else {
                    format!("{} = {:.4} m", t.coordinates[i], row[1 + i])
                }
            })
            .collect();
        let v: Vec<String> =
            (0..nv).map(|i| format!("{} = {:.4}", t.velocities[i], row[1 + nq + i])).collect();
        format!("{}; {}", q.join(", "), v.join(", "))
    };
    let _ = writeln!(out, "  t = {:<7} {}", format!("{:.4}", first[0]), state(first));
    let _ = writeln!(out, "  t = {:<7} {}", format!("{:.4}", last[0]), state(last));
    let peak: Vec<String> = (0..nu)
        .map(|j| {
            let m = t.rows.iter().fold(0.0f64, |m, r| {
                let u = r[1 + nq + nv + j];
                if u.is_finite() {
                    m.max(u.abs())
                } else {
                    m
                }
            });
            format!("{} {:.4}", t.inputs[j], m)
        })
        .collect();
    let energy = |row: &[f64]| row[1 + nq + nv + nu];
    let _ = writeln!(
        out,
        "  peak |u|: {}; energy {:.6} J → {:.6} J",
        peak.join(", "),
        energy(first),
        energy(last)
    );
    if t.constrained {
        let worst = t.rows.iter().fold(0.0f64, |m, r| m.max(r[r.len() - 1]));
        let _ = writeln!(out, "  constraint residual max ‖A(q) q̇‖: {worst:.2e}");
    }
    if report.max_position_residual > 0.0 {
        let _ = writeln!(
            out,
            "  position constraints: max |φ(q)| {:.2e} after a step, {} steps projected back \
             (drift control)",
            report.max_position_residual, report.drift_corrections
        );
    }
    let _ = writeln!(
        out,
        "  {} samples (every {} s), {} steps ({} rejected), {} evaluations",
        t.rows.len(),
        report.record_every,
        report.stats.steps,
        report.stats.rejected,
        report.stats.evaluations
    );
    out.push_str(&format!(
        "  ended: {}\n",
        ending(entry, report).unwrap_or_else(|| "completed".into())
    ));
    out
}
