//! Formation tracking error (Figures 6.4/6.10) and observer estimation errors (Figure 6.5).

use super::{figure, legend, runs_title, stroke, TIME};
use crate::analysis::Analysed;
use crate::palette;
use crate::plot::{Figure, Panel, Series};
use crate::run::AgentTrace;

/// A panel with one line per agent (and per run) of the chosen column.
fn per_agent_panel(runs: &[Analysed], title: &str, y_label: &str, column: fn(&AgentTrace) -> &[f64]) -> Panel {
    let mut p = Panel::new(title, TIME, y_label);
    for (k, a) in runs.iter().enumerate() {
        for (idx, tr) in a.run.agents.iter().enumerate() {
            p.series.push(Series::from_columns(palette::agent(idx + 1), stroke(k), 2, &tr.t, column(tr)));
        }
    }
    p
}

/// ‖xᵢ − ξ₀ − Δᵢ‖ per agent, linear and log scale.
pub fn formation(runs: &[Analysed]) -> Figure {
    let title = "Formation error ‖xᵢ − ξ₀ − Δᵢ‖";
    let linear = per_agent_panel(runs, &format!("{title} (linear)"), "form_err", |tr| &tr.form_err);
    let log = per_agent_panel(runs, &format!("{title} (log)"), "form_err", |tr| &tr.form_err).log();
    figure(
        "form_err",
        format!("Formation tracking error — {}", runs_title(runs)),
        "Norm of each follower's formation tracking error against the true leader state and displacement, linear and logarithmic.",
        legend(runs, &[]),
        vec![linear, log],
        1,
    )
}

/// Estimation errors of ξ̂ᵢ, Ŝᵢ and Δ̂ᵢ per agent, log scale.
pub fn estimation(runs: &[Analysed]) -> Figure {
    let panels = vec![
        per_agent_panel(runs, "Leader state ξ₀: estimation error xi_err", "xi_err", |tr| &tr.xi_err).log(),
        per_agent_panel(runs, "Leader dynamics S₀: estimation error S_err (Frobenius)", "S_err", |tr| &tr.s_err).log(),
        per_agent_panel(runs, "Displacement Δᵢ: estimation error delta_err", "delta_err", |tr| &tr.delta_err).log(),
    ];
    figure(
        "estimation",
        format!("Observer estimation errors — {}", runs_title(runs)),
        "Errors of the adaptive distributed observer's estimates of the leader state, the leader dynamics and the displacement (log scale).",
        legend(runs, &[]),
        panels,
        1,
    )
}
