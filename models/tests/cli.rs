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
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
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
    assert!(out.contains("\\begin{aligned}"), "{out}");
    assert!(out.contains("m l \\cos(\\alpha)"), "{out}");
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
    assert_rejected(&["simulate", "-m", "planar-wip", "--plot", "run.png"], &["only SVG"]);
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
        &["error: planar-wip fell over at t = 0.46", "`alpha` passed 90°", "complete"],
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
