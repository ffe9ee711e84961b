//! Issue 4 (functional parts; speed lives in `coordinator bench`): a generated swarm of 30
//! agents runs as 32 processes and converges; an explicit graph refuses another --agents.

#[path = "support.rs"]
mod support;

use std::time::Duration;

use support::*;

/// Largest form_err of any agent at t ≥ `from`, and the agents seen there.
fn tail_form_err(csv: &str, from: f64) -> (f64, std::collections::BTreeSet<u32>) {
    let mut worst = 0.0f64;
    let mut agents = std::collections::BTreeSet::new();
    for line in csv.lines().skip(1) {
        let cols: Vec<&str> = line.split(',').collect();
        let t: f64 = cols[0].parse().expect("t");
        if t + 1e-9 >= from {
            agents.insert(cols[1].parse().expect("agent"));
            worst = worst.max(cols[2].parse().expect("form_err"));
        }
    }
    (worst, agents)
}

#[test]
fn generated_swarm_of_30_completes_and_converges() {
    let (out, prefix) = unique("s30");
    let out_s = out.to_string_lossy().into_owned();
    let args = ["--agents", "30", "--graph", "configs/swarm.toml", "--duration", "25", "--quiet", "--out", &out_s, "--prefix", &prefix];
    let output = run(coordinator(&args), Duration::from_secs(600));
    assert!(output.status.success(), "30-agent run failed: {:?}\n{}", output.status, text(&output.stderr));
    assert!(leftovers(&prefix).is_empty(), "leftovers: {:?}", leftovers(&prefix));
    let summary: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("summary.json")).expect("summary.json")).expect("json");
    assert_eq!(summary["agents"], 30);
    assert_eq!(summary["messages"]["lost_rows"], 0);
    let re = summary["graph"]["spectrum_L_plus_B"]["min_re"].as_f64().expect("min Re λ(L+B) in summary.json");
    assert!(re > 0.0, "generated graph: min Re λ(L+B) = {re}");
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).expect("timeseries.csv");
    let (worst, agents) = tail_form_err(&csv, 15.0);
    assert_eq!(agents.len(), 30, "rows of every agent in the last 10 s");
    assert!(worst <= 0.01, "form_err over the last 10 s reaches {worst:.3e} (> 0.01)");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn explicit_graph_rejects_another_agent_count() {
    for extra in [&[][..], &["--in-process"][..]] {
        let (out, prefix) = unique("rej");
        let out_s = out.to_string_lossy().into_owned();
        let mut args = vec!["--agents", "7", "--graph", "configs/ch6.toml", "--out", &out_s, "--prefix", &prefix];
        args.extend_from_slice(extra);
        let output = run(coordinator(&args), Duration::from_secs(60));
        let err = text(&output.stderr);
        assert_eq!(output.status.code(), Some(2), "{args:?}: expected exit 2 (bad input), got {:?}\n{err}", output.status);
        assert!(err.contains("--agents 7 does not match the explicit graph"), "{args:?}: message does not say why: {err}");
        assert!(err.contains("has 5 agents") && err.contains("generated graph"), "{args:?}: message lacks the count or the hint: {err}");
        assert!(!out.exists(), "{args:?}: nothing may be written for bad input");
    }
}
