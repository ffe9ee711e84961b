//! `bench.svg`: log–log panels of the bench's medians against the number of agents, drawn as
//! plain SVG (no font or raster dependency; any browser renders it).

use crate::bench::Mode;
use crate::bench_report::Row;

const W: f64 = 460.0;
const H: f64 = 320.0;
const PAD_L: f64 = 64.0;
const PAD_R: f64 = 16.0;
const PAD_T: f64 = 34.0;
const PAD_B: f64 = 46.0;

/// One curve: label, colour, points (N, value).
struct Curve {
    label: &'static str,
    color: &'static str,
    points: Vec<(f64, f64)>,
}

fn curve(rows: &[Row], mode: Mode, label: &'static str, color: &'static str, f: impl Fn(&Row) -> f64) -> Curve {
    let points = rows.iter().filter(|r| r.mode == mode).map(|r| (r.agents as f64, f(r))).filter(|p| p.1.is_finite() && p.1 > 0.0).collect();
    Curve { label, color, points }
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

fn panel(x0: f64, title: &str, y_label: &str, curves: &[Curve]) -> String {
    let (xa, xb) = decades(curves.iter().flat_map(|c| c.points.iter().map(|p| p.0)));
    let (ya, yb) = decades(curves.iter().flat_map(|c| c.points.iter().map(|p| p.1)));
    let px = |x: f64| x0 + PAD_L + (x.log10() - xa) / (xb - xa) * (W - PAD_L - PAD_R);
    let py = |y: f64| PAD_T + (yb - y.log10()) / (yb - ya) * (H - PAD_T - PAD_B);
    let mut s = format!("<text x=\"{:.1}\" y=\"20\" font-size=\"14\" text-anchor=\"middle\">{title}</text>\n", x0 + W / 2.0);
    s.push_str(&format!(
        "<rect x=\"{:.1}\" y=\"{PAD_T}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"none\" stroke=\"#444\"/>\n",
        x0 + PAD_L,
        W - PAD_L - PAD_R,
        H - PAD_T - PAD_B
    ));
    for d in (xa as i32)..=(xb as i32) {
        let x = px(10f64.powi(d));
        s.push_str(&format!("<text x=\"{x:.1}\" y=\"{:.1}\" font-size=\"11\" text-anchor=\"middle\">1e{d}</text>\n", H - PAD_B + 16.0));
    }
    for d in (ya as i32)..=(yb as i32) {
        let y = py(10f64.powi(d));
        s.push_str(&format!("<line x1=\"{:.1}\" x2=\"{:.1}\" y1=\"{y:.1}\" y2=\"{y:.1}\" stroke=\"#ddd\"/>\n", x0 + PAD_L, x0 + W - PAD_R));
        s.push_str(&format!(
            "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"11\" text-anchor=\"end\">1e{d}</text>\n",
            x0 + PAD_L - 4.0,
            y + 4.0
        ));
    }
    s.push_str(&format!("<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"12\" text-anchor=\"middle\">agents N</text>\n", x0 + W / 2.0, H - 8.0));
    s.push_str(&format!(
        "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"12\" text-anchor=\"middle\" transform=\"rotate(-90 {:.1} {:.1})\">{y_label}</text>\n",
        x0 + 14.0,
        H / 2.0,
        x0 + 14.0,
        H / 2.0
    ));
    for (i, c) in curves.iter().enumerate() {
        let pts: Vec<String> = c.points.iter().map(|&(x, y)| format!("{:.1},{:.1}", px(x), py(y))).collect();
        s.push_str(&format!("<polyline fill=\"none\" stroke=\"{}\" stroke-width=\"2\" points=\"{}\"/>\n", c.color, pts.join(" ")));
        for &(x, y) in &c.points {
            s.push_str(&format!("<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"3\" fill=\"{}\"/>\n", px(x), py(y), c.color));
        }
        let ly = PAD_T + 14.0 + 14.0 * i as f64;
        s.push_str(&format!(
            "<text x=\"{:.1}\" y=\"{ly:.1}\" font-size=\"11\" fill=\"{}\">{}</text>\n",
            x0 + PAD_L + 8.0,
            c.color,
            c.label
        ));
    }
    s
}

/// The whole figure: wall time per simulated second, tick latency, memory.
pub fn svg(rows: &[Row]) -> String {
    let panels = [
        panel(
            0.0,
            "wall time per simulated second",
            "s / s",
            &[
                curve(rows, Mode::Multi, "multi-process", "#1f77b4", |r| r.wall_per_sim_s),
                curve(rows, Mode::InProcess, "in-process", "#d62728", |r| r.wall_per_sim_s),
                curve(rows, Mode::Zenoh, "processes over Zenoh", "#9467bd", |r| r.wall_per_sim_s),
            ],
        ),
        panel(
            W,
            "lockstep latency per MPC period",
            "µs",
            &[
                curve(rows, Mode::Multi, "multi p50", "#1f77b4", |r| r.period_p50_us),
                curve(rows, Mode::Multi, "multi p99", "#6baed6", |r| r.period_p99_us),
                curve(rows, Mode::InProcess, "in-process p50", "#d62728", |r| r.period_p50_us),
                curve(rows, Mode::Zenoh, "Zenoh p50", "#9467bd", |r| r.period_p50_us),
            ],
        ),
        panel(
            2.0 * W,
            "memory (peak RSS, /dev/shm)",
            "MB",
            &[
                curve(rows, Mode::Multi, "multi RSS total", "#1f77b4", |r| r.rss_total_mb),
                curve(rows, Mode::InProcess, "in-process RSS", "#d62728", |r| r.rss_total_mb),
                curve(rows, Mode::Multi, "multi /dev/shm", "#2ca02c", |r| r.shm_mb),
            ],
        ),
    ];
    format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{H}\" font-family=\"sans-serif\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n{}</svg>\n",
        3.0 * W,
        panels.concat()
    )
}
