//! Test helper of the report tests: a run directory in the coordinator's output contract,
//! written from the in-process simulator (`swarm_core::sim::run_in_process`) instead of a real
//! multi-process run. `mpc.csv` has no wall-clock solve times (the core has no clock): the
//! `solve_us` field is left empty.
//!
//! Included by `report_render.rs` and `report_browser.rs` with `#[path]`; also a test target of
//! its own that checks the files it writes.
#![allow(dead_code)]

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use swarm_core::sim::{run_in_process, RunData};
use swarm_core::Scenario;

/// Root of the workspace (where `configs/` lives).
pub fn workspace_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A fresh, empty directory under the system temp dir, unique per process and name.
pub fn fresh_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("report-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create temp dir");
    dir
}

/// Runs `configs/{config}` with the overrides (e.g. `duration=2.0`) in process and writes
/// `timeseries.csv`, `mpc.csv`, `summary.json` and `scenario.resolved.toml` into `dir`.
pub fn write_fixture_run(config: &Path, overrides: &[(&str, &str)], dir: &Path) -> anyhow::Result<Scenario> {
    let overrides: Vec<(String, String)> = overrides.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
    let scenario = Scenario::from_file(config, &overrides)?;
    let data = run_in_process(&scenario).map_err(|e| anyhow::anyhow!("in-process run: {e:?}"))?;
    std::fs::create_dir_all(dir)?;
    std::fs::write(dir.join("timeseries.csv"), timeseries_csv(&data))?;
    std::fs::write(dir.join("mpc.csv"), mpc_csv(&data))?;
    std::fs::write(dir.join("scenario.resolved.toml"), scenario.to_toml())?;
    std::fs::write(dir.join("summary.json"), summary_json(&scenario, &data)?)?;
    Ok(scenario)
}

fn timeseries_csv(data: &RunData) -> String {
    let (nx, nu) = data.rows.first().map_or((0, 0), |r| (r.x.len(), r.u.len()));
    let mut out = String::from("t,agent,form_err,xi_err,S_err,delta_err,u_violation");
    (0..nx).for_each(|c| write!(out, ",x{c}").unwrap_or(()));
    (0..nu).for_each(|c| write!(out, ",u{c}").unwrap_or(()));
    out.push('\n');
    for r in &data.rows {
        let _ = write!(out, "{},{},{:e},{:e},{:e},{:e},{:e}", r.t, r.agent, r.form_err, r.xi_err, r.s_err, r.delta_err, r.u_violation);
        r.x.iter().chain(&r.u).for_each(|v| write!(out, ",{v}").unwrap_or(()));
        out.push('\n');
    }
    out
}

fn mpc_csv(data: &RunData) -> String {
    let mut out = String::from("t,agent,status,solve_us,iterations,cost\n");
    for m in &data.mpc {
        let _ = writeln!(out, "{},{},{},,{},{:e}", m.t, m.agent, m.status.name(), m.iterations, m.cost);
    }
    out
}

fn summary_json(s: &Scenario, data: &RunData) -> anyhow::Result<String> {
    let summary = serde_json::json!({
        "source": "in-process fixture (swarm_core::sim::run_in_process)",
        "scenario": s.name,
        "seed": s.seed,
        "agents": s.n_agents(),
        "simulated_time_s": s.duration,
        "cost": { "J": data.cost.total, "J_from_5s": data.cost.settled },
        "resolved_scenario": s.to_toml(),
    });
    Ok(serde_json::to_string_pretty(&summary)?)
}

#[test]
fn fixture_run_writes_the_contract_files() {
    let dir = fresh_dir("fixture");
    let s = write_fixture_run(&workspace_root().join("configs/ch6-numerical.toml"), &[("duration", "0.5")], &dir).expect("fixture");
    let ts = std::fs::read_to_string(dir.join("timeseries.csv")).expect("timeseries");
    let mut lines = ts.lines();
    assert_eq!(lines.next(), Some("t,agent,form_err,xi_err,S_err,delta_err,u_violation,x0,x1,x2,u0"));
    assert_eq!(lines.count() as u64, (s.ticks() + 1) * s.n_agents() as u64);
    let mpc = std::fs::read_to_string(dir.join("mpc.csv")).expect("mpc");
    assert!(mpc.lines().nth(1).is_some_and(|l| l.starts_with("0,1,")), "{mpc}");
    let back = Scenario::from_file(&dir.join("scenario.resolved.toml"), &[]).expect("parse");
    assert_eq!(back, s);
    std::fs::remove_dir_all(&dir).ok();
}
