//! Test helper of the report tests: a run directory in the coordinator's output contract, written
//! by the shipped in-process run (`coordinator --in-process`, the lockstep's scheduler: the same
//! files, byte for byte, as the multi-process run).
//!
//! Included by `report_render.rs` and `report_browser.rs` with `#[path]`; also a test target of
//! its own that checks the files it writes.
#![allow(dead_code)]

#[path = "support.rs"]
mod support;

use std::path::{Path, PathBuf};
use std::time::Duration;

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

/// Runs `configs/{config}` with the overrides (e.g. `duration=2.0`) through `coordinator
/// --in-process` into `dir` (`timeseries.csv`, `mpc.csv`, `links.csv`, `summary.json`,
/// `scenario.resolved.*`) and returns the scenario it ran.
pub fn write_fixture_run(config: &Path, overrides: &[(&str, &str)], dir: &Path) -> anyhow::Result<Scenario> {
    let owned: Vec<(String, String)> = overrides.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
    let scenario = Scenario::from_file(config, &owned)?;
    let (agents, config) = (scenario.n_agents().to_string(), config.to_string_lossy().into_owned());
    let out = dir.to_string_lossy().into_owned();
    let sets: Vec<String> = overrides.iter().map(|(k, v)| format!("{k}={v}")).collect();
    let mut args = vec!["--agents", &agents, "--graph", &config, "--in-process", "--quiet", "--force", "--out", &out];
    sets.iter().for_each(|s| args.extend(["--set", s.as_str()]));
    let output = support::run(support::coordinator(&args), Duration::from_secs(300));
    // 3: completed degraded (a fault scenario): the files are complete.
    anyhow::ensure!(matches!(output.status.code(), Some(0 | 3)), "coordinator {args:?}: {}", support::text(&output.stderr));
    Ok(scenario)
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
    assert!(mpc.lines().nth(1).is_some_and(|l| l.starts_with("0.000000,1,")), "{mpc}");
    let back = Scenario::from_file(&dir.join("scenario.resolved.toml"), &[]).expect("parse");
    assert_eq!(back, s);
    std::fs::remove_dir_all(&dir).ok();
}
