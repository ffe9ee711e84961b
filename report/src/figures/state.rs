//! Outputs against ξ₀ + Δᵢ per axis (Figures 6.3/6.9), plane views of 3-D paths (Figure 6.9) and
//! applied inputs with their bounds (Figures 6.6/6.11).

use super::{desired_entry, figure, figure_with_rows, legend, runs_title, stroke, TIME};
use crate::analysis::Analysed;
use crate::palette;
use crate::plot::{Figure, LegendEntry, Mark, Panel, Series, Stroke};
use crate::reference::output_dim;

/// One panel per output axis: y_i solid in the agent's colour, ξ₀ + Δᵢ grey dashed.
pub fn outputs(runs: &[Analysed]) -> Figure {
    let labels = runs[0].output_labels();
    let panels = labels
        .iter()
        .enumerate()
        .map(|(c, label)| {
            let mut p = Panel::new(format!("{label}: follower and desired"), TIME, label.clone());
            for (k, a) in runs.iter().enumerate() {
                for (idx, tr) in a.run.agents.iter().enumerate() {
                    let i = idx + 1;
                    if c >= tr.x.len() {
                        continue;
                    }
                    if k == 0 {
                        p.series.push(Series::from_columns(
                            palette::LEADER,
                            Stroke::Dashed,
                            2,
                            &a.leader.t,
                            &a.leader.desired(&a.run.scenario, i, c),
                        ));
                    }
                    p.series.push(Series::from_columns(palette::agent(i), stroke(k), 2, &tr.t, &tr.x[c]));
                }
            }
            p
        })
        .collect();
    figure(
        "outputs",
        format!("Formation tracking: outputs yᵢ vs ξ₀ + Δᵢ — {}", runs_title(runs)),
        "Each follower's output (solid, agent colour) against the leader shifted by its desired displacement (grey dashes).",
        legend(runs, &[desired_entry()]),
        panels,
        1,
    )
}

/// Plane views x–y, x–z, y–z of the 3-D paths; None when the outputs are not 3-D.
pub fn paths(runs: &[Analysed]) -> Option<Figure> {
    let s = &runs[0].run.scenario;
    if (1..=s.n_agents()).any(|i| output_dim(s, i) != 3) {
        return None;
    }
    let names = ["ζx [m]", "ζy [m]", "ζz [m]"];
    let panels = [(0, 1), (0, 2), (1, 2)].iter().map(|&(a, b)| plane_view(runs, a, b, names[a], names[b])).collect();
    let leader = LegendEntry { label: "leader ξ₀".into(), color: palette::NEUTRAL, mark: Mark::Line(Stroke::LongDashed) };
    let end = LegendEntry { label: "final position".into(), color: palette::NEUTRAL, mark: Mark::Dots(5) };
    Some(figure_with_rows(
        "paths",
        format!("Paths in three plane views — {}", runs_title(runs)),
        "Top (x–y) and side views of every follower's path, the desired paths ξ₀ + Δᵢ (grey dashes) and the leader (dark grey).",
        legend(runs, &[desired_entry(), leader, end]),
        panels,
        3,
        460,
    ))
}

fn plane_view(runs: &[Analysed], a: usize, b: usize, xa: &str, xb: &str) -> Panel {
    let mut p =
        Panel::new(format!("{} – {} plane", &xa[..xa.find(' ').unwrap_or(xa.len())], &xb[..xb.find(' ').unwrap_or(xb.len())]), xa, xb);
    p.equal_aspect = true;
    for (k, run) in runs.iter().enumerate() {
        let s = &run.run.scenario;
        if k == 0 {
            for i in 1..=s.n_agents() {
                p.series.push(Series::from_columns(
                    palette::LEADER,
                    Stroke::Dashed,
                    1,
                    &run.leader.desired(s, i, a),
                    &run.leader.desired(s, i, b),
                ));
            }
            p.series.push(Series::from_columns(palette::NEUTRAL, Stroke::LongDashed, 2, &run.leader.xi0[a], &run.leader.xi0[b]));
        }
        for (idx, tr) in run.run.agents.iter().enumerate() {
            p.series.push(Series::from_columns(palette::agent(idx + 1), stroke(k), 2, &tr.x[a], &tr.x[b]));
            if let (Some(x), Some(y)) = (tr.x[a].last(), tr.x[b].last()) {
                p.series.push(Series { color: palette::agent(idx + 1), mark: Mark::Dots(5), width: 1, points: vec![(*x, *y)] });
            }
        }
    }
    p
}

/// One panel per applied input, with each agent's bounds u_min/u_max (dark grey dashes).
pub fn inputs(runs: &[Analysed]) -> Figure {
    let labels = runs[0].input_labels();
    let panels = labels
        .iter()
        .enumerate()
        .map(|(c, label)| {
            let mut p = Panel::new(format!("{label}: applied input and bounds"), TIME, label.clone());
            for (k, a) in runs.iter().enumerate() {
                if k == 0 {
                    p.series.extend(bound_lines(a, c));
                }
                for (idx, tr) in a.run.agents.iter().enumerate() {
                    if let Some(u) = tr.u.get(c) {
                        p.series.push(Series::from_columns(palette::agent(idx + 1), stroke(k), 1, &tr.t, u));
                    }
                }
            }
            p
        })
        .collect();
    let bound = LegendEntry { label: "u_min, u_max".into(), color: palette::BOUND, mark: Mark::Line(Stroke::Dashed) };
    figure(
        "inputs",
        format!("Applied inputs and their bounds — {}", runs_title(runs)),
        "Inputs applied to each follower; dashed lines are the bounds u_min and u_max of (6.3).",
        legend(runs, &[bound]),
        panels,
        1,
    )
}

/// Horizontal lines at the distinct bounds of input c over the agents.
fn bound_lines(a: &Analysed, c: usize) -> Vec<Series> {
    let (t0, t1) = (a.leader.t.first().copied().unwrap_or(0.0), a.leader.t.last().copied().unwrap_or(1.0));
    let mut levels: Vec<f64> = a.run.scenario.agents.iter().flat_map(|s| [s.u_min.get(c), s.u_max.get(c)]).flatten().copied().collect();
    levels.sort_by(f64::total_cmp);
    levels.dedup_by(|x, y| (*x - *y).abs() < 1e-12);
    levels.into_iter().map(|v| Series::line(palette::BOUND, Stroke::Dashed, 1, vec![(t0, v), (t1, v)])).collect()
}
