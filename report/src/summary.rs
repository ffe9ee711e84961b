//! The tables of the report: per-agent statistics recomputed from the traces, the run's own
//! `summary.json` flattened to key/value rows, and the differences between compared runs.

use swarm_core::metrics::percentile;

use crate::analysis::Analysed;
use crate::reference::SETTLED_FROM;

/// A table as header and rows of already formatted cells.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Table {
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

/// Statuses under which the agent applied its own optimiser's input (anything else fell back to (6.15)).
const OPTIMAL: [&str; 2] = ["solved", "almost_solved"];

/// Number with 3 significant digits, scientific when very small or large.
pub fn num(v: f64) -> String {
    let a = v.abs();
    if !v.is_finite() {
        return if v.is_nan() { "–".into() } else { format!("{v}") };
    }
    if a != 0.0 && !(1e-2..1e4).contains(&a) {
        format!("{v:.2e}")
    } else {
        format!("{v:.3}")
    }
}

fn max_from(t: &[f64], v: &[f64], from: f64) -> f64 {
    t.iter().zip(v).filter(|(t, _)| **t >= from - 1e-9).map(|(_, v)| *v).fold(f64::NAN, f64::max)
}

/// One row per agent: final and worst errors, input violation, MPC outcomes, solve times, J.
pub fn agent_table(a: &Analysed) -> Table {
    let header = [
        "agent",
        "final form_err",
        "worst form_err",
        "worst form_err t≥5 s",
        "final xi_err",
        "final S_err",
        "final delta_err",
        "max u_violation",
        "MPC instants",
        "fallbacks",
        "solve p50 [ms]",
        "solve p95 [ms]",
        "solve max [ms]",
        "J",
        "J t≥5 s",
    ];
    let rows = a
        .run
        .agents
        .iter()
        .zip(&a.run.mpc)
        .zip(&a.costs)
        .enumerate()
        .map(|(idx, ((tr, mpc), cost))| {
            let last = |v: &[f64]| v.last().copied().unwrap_or(f64::NAN);
            let ms: Vec<f64> = mpc.solve_us.iter().filter(|v| v.is_finite()).map(|us| us / 1000.0).collect();
            let fallbacks = mpc.status.iter().filter(|s| !OPTIMAL.contains(&s.as_str())).count();
            vec![
                (idx + 1).to_string(),
                num(last(&tr.form_err)),
                num(max_from(&tr.t, &tr.form_err, f64::NEG_INFINITY)),
                num(max_from(&tr.t, &tr.form_err, SETTLED_FROM)),
                num(last(&tr.xi_err)),
                num(last(&tr.s_err)),
                num(last(&tr.delta_err)),
                num(tr.u_violation.iter().copied().fold(f64::NAN, f64::max)),
                mpc.t.len().to_string(),
                fallbacks.to_string(),
                num(percentile(&ms, 50.0)),
                num(percentile(&ms, 95.0)),
                num(ms.iter().copied().fold(f64::NAN, f64::max)),
                num(cost.total),
                num(cost.settled),
            ]
        })
        .collect();
    Table { header: header.iter().map(|h| h.to_string()).collect(), rows }
}

/// Facts of the run from its scenario and traces.
pub fn run_table(a: &Analysed) -> Table {
    let s = &a.run.scenario;
    let total = a.total_cost();
    let rows = vec![
        vec!["scenario".into(), s.name.clone()],
        vec!["seed".into(), s.seed.to_string()],
        vec!["agents".into(), s.n_agents().to_string()],
        vec!["status".into(), a.run.partial().map_or("complete".into(), |why| format!("PARTIAL: {why}"))],
        vec!["simulated time [s]".into(), num(a.run.simulated())],
        vec!["controller".into(), format!("{:?}", s.controller.kind).to_lowercase()],
        vec!["link weights".into(), if a.run.links.recorded { "links.csv".into() } else { "recomputed from the scenario".into() }],
        vec!["J (recomputed, all agents)".into(), num(total.total)],
        vec!["J t≥5 s (recomputed, all agents)".into(), num(total.settled)],
    ];
    Table { header: vec!["quantity".into(), "value".into()], rows }
}

/// Every scalar of the run's `summary.json`, nested keys dotted (empty without one).
pub fn summary_json_table(a: &Analysed) -> Table {
    let mut rows = Vec::new();
    if let Some(summary) = &a.run.summary {
        flatten("", summary, 0, &mut rows);
    }
    Table { header: vec!["key".into(), "value".into()], rows }
}

/// Scalars of a JSON tree as `a.b.c = value` rows; long strings (the embedded scenario) are skipped.
fn flatten(prefix: &str, v: &serde_json::Value, depth: usize, rows: &mut Vec<Vec<String>>) {
    const MAX_ROWS: usize = 120;
    if rows.len() >= MAX_ROWS || depth > 4 {
        return;
    }
    let key = |k: &str| if prefix.is_empty() { k.to_string() } else { format!("{prefix}.{k}") };
    match v {
        // The embedded resolved scenario is shown by the page's own tables, not flattened.
        serde_json::Value::Object(map) => {
            map.iter().filter(|(k, v)| !(k.contains("scenario") && v.is_object())).for_each(|(k, v)| flatten(&key(k), v, depth + 1, rows))
        }
        serde_json::Value::Array(items) if items.iter().all(|i| !i.is_object() && !i.is_array()) && items.len() <= 12 => {
            rows.push(vec![prefix.to_string(), items.iter().map(scalar).collect::<Vec<_>>().join(", ")]);
        }
        serde_json::Value::Array(items) => {
            items.iter().enumerate().for_each(|(i, v)| flatten(&format!("{prefix}[{i}]"), v, depth + 1, rows))
        }
        serde_json::Value::String(s) if s.len() > 200 || s.contains('\n') => {}
        other => rows.push(vec![prefix.to_string(), scalar(other)]),
    }
}

fn scalar(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::Number(n) => {
            n.as_f64().map_or_else(|| n.to_string(), |f| if f.fract() == 0.0 && f.abs() < 1e15 { format!("{f}") } else { num(f) })
        }
        serde_json::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// One row per run: J, J from 5 s, worst and final formation errors, and their change against the first run.
pub fn compare_table(runs: &[Analysed]) -> Table {
    let header = [
        "run",
        "controller",
        "J",
        "ΔJ",
        "J t≥5 s",
        "ΔJ t≥5 s",
        "worst form_err",
        "Δ worst",
        "worst form_err t≥5 s",
        "Δ worst t≥5 s",
        "final form_err",
        "Δ final",
        "fallbacks",
    ];
    let metrics = |a: &Analysed| {
        let c = a.total_cost();
        [c.total, c.settled, a.worst_form_err(f64::NEG_INFINITY), a.worst_form_err(SETTLED_FROM), a.final_form_err()]
    };
    let base = metrics(&runs[0]);
    let rows = runs
        .iter()
        .map(|a| {
            let m = metrics(a);
            let mut row = vec![a.run.label.clone(), format!("{:?}", a.run.scenario.controller.kind).to_lowercase()];
            for (v, b) in m.iter().zip(base) {
                row.push(num(*v));
                row.push(relative_change(*v, b));
            }
            let fallbacks: usize = a.run.mpc.iter().map(|m| m.status.iter().filter(|s| !OPTIMAL.contains(&s.as_str())).count()).sum();
            row.push(fallbacks.to_string());
            row
        })
        .collect();
    Table { header: header.iter().map(|h| h.to_string()).collect(), rows }
}

/// `+1.23 (+4.5 %)` against the reference value.
fn relative_change(v: f64, reference: f64) -> String {
    let d = v - reference;
    if reference.abs() > 0.0 && reference.is_finite() {
        format!("{}{} ({:+.1} %)", if d >= 0.0 { "+" } else { "" }, num(d), 100.0 * d / reference)
    } else {
        format!("{}{}", if d >= 0.0 { "+" } else { "" }, num(d))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_and_changes() {
        assert_eq!(num(1.0), "1.000");
        assert_eq!(num(1.5e-5), "1.50e-5");
        assert_eq!(num(f64::NAN), "–");
        assert_eq!(relative_change(3.0, 2.0), "+1.000 (+50.0 %)");
        assert_eq!(relative_change(1.0, 2.0), "-1.000 (-50.0 %)");
    }

    #[test]
    fn summary_json_flattens_to_dotted_keys() {
        let v = serde_json::json!({"a": 1, "b": {"c": 2.5, "d": [1, 2]}, "scenario": "x\ny", "scenario_resolved": {"f": 1}, "per_agent": [{"e": 3}]});
        let mut rows = Vec::new();
        flatten("", &v, 0, &mut rows);
        let keys: Vec<&str> = rows.iter().map(|r| r[0].as_str()).collect();
        assert_eq!(keys, vec!["a", "b.c", "b.d", "per_agent[0].e"]);
        assert_eq!(rows[2][1], "1, 2");
    }
}
