//! The report's figures, built from one run or several overlaid ones: colour per agent always,
//! stroke per run when there is more than one.

mod chapter3;
mod errors;
mod links;
mod six_dof;
mod solver;
mod state;

use crate::analysis::Analysed;
use crate::palette;
use crate::plot::{Figure, LegendEntry, Mark, Stroke};

/// Width of every figure, px.
pub const WIDTH: u32 = 1200;
/// Height of one row of panels, px.
pub const ROW_HEIGHT: u32 = 300;
/// Label of the time axis.
pub const TIME: &str = "t [s]";

/// Every figure of the report, in reading order: link weights, outputs, paths (3-D outputs),
/// formation error, estimation errors, inputs, MPC; then, for a 6-DOF run, Chapter 5's paths,
/// position errors, attitude, thrust and estimates; for a Chapter 3 run, its tracking error,
/// inputs against their sets and estimates.
pub fn all(runs: &[Analysed]) -> Vec<Figure> {
    let mut out = vec![links::weights(runs), state::outputs(runs)];
    out.extend(state::paths(runs));
    out.extend([errors::formation(runs), errors::estimation(runs), state::inputs(runs), solver::mpc(runs)]);
    out.extend(six_dof::all(runs));
    out.extend(chapter3::all(runs));
    out
}

/// Stroke of run `k` of an overlay (solid for a single run).
fn stroke(k: usize) -> Stroke {
    palette::run_stroke(k)
}

/// Agents 1..=M (largest M among the runs), then the runs' strokes when overlaid.
fn legend(runs: &[Analysed], extra: &[LegendEntry]) -> Vec<LegendEntry> {
    let m = runs.iter().map(|r| r.run.n_agents()).max().unwrap_or(0);
    let mut out: Vec<LegendEntry> =
        (1..=m).map(|i| LegendEntry { label: format!("agent {i}"), color: palette::agent(i), mark: Mark::Line(Stroke::Solid) }).collect();
    out.extend_from_slice(extra);
    if runs.len() > 1 {
        out.extend(runs.iter().enumerate().map(|(k, r)| LegendEntry {
            label: r.run.label.clone(),
            color: palette::NEUTRAL,
            mark: Mark::Line(stroke(k)),
        }));
    }
    out
}

/// "ξ₀ + Δᵢ (desired)" in grey dashes.
fn desired_entry() -> LegendEntry {
    LegendEntry { label: "ξ₀ + Δᵢ (desired)".into(), color: palette::LEADER, mark: Mark::Line(Stroke::Dashed) }
}

/// Figure of `panels` stacked in `columns`, height from the number of rows.
fn figure(stem: &str, title: String, caption: &str, legend: Vec<LegendEntry>, panels: Vec<crate::plot::Panel>, columns: usize) -> Figure {
    figure_with_rows(stem, title, caption, legend, panels, columns, ROW_HEIGHT)
}

/// [`figure`] with a chosen height per row of panels, px.
fn figure_with_rows(
    stem: &str,
    title: String,
    caption: &str,
    legend: Vec<LegendEntry>,
    panels: Vec<crate::plot::Panel>,
    columns: usize,
    row_height: u32,
) -> Figure {
    let rows = panels.len().div_ceil(columns.max(1)).max(1) as u32;
    let legend_rows = legend.len().div_ceil(6) as u32;
    Figure {
        stem: stem.to_string(),
        title,
        caption: caption.to_string(),
        legend,
        panels,
        columns,
        width: WIDTH,
        height: 70 + legend_rows * 26 + rows * row_height,
    }
}

/// Title suffix naming the run(s).
fn runs_title(runs: &[Analysed]) -> String {
    let names: Vec<&str> = runs.iter().map(|r| r.run.label.as_str()).collect();
    names.join(" vs ")
}
