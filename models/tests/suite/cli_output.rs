//! The unit tests of `wip_models::cli::output` (models/src/cli/output.rs): the CSV and SVG of a
//! run, the thinning of long series for the plot, and how an output file is replaced.

use wip_models::cli::output::{thin, Output, Trajectory, PLOT_BUCKETS};

fn sample() -> Trajectory {
    Trajectory {
        model: "pendulum",
        coordinates: vec!["theta".into()],
        angles: vec![true],
        tilt: Some(0),
        velocities: vec!["theta_dot".into()],
        inputs: vec!["tau".into()],
        controlled: vec![true],
        push: None,
        constrained: false,
        rows: vec![vec![0.0, 1.0, 0.0, 0.0, -5.3], vec![0.01, 0.99, -0.1, f64::NAN, -5.3]],
    }
}

#[test]
fn csv_has_a_header_and_one_line_per_sample() {
    let csv = sample().to_csv(&["integrator: RK4".into()]);
    let lines: Vec<&str> = csv.lines().skip(1).collect();
    assert!(csv.starts_with("# integrator: RK4\n"));
    assert_eq!(lines[0], "t,theta,theta_dot,tau,energy");
    assert_eq!(lines.len(), 3);
    assert_eq!(lines[2], "0.01,0.99,-0.1,NaN,-5.3");
}

#[test]
fn svg_is_a_document() {
    let svg = sample().to_svg(Some((0.01, "fell over"))).unwrap();
    assert!(svg.contains("stopped at t = 0.010 s"), "the early stop is marked");
    assert!(svg.contains("tilt theta (deg)") && svg.contains("input torques (N·m)"));
    assert!(!svg.contains(">-0.0<") && !svg.contains(">-0<"), "no negative zero ticks");
    assert!(svg.starts_with("<svg") || svg.starts_with("<?xml"), "{}", &svg[..40]);
    assert!(svg.contains("theta"));
}

#[test]
fn a_long_series_is_thinned_to_its_extremes() {
    let n = 100_000;
    let time: Vec<f64> = (0..n).map(|i| i as f64).collect();
    let mut ys = vec![0.0; n];
    ys[54_321] = 7.0;
    ys[77_777] = -3.0;
    let points = thin(&time, &ys);
    assert!(points.len() <= 2 * PLOT_BUCKETS + 1, "{}", points.len());
    assert!(points.contains(&(54_321.0, 7.0)) && points.contains(&(77_777.0, -3.0)));
    assert!(points.windows(2).all(|w| w[0].0 < w[1].0), "in time order");
    assert_eq!(points.last(), Some(&(99_999.0, 0.0)));
    assert_eq!(thin(&time[..10], &ys[..10]).len(), 10, "short series are drawn whole");
}

#[test]
fn a_regular_file_is_replaced_whole_and_the_temporary_file_goes() {
    let dir = std::env::temp_dir().join(format!("wip-output-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("out.csv");
    Output::prepare("--csv", &path).unwrap().write(b"one").unwrap();
    let unused = Output::prepare("--csv", &path).unwrap();
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 2, "the temporary file exists");
    drop(unused);
    Output::prepare("--csv", &path).unwrap().write(b"two").unwrap();
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "two");
    let leftovers = std::fs::read_dir(&dir).unwrap().count();
    assert_eq!(leftovers, 1, "no temporary file is left behind");
    assert!(Output::prepare("--csv", &dir.join("missing/out.csv")).is_err());
    std::fs::remove_dir_all(&dir).unwrap();
}
