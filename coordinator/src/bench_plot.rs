//! `bench.svg`: four log–log panels of the bench's medians against the number of agents (2 × 2),
//! drawn as plain SVG (no font or raster dependency; any browser renders it). Each panel's legend
//! sits under its axes, so it never hides a curve.

use crate::bench::Mode;
use crate::bench_report::Row;

const W: f64 = 480.0;
const PLOT_H: f64 = 250.0;
const PAD_L: f64 = 64.0;
const PAD_R: f64 = 16.0;
const PAD_T: f64 = 34.0;
/// Tick labels and the x-axis title under the axes.
const AXIS_H: f64 = 40.0;
const LEGEND_LINE: f64 = 15.0;
const LEGEND_LINES: f64 = 5.0;
const H: f64 = PAD_T + PLOT_H + AXIS_H + LEGEND_LINES * LEGEND_LINE + 8.0;

/// The peer simulator, measured on this machine: gym-pybullet-drones, PID control, one process,
/// 5 drones, 4.3× real time, i.e. 1 / 4.3 = 0.233 s of wall per simulated second. It was
/// measured at N = 5 only, so it is drawn as one point there (a line across N would claim
/// figures nobody measured).
const PEER_N: f64 = 5.0;
const PEER_WALL_PER_SIM_S: f64 = 0.233;

/// How a curve is drawn.
#[derive(Clone, Copy, PartialEq)]
enum Style {
    Solid,
    Dashed,
    /// A diamond per point, no line.
    Diamond,
}

/// One curve: label, colour, style, points (N, value).
struct Curve {
    label: &'static str,
    color: &'static str,
    style: Style,
    points: Vec<(f64, f64)>,
}

fn curve(rows: &[Row], mode: Mode, label: &'static str, color: &'static str, f: impl Fn(&Row) -> Option<f64>) -> Curve {
    // Log axes: a value ≤ 0 (an overhead below the floor's noise) has no place and is left out.
    let points = rows
        .iter()
        .filter(|r| r.mode == mode)
        .filter_map(|r| Some((r.agents as f64, f(r)?)))
        .filter(|p| p.1.is_finite() && p.1 > 0.0)
        .collect();
    Curve { label, color, style: Style::Solid, points }
}

fn dashed(c: Curve) -> Curve {
    Curve { style: Style::Dashed, ..c }
}

/// Decade range covering the positive values.
fn decades(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = v.filter(|x| x.is_finite() && *x > 0.0).fold((f64::INFINITY, 0.0f64), |(a, b), x| (a.min(x), b.max(x)));
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let (a, b) = (lo.log10().floor(), hi.log10().ceil());
    (a, if b > a { b } else { a + 1.0 })
}

/// 10^d as a reader writes it: 0.01, 1, 1000; powers beyond ±4 as 1e5.
fn decade_label(d: i32) -> String {
    match d {
        0..=4 => format!("{}", 10u64.pow(d as u32)),
        -4..=-1 => format!("{:.*}", (-d) as usize, 10f64.powi(d)),
        _ => format!("1e{d}"),
    }
}

fn diamond(x: f64, y: f64, color: &str) -> String {
    format!(
        "<polygon points=\"{x:.1},{:.1} {:.1},{y:.1} {x:.1},{:.1} {:.1},{y:.1}\" fill=\"{color}\"/>\n",
        y - 6.0,
        x + 6.0,
        y + 6.0,
        x - 6.0
    )
}

/// Frame, decade grid and labels, axis titles of the panel at (x0, y0).
fn axes(x0: f64, y0: f64, title: &str, y_label: &str, (xa, xb): (f64, f64), (ya, yb): (f64, f64)) -> String {
    let px = |x: f64| x0 + PAD_L + (x - xa) / (xb - xa) * (W - PAD_L - PAD_R);
    let py = |y: f64| y0 + PAD_T + (yb - y) / (yb - ya) * PLOT_H;
    let (top, bottom, left, right) = (y0 + PAD_T, y0 + PAD_T + PLOT_H, x0 + PAD_L, x0 + W - PAD_R);
    let mut s = format!("<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"14\" text-anchor=\"middle\">{title}</text>\n", x0 + W / 2.0, y0 + 20.0);
    for d in (xa as i32)..=(xb as i32) {
        let x = px(d as f64);
        s.push_str(&format!("<line x1=\"{x:.1}\" x2=\"{x:.1}\" y1=\"{top:.1}\" y2=\"{bottom:.1}\" stroke=\"#e4e4e4\"/>\n"));
        s.push_str(&format!(
            "<text x=\"{x:.1}\" y=\"{:.1}\" font-size=\"11\" text-anchor=\"middle\">{}</text>\n",
            bottom + 15.0,
            decade_label(d)
        ));
    }
    for d in (ya as i32)..=(yb as i32) {
        let y = py(d as f64);
        s.push_str(&format!("<line x1=\"{left:.1}\" x2=\"{right:.1}\" y1=\"{y:.1}\" y2=\"{y:.1}\" stroke=\"#e4e4e4\"/>\n"));
        s.push_str(&format!(
            "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"11\" text-anchor=\"end\">{}</text>\n",
            left - 4.0,
            y + 4.0,
            decade_label(d)
        ));
    }
    s.push_str(&format!(
        "<rect x=\"{left:.1}\" y=\"{top:.1}\" width=\"{:.1}\" height=\"{PLOT_H:.1}\" fill=\"none\" stroke=\"#444\"/>\n",
        right - left
    ));
    s.push_str(&format!(
        "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"12\" text-anchor=\"middle\">agents N</text>\n",
        x0 + W / 2.0,
        bottom + 32.0
    ));
    let (lx, ly) = (x0 + 14.0, y0 + PAD_T + PLOT_H / 2.0);
    s.push_str(&format!(
        "<text x=\"{lx:.1}\" y=\"{ly:.1}\" font-size=\"12\" text-anchor=\"middle\" transform=\"rotate(-90 {lx:.1} {ly:.1})\">{y_label}</text>\n"
    ));
    s
}

/// One curve's line or markers and its legend entry (`slot`-th line under the axes).
fn draw(c: &Curve, slot: usize, x0: f64, y0: f64, to_px: &dyn Fn(f64, f64) -> (f64, f64)) -> String {
    let pts: Vec<(f64, f64)> = c.points.iter().map(|&(x, y)| to_px(x, y)).collect();
    let dash = if c.style == Style::Dashed { " stroke-dasharray=\"6 4\"" } else { "" };
    let mut s = String::new();
    if c.style != Style::Diamond {
        let line: Vec<String> = pts.iter().map(|(x, y)| format!("{x:.1},{y:.1}")).collect();
        s.push_str(&format!("<polyline fill=\"none\" stroke=\"{}\" stroke-width=\"2\"{dash} points=\"{}\"/>\n", c.color, line.join(" ")));
    }
    for &(x, y) in &pts {
        s.push_str(&match c.style {
            Style::Diamond => diamond(x, y, c.color),
            _ => format!("<circle cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"3\" fill=\"{}\"/>\n", c.color),
        });
    }
    let (lx, ly) = (x0 + PAD_L, y0 + PAD_T + PLOT_H + AXIS_H + LEGEND_LINE * (slot as f64 + 0.7));
    s.push_str(&match c.style {
        Style::Diamond => diamond(lx + 12.0, ly - 4.0, c.color),
        _ => format!(
            "<line x1=\"{lx:.1}\" x2=\"{:.1}\" y1=\"{:.1}\" y2=\"{:.1}\" stroke=\"{}\" stroke-width=\"2\"{dash}/>\n",
            lx + 24.0,
            ly - 4.0,
            ly - 4.0,
            c.color
        ),
    });
    s.push_str(&format!("<text x=\"{:.1}\" y=\"{ly:.1}\" font-size=\"11\">{}</text>\n", lx + 32.0, c.label));
    s
}

/// A panel at (x0, y0): axes over the decades of its data, its non-empty curves, their legend.
fn panel(x0: f64, y0: f64, title: &str, y_label: &str, curves: Vec<Curve>) -> String {
    let curves: Vec<Curve> = curves.into_iter().filter(|c| !c.points.is_empty()).collect();
    let xs = decades(curves.iter().flat_map(|c| c.points.iter().map(|p| p.0)));
    let ys = decades(curves.iter().flat_map(|c| c.points.iter().map(|p| p.1)));
    let mut s = axes(x0, y0, title, y_label, xs, ys);
    let to_px = |x: f64, y: f64| {
        let px = x0 + PAD_L + (x.log10() - xs.0) / (xs.1 - xs.0) * (W - PAD_L - PAD_R);
        (px, y0 + PAD_T + (ys.1 - y.log10()) / (ys.1 - ys.0) * PLOT_H)
    };
    for (i, c) in curves.iter().enumerate() {
        s.push_str(&draw(c, i, x0, y0, &to_px));
    }
    s
}

fn wall_panel(rows: &[Row], x0: f64, y0: f64) -> String {
    let peer = Curve {
        label: "peer: gym-pybullet-drones, PID, 1 process, N = 5: 0.233 s/s (4.3× RT)",
        color: "#ff7f0e",
        style: Style::Diamond,
        points: vec![(PEER_N, PEER_WALL_PER_SIM_S)],
    };
    let curves = vec![
        curve(rows, Mode::Multi, "one process per agent (shared memory)", "#1f77b4", |r| Some(r.wall_per_sim_s)),
        curve(rows, Mode::Zenoh, "one process per agent over Zenoh", "#9467bd", |r| Some(r.wall_per_sim_s)),
        curve(rows, Mode::InProcess, "one process, one thread", "#d62728", |r| Some(r.wall_per_sim_s)),
        peer,
    ];
    panel(x0, y0, "wall time per simulated second", "s / s", curves)
}

fn solve_panel(rows: &[Row], x0: f64, y0: f64) -> String {
    let curves = vec![
        curve(rows, Mode::Multi, "processes p50", "#1f77b4", |r| Some(r.solve_p50_us)),
        dashed(curve(rows, Mode::Multi, "processes p99", "#1f77b4", |r| Some(r.solve_p99_us))),
        // The solves' own CPU: the processes' wall p99 above it is preemption.
        dashed(curve(rows, Mode::Multi, "processes p99, thread CPU", "#2ca02c", |r| Some(r.solve_cpu_p99_us).filter(|v| v.is_finite()))),
        curve(rows, Mode::InProcess, "one process p50", "#d62728", |r| Some(r.solve_p50_us)),
        dashed(curve(rows, Mode::InProcess, "one process p99", "#d62728", |r| Some(r.solve_p99_us))),
    ];
    panel(x0, y0, "MPC solve time", "µs", curves)
}

fn cpu_panel(rows: &[Row], x0: f64, y0: f64) -> String {
    let curves = vec![
        curve(rows, Mode::Multi, "processes: overhead (CPU − floor) / agent-tick", "#1f77b4", |r| r.overhead_cpu_us_per_agent_tick),
        curve(rows, Mode::Zenoh, "over Zenoh: overhead / agent-tick", "#9467bd", |r| r.overhead_cpu_us_per_agent_tick),
        curve(rows, Mode::InProcess, "floor: one process, one thread, CPU / agent-tick", "#d62728", |r| r.cpu_per_agent_tick_us),
    ];
    panel(x0, y0, "CPU per agent-tick: overhead beside the floor", "µs", curves)
}

fn memory_panel(rows: &[Row], x0: f64, y0: f64) -> String {
    let curves = vec![
        curve(rows, Mode::Multi, "processes: peak memory (summary.json memory)", "#1f77b4", |r| Some(r.peak_memory_mb)),
        curve(rows, Mode::Multi, "processes: /dev/shm", "#2ca02c", |r| Some(r.shm_mb)),
        curve(rows, Mode::Zenoh, "over Zenoh: peak memory (this host)", "#9467bd", |r| Some(r.peak_memory_mb)),
        curve(rows, Mode::InProcess, "one process: peak RSS", "#d62728", |r| Some(r.rss_total_mb)),
    ];
    panel(x0, y0, "peak memory", "MB", curves)
}

/// The whole figure: wall per simulated second and MPC solve time above, CPU overhead per
/// agent-tick and memory below.
pub fn svg(rows: &[Row]) -> String {
    let panels = [wall_panel(rows, 0.0, 0.0), solve_panel(rows, W, 0.0), cpu_panel(rows, 0.0, H), memory_panel(rows, W, H)];
    format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" font-family=\"sans-serif\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n{}</svg>\n",
        2.0 * W,
        2.0 * H,
        panels.concat()
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decades_are_labelled_as_numbers() {
        let labels: Vec<String> = [-5, -2, 0, 3, 5].into_iter().map(decade_label).collect();
        assert_eq!(labels, ["1e-5", "0.01", "1", "1000", "1e5"]);
    }

    #[test]
    fn the_peer_is_one_point_at_its_n() {
        let svg = svg(&[]);
        assert_eq!(svg.matches("<polygon").count(), 2, "the point and its legend swatch");
        assert!(svg.contains("gym-pybullet-drones"));
    }
}
