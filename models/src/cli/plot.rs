//! The plot of a run (`wip simulate --plot FILE.svg|FILE.png`), drawn for a report: one
//! physical quantity per panel with its unit on the axis, the legend beside the plot area (never
//! over the data), ticks without `-0.0`, the controller's inputs and the disturbance on panels of
//! their own, the Okabe–Ito colours (distinguishable with every common colour-vision deficiency),
//! and an early stop marked on every panel.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::output::Trajectory;

/// Okabe & Ito (2008), "Color Universal Design": blue, vermillion, bluish green, reddish purple,
/// orange, sky blue, black. Yellow is left out: it does not show on white.
const PALETTE: [RGBColor; 7] = [
    RGBColor(0x00, 0x72, 0xB2),
    RGBColor(0xD5, 0x5E, 0x00),
    RGBColor(0x00, 0x9E, 0x73),
    RGBColor(0xCC, 0x79, 0xA7),
    RGBColor(0xE6, 0x9F, 0x00),
    RGBColor(0x56, 0xB4, 0xE9),
    RGBColor(0x00, 0x00, 0x00),
];

/// The stop marker: a grey that no line of the palette has.
const STOP: RGBColor = RGBColor(0x66, 0x66, 0x66);

/// Pixels: the whole width, one panel's height, and the legend column right of each plot area.
pub const WIDTH: u32 = 1000;
const PANEL_HEIGHT: u32 = 210;
const LEGEND_WIDTH: u32 = 190;

/// The font every text uses: DejaVu Sans, embedded, measures the text and draws it in a PNG; an
/// SVG names the family and its viewer picks its own sans-serif.
pub const FONT: &str = "sans-serif";

/// Registers the embedded font with plotters, once.
fn register_font() -> Result<(), String> {
    static REGISTERED: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        let bytes: &'static [u8] = include_bytes!("../../assets/DejaVuSans.ttf");
        plotters::style::register_font(FONT, FontStyle::Normal, bytes).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err("the embedded font cannot be read".into())
    }
}

/// One line: its legend entry, values at the samples' times, and dashed for a disturbance.
struct Line {
    name: String,
    ys: Vec<f64>,
    dashed: bool,
}

/// One panel: one physical quantity in one unit.
struct Panel {
    quantity: String,
    unit: &'static str,
    lines: Vec<Line>,
}

/// What a velocity is, from its name: the derivative of a coordinate (`x_dot`, or the
/// coordinate's own name for a model's chosen velocities), `v` (m/s) or `omega` (rad/s).
fn velocity_is_angle(t: &Trajectory, name: &str) -> Option<bool> {
    let base = name.strip_suffix("_dot").unwrap_or(name);
    if let Some(i) = t.coordinates.iter().position(|c| c == base) {
        return Some(t.angles[i]);
    }
    match name {
        "v" => Some(false),
        "omega" => Some(true),
        _ => None,
    }
}

/// An input's unit: `tau…` are torques, the others forces.
fn input_unit(name: &str) -> &'static str {
    if name.starts_with("tau") {
        "N·m"
    } else {
        "N"
    }
}

/// The panels of `t`, empty ones left out.
fn panels(t: &Trajectory) -> Vec<Panel> {
    let nq = t.coordinates.len();
    let nv = t.velocities.len();
    let degrees = 180.0 / std::f64::consts::PI;
    let column =
        |c: usize, scale: f64| -> Vec<f64> { t.rows.iter().map(|r| r[c] * scale).collect() };
    let line = |name: &str, ys: Vec<f64>, dashed: bool| Line { name: name.to_string(), ys, dashed };
    let mut panels = Vec::new();
    let mut push = |quantity: &str, unit: &'static str, lines: Vec<Line>| {
        if !lines.is_empty() {
            panels.push(Panel { quantity: quantity.to_string(), unit, lines });
        }
    };
    if let Some(i) = t.tilt {
        let name = &t.coordinates[i];
        push(&format!("tilt {name}"), "deg", vec![line(name, column(1 + i, degrees), false)]);
    }
    let coordinates = |angle: bool, scale: f64| -> Vec<Line> {
        (0..nq)
            .filter(|&i| t.angles[i] == angle && Some(i) != t.tilt)
            .map(|i| line(&t.coordinates[i], column(1 + i, scale), false))
            .collect()
    };
    let angles = if t.tilt.is_some() { "other angles" } else { "angles" };
    push(angles, "deg", coordinates(true, degrees));
    push("positions", "m", coordinates(false, 1.0));
    let velocities = |kind: Option<bool>, scale: f64| -> Vec<Line> {
        (0..nv)
            .filter(|&i| velocity_is_angle(t, &t.velocities[i]) == kind)
            .map(|i| line(&t.velocities[i], column(1 + nq + i, scale), false))
            .collect()
    };
    push("angular velocities", "deg/s", velocities(Some(true), degrees));
    push("velocities", "m/s", velocities(Some(false), 1.0));
    push("other velocities", "SI", velocities(None, 1.0));
    let inputs = |controlled: bool, unit: &str| -> Vec<Line> {
        (0..t.inputs.len())
            .filter(|&j| t.controlled[j] == controlled && input_unit(&t.inputs[j]) == unit)
            .map(|j| line(&t.inputs[j], column(1 + nq + nv + j, 1.0), !controlled))
            .collect()
    };
    push("input torques", "N·m", inputs(true, "N·m"));
    push("input forces", "N", inputs(true, "N"));
    let disturbances_n = inputs(false, "N");
    let disturbances_nm = inputs(false, "N·m");
    match t.push {
        // The push enters through disturbance inputs of its own: those are the disturbance.
        _ if !disturbances_n.is_empty() || !disturbances_nm.is_empty() => {
            push("disturbance forces", "N", disturbances_n);
            push("disturbance torques", "N·m", disturbances_nm);
        }
        // Otherwise it is added to the inputs above; shown here on its own as well.
        Some(p) => {
            let ys = t
                .rows
                .iter()
                .map(|r| if r[0] >= p.start && r[0] < p.start + p.duration { p.value } else { 0.0 })
                .collect();
            let unit = if t.angles.iter().all(|&a| a) { "N·m" } else { "N" };
            push("disturbance (push)", unit, vec![line("push", ys, true)]);
        }
        None => {}
    }
    panels
}

/// The figure's size in pixels for `t`.
pub fn size(t: &Trajectory) -> (u32, u32) {
    (WIDTH, PANEL_HEIGHT * panels(t).len() as u32 + 30)
}

/// Draws `t` on `root`, an area of [`size`]; `stop = (t, why)` for a run that ended early.
///
/// # Errors
/// The backend's message if drawing fails.
pub fn draw<DB: DrawingBackend>(
    t: &Trajectory,
    stop: Option<(f64, &str)>,
    root: &DrawingArea<DB, Shift>,
) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    register_font()?;
    let panels = panels(t);
    let time: Vec<f64> = t.rows.iter().map(|r| r[0]).collect();
    let (t0, t1) = match (time.first(), time.last()) {
        (Some(&a), Some(&b)) if b > a => (a, b),
        (Some(&a), _) => (a, a + 1.0),
        _ => (0.0, 1.0),
    };
    root.fill(&WHITE).map_err(err)?;
    let (title, body) = root.split_vertically(30);
    let note = stop.map_or(String::new(), |(at, why)| {
        format!(", stopped at t = {at:.3} s ({why}; grey line)")
    });
    title
        .draw(&Text::new(
            format!("{}: simulated run{note}", t.model),
            (12, 8),
            (FONT, 17).into_font().color(&BLACK),
        ))
        .map_err(err)?;
    let areas = body.split_evenly((panels.len().max(1), 1));
    let x_step = nice_step(t1 - t0);
    for (index, (area, panel)) in areas.iter().zip(&panels).enumerate() {
        let (plot, legend) = area.split_horizontally(WIDTH - LEGEND_WIDTH);
        let (lo, hi) =
            widen(super::output::range(panel.lines.iter().flat_map(|l| l.ys.iter().copied())));
        let y_step = nice_step(hi - lo);
        let last = index + 1 == panels.len();
        let mut chart = ChartBuilder::on(&plot)
            .margin_top(6)
            .margin_bottom(4)
            .margin_left(8)
            .margin_right(16)
            .x_label_area_size(if last { 40 } else { 22 })
            .y_label_area_size(78)
            .build_cartesian_2d(t0..t1, lo..hi)
            .map_err(err)?;
        let x_formatter = |v: &f64| tick(*v, x_step);
        let y_formatter = |v: &f64| tick(*v, y_step);
        let mut mesh = chart.configure_mesh();
        mesh.x_labels(10)
            .y_labels(6)
            .x_label_formatter(&x_formatter)
            .y_label_formatter(&y_formatter)
            .y_desc(format!("{} ({})", panel.quantity, panel.unit))
            .axis_desc_style((FONT, 14))
            .label_style((FONT, 13))
            .bold_line_style(BLACK.mix(0.08))
            .light_line_style(WHITE.mix(0.0));
        if last {
            mesh.x_desc("time t (s)");
        }
        mesh.draw().map_err(err)?;
        if lo < 0.0 && hi > 0.0 {
            let zero = PathElement::new([(t0, 0.0), (t1, 0.0)], BLACK.mix(0.35).stroke_width(1));
            chart.draw_series(std::iter::once(zero)).map_err(err)?;
        }
        if let Some((at, _)) = stop {
            let mark = PathElement::new([(at, lo), (at, hi)], STOP.stroke_width(2));
            chart.draw_series(std::iter::once(mark)).map_err(err)?;
        }
        for (k, line) in panel.lines.iter().enumerate() {
            let style = PALETTE[k % PALETTE.len()].stroke_width(2);
            let points = super::output::thin(&time, &line.ys);
            if line.dashed {
                chart.draw_series(DashedLineSeries::new(points, 8, 5, style)).map_err(err)?;
            } else {
                chart.draw_series(LineSeries::new(points, style)).map_err(err)?;
            }
        }
        // The legend: its own column right of the plot area, so it never covers a curve.
        let font = (FONT, 14).into_font().color(&BLACK);
        let mut y = 14;
        for (k, line) in panel.lines.iter().enumerate() {
            let style = PALETTE[k % PALETTE.len()].stroke_width(3);
            if line.dashed {
                legend.draw(&PathElement::new([(6, y), (14, y)], style)).map_err(err)?;
                legend.draw(&PathElement::new([(20, y), (28, y)], style)).map_err(err)?;
            } else {
                legend.draw(&PathElement::new([(6, y), (28, y)], style)).map_err(err)?;
            }
            legend.draw(&Text::new(line.name.clone(), (36, y - 8), font.clone())).map_err(err)?;
            y += 20;
        }
        if stop.is_some() {
            legend.draw(&PathElement::new([(6, y), (28, y)], STOP.stroke_width(2))).map_err(err)?;
            legend.draw(&Text::new("stop", (36, y - 8), font.clone())).map_err(err)?;
        }
    }
    root.present().map_err(err)?;
    Ok(())
}

/// A constant panel (a saturated input, no push) gets a range of ±10 % of its value, at least
/// ±1, so its ticks are a few round numbers rather than the digits of rounding noise.
// pub for the tests in models/tests/suite/cli_plot.rs
#[doc(hidden)]
pub fn widen((lo, hi): (f64, f64)) -> (f64, f64) {
    let scale = lo.abs().max(hi.abs()).max(1.0);
    if hi - lo > 1e-6 * scale {
        return (lo, hi);
    }
    let centre = 0.5 * (lo + hi);
    let half = (0.1 * centre.abs()).max(1.0);
    (centre - half, centre + half)
}

/// A tick step near a sixth of `span`: 1, 2 or 5 times a power of ten.
// pub for the tests in models/tests/suite/cli_plot.rs
#[doc(hidden)]
pub fn nice_step(span: f64) -> f64 {
    if !(span.is_finite() && span > 0.0) {
        return 1.0;
    }
    let raw = span / 6.0;
    let power = 10f64.powf(raw.log10().floor());
    let m = raw / power;
    power
        * if m < 1.5 {
            1.0
        } else if m < 3.5 {
            2.0
        } else if m < 7.5 {
            5.0
        } else {
            10.0
        }
}

/// A tick label with as many decimals as `step` needs, and `0` for zero, never `-0.0`.
pub fn tick(v: f64, step: f64) -> String {
    let decimals = if step > 0.0 && step < 1.0 {
        ((-step.log10()).ceil().max(0.0) as usize).min(12)
    } else {
        0
    };
    let s = format!("{v:.decimals$}");
    match s.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => s,
    }
}
