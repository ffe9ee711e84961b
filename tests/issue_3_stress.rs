//! Issue 3 stress suite: the real processes run `configs/faults/*.toml` and the outputs prove what
//! happened — counts, fates, exit codes, accuracy. No wall-clock assertion except the hang's
//! detection bound (one tick deadline plus generous slack).

#[path = "support.rs"]
mod support;

use std::collections::HashMap;
use std::path::PathBuf;
use std::time::Duration;

use support::*;

struct Run {
    code: Option<i32>,
    stderr: String,
    dir: PathBuf,
    rows: Vec<(usize, HashMap<String, f64>)>,
    summary: serde_json::Value,
}

/// One run at a time: on 2 cores, concurrent 6-process runs could miss the 1 s tick deadline.
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn run_scenario(tag: &str, file: &str, extra: &[&str]) -> Run {
    let _one = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let (dir, prefix) = unique(tag);
    let out = dir.to_string_lossy().into_owned();
    let mut args = vec!["--agents", "5", "--graph", file, "--quiet", "--out", &out, "--prefix", &prefix];
    args.extend_from_slice(extra);
    let output = run(coordinator(&args), Duration::from_secs(120));
    let stderr = text(&output.stderr);
    let summary = std::fs::read_to_string(dir.join("summary.json")).ok().and_then(|t| serde_json::from_str(&t).ok()).unwrap_or_default();
    let rows = if dir.join("timeseries.csv").exists() { timeseries(&dir) } else { Vec::new() };
    assert!(leftovers(&prefix).is_empty(), "leftovers of {tag}");
    Run { code: output.status.code(), stderr, dir, rows, summary }
}

impl Run {
    /// Worst `col` over rows with t in [t0, t1] of the given agents (all when empty).
    fn worst(&self, col: &str, t0: f64, t1: f64, agents: &[usize]) -> f64 {
        self.rows
            .iter()
            .filter(|(a, r)| (agents.is_empty() || agents.contains(a)) && (t0 - 1e-9..=t1 + 1e-9).contains(&r["t"]))
            .map(|(_, r)| r[col])
            .fold(0.0, f64::max)
    }

    fn edges(&self) -> Vec<serde_json::Value> {
        self.summary["faults"]["links"].as_array().cloned().unwrap_or_default()
    }

    fn fate(&self, agent: usize) -> serde_json::Value {
        self.summary["faults"]["agents"][agent - 1].clone()
    }

    /// The ch6 accuracy targets of the README, from `from` seconds on.
    fn assert_targets(&self, what: &str) {
        assert!(self.worst("form_err", 10.0, 10.0, &[]) <= 0.1, "{what}: form_err at 10 s");
        assert!(self.worst("form_err", 15.0, 1e9, &[]) <= 0.01, "{what}: form_err after 15 s = {}", self.worst("form_err", 15.0, 1e9, &[]));
        for col in ["xi_err", "S_err", "delta_err"] {
            assert!(self.worst(col, 12.0, 1e9, &[]) <= 1e-3, "{what}: {col} after 12 s = {}", self.worst(col, 12.0, 1e9, &[]));
        }
        assert_eq!(self.summary["max_u_violation"].as_f64(), Some(0.0), "{what}: u_violation");
        let (fb, solves) =
            (self.summary["mpc"]["fallbacks"].as_f64().unwrap_or(1e9), self.summary["mpc"]["solves"].as_f64().unwrap_or(0.0));
        assert!(fb <= 0.01 * solves, "{what}: {fb} fallbacks of {solves}");
    }

    fn assert_finite(&self) {
        assert!(self.rows.iter().all(|(_, r)| r.values().all(|v| v.is_finite())), "non-finite value in timeseries.csv");
    }
}

#[test]
fn corruption_on_every_edge_is_always_rejected_and_targets_hold() {
    let r = run_scenario("cor", "configs/faults/corrupt10.toml", &["--duration", "20"]);
    assert_eq!(r.code, Some(3), "rejected data makes a degraded run: {}", r.stderr);
    let edges = r.edges();
    assert_eq!(edges.len(), 7);
    for e in &edges {
        let injected = e["corrupt_injected"].as_u64().unwrap_or(0);
        assert!(injected > 100, "{e}");
        assert_eq!(Some(injected), e["corrupt_rejected"].as_u64(), "injected = rejected on {e}");
        assert_eq!(e["delivered"].as_u64().unwrap_or(0) + injected, e["sent"].as_u64().unwrap_or(0), "{e}");
    }
    let csv = std::fs::read_to_string(r.dir.join("links.csv")).expect("links.csv");
    assert!(csv.starts_with("t,from,to,weight,delivered,dropped,corrupted"));
    r.assert_finite();
    r.assert_targets("corrupt 10 %");
}

#[test]
fn drop_sweep_completes_and_targets_hold_up_to_30_percent() {
    let mut table = String::from("| drop p | final form_err | worst form_err t ≥ 15 s | exit |\n|---|---|---|---|\n");
    for p in ["0", "0.1", "0.3", "0.5", "0.7", "0.9"] {
        let set = format!("faults.0.fault.p={p}");
        let r = run_scenario("drop", "configs/faults/drop.toml", &["--duration", "20", "--set", &set]);
        assert_eq!(r.code, Some(0), "p = {p}: {}", r.stderr);
        r.assert_finite();
        let dropped: u64 = r.edges().iter().map(|e| e["dropped"].as_u64().unwrap_or(0)).sum();
        assert_eq!(dropped == 0, p == "0", "p = {p}: {dropped} dropped");
        if p.parse::<f64>().unwrap_or(1.0) <= 0.3 {
            r.assert_targets(&format!("drop {p}"));
        }
        let last = r.summary["per_agent"]
            .as_array()
            .into_iter()
            .flatten()
            .map(|a| a["final"]["form_err"].as_f64().unwrap_or(f64::NAN))
            .fold(0.0, f64::max);
        table.push_str(&format!("| {p} | {last:.3e} | {:.3e} | {:?} |\n", r.worst("form_err", 15.0, 1e9, &[]), r.code));
    }
    println!("{table}");
}

#[test]
fn crashed_agent_is_routed_around() {
    let r = run_scenario("crash", "configs/faults/crash3.toml", &[]);
    assert_eq!(r.code, Some(3), "{}", r.stderr);
    assert_eq!(r.fate(3)["fate"], "crashed");
    assert_eq!(r.fate(3)["events"][0]["tick"], 1000);
    assert!(r.rows.iter().filter(|(a, _)| *a == 3).all(|(_, row)| row["t"] < 10.0), "no rows of agent 3 after its crash");
    for e in r.edges().iter().filter(|e| e["from"] == 3) {
        assert!(e["left_out_ticks"].as_u64().unwrap_or(0) > 1000, "edge 3→{} must be left out after the crash", e["to"]);
    }
    let survivors = [1, 2, 4, 5];
    assert!(r.worst("form_err", 20.0, 1e9, &survivors) <= 0.01, "survivors after 20 s: {}", r.worst("form_err", 20.0, 1e9, &survivors));
    assert!(r.fate(3)["inputs_held_by_world"].as_u64().unwrap_or(0) >= 2000);
}

#[test]
fn restarted_agent_rejoins_and_converges() {
    let r = run_scenario("rejoin", "configs/faults/restart3.toml", &[]);
    assert_eq!(r.code, Some(3), "{}", r.stderr);
    let f = r.fate(3);
    assert_eq!(f["fate"], "rejoined", "{f}");
    assert_eq!(f["events"][1]["first_tick"], 1501);
    assert!(r.rows.iter().any(|(a, row)| *a == 3 && row["t"] > 15.0));
    assert!(r.worst("form_err", 25.0, 1e9, &[3]) <= 0.01, "agent 3 after 25 s: {}", r.worst("form_err", 25.0, 1e9, &[3]));
    assert!(r.worst("form_err", 25.0, 1e9, &[]) <= 0.01);
}

#[test]
fn hanging_agent_is_detected_within_a_deadline_and_treated_as_crashed() {
    let r = run_scenario("hang", "configs/faults/hang2.toml", &["--duration", "8"]);
    assert_eq!(r.code, Some(3), "{}", r.stderr);
    let f = r.fate(2);
    assert_eq!(f["fate"], "hung", "{f}");
    let ev = &f["events"][0];
    assert_eq!(ev["treated_as"], "crashed");
    assert_eq!(ev["detected_tick"], 500, "the world gives up at the hang's own tick");
    let after = ev["detected_after_s"].as_f64().unwrap_or(1e9);
    // One tick deadline (1 s) plus the coordinator's supervision period and a loaded machine.
    assert!((0.9..5.0).contains(&after), "detected after {after} s");
    assert!(r.rows.iter().filter(|(a, _)| *a == 2).all(|(_, row)| row["t"] < 5.0));
}

#[test]
fn pinning_edge_cut_stays_bounded_and_recovers() {
    let r = run_scenario("pin", "configs/faults/pin_cut.toml", &["--duration", "25"]);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    let pin = r.edges().into_iter().find(|e| e["from"] == 0).expect("pinning edge");
    assert_eq!(pin["dropped"], 501, "5 s of ticks cut: {pin}");
    let peak = r.worst("form_err", 8.0, 23.0, &[]);
    println!("pinning-edge cut: peak form_err {peak:.3e}, peak xi_err {:.3e}", r.worst("xi_err", 8.0, 23.0, &[]));
    assert!(peak < 1.0, "bounded: {peak}");
    assert!(r.worst("form_err", 23.0, 1e9, &[]) <= 0.01);
    assert!(r.worst("xi_err", 23.0, 1e9, &[]) <= 1e-3);
    assert!(r.fate(1)["isolated_time"].as_f64().unwrap_or(0.0) > 4.0, "agent 1 is isolated during the cut");
}
