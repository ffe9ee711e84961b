//! Chapter 3's figures of a single-vehicle run (the seed's Figures 3.2–3.5 and 3.8–3.10), drawn
//! only when `timeseries.csv` has the columns of `timeseries::CHAPTER3`: the tracking error, the
//! command u_c against Ω_uc (3.4) and the applied input u against Ω_u (3.2), and the estimates
//! Θ̂, ϑ̂⁰ (3.12) against the true fault. Overlay the auxiliary law or the non-adaptive run as a
//! second run (the seed's yellow and comparison lines).

use swarm_core::chapter3::TightenedSet;

use super::{figure, legend, runs_title, stroke, TIME};
use crate::analysis::Analysed;
use crate::palette;
use crate::plot::{Figure, LegendEntry, Mark, Panel, Series, Stroke};

/// The Chapter 3 figures; none unless every run has the Chapter 3 columns.
pub fn all(runs: &[Analysed]) -> Vec<Figure> {
    if runs.is_empty() || !runs.iter().all(|r| r.run.has_chapter3()) {
        return Vec::new();
    }
    vec![tracking(runs), inputs(runs), estimates(runs)]
}

/// Channels the runs' first vehicle has (its input dimension, at most 3).
fn channels(runs: &[Analysed]) -> usize {
    runs[0].run.scenario.agents.first().map_or(1, |a| a.u_min.len()).min(3)
}

fn bound_entry(label: &str) -> LegendEntry {
    LegendEntry { label: label.into(), color: palette::BOUND, mark: Mark::Line(Stroke::Dashed) }
}

/// ‖e‖ = ‖y − yᵈ‖, linear and log (Figures 3.2 and 3.8).
fn tracking(runs: &[Analysed]) -> Figure {
    let panel = |title: &str| {
        let mut p = Panel::new(title, TIME, "track_err");
        for (k, a) in runs.iter().enumerate() {
            for (idx, tr) in a.run.agents.iter().enumerate() {
                if let Some(e) = tr.ch3("track_err") {
                    p.series.push(Series::from_columns(palette::agent(idx + 1), stroke(k), 2, &tr.t, e));
                }
            }
        }
        p
    };
    figure(
        "tracking_3",
        format!("Tracking error — {}", runs_title(runs)),
        "‖e‖ = ‖y − yᵈ‖ of the vehicle against its reference (column track_err), linear and logarithmic (Figures 3.2, 3.8).",
        legend(runs, &[]),
        vec![panel("Tracking error ‖e‖ (linear)"), panel("Tracking error ‖e‖ (log)").log()],
        1,
    )
}

/// A horizontal line at `y` across the run's time span.
fn level(a: &Analysed, y: f64) -> Series {
    let t = &a.run.agents[0].t;
    let (t0, t1) = (t.first().copied().unwrap_or(0.0), t.last().copied().unwrap_or(1.0));
    Series::line(palette::BOUND, Stroke::Dashed, 1, vec![(t0, y), (t1, y)])
}

/// Per channel, u_c against Ω_uc and the applied u against Ω_u (Figures 3.4 and 3.9).
fn inputs(runs: &[Analysed]) -> Figure {
    let a0 = &runs[0];
    let spec = a0.run.scenario.agents.first();
    let omega_uc = match (spec, &a0.run.scenario.chapter3) {
        (Some(s), Some(c3)) => Some(TightenedSet::new(&s.u_min, &s.u_max, &c3.theta_bar, &c3.offset_bar)),
        _ => None,
    };
    let mut panels = Vec::new();
    for c in 0..channels(runs) {
        let mut pc = Panel::new(format!("command u_c,{c} and Ω_uc (3.4)"), TIME, format!("u{c}"));
        let mut pa = Panel::new(format!("applied u_{c} = Θ⁻¹u_c + ϑ⁰ and Ω_u (3.2)"), TIME, format!("ua{c}"));
        for (k, a) in runs.iter().enumerate() {
            let tr = &a.run.agents[0];
            if let Some(u) = tr.u.get(c) {
                pc.series.push(Series::from_columns(palette::agent(1), stroke(k), 2, &tr.t, u));
            }
            if let Some(u) = tr.ch3(&format!("ua{c}")) {
                pa.series.push(Series::from_columns(palette::agent(1), stroke(k), 2, &tr.t, u));
            }
        }
        if let Some(set) = &omega_uc {
            pc.series.extend([level(a0, set.lo[c]), level(a0, set.hi[c])]);
        }
        if let Some(s) = spec {
            pa.series.extend([level(a0, s.u_min[c]), level(a0, s.u_max[c])]);
        }
        panels.extend([pc, pa]);
    }
    figure(
        "inputs_3",
        format!("Command and applied input against their sets — {}", runs_title(runs)),
        "Per channel: the command u_c against the tightened set Ω_uc of (3.4), and the input the faulty actuator applied, u = Θ⁻¹u_c + ϑ⁰, against Ω_u (3.2); dashed lines are the bounds (Figures 3.4, 3.9).",
        legend(runs, &[bound_entry("bounds")]),
        panels,
        2,
    )
}

/// Per channel, ϑ̂ against ϑ and ϑ̂⁰ against ϑ⁰ (Figures 3.5 and 3.10).
fn estimates(runs: &[Analysed]) -> Figure {
    let mut panels = Vec::new();
    for c in 0..channels(runs) {
        for (name, truth, label) in [("theta_hat", "theta_true", "ϑ̂"), ("offset_hat", "offset_true", "ϑ̂⁰")] {
            let mut p = Panel::new(format!("{label}{c} and its true value"), TIME, format!("{name}{c}"));
            for (k, a) in runs.iter().enumerate() {
                let tr = &a.run.agents[0];
                if let Some(v) = tr.ch3(&format!("{truth}{c}")) {
                    p.series.push(Series::from_columns(palette::LEADER, if k == 0 { Stroke::Dashed } else { stroke(k) }, 2, &tr.t, v));
                }
                if let Some(v) = tr.ch3(&format!("{name}{c}")) {
                    p.series.push(Series::from_columns(palette::agent(1), stroke(k), 2, &tr.t, v));
                }
            }
            panels.push(p);
        }
    }
    let truth = LegendEntry { label: "true value".into(), color: palette::LEADER, mark: Mark::Line(Stroke::Dashed) };
    figure(
        "estimates_3",
        format!("Adaptive estimates — {}", runs_title(runs)),
        "Per channel: the estimates Θ̂ = diag(ϑ̂ᵢ) and ϑ̂⁰ of (3.12) (solid) against the fault in force (grey dashes) (Figures 3.5, 3.10).",
        legend(runs, &[truth]),
        panels,
        2,
    )
}
