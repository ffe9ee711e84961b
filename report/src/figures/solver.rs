//! MPC solve time, iterations and status at every MPC instant.

use super::{figure, legend, runs_title, stroke, TIME};
use crate::analysis::Analysed;
use crate::palette;
use crate::plot::{Figure, Mark, Panel, Series};

/// Status names of `mpc.csv`, bottom to top of the status panel.
pub const STATUSES: [&str; 8] =
    ["solved", "almost_solved", "max_iterations", "max_time", "infeasible", "numerical_error", "non_finite", "baseline"];

/// Solve time [ms], iterations and status per agent over time.
pub fn mpc(runs: &[Analysed]) -> Figure {
    let recorded = runs.iter().any(|a| a.run.mpc.iter().any(|m| m.solve_us.iter().any(|v| v.is_finite())));
    let time_title = if recorded { "Wall-clock solve time" } else { "Wall-clock solve time (not recorded in this run)" };
    let mut time = Panel::new(time_title, TIME, "solve time [ms]");
    let mut iterations = Panel::new("Solver iterations", TIME, "iterations");
    let mut status = Panel::new("Status (other than solved: the feasible law (6.15) was applied)", TIME, "");
    status.y_categories = Some(STATUSES.iter().map(|s| s.to_string()).collect());
    for (k, a) in runs.iter().enumerate() {
        let m = a.run.mpc.len().max(1) as f64;
        for (idx, tr) in a.run.mpc.iter().enumerate() {
            let c = palette::agent(idx + 1);
            let ms: Vec<f64> = tr.solve_us.iter().map(|us| us / 1000.0).collect();
            time.series.push(Series::from_columns(c, stroke(k), 1, &tr.t, &ms));
            time.series.push(Series { color: c, mark: Mark::Dots(2), width: 1, points: zip(&tr.t, &ms) });
            iterations.series.push(Series::from_columns(c, stroke(k), 1, &tr.t, &tr.iterations));
            // Agents side by side within a status row, so that coinciding instants stay visible.
            let offset = (idx as f64 + 0.5) / m * 0.6 - 0.3 + 0.08 * k as f64;
            let levels: Vec<f64> = tr.status.iter().map(|s| status_level(s) + offset).collect();
            status.series.push(Series { color: c, mark: Mark::Dots(2), width: 1, points: zip(&tr.t, &levels) });
        }
    }
    figure(
        "mpc",
        format!("LMPC solver: time, iterations and status — {}", runs_title(runs)),
        "Wall-clock time and iterations of each agent's QP solve at every MPC instant, and its status.",
        legend(runs, &[]),
        vec![time, iterations, status],
        1,
    )
}

/// Row of a status name in the status panel (unknown names: NaN, not drawn).
pub fn status_level(name: &str) -> f64 {
    STATUSES.iter().position(|s| *s == name).map_or(f64::NAN, |p| p as f64)
}

fn zip(a: &[f64], b: &[f64]) -> Vec<(f64, f64)> {
    a.iter().copied().zip(b.iter().copied()).collect()
}
