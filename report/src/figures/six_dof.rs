//! Chapter 5's figures of a 6-DOF run (the seed's Figures 5.3–5.7), drawn only when
//! `timeseries.csv` has the columns of `timeseries::SIX_DOF`: paths in two plane views and a 3-D
//! view, position errors, UAV 1's attitude against its desired angles, commanded against delivered
//! thrust and the rotor thrusts against their bound, UAV 1's adaptive estimates. Pass the
//! fault-free twin or the non-adaptive run as a second run to overlay it (the seed's dotted lines).

use swarm_core::scenario::ModelSpec;

use super::{figure, figure_with_rows, legend, runs_title, stroke, TIME};
use crate::analysis::Analysed;
use crate::palette;
use crate::plot::{Figure, LegendEntry, Mark, Panel, Series, Stroke};
use crate::run::AgentTrace;

/// F̄ of the seed's Section 5.5 when the scenario names none, N.
const DEFAULT_THRUST_BOUND: f64 = 28.8;

/// The Chapter 5 figures, in reading order; none unless every run has the 6-DOF columns.
pub fn all(runs: &[Analysed]) -> Vec<Figure> {
    if runs.is_empty() || !runs.iter().all(|r| r.run.has_six_dof()) {
        return Vec::new();
    }
    vec![paths(runs), pos_err(runs), attitude(runs), thrust(runs), estimates(runs)]
}

fn leader_entry() -> LegendEntry {
    LegendEntry { label: "leader ζ₀".into(), color: palette::NEUTRAL, mark: Mark::Line(Stroke::LongDashed) }
}

fn desired(label: &str) -> LegendEntry {
    LegendEntry { label: label.into(), color: palette::LEADER, mark: Mark::Line(Stroke::Dashed) }
}

/// Each UAV's position (x0, x1, x2) in the x–y and x–z planes (Figures 5.3/5.4).
fn paths(runs: &[Analysed]) -> Figure {
    let names = ["ζx [m]", "ζy [m]", "ζz [m]"];
    let panels = [(0, 1), (0, 2)]
        .iter()
        .map(|&(a, b)| {
            let short = |n: &str| n[..n.find(' ').unwrap_or(n.len())].to_string();
            let mut p = Panel::new(format!("{} – {} plane", short(names[a]), short(names[b])), names[a], names[b]);
            p.equal_aspect = true;
            for (k, run) in runs.iter().enumerate() {
                if k == 0 && run.leader.xi0.len() > b {
                    p.series.push(Series::from_columns(palette::NEUTRAL, Stroke::LongDashed, 2, &run.leader.xi0[a], &run.leader.xi0[b]));
                }
                for (idx, tr) in run.run.agents.iter().enumerate() {
                    let (Some(xa), Some(xb)) = (tr.x.get(a), tr.x.get(b)) else { continue };
                    p.series.push(Series::from_columns(palette::agent(idx + 1), stroke(k), 2, xa, xb));
                    if let (Some(x), Some(y)) = (xa.last(), xb.last()) {
                        p.series.push(Series { color: palette::agent(idx + 1), mark: Mark::Dots(5), width: 1, points: vec![(*x, *y)] });
                    }
                }
            }
            p
        })
        .chain(std::iter::once(isometric(runs)))
        .collect();
    let end = LegendEntry { label: "final position".into(), color: palette::NEUTRAL, mark: Mark::Dots(5) };
    figure_with_rows(
        "six_dof_paths",
        format!("6-DOF paths in two plane views and a 3-D view — {}", runs_title(runs)),
        "Each UAV's position ζᵢ = (x0, x1, x2) seen from above (x–y), from the side (x–z) and in an isometric 3-D view, with the leader ζ₀ (dark grey) (Figures 5.3/5.4).",
        legend(runs, &[leader_entry(), end]),
        panels,
        2,
        460,
    )
}

/// The isometric projection of (x, y, z): the x and y axes 30° below the horizontal, z up.
fn project(x: f64, y: f64, z: f64) -> (f64, f64) {
    let (c, h) = (std::f64::consts::FRAC_PI_6.cos(), 0.5);
    ((x - y) * c, z - (x + y) * h)
}

/// The paths in 3-D, drawn in the isometric projection (Figure 5.3's 3-D view).
fn isometric(runs: &[Analysed]) -> Panel {
    let mut p = Panel::new("3-D view (isometric: x, y 30° below the horizontal, z up)", "(x − y)·cos 30° [m]", "z − (x + y)/2 [m]");
    p.equal_aspect = true;
    let path =
        |x: &[f64], y: &[f64], z: &[f64]| -> Vec<(f64, f64)> { x.iter().zip(y).zip(z).map(|((x, y), z)| project(*x, *y, *z)).collect() };
    for (k, run) in runs.iter().enumerate() {
        if let (0, [x, y, z, ..]) = (k, run.leader.xi0.as_slice()) {
            p.series.push(Series::line(palette::NEUTRAL, Stroke::LongDashed, 2, path(x, y, z)));
        }
        for (idx, tr) in run.run.agents.iter().enumerate() {
            let [x, y, z, ..] = tr.x.as_slice() else { continue };
            let points = path(x, y, z);
            let last = points.last().copied();
            p.series.push(Series::line(palette::agent(idx + 1), stroke(k), 2, points));
            if let Some(end) = last {
                p.series.push(Series { color: palette::agent(idx + 1), mark: Mark::Dots(5), width: 1, points: vec![end] });
            }
        }
    }
    p
}

/// A panel with one line per agent (and per run) of the 6-DOF column `name`.
fn per_agent(runs: &[Analysed], title: &str, name: &str) -> Panel {
    let mut p = Panel::new(title, TIME, name);
    for (k, a) in runs.iter().enumerate() {
        for (idx, tr) in a.run.agents.iter().enumerate() {
            if let Some(y) = tr.six(name) {
                p.series.push(Series::from_columns(palette::agent(idx + 1), stroke(k), 2, &tr.t, y));
            }
        }
    }
    p
}

/// ‖ζᵢ − ζ₀ − Δᵢ₀‖ of every UAV, linear and log (Figure 5.4's errors).
fn pos_err(runs: &[Analysed]) -> Figure {
    let title = "Position error ‖ζᵢ − ζ₀ − Δᵢ₀‖";
    figure(
        "pos_err",
        format!("Position tracking error — {}", runs_title(runs)),
        "Norm of each UAV's position error against the leader shifted by its displacement (column pos_err), linear and logarithmic.",
        legend(runs, &[]),
        vec![per_agent(runs, &format!("{title} (linear)"), "pos_err"), per_agent(runs, &format!("{title} (log)"), "pos_err").log()],
        1,
    )
}

/// UAV 1's trace of each run.
fn uav1(runs: &[Analysed]) -> impl Iterator<Item = (usize, &AgentTrace)> {
    runs.iter().enumerate().filter_map(|(k, a)| a.run.agents.first().map(|tr| (k, tr)))
}

/// UAV 1's φ, θ, ψ (x6, x7, x8) against the desired angles u1, u2, u3 (Figure 5.5).
fn attitude(runs: &[Analysed]) -> Figure {
    let names = ["φ (x6) [rad]", "θ (x7) [rad]", "ψ (x8) [rad]"];
    let panels = names
        .iter()
        .enumerate()
        .map(|(c, label)| {
            let mut p = Panel::new(format!("UAV 1: {label} and desired (u{})", c + 1), TIME, *label);
            for (k, tr) in uav1(runs) {
                if let Some(u) = tr.u.get(c + 1) {
                    p.series.push(Series::from_columns(palette::LEADER, stroke_or_dashed(k), 2, &tr.t, u));
                }
                if let Some(x) = tr.x.get(c + 6) {
                    p.series.push(Series::from_columns(palette::agent(1), stroke(k), 2, &tr.t, x));
                }
            }
            p
        })
        .collect();
    figure(
        "attitude",
        format!("UAV 1 attitude against the desired angles — {}", runs_title(runs)),
        "UAV 1's roll, pitch and yaw (x6, x7, x8, solid) against the outer layer's desired angles (u1, u2, u3, grey dashes) (Figure 5.5).",
        legend_uav1(runs, &[desired("desired angle")]),
        panels,
        1,
    )
}

/// Grey dashes for the reference of a single run, the run's stroke when overlaid.
fn stroke_or_dashed(k: usize) -> Stroke {
    if k == 0 {
        Stroke::Dashed
    } else {
        stroke(k)
    }
}

/// Legend of UAV 1 only, then `extra` and the runs' strokes.
fn legend_uav1(runs: &[Analysed], extra: &[LegendEntry]) -> Vec<LegendEntry> {
    let mut out = vec![LegendEntry { label: "UAV 1".into(), color: palette::agent(1), mark: Mark::Line(Stroke::Solid) }];
    out.extend(legend(runs, extra).into_iter().filter(|e| !e.label.starts_with("agent ")));
    out
}

/// Per-rotor bound F̄/4 of the scenario's first 6-DOF agent, and whether the scenario named it.
fn rotor_bound(a: &Analysed) -> (f64, bool) {
    let named = a.run.scenario.agents.iter().find_map(|s| match s.model {
        ModelSpec::Quadrotor6Dof { thrust_bound, .. } => Some(thrust_bound),
        _ => None,
    });
    (named.unwrap_or(DEFAULT_THRUST_BOUND) / 4.0, named.is_some())
}

/// Total thrust, rotors 1–4 with the rotor bound F̄/4 and the delivered torques of every UAV
/// (Figure 5.7).
fn thrust(runs: &[Analysed]) -> Figure {
    let (bound, named) = rotor_bound(&runs[0]);
    let (t0, t1) = {
        let t = &runs[0].leader.t;
        (t.first().copied().unwrap_or(0.0), t.last().copied().unwrap_or(1.0))
    };
    let mut command = Panel::new("UAV 1: commanded thrust setpoint u0 (grey dashes) and delivered F", TIME, "thrust [N]");
    for (k, tr) in uav1(runs) {
        if let Some(u) = tr.u.first() {
            command.series.push(Series::from_columns(palette::LEADER, stroke_or_dashed(k), 2, &tr.t, u));
        }
        if let Some(f) = tr.six("thrust") {
            command.series.push(Series::from_columns(palette::agent(1), stroke(k), 2, &tr.t, f));
        }
    }
    let mut panels = vec![command, per_agent(runs, "Total thrust F", "thrust")];
    for r in 1..=4 {
        let name = format!("rotor{r}");
        let mut p = per_agent(runs, &format!("Rotor {r} thrust and its bound F̄/4"), &name);
        p.y_label = format!("{name} [N]");
        p.series.push(Series::line(palette::BOUND, Stroke::Dashed, 1, vec![(t0, bound), (t1, bound)]));
        p.series.push(Series::line(palette::BOUND, Stroke::Dashed, 1, vec![(t0, 0.0), (t1, 0.0)]));
        panels.push(p);
    }
    panels[1].y_label = "thrust [N]".into();
    for (axis, name) in ["φ", "θ", "ψ"].iter().zip(["tau_x", "tau_y", "tau_z"]) {
        let mut p = per_agent(runs, &format!("Delivered torque τ_{axis}"), name);
        p.y_label = format!("{name} [N·m]");
        panels.push(p);
    }
    let source = if named { "the scenario's thrust_bound/4" } else { "the seed's 28.8 N / 4, the scenario names none" };
    let caption = format!(
        "UAV 1's commanded thrust against the delivered one (Figure 5.7, left and right), then the total thrust, the four rotor thrusts and the three delivered torques of every UAV after the fault and the clip; dashed lines are 0 and F̄/4 = {bound} N ({source}) (Figure 5.7)."
    );
    let entry = LegendEntry { label: format!("0, F̄/4 = {bound} N"), color: palette::BOUND, mark: Mark::Line(Stroke::Dashed) };
    figure("thrust", format!("Thrust and rotor thrusts — {}", runs_title(runs)), &caption, legend(runs, &[entry]), panels, 1)
}

/// UAV 1's ϑ̂_ζ against ϑ_ζ and ϑ̂⁰_ω,x against ϑ⁰_ω,x (Figure 5.6).
fn estimates(runs: &[Analysed]) -> Figure {
    let pairs = [
        ("estimate theta_zeta of ϑ_ζ = m/ϑ_cl and its true value", "theta_zeta", "theta_zeta_true", "theta_zeta [kg]"),
        ("estimate theta0_omega_x of ϑ⁰_ω,x and its true value", "theta0_omega_x", "theta0_omega_true_x", "theta0_omega_x [rad/s²]"),
    ];
    let panels = pairs
        .iter()
        .map(|&(title, est, truth, y_label)| {
            let mut p = Panel::new(format!("UAV 1: {title}"), TIME, y_label);
            for (k, tr) in uav1(runs) {
                if let Some(v) = tr.six(truth) {
                    p.series.push(Series::from_columns(palette::LEADER, stroke_or_dashed(k), 2, &tr.t, v));
                }
                if let Some(v) = tr.six(est) {
                    p.series.push(Series::from_columns(palette::agent(1), stroke(k), 2, &tr.t, v));
                }
            }
            p
        })
        .collect();
    figure(
        "estimates_6dof",
        format!("UAV 1 adaptive estimates — {}", runs_title(runs)),
        "UAV 1's estimates (solid) of the outer layer's ϑ_ζ (5.22a) and the inner layer's additive ϑ⁰_ω,x (5.29b) against their true values under the fault in force (grey dashes) (Figure 5.6).",
        legend_uav1(runs, &[desired("true value")]),
        panels,
        1,
    )
}
