//! The `wip` binary end to end: every subcommand, the output files, and every kind of bad input,
//! which must give a clear message and a non-zero exit status, never a panic.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const WIP: &str = env!("CARGO_BIN_EXE_wip");

/// Runs `wip args…` in `dir`.
fn wip_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(WIP).args(args).current_dir(dir).output().expect("the binary runs")
}

fn wip(args: &[&str]) -> Output {
    wip_in(&std::env::temp_dir(), args)
}

/// `wip verify --json`, run once for the tests that read it: the whole verification takes a
/// second or two of the test run each time.
fn verify_json() -> &'static Output {
    static OUTPUT: std::sync::OnceLock<Output> = std::sync::OnceLock::new();
    OUTPUT.get_or_init(|| wip(&["verify", "--json"]))
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A fresh directory for one test's files.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("wip-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Asserts exit status `code` and that stderr contains every one of `needles`, and that no
/// panic was printed.
#[track_caller]
fn assert_fails(o: &Output, code: i32, needles: &[&str]) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(code), "stdout:\n{}\nstderr:\n{err}", stdout(o));
    assert!(!err.contains("panicked"), "{err}");
    for needle in needles {
        assert!(err.contains(needle), "expected `{needle}` in stderr:\n{err}");
    }
}

/// Bad input: exit status 2 and the message.
#[track_caller]
fn assert_rejected(args: &[&str], needles: &[&str]) {
    assert_fails(&wip(args), 2, needles);
}

/// Parses a CSV written by `wip simulate`: header and rows of numbers.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    parse_csv(&std::fs::read_to_string(path).unwrap())
}

/// Parses CSV text: the `#` comment lines skipped, the header, then rows of numbers.
fn parse_csv(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header = lines.next().unwrap().split(',').map(str::to_string).collect();
    let rows = lines
        .map(|l| l.split(',').map(|x| x.parse::<f64>().unwrap()).collect::<Vec<f64>>())
        .collect();
    (header, rows)
}

/// Names in `dir` that are not `expected`: leftovers of a non-atomic write.
fn leftovers(dir: &Path, expected: &[&str]) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !expected.contains(&n.as_str()))
        .collect()
}

// ---------------------------------------------------------------------------------------------
// Subcommands.

#[test]
fn list_names_every_model_with_its_dimensions() {
    let o = wip(&["list"]);
    assert!(o.status.success());
    let out = stdout(&o);
    for (name, dims) in [
        ("pendulum", "1 / 1"),
        ("planar-wip", "2 / 2"),
        ("cart-pole", "2 / 2"),
        ("two-link-arm", "2 / 2"),
        ("three-link-arm", "3 / 3"),
        ("spatial-chain6", "6 / 6"),
        ("puma560", "6 / 6"),
        ("mobile-platform", "5 / 2"),
        ("incline-wip", "2 / 2"),
        ("double-pendulum-wip", "3 / 3"),
        ("telescoping-wip", "3 / 3"),
        ("asymmetric-wip", "6 / 3"),
        ("mobile-manipulator", "8 / 5"),
        ("full-wip", "6 / 3"),
        ("upkie", "9 / 5"),
        ("ascento", "11 / 3"),
    ] {
        let line = out.lines().find(|l| l.starts_with(name)).unwrap_or_else(|| panic!("{out}"));
        assert!(line.contains(dims), "{line}");
    }
    assert!(out.contains("B = [1/r, −1]ᵀ"), "the planar WIP's input matrix is stated");
}

#[test]
fn equations_print_text_latex_and_classification() {
    let o = wip(&["equations"]);
    assert!(o.status.success());
    let out = stdout(&o);
    assert!(out.starts_with("full-wip (FullWip)"), "{out}");
    assert!(out.contains("M[1][1] = "), "{out}");
    assert!(out.contains("holonomic"), "the constraint classification: {out}");
    let o = wip(&["equations", "--model", "planar-wip", "--latex"]);
    assert!(o.status.success());
    let out = stdout(&o);
    assert!(out.contains("\\begin{align*}"), "{out}");
    assert!(out.contains("m l \\cos(\\alpha)"), "{out}");
    assert!(out.is_ascii(), "{out}");
    let o = wip(&["equations", "--model", "PlanarWip"]);
    assert!(stdout(&o).contains("M[1][2] = m*l*cos(alpha)"), "the type name is accepted");
}

#[test]
fn verify_reports_agreement_for_every_model() {
    let o = wip(&["verify", "--samples", "5"]);
    let out = stdout(&o);
    assert!(o.status.success(), "{out}\n{}", stderr(&o));
    assert!(out.contains("0 unexplained"), "{out}");
    assert!(out.contains("every model agrees with the reference"), "{out}");
    for name in ["pendulum", "planar-wip", "full-wip", "puma560", "mobile-platform"] {
        let line = out.lines().find(|l| l.starts_with(name)).unwrap_or_else(|| panic!("{out}"));
        assert!(line.ends_with("agrees"), "{line}");
    }
}

#[test]
fn demo_runs_without_arguments() {
    let o = wip(&[]);
    let out = stdout(&o);
    assert!(o.status.success(), "{out}\n{}", stderr(&o));
    for needle in ["settling time", "peak wheel torque", "relative energy drift", "0 unexplained"] {
        assert!(out.contains(needle), "`{needle}` in\n{out}");
    }
}

/// Runs `pdflatex` on `file` in `dir`; `None` when pdflatex is not installed.
fn pdflatex(dir: &Path, file: &str) -> Option<Output> {
    let run = Command::new("pdflatex")
        .args(["-interaction=nonstopmode", "-halt-on-error", "-no-shell-escape", file])
        .current_dir(dir)
        .output();
    match run {
        Ok(o) => Some(o),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
        Err(e) => panic!("pdflatex: {e}"),
    }
}

/// `--latex` is a fragment a minimal amsmath document inputs, `--latex-document` a document;
/// both compile, for a small model and for the largest (the PUMA's entries are thousands of
/// terms long, broken into lines).
#[test]
fn latex_output_compiles_with_pdflatex() {
    let dir = scratch("latex");
    for model in ["planar-wip", "full-wip", "puma560"] {
        let fragment = wip(&["equations", "-m", model, "--latex"]);
        assert!(fragment.status.success(), "{}", stderr(&fragment));
        let fragment = stdout(&fragment);
        assert!(fragment.is_ascii(), "{model}: raw Unicode");
        let longest = fragment.lines().map(str::len).max().unwrap();
        assert!(longest < 200, "{model}: a line of {longest} characters");
        let document = wip(&["equations", "-m", model, "--latex-document"]);
        assert!(document.status.success(), "{}", stderr(&document));
        std::fs::write(dir.join(format!("{model}-fragment.tex")), &fragment).unwrap();
        std::fs::write(
            dir.join(format!("{model}-wrapper.tex")),
            format!(
                "\\documentclass{{article}}\n\\usepackage{{amsmath}}\n\\begin{{document}}\n\
                 \\input{{{model}-fragment}}\n\\end{{document}}\n"
            ),
        )
        .unwrap();
        std::fs::write(dir.join(format!("{model}-document.tex")), stdout(&document)).unwrap();
        for file in [format!("{model}-wrapper.tex"), format!("{model}-document.tex")] {
            let Some(o) = pdflatex(&dir, &file) else {
                println!("skipped: pdflatex is not on PATH (Debian: texlive-latex-base)");
                return;
            };
            assert!(o.status.success(), "{file}:\n{}", stdout(&o));
            let pdf = dir.join(file.replace(".tex", ".pdf"));
            assert!(std::fs::read(&pdf).unwrap().starts_with(b"%PDF"), "{}", pdf.display());
        }
    }
}

/// `--height` sets the body height of the wheel-legged robot (the summary's last state shows the
/// hips there, the drift-control line its residual); a height its legs cannot stand at, or a
/// model without legs, is refused before any work.
#[test]
fn simulate_holds_the_commanded_height_and_refuses_what_it_cannot() {
    let o = wip(&["simulate", "--model", "upkie", "--height", "0.33", "--duration", "3"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    let last = out.lines().find(|l| l.trim_start().starts_with("t = 3.0000")).expect("end state");
    assert!(last.contains("z = 0.3300 m"), "{last}");
    assert!(out.contains("position constraints: max |φ(q)|"), "{out}");
    let o = wip(&["simulate", "--model", "upkie", "--height", "0.5"]);
    assert_fails(&o, 2, &["--height 0.5", "0.196 m to 0.359 m"]);
    let o = wip(&["simulate", "--model", "ascento", "--height", "0.3"]);
    assert_fails(&o, 2, &["--height 0.3", "0.430 m to 0.500 m"]);
    let o = wip(&["simulate", "--model", "planar-wip", "--height", "0.3"]);
    assert_fails(&o, 2, &["planar-wip has no commanded body height", "upkie"]);
}

#[test]
fn simulate_help_lists_the_models_and_inputs() {
    let o = wip(&["simulate", "--help"]);
    assert!(o.status.success());
    let out = stdout(&o);
    assert!(out.contains("full-wip") && out.contains("B = [1, 0]ᵀ"), "{out}");
}

#[test]
fn simulate_writes_csv_and_svg() {
    let dir = scratch("outputs");
    let o = wip_in(
        &dir,
        &[
            "simulate",
            "--model",
            "planar-wip",
            "--duration",
            "1",
            "--csv",
            "run.csv",
            "--plot",
            "run.svg",
        ],
    );
    assert!(o.status.success(), "{}\n{}", stdout(&o), stderr(&o));
    assert!(stdout(&o).contains("wrote run.csv (101 rows), run.svg"), "{}", stdout(&o));
    let (header, rows) = read_csv(&dir.join("run.csv"));
    assert_eq!(header, ["t", "x", "alpha", "x_dot", "alpha_dot", "tau", "energy"]);
    assert_eq!(rows.len(), 101, "t = 0, 0.01, …, 1");
    assert!(rows.iter().all(|r| r.len() == header.len()));
    assert_eq!(rows[0][0], 0.0);
    assert!((rows[100][0] - 1.0).abs() < 1e-12);
    assert!((rows[0][2] - 10f64.to_radians()).abs() < 1e-15, "starts at 10°");
    assert!(rows.iter().all(|r| r[5].abs() <= 2.0 + 1e-12), "torque limit 2 N·m");
    let svg = std::fs::read_to_string(dir.join("run.svg")).unwrap();
    assert!(svg.starts_with("<svg") || svg.starts_with("<?xml"), "{}", &svg[..60]);
    assert!(svg.trim_end().ends_with("</svg>"));
    assert!(svg.contains("alpha") && svg.contains("tau"));
    assert!(leftovers(&dir, &["run.csv", "run.svg"]).is_empty(), "no temporary files");

    // A constrained model: ν columns, every input, and the constraint residual.
    let o = wip_in(
        &dir,
        &[
            "simulate",
            "-m",
            "full-wip",
            "--duration",
            "0.5",
            "--push",
            "0.1,0.1,20",
            "--csv",
            "run.csv",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let (header, rows) = read_csv(&dir.join("run.csv"));
    assert_eq!(
        header.join(","),
        "t,x,y,theta,alpha,theta_r,theta_l,v,omega,alpha_dot,tau_r,tau_l,d_r,d_l,energy,constraint_residual"
    );
    assert_eq!(rows.len(), 51);
    assert!(rows.iter().all(|r| r[15] < 1e-12), "A(q) q̇ = 0");
    let pushed: Vec<f64> = rows.iter().map(|r| r[12]).collect();
    assert_eq!(pushed[15], 10.0, "the push: half of 20 N on each wheel centre at t = 0.15 s");
    assert_eq!(pushed[25], 0.0, "and off after it");
}

/// The texts of an SVG: what its `<text>` elements say.
fn svg_texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| Some(t.split_once('>')?.1.split_once("</text>")?.0.trim().to_string()))
        .collect()
}

/// Plots for a report: one quantity per panel with its unit on the axis (torques and forces
/// never share one), the disturbance on a panel of its own, ticks without `-0.0`, and PNG by
/// the extension.
#[test]
fn plots_have_units_per_axis_and_come_as_svg_or_png() {
    let dir = scratch("plots");
    let run = |model: &str, file: &str| {
        let o = wip_in(
            &dir,
            &["simulate", "-m", model, "--duration", "1.5", "--push", "0.5,0.1,20", "--plot", file],
        );
        assert!(o.status.success(), "{}", stderr(&o));
    };
    run("full-wip", "full.svg");
    let texts = svg_texts(&std::fs::read_to_string(dir.join("full.svg")).unwrap());
    for label in [
        "tilt alpha (deg)",
        "positions (m)",
        "velocities (m/s)",
        "angular velocities (deg/s)",
        "input torques (N·m)",
        "disturbance forces (N)",
        "time t (s)",
    ] {
        assert!(texts.iter().any(|t| t == label), "no axis `{label}` in {texts:?}");
    }
    assert!(!texts.iter().any(|t| t.contains("N·m") && t.contains("(N)")), "{texts:?}");
    let negative_zero = |t: &String| {
        t.strip_prefix('-')
            .is_some_and(|r| !r.is_empty() && r.chars().all(|c| c == '0' || c == '.'))
    };
    assert!(!texts.iter().any(negative_zero), "a tick reads -0: {texts:?}");
    // A model whose push enters through the controlled inputs: the push on its own panel, and
    // torques and forces apart.
    run("telescoping-wip", "tele.svg");
    let texts = svg_texts(&std::fs::read_to_string(dir.join("tele.svg")).unwrap());
    for label in ["input torques (N·m)", "input forces (N)", "disturbance (push) (N)"] {
        assert!(texts.iter().any(|t| t == label), "no axis `{label}` in {texts:?}");
    }
    assert!(!texts.iter().any(negative_zero), "a tick reads -0: {texts:?}");
    run("planar-wip", "run.PNG");
    let png = std::fs::read(dir.join("run.PNG")).unwrap();
    assert!(png.starts_with(b"\x89PNG\r\n\x1a\n"), "the PNG signature");
    assert!(png.len() > 10_000, "a picture, not an empty image: {} bytes", png.len());
    assert!(leftovers(&dir, &["full.svg", "tele.svg", "run.PNG"]).is_empty());
}

#[test]
fn simulate_every_model_with_every_integrator_that_applies() {
    for model in [
        "pendulum",
        "planar-wip",
        "cart-pole",
        "two-link-arm",
        "three-link-arm",
        "spatial-chain6",
        "puma560",
        "mobile-platform",
        "incline-wip",
        "double-pendulum-wip",
        "telescoping-wip",
        "asymmetric-wip",
        "mobile-manipulator",
        "full-wip",
    ] {
        for integrator in ["dopri", "rk4", "midpoint"] {
            let o =
                wip(&["simulate", "-m", model, "--duration", "0.2", "--integrator", integrator]);
            let constrained =
                ["mobile-platform", "asymmetric-wip", "mobile-manipulator", "full-wip"]
                    .contains(&model);
            if integrator == "midpoint" && constrained {
                assert_fails(&o, 2, &["canonical coordinates", "use --integrator dopri or rk4"]);
            } else {
                assert!(o.status.success(), "{model} {integrator}: {}", stderr(&o));
                assert!(stdout(&o).contains("ended: completed"), "{}", stdout(&o));
            }
        }
    }
}

#[test]
fn parameters_come_from_files_then_the_command_line() {
    let dir = scratch("params");
    std::fs::write(dir.join("p.toml"), "l = 2\nm = 2.0\n").unwrap();
    std::fs::write(dir.join("p.json"), r#"{"l": 2, "m": 2.0}"#).unwrap();
    // The pendulum released from 1 rad: E(0) = −m g l cos 1.
    let energy = |args: &[&str]| {
        let mut all = vec!["simulate", "-m", "pendulum", "--duration", "0.01", "--csv", "e.csv"];
        all.extend_from_slice(args);
        let o = wip_in(&dir, &all);
        assert!(o.status.success(), "{}", stderr(&o));
        read_csv(&dir.join("e.csv")).1[0][4]
    };
    let e = |m: f64, l: f64| -m * 9.81 * l * 1f64.cos();
    assert!((energy(&[]) - e(1.0, 1.0)).abs() < 1e-12);
    assert!((energy(&["--params", "p.toml"]) - e(2.0, 2.0)).abs() < 1e-12);
    assert!((energy(&["--params", "p.json"]) - e(2.0, 2.0)).abs() < 1e-12);
    assert!((energy(&["--params", "p.toml", "--param", "m=3"]) - e(3.0, 2.0)).abs() < 1e-12);
}

/// The rows of the `wip identify` table: base parameter name, then the numeric columns (true,
/// estimate, error, relative error or NaN for `–`, standard error, |error|/se).
fn identify_table(out: &str) -> Vec<(String, Vec<f64>)> {
    out.lines()
        .skip_while(|l| !l.starts_with("base parameter"))
        .skip(1)
        .take_while(|l| !l.trim().is_empty())
        .map(|l| {
            let fields: Vec<&str> = l.split_whitespace().collect();
            let numbers = fields[fields.len() - 6..]
                .iter()
                .map(|x| if *x == "–" { f64::NAN } else { x.parse().unwrap() })
                .collect();
            (fields[0].to_string(), numbers)
        })
        .collect()
}

/// `wip identify` runs with no options, prints one row per base parameter, each estimate within
/// 4 standard errors of the truth; without noise the relative errors are below 1e-8 (and
/// zero-valued parameters come out within 1e-10).
#[test]
fn identify_prints_the_base_parameters_against_the_truth() {
    let o = wip(&["identify"]);
    let out = stdout(&o);
    assert!(o.status.success(), "{out}\n{}", stderr(&o));
    for needle in ["1000 samples", "2000 equations in 6 base parameters", "condition number"] {
        assert!(out.contains(needle), "`{needle}` in\n{out}");
    }
    let rows = identify_table(&out);
    let names: Vec<&str> = rows.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        [
            "platform.m",
            "wheels.mc_x",
            "wheels.mc_z",
            "pendulum.mc_x",
            "pendulum.mc_z",
            "pendulum.I_yy"
        ],
        "{out}"
    );
    for (name, numbers) in &rows {
        assert!(numbers[5] < 4.0, "{name}: {numbers:?}");
    }

    let o = wip(&["identify", "--noise", "0", "--acceleration-noise", "0", "--samples", "200"]);
    let out = stdout(&o);
    assert!(o.status.success(), "{out}\n{}", stderr(&o));
    for (name, numbers) in identify_table(&out) {
        let relative = numbers[3];
        if relative.is_nan() {
            assert!(numbers[2].abs() < 1e-10, "{name}: {numbers:?}");
        } else {
            assert!(relative < 1e-8, "{name}: {numbers:?}");
        }
    }
}

#[test]
fn identify_rejects_bad_settings() {
    assert_rejected(&["identify", "--noise", "-1"], &["--noise: must be at least 0, got -1"]);
    assert_rejected(&["identify", "--acceleration-noise", "nan"], &["`nan` is not finite"]);
    assert_rejected(&["identify", "--duration", "0"], &["--duration: must be positive"]);
    assert_rejected(
        &["identify", "--samples", "3"],
        &["--samples: `3` is not a whole number from 6"],
    );
    assert_rejected(&["identify", "--samples", "many"], &["--samples: `many`"]);
    assert_rejected(&["identify", "--samples", "-5"], &["--samples: `-5`"]);
    assert_rejected(&["identify", "--seed", "-1"], &["invalid value '-1' for '--seed <N>'"]);
    assert_rejected(
        &["identify", "--excitation", "0", "--duration", "1"],
        &["does not excite every base parameter", "raise the excitation"],
    );
    // A run that cannot be completed is a failure, not bad input: exit status 1.
    assert_fails(
        &wip(&["identify", "--excitation", "20", "--duration", "2"]),
        1,
        &["fell over at t = ", "lower it (`--excitation 20`)"],
    );
}

// ---------------------------------------------------------------------------------------------
// Bad input: exit status 2 and a message that says what is wrong.

#[test]
fn unknown_names_are_rejected_with_a_suggestion() {
    assert_rejected(
        &["simulate", "--model", "planar-wp"],
        &["unknown model `planar-wp`", "did you mean `planar-wip`?"],
    );
    assert_rejected(&["equations", "--model", "ful-wip"], &["did you mean `full-wip`?"]);
    assert_rejected(
        &["simulate", "-m", "planar-wip", "--controller", "lqx"],
        &["unknown controller `lqx`", "did you mean `lqr`?"],
    );
    assert_rejected(
        &["simulate", "-m", "planar-wip", "--integrator", "rk5"],
        &["unknown integrator `rk5`", "did you mean `rk4`?"],
    );
    assert_rejected(
        &["simulate", "-m", "planar-wip", "--param", "i_mm=0.1"],
        &["unknown parameter `i_mm`", "did you mean `i_m`?", "its parameters: m_p, m_w"],
    );
    assert_rejected(&["simulate", "-m", "planar-wip", "--param", "m"], &["is not `name=value`"]);
}

#[test]
fn non_physical_parameters_are_rejected() {
    let planar = |assignment: &str| {
        vec![
            "simulate".to_string(),
            "-m".into(),
            "planar-wip".into(),
            "--param".into(),
            assignment.into(),
        ]
    };
    for (assignment, needle) in [
        ("m=-1", "link `pendulum` has mass -1 kg; it must be positive"),
        ("m=0", "link `pendulum` has mass 0 kg; it must be positive"),
        ("m_w=0", "link `wheels` has mass 0 kg"),
        ("i_m=-0.5", "triangle inequality"),
        ("i_xx=1", "triangle inequality"),
        ("r=0", "wheel radius `r` must be positive, got 0"),
        ("r=-0.08", "wheel radius `r` must be positive, got -0.08"),
    ] {
        let args = planar(assignment);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        assert_rejected(&args, &["non-physical parameters for planar-wip", needle]);
    }
    assert_rejected(
        &["simulate", "-m", "full-wip", "--param", "r=0"],
        &["non-physical parameters for full-wip", "wheel radius `r` must be positive"],
    );
    assert_rejected(
        &["simulate", "-m", "full-wip", "--param", "d=-0.3"],
        &["track `d` must be positive"],
    );
    assert_rejected(
        &["simulate", "-m", "puma560", "--param", "m2=-1"],
        &["link `link2` has mass -1 kg"],
    );
    // The PUMA 560's link 1 is non-physical by the model's design (see its docs): accepted.
    assert!(wip(&["simulate", "-m", "puma560", "--duration", "0.1"]).status.success());
}

#[test]
fn bad_parameter_files_are_rejected() {
    let dir = scratch("bad-files");
    std::fs::write(dir.join("malformed.toml"), "m = [1\n").unwrap();
    std::fs::write(dir.join("malformed.json"), "{\"m\": 1,").unwrap();
    std::fs::write(dir.join("string.toml"), "m = \"heavy\"\n").unwrap();
    std::fs::write(dir.join("nested.json"), r#"{"m": {"value": 1}}"#).unwrap();
    std::fs::write(dir.join("list.json"), "[1, 2]").unwrap();
    std::fs::write(dir.join("inf.toml"), "m = inf\n").unwrap();
    std::fs::write(dir.join("unknown.toml"), "mass = 1\n").unwrap();
    std::fs::write(dir.join("p.yaml"), "m: 1\n").unwrap();
    for (file, needles) in [
        ("missing.toml", vec!["cannot read parameter file `missing.toml`"]),
        ("malformed.toml", vec!["`malformed.toml` is not valid TOML", "line 1"]),
        ("malformed.json", vec!["`malformed.json` is not valid JSON"]),
        ("string.toml", vec!["parameter `m` in `string.toml` must be a number, found a string"]),
        ("nested.json", vec!["must be a number, found an object"]),
        ("list.json", vec!["must hold one JSON object"]),
        ("inf.toml", vec!["parameter `m` in `inf.toml` is not finite"]),
        ("unknown.toml", vec!["unknown parameter `mass` (unknown.toml)"]),
        ("p.yaml", vec!["must end in `.toml` or `.json`"]),
    ] {
        let o = wip_in(&dir, &["simulate", "-m", "planar-wip", "--params", file]);
        assert_fails(&o, 2, &needles);
    }
}

#[test]
fn bad_states_and_numbers_are_rejected() {
    assert_rejected(
        &["simulate", "-m", "planar-wip", "--q0", "0,0.1,0.2"],
        &["--q0 has 3 values but planar-wip has 2 coordinates (x, alpha)"],
    );
    assert_rejected(
        &["simulate", "-m", "full-wip", "--v0", "0,0,0,0,0,0"],
        &["--v0 has 6 values but full-wip has 3 independent velocities ν (v, omega, alpha_dot)"],
    );
    assert_rejected(&["simulate", "-m", "planar-wip", "--q0", "nan,0"], &["`nan` is not finite"]);
    assert_rejected(&["simulate", "-m", "planar-wip", "--v0", "0,inf"], &["`inf` is not finite"]);
    assert_rejected(&["simulate", "-m", "planar-wip", "--q0", "0,x"], &["`x` is not a number"]);
    assert_rejected(&["simulate", "-m", "planar-wip", "--param", "m=NaN"], &["not finite"]);
    assert_rejected(
        &["simulate", "-m", "planar-wip", "--duration", "-1"],
        &["--duration: must be positive"],
    );
    assert_rejected(
        &["simulate", "-m", "planar-wip", "--push", "1,0.1"],
        &["START,DURATION,VALUE"],
    );
    assert_rejected(
        &["simulate", "-m", "planar-wip", "--step", "0.01"],
        &["--step is the fixed step"],
    );
    assert_rejected(
        &["simulate", "-m", "planar-wip", "--rtol", "0", "--atol", "0"],
        &["not both zero"],
    );
    assert_rejected(
        &["simulate", "-m", "planar-wip", "--plot", "run.pdf"],
        &["`*.svg` or `*.png`"],
    );
    assert_rejected(
        &["simulate", "-m", "double-pendulum-wip", "--controller", "pd"],
        &["no PD gains", "use --controller lqr or none"],
    );
    assert_rejected(
        &["simulate", "-m", "planar-wip", "--csv", "no/such/dir/run.csv"],
        &["directory `no/such/dir` does not exist"],
    );
}

// ---------------------------------------------------------------------------------------------
// A run that ends early.

/// The planar WIP without a controller falls over from 10°: the run stops where |α| passes 90°,
/// says when, exits with status 1, and still writes the partial trajectory, complete up to there.
#[test]
fn a_fall_stops_the_run_and_keeps_what_was_computed() {
    let dir = scratch("fall");
    std::fs::write(dir.join("run.csv"), "an older file that must be replaced whole\n").unwrap();
    let o = wip_in(
        &dir,
        &[
            "simulate",
            "-m",
            "planar-wip",
            "--controller",
            "none",
            "--csv",
            "run.csv",
            "--plot",
            "run.svg",
        ],
    );
    assert_fails(
        &o,
        1,
        &[
            "error: planar-wip fell over at t = 0.46",
            "`alpha` reached 90.0° from upright, the edge of its envelope (-90°, 90°)",
            "complete",
        ],
    );
    let (header, rows) = read_csv(&dir.join("run.csv"));
    assert_eq!(header.len(), 7);
    let last = rows.last().unwrap();
    assert!(last[0] > 0.4 && last[0] < 0.5, "stopped at t = {}", last[0]);
    assert!(
        (last[2].abs() - std::f64::consts::FRAC_PI_2).abs() < 1e-6,
        "α = {} at the stop",
        last[2]
    );
    assert!(rows.windows(2).all(|w| w[1][0] > w[0][0]), "times increase");
    let svg = std::fs::read_to_string(dir.join("run.svg")).unwrap();
    assert!(svg.trim_end().ends_with("</svg>"));
    assert!(svg.contains("stopped at t = 0.46"), "the plot marks the stop");
    assert!(leftovers(&dir, &["run.csv", "run.svg"]).is_empty());

    // The inverted pendulum without a controller falls too; hanging, it has nothing to fall from.
    assert_fails(&wip(&["simulate", "-m", "pendulum", "--q0", "3.0"]), 1, &["pendulum fell over"]);
    assert!(wip(&["simulate", "-m", "pendulum", "--q0", "0.5", "--duration", "1"])
        .status
        .success());
    // With the LQR it stays up.
    assert!(wip(&["simulate", "-m", "pendulum", "--q0", "3.0", "--controller", "lqr"])
        .status
        .success());
}

// ---------------------------------------------------------------------------------------------
// Output files: nothing is destroyed that the user did not name as an output.

/// `-` streams the CSV to standard output (the summary goes to standard error); a device is
/// written in place and stays a device; a named pipe's reader gets the CSV and the pipe stays a
/// pipe; a symbolic link is followed and stays a link; a replaced file keeps its permissions.
#[test]
fn outputs_that_are_not_regular_files_are_written_in_place() {
    use std::os::unix::fs::{FileTypeExt, PermissionsExt};
    let dir = scratch("in-place");
    let run = |csv: &str| {
        wip_in(&dir, &["simulate", "-m", "planar-wip", "--duration", "0.5", "--csv", csv])
    };

    let o = run("-");
    assert!(o.status.success(), "{}", stderr(&o));
    let (header, rows) = parse_csv(&stdout(&o));
    assert_eq!(header, ["t", "x", "alpha", "x_dot", "alpha_dot", "tau", "energy"]);
    assert_eq!(rows.len(), 51);
    assert!(stderr(&o).contains("ended: completed"), "the summary: {}", stderr(&o));
    assert!(stderr(&o).contains("wrote standard output (51 rows)"), "{}", stderr(&o));

    let o = run("/dev/null");
    assert!(o.status.success(), "{}", stderr(&o));
    let null = std::fs::symlink_metadata("/dev/null").unwrap();
    assert!(null.file_type().is_char_device(), "/dev/null is still a device");

    let fifo = dir.join("fifo");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
    };
    let o = run("fifo");
    assert!(o.status.success(), "{}", stderr(&o));
    let (header, rows) = parse_csv(&reader.join().unwrap());
    assert_eq!((header.len(), rows.len()), (7, 51), "the reader got the whole CSV");
    assert!(std::fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo());

    std::fs::write(dir.join("real.csv"), "old\n").unwrap();
    std::fs::set_permissions(dir.join("real.csv"), std::fs::Permissions::from_mode(0o640)).unwrap();
    std::os::unix::fs::symlink("real.csv", dir.join("link.csv")).unwrap();
    let o = run("link.csv");
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(std::fs::symlink_metadata(dir.join("link.csv")).unwrap().file_type().is_symlink());
    assert_eq!(read_csv(&dir.join("real.csv")).1.len(), 51, "written through the link");
    let mode = std::fs::metadata(dir.join("real.csv")).unwrap().permissions().mode();
    assert_eq!(mode & 0o777, 0o640, "the replaced file keeps its permissions");
    assert!(leftovers(&dir, &["fifo", "real.csv", "link.csv"]).is_empty());

    std::os::unix::fs::symlink("nowhere.csv", dir.join("dangling.csv")).unwrap();
    assert_fails(&run("dangling.csv"), 2, &["symbolic link to a file that does not exist"]);
    assert!(!dir.join("nowhere.csv").exists());

    std::fs::write(dir.join("kept.csv"), "keep me\n").unwrap();
    std::fs::set_permissions(dir.join("kept.csv"), std::fs::Permissions::from_mode(0o444)).unwrap();
    assert_fails(&run("kept.csv"), 2, &["--csv kept.csv: is read-only"]);
    assert_eq!(std::fs::read_to_string(dir.join("kept.csv")).unwrap(), "keep me\n");
    assert_fails(&run("."), 2, &["--csv .: is a directory"]);
}

/// Two outputs that are one file, or an output that is the input, are refused before the run:
/// nothing is written.
#[test]
fn an_output_that_is_another_output_or_an_input_is_refused() {
    let dir = scratch("same-file");
    let simulate = |extra: &[&str]| {
        let mut args = vec!["simulate", "-m", "planar-wip", "--duration", "0.2"];
        args.extend_from_slice(extra);
        wip_in(&dir, &args)
    };
    assert_fails(
        &simulate(&["--csv", "r.svg", "--plot", "r.svg"]),
        2,
        &["--csv r.svg and --plot r.svg are the same file"],
    );
    assert_fails(&simulate(&["--csv", "./r.svg", "--plot", "r.svg"]), 2, &["the same file"]);
    assert!(leftovers(&dir, &[]).is_empty(), "nothing written: {:?}", leftovers(&dir, &[]));
    std::fs::write(dir.join("r.svg"), "old").unwrap();
    std::os::unix::fs::symlink("r.svg", dir.join("s.svg")).unwrap();
    assert_fails(&simulate(&["--csv", "s.svg", "--plot", "r.svg"]), 2, &["the same file"]);
    assert_fails(&simulate(&["--csv", "-", "--plot", "-"]), 2, &["the same file"]);
    assert_eq!(std::fs::read_to_string(dir.join("r.svg")).unwrap(), "old");

    std::fs::write(dir.join("p.toml"), "m = 5\n").unwrap();
    let o = simulate(&["--params", "p.toml", "--csv", "p.toml"]);
    assert_fails(&o, 2, &["--csv p.toml would overwrite the input --params p.toml"]);
    assert_eq!(std::fs::read_to_string(dir.join("p.toml")).unwrap(), "m = 5\n");
    assert!(leftovers(&dir, &["r.svg", "s.svg", "p.toml"]).is_empty());

    // A character device loses nothing by being written twice.
    let o = simulate(&["--csv", "/dev/null", "--plot", "/dev/null"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// Runs `wip args…` with standard output on `/dev/full`.
fn wip_to_full(args: &[&str]) -> Output {
    let full = std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap();
    Command::new(WIP)
        .args(args)
        .current_dir(std::env::temp_dir())
        .stdout(full)
        .output()
        .expect("the binary runs")
}

/// Every write error is exit status 1 with the path (or "standard output") and the OS error.
#[test]
fn write_errors_are_failures_that_name_the_file() {
    assert_fails(
        &wip(&["simulate", "-m", "planar-wip", "--duration", "0.2", "--csv", "/dev/full"]),
        1,
        &["cannot write `/dev/full`: No space left on device"],
    );
    for args in [
        &["equations", "--latex"][..],
        &["list"],
        &["--help"],
        &["simulate", "-m", "planar-wip", "--duration", "0.2"],
        &["simulate", "-m", "planar-wip", "--duration", "0.2", "--csv", "-"],
    ] {
        assert_fails(
            &wip_to_full(args),
            1,
            &["cannot write standard output", "No space left on device"],
        );
    }
}

/// Waits until `dir` holds a file whose name ends in `.tmp`, at most 60 s.
fn wait_for_temporary_file(dir: &Path) {
    for _ in 0..600 {
        if leftovers(dir, &[]).iter().any(|n| n.ends_with(".tmp")) {
            return;
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    panic!("no temporary file appeared in {}", dir.display());
}

/// Ctrl-C (SIGINT) or SIGTERM during a run removes the outputs' temporary files, leaves the
/// earlier file as it was, and ends the process by that signal.
#[test]
fn an_interrupted_run_leaves_no_temporary_file() {
    use std::os::unix::process::ExitStatusExt;
    for (signal, number) in [("INT", 2), ("TERM", 15)] {
        let dir = scratch(&format!("signal-{signal}"));
        std::fs::write(dir.join("out.csv"), "old\n").unwrap();
        let mut child = Command::new(WIP)
            .args(["simulate", "-m", "full-wip", "--duration", "1000"])
            .args(["--csv", "out.csv", "--plot", "out.svg"])
            .current_dir(&dir)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        wait_for_temporary_file(&dir);
        let pid = child.id().to_string();
        assert!(Command::new("kill")
            .args([&format!("-{signal}"), &pid])
            .status()
            .unwrap()
            .success());
        let status = child.wait().unwrap();
        assert_eq!(status.signal(), Some(number), "{status:?}");
        assert!(leftovers(&dir, &["out.csv"]).is_empty(), "{:?}", leftovers(&dir, &["out.csv"]));
        assert_eq!(std::fs::read_to_string(dir.join("out.csv")).unwrap(), "old\n");
    }
}

// ---------------------------------------------------------------------------------------------
// Verdicts that are true.

/// A body on wheels that starts outside its envelope has fallen before the run: refused, with
/// the tilt taken modulo 2π; on a slope the envelope is nearer uphill.
#[test]
fn a_start_on_the_ground_is_refused() {
    let two_turns_and_two = format!("0,{}", 2.0 + 4.0 * std::f64::consts::PI);
    for q0 in ["0,2", two_turns_and_two.as_str()] {
        assert_rejected(
            &["simulate", "-m", "planar-wip", "--q0", q0],
            &["--q0: `alpha` starts 114.6° from upright, outside the envelope (-90°, 90°)"],
        );
    }
    assert_rejected(
        &["simulate", "-m", "full-wip", "--q0", "0,0,0,-1.7,0,0"],
        &["`alpha` starts -97.4° from upright"],
    );
    // The default slope is 10°: uphill the ground is 80° from the vertical.
    assert_rejected(
        &["simulate", "-m", "incline-wip", "--q0", "0,1.45"],
        &["`alpha` starts 83.1° from upright, outside the envelope (-100°, 80°)"],
    );
    let o = wip(&["simulate", "-m", "incline-wip", "--q0", "0,-1.6", "--controller", "none"]);
    assert_fails(&o, 1, &["incline-wip fell over", "the edge of its envelope (-100°, 80°)"]);
}

/// A fixed step that blows the closed loop up is a numerical divergence, not a fall.
#[test]
fn a_numerical_blow_up_is_reported_as_divergence() {
    let o = wip(&[
        "simulate",
        "-m",
        "planar-wip",
        "--integrator",
        "rk4",
        "--step",
        "0.5",
        "--record-every",
        "0.5",
    ]);
    assert_fails(&o, 1, &["planar-wip diverged numerically at t = ", "lower --step"]);
    assert!(!stderr(&o).contains("fell"), "{}", stderr(&o));
}

// ---------------------------------------------------------------------------------------------
// Bounded resources: sizes from the input are checked before anything is allocated.

#[test]
fn sizes_beyond_the_limits_are_refused_before_the_run() {
    assert_rejected(
        &["simulate", "-m", "full-wip", "--duration", "999", "--record-every", "1e-5"],
        &[
            "--record-every 0.00001 over --duration 999 would record",
            "more than the limit of 1e6",
            "raise --record-every to at least 0.001 s or shorten --duration",
        ],
    );
    assert_rejected(
        &[
            "simulate",
            "-m",
            "planar-wip",
            "--integrator",
            "rk4",
            "--step",
            "1e-7",
            "--duration",
            "10",
        ],
        &["--step 0.0000001: --duration 10 would take more than 1e7 steps", "raise --step"],
    );
    assert_rejected(&["verify", "--samples", "1000000"], &["--samples 1000000: give 1 to 100000"]);
    assert_rejected(
        &["simulate", "-m", "planar-wip", "--params", "/dev/zero"],
        &["cannot read parameter file `/dev/zero`: longer than 1048576 bytes"],
    );
    let dir = scratch("big-params");
    std::fs::write(dir.join("big.toml"), "# padding\n".repeat(200_000)).unwrap();
    let o = wip_in(&dir, &["simulate", "-m", "planar-wip", "--params", "big.toml"]);
    assert_fails(&o, 2, &["`big.toml`: longer than 1048576 bytes"]);
}

// ---------------------------------------------------------------------------------------------
// Say what is done.

/// The summary and the CSV's comment lines give the integrator, the step actually taken and the
/// record interval; a step longer than the record interval, and options without effect, are
/// warnings.
#[test]
fn the_step_and_record_interval_used_are_reported() {
    let dir = scratch("step");
    let run = |extra: &[&str]| {
        let mut args = vec!["simulate", "-m", "planar-wip", "--duration", "1", "--csv", "s.csv"];
        args.extend_from_slice(extra);
        wip_in(&dir, &args)
    };
    let o = run(&["--integrator", "rk4", "--step", "0.05"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains(
            "warning: --step 0.05 is longer than --record-every 0.01: every step ends on a \
             recorded sample, so the steps taken are 0.01 s"
        ),
        "{}",
        stderr(&o)
    );
    let out = stdout(&o);
    assert!(out.contains("RK4, step 0.01 s"), "{out}");
    assert!(out.contains("101 samples (every 0.01 s), 100 steps"), "{out}");
    let text = std::fs::read_to_string(dir.join("s.csv")).unwrap();
    let comments: Vec<&str> = text.lines().take_while(|l| l.starts_with('#')).collect();
    for needle in [
        "# wip simulate --model planar-wip",
        "# integrator: RK4, step 0.01 s",
        "# record interval: 0.01 s",
        "# duration: 1 s",
        "# ended: completed",
    ] {
        assert!(comments.contains(&needle), "`{needle}` in {comments:?}");
    }
    assert_eq!(text.lines().nth(comments.len()).unwrap(), "t,x,alpha,x_dot,alpha_dot,tau,energy");

    let o = run(&["--integrator", "rk4", "--step", "0.05", "--record-every", "0.05"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
    assert!(stdout(&o).contains("RK4, step 0.05 s"), "{}", stdout(&o));
    assert!(stdout(&o).contains("21 samples (every 0.05 s), 20 steps"), "{}", stdout(&o));

    let o = run(&["--controller", "none", "--torque-limit", "3"]);
    assert!(stderr(&o).contains("warning: --torque-limit has no effect without a controller"));
    let o = run(&["--push", "2,0.1,5"]);
    assert!(stderr(&o).contains("warning: --push starts after the run ends"), "{}", stderr(&o));
    let o = run(&["--param", "m=6"]);
    let text = std::fs::read_to_string(dir.join("s.csv")).unwrap();
    assert!(o.status.success() && text.contains("# parameters: --param m=6\n"), "{text}");
}

// ---------------------------------------------------------------------------------------------
// Physical parameter ranges, checked before any controller is designed.

#[test]
fn parameters_outside_their_physical_range_are_rejected() {
    for (model, assignment, needle) in [
        ("planar-wip", "g=-9.81", "gravity `g` must be positive for a balancing model, got -9.81"),
        ("planar-wip", "g=0", "gravity `g` must be positive for a balancing model, got 0"),
        ("full-wip", "g=0", "gravity `g` must be positive"),
        ("pendulum", "g=-1", "gravity `g` must be positive"),
        ("two-link-arm", "g=-9.81", "gravity `g` must not be negative, got -9.81"),
        (
            "planar-wip",
            "l=0",
            "`l`, the distance from the pivot to the centre of mass, must be positive, got 0",
        ),
        ("cart-pole", "l=-0.5", "must be positive, got -0.5"),
        (
            "incline-wip",
            "beta=2",
            "slope `beta` must be between -90° and 90° (±1.5708 rad), got 2 rad (114.6°)",
        ),
        ("incline-wip", "beta=-1.5708", "slope `beta` must be between -90° and 90°"),
    ] {
        let o = wip(&["simulate", "-m", model, "--param", assignment]);
        assert_fails(&o, 2, &[&format!("non-physical parameters for {model}: "), needle]);
        assert!(!stderr(&o).contains("LQR"), "refused before the design: {}", stderr(&o));
    }
    // An arm in free fall, or on a space station, is physical.
    assert!(wip(&["simulate", "-m", "two-link-arm", "--param", "g=0", "--duration", "0.1"])
        .status
        .success());
}

// ---------------------------------------------------------------------------------------------
// `wip params`.

/// The table names every parameter with its default, unit and meaning; the TOML reads back
/// through `--params` to the very same run as the defaults.
#[test]
fn params_lists_every_parameter_and_its_toml_reads_back() {
    let o = wip(&["params", "-m", "planar-wip"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.starts_with("planar-wip (PlanarWip): 10 parameters"), "{out}");
    let line = |name: &str| {
        out.lines()
            .find(|l| l.split_whitespace().next() == Some(name))
            .unwrap_or_else(|| panic!("`{name}` in\n{out}"))
            .split_whitespace()
            .collect::<Vec<_>>()
            .join(" ")
    };
    assert_eq!(line("r"), "r 0.08 m Wheel radius r");
    assert_eq!(line("g"), "g 9.81 m/s² Gravitational acceleration g");
    assert_eq!(line("i_w"), "i_w 0.00096 kg·m² Spin inertia of one wheel about its axle I_w");

    let dir = scratch("params-toml");
    let o = wip(&["params", "-m", "planar-wip", "--toml"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let toml = stdout(&o);
    assert!(toml.contains("# Wheel radius r (m)\nr = 0.08\n"), "{toml}");
    std::fs::write(dir.join("p.toml"), toml.replace("m = 5.0", "m = 6.0")).unwrap();
    let run = |extra: &[&str]| {
        let mut args = vec!["simulate", "-m", "planar-wip", "--duration", "0.3", "--csv", "-"];
        args.extend_from_slice(extra);
        let o = wip_in(&dir, &args);
        assert!(o.status.success(), "{}", stderr(&o));
        parse_csv(&stdout(&o)).1
    };
    assert_eq!(run(&["--params", "p.toml"]), run(&["--param", "m=6"]), "the file reads back");
    assert_ne!(run(&["--params", "p.toml"]), run(&[]), "and its edit takes effect");
    for e in ["pendulum", "full-wip", "puma560", "spatial-chain6", "mobile-manipulator"] {
        let o = wip(&["params", "-m", e, "--toml"]);
        std::fs::write(dir.join("all.toml"), stdout(&o)).unwrap();
        let o = wip_in(&dir, &["simulate", "-m", e, "--duration", "0.05", "--params", "all.toml"]);
        assert!(o.status.success(), "{e}: {}", stderr(&o));
    }
}

/// Runs `wip args…` in `dir` as an unprivileged user: as `nobody` through `setpriv` when the
/// tests run as root (root may write anything, so the permission checks would not be tested),
/// directly otherwise. `None` if that is impossible here (root without `setpriv`).
fn wip_unprivileged(dir: &Path, args: &[&str]) -> Option<Output> {
    let uid = Command::new("id").arg("-u").output().ok()?;
    if String::from_utf8_lossy(&uid.stdout).trim() != "0" {
        return Some(wip_in(dir, args));
    }
    Command::new("setpriv")
        .args(["--reuid=65534", "--regid=65534", "--clear-groups", WIP])
        .args(args)
        .current_dir(dir)
        .output()
        .ok()
}

/// Without permission to write the directory or the file, the run fails before it starts
/// (nothing is printed, nothing is created) with the OS error, and the other user's file is not
/// replaced although the directory would allow the rename.
#[test]
fn outputs_without_permission_fail_before_the_run() {
    use std::os::unix::fs::PermissionsExt;
    let dir = scratch("permissions");
    let closed = dir.join("closed");
    let open = dir.join("open");
    std::fs::create_dir_all(&closed).unwrap();
    std::fs::create_dir_all(&open).unwrap();
    for (d, mode) in [(&dir, 0o755), (&closed, 0o555), (&open, 0o777)] {
        std::fs::set_permissions(d, std::fs::Permissions::from_mode(mode)).unwrap();
    }
    std::fs::write(open.join("theirs.csv"), "not yours\n").unwrap();
    std::fs::set_permissions(open.join("theirs.csv"), std::fs::Permissions::from_mode(0o644))
        .unwrap();
    let simulate = ["simulate", "-m", "planar-wip", "--duration", "0.1", "--csv"];
    let Some(o) = wip_unprivileged(&closed, &[&simulate[..], &["out.csv"]].concat()) else {
        eprintln!("skipped: running as root without setpriv, no unprivileged user to test with");
        return;
    };
    if stderr(&o).contains("setpriv") {
        eprintln!("skipped: setpriv cannot change the user here: {}", stderr(&o));
        return;
    }
    assert_fails(&o, 1, &["cannot write `out.csv`: Permission denied"]);
    assert!(stdout(&o).is_empty(), "refused before the run: {}", stdout(&o));
    assert!(leftovers(&closed, &[]).is_empty());
    let o = wip_unprivileged(&open, &[&simulate[..], &["theirs.csv"]].concat()).unwrap();
    assert_fails(&o, 1, &["cannot write `theirs.csv`: Permission denied"]);
    assert_eq!(std::fs::read_to_string(open.join("theirs.csv")).unwrap(), "not yours\n");
    assert!(leftovers(&open, &["theirs.csv"]).is_empty());
}

/// A long run is thinned for the plot, not for the CSV.
#[test]
fn a_long_run_gives_a_small_plot_and_a_full_csv() {
    let dir = scratch("long-plot");
    let o = wip_in(
        &dir,
        &[
            "simulate",
            "-m",
            "planar-wip",
            "--duration",
            "20",
            "--record-every",
            "0.0005",
            "--csv",
            "long.csv",
            "--plot",
            "long.svg",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(read_csv(&dir.join("long.csv")).1.len(), 40001);
    let size = std::fs::metadata(dir.join("long.svg")).unwrap().len();
    assert!(size < 1_500_000, "the SVG has {size} bytes");
}

// ---------------------------------------------------------------------------------------------
// `wip verify --json`, `--markdown`, `--section`.

/// The counts on the text report's coverage line: rows, agree, differ, unexplained, not
/// checkable, definitions.
fn coverage_counts(text: &str) -> [usize; 6] {
    let line = text.lines().find(|l| l.starts_with("chapter coverage:")).expect("coverage line");
    let numbers: Vec<usize> = line
        .split(|c: char| !c.is_ascii_digit())
        .filter(|w| !w.is_empty())
        .map(|w| w.parse().unwrap())
        .collect();
    [numbers[0], numbers[1], numbers[2], numbers[3], numbers[4], numbers[5]]
}

#[test]
fn verify_json_has_every_row_and_the_text_reports_counts() {
    let o = verify_json();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(o));
    let json: serde_json::Value = serde_json::from_str(&stdout(o)).expect("valid JSON");
    let rows = json["rows"].as_array().unwrap();
    // 144 rows over the chapter's sections, then the assumption switch's rows.
    let chapter = rows.iter().filter(|r| r["section"] != "assumptions").count();
    assert_eq!(chapter, 144);
    assert!(rows.len() > 144);
    let count = |status: &str| rows.iter().filter(|r| r["status"] == status).count();
    let c = &json["counts"];
    assert_eq!(c["agree"].as_u64().unwrap() as usize, count("agrees"));
    assert_eq!(c["differ"].as_u64().unwrap() as usize, count("differs"));
    assert_eq!(c["unexplained"].as_u64().unwrap(), 0);
    // Every row cites a chapter equation, remark or property number.
    for r in rows {
        let item = r["item"].as_str().unwrap();
        assert!(item.contains("3."), "row without an equation number: {r}");
    }
    // The text report counts the same rows the same way.
    let text = stdout(&wip(&["verify", "--samples", "1"]));
    let [n, agree, differ, unexplained, not_checkable, definitions] = coverage_counts(&text);
    assert_eq!(n, rows.len());
    assert_eq!(agree, count("agrees"));
    assert_eq!(differ, count("differs"));
    assert_eq!(unexplained, 0);
    assert_eq!(not_checkable, count("not checkable"));
    assert_eq!(definitions, count("definition"));
}

#[test]
fn verify_section_prints_only_that_sections_rows() {
    let o = wip(&["verify", "--section", "3.2", "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let json: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let rows = json["rows"].as_array().unwrap();
    assert!(rows.len() >= 22);
    for r in rows {
        assert_eq!(r["section"], "3.2");
        // Every number cited is one of eqs. 3.1–3.22 (or Remark 3.1).
        let item = r["item"].as_str().unwrap();
        let cited: Vec<u32> = item
            .split("3.")
            .skip(1)
            .map(|w| w.chars().take_while(char::is_ascii_digit).collect::<String>())
            .filter(|w| !w.is_empty())
            .map(|w| w.parse().unwrap())
            .collect();
        assert!(!cited.is_empty(), "{item}");
        assert!(cited.iter().all(|&n| (1..=22).contains(&n)), "{item}");
    }
    let text = stdout(&wip(&["verify", "--section", "3.2"]));
    assert!(text.contains("Sect. 3.2 "), "{text}");
    assert!(!text.contains("Sect. 3.4 ") && !text.contains("Sect. 3.3.5 "), "{text}");
    assert_eq!(coverage_counts(&text)[0], rows.len());
}

#[test]
fn verify_an_unknown_section_lists_the_valid_ones() {
    assert_rejected(
        &["verify", "--section", "3.9"],
        &["--section 3.9", "3.2", "3.3.1", "3.3.5", "3.3.6", "3.4", "assumptions"],
    );
}

#[test]
fn verify_markdown_is_one_table_per_section() {
    let o = wip(&["verify", "--markdown"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let md = stdout(&o);
    let headers = md.lines().filter(|l| l.starts_with("| item | verdict |")).count();
    assert_eq!(headers, 7, "one table per section:\n{md}");
    assert_eq!(md.lines().filter(|l| *l == "|---|---|---|---|---|---|---|---|").count(), 7);
    let table_rows =
        md.lines().filter(|l| l.starts_with("| ") && !l.starts_with("| item ")).count();
    let json: serde_json::Value = serde_json::from_str(&stdout(verify_json())).unwrap();
    assert_eq!(table_rows, json["rows"].as_array().unwrap().len());
    assert!(md.contains("| 3.80 (no reaction) | agrees |"), "{md}");
}

// ---------------------------------------------------------------------------------------------
// URDF files and sources derived at run time: `equations --urdf` and `check`.

/// `path` in the workspace, as an argument.
fn in_workspace(path: &str) -> String {
    format!("{}/../{path}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn equations_of_a_urdf_are_derived_at_run_time() {
    let o = wip(&["equations", "--urdf", &in_workspace("tests/data/urdf/ur5_robot.urdf")]);
    let out = stdout(&o);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(out.contains("(Ur5)\n\nUr5: q = (shoulder_pan_joint, "), "{}", &out[..200]);
    assert!(out.contains("M[1][1] = "), "the mass matrix");
    assert!(out.contains("G[6] = "), "the gravity vector");
    assert!(out.contains("\nconstants: "), "the constants");
    let counts = out.lines().find(|l| l.starts_with("mass_matrix (")).unwrap_or_default();
    assert!(counts.contains(" mul, ") && counts.ends_with(" sin_cos"), "the counts: {counts}");
    let o = wip(&[
        "equations",
        "--urdf",
        &in_workspace("tests/data/urdf_own/pendulum.urdf"),
        "--coordinates",
        "x",
        "--base",
        "trans_x(x)",
        "--latex",
    ]);
    let out = stdout(&o);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(out.starts_with("% wip equations --urdf "), "{out}");
    assert!(out.contains("\\begin{align*}\nM_{11} &= "), "{out}");
    assert!(out.contains("% plan (per generated function"), "{out}");
    assert!(out.is_ascii(), "{out}");
}

#[test]
fn check_reports_the_forms_and_costs_of_a_urdf() {
    // The pendulum: the report's shape is what is checked (the off-axis arm, which the suite
    // derives, takes 9 s to expand in the unoptimized engine of a test build).
    let file = in_workspace("tests/data/urdf_own/pendulum.urdf");
    let o = wip(&["check", &file]);
    let out = stdout(&o);
    assert!(o.status.success(), "{out}\n{}", stderr(&o));
    assert!(out.starts_with(&format!("{file}: `")), "{out}");
    assert!(out.contains("derives; q = ("), "{out}");
    assert!(out.contains(" bytes of tokens; "), "{out}");
    for needle in ["expansion ", "function", "instructions", "mass_matrix", "(chosen by cost)"] {
        assert!(out.contains(needle), "`{needle}` in\n{out}");
    }
}

#[test]
fn check_names_the_line_of_a_urdf_error() {
    let file = in_workspace("tests/ui/cases/urdf/zero_axis.urdf");
    let o = wip(&["check", &file]);
    assert_fails(
        &o,
        1,
        &[&format!("{file}: `R` does not derive"), &format!("{file}:7:5: "), "axis of zero length"],
    );
}

#[test]
fn check_derives_the_models_of_a_rust_source() {
    let o = wip(&["check", &in_workspace("models/src/full_wip.rs")]);
    let out = stdout(&o);
    assert!(o.status.success(), "{out}\n{}", stderr(&o));
    assert!(out.contains("`FullWip` derives; q = (x, y, theta, alpha, theta_r, theta_l)"), "{out}");
    assert!(out.contains("forward_dynamics"), "{out}");
}

#[test]
fn check_names_the_line_of_an_error_in_a_rust_source() {
    let dir = scratch("check-source");
    let source = "use wip_runtime::Model;\n\n#[derive(Model)]\n\
                  #[model(coordinates(alpha), gravity = [0, 0, -g])]\n\
                  #[body(name = arm, frame = [rot_y(beta)], mass = m)]\n\
                  pub struct Arm { pub m: f64, pub g: f64 }\n";
    std::fs::write(dir.join("arm.rs"), source).unwrap();
    let o = wip_in(&dir, &["check", "arm.rs"]);
    assert_fails(&o, 1, &["arm.rs: `Arm` does not derive", "arm.rs:5:"]);
    std::fs::write(dir.join("broken.rs"), "struct A {\n").unwrap();
    assert_fails(&wip_in(&dir, &["check", "broken.rs"]), 1, &["broken.rs does not parse"]);
}

#[test]
fn check_and_equations_refuse_bad_input() {
    let dir = scratch("check-input");
    std::fs::write(dir.join("notes.txt"), "not xml").unwrap();
    std::fs::write(dir.join("page.xml"), "<html/>").unwrap();
    std::fs::write(dir.join("empty.rs"), "fn main() {}\n").unwrap();
    let ur5 = in_workspace("tests/data/urdf/ur5_robot.urdf");
    let cases: &[(&[&str], &[&str])] = &[
        (&["check", "missing.urdf"], &["cannot read missing.urdf"]),
        (&["equations", "--urdf", "missing.urdf"], &["cannot read missing.urdf"]),
        (&["check", "notes.txt"], &["notes.txt is neither a URDF", "nor a Rust source"]),
        (&["check", "page.xml"], &["page.xml is not a URDF: its root element is `<html>`"]),
        (&["check", "empty.rs"], &["no struct with `#[model(...)]` in empty.rs"]),
        (&["equations", "--urdf", &ur5, "--base", "trans_x(x"], &["--base `trans_x(x`: "]),
        (&["equations", "--urdf", &ur5, "--coordinates", "x y"], &["--coordinates `x y`: "]),
        (&["equations", "--base", "trans_x(x)"], &["--base only applies to --urdf FILE"]),
        (&["equations", "--urdf", &ur5, "--model", "pendulum"], &["cannot be used with"]),
        (&["check", "empty.rs", "--gravity", "0, 0, -1"], &["--gravity only applies to a URDF"]),
    ];
    for (args, needles) in cases {
        assert_fails(&wip_in(&dir, args), 2, needles);
    }
    // A URDF that does not derive is bad input to `equations`.
    let zero_axis = in_workspace("tests/ui/cases/urdf/zero_axis.urdf");
    assert_fails(&wip(&["equations", "--urdf", &zero_axis]), 2, &[":7:5: "]);
    assert!(leftovers(&dir, &["notes.txt", "page.xml", "empty.rs"]).is_empty(), "writes nothing");
}
