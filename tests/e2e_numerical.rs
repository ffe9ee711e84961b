//! End to end: the real coordinator, world and agent processes on the numerical example of
//! Section 6.5.1; errors must fall, inputs stay in bounds, nothing is left in shared memory.

#[path = "support.rs"]
mod support;

use std::time::Duration;

use support::*;

#[test]
fn numerical_example_converges_and_cleans_up() {
    let (out, prefix) = unique("num");
    let out_s = out.to_string_lossy().into_owned();
    let cmd = coordinator(&[
        "--agents",
        "3",
        "--graph",
        "configs/ch6-numerical.toml",
        "--duration",
        "8",
        "--quiet",
        "--out",
        &out_s,
        "--prefix",
        &prefix,
    ]);
    let output = run(cmd, Duration::from_secs(120));
    assert!(output.status.success(), "coordinator failed: {:?}\n{}", output.status, text(&output.stderr));
    for f in ["timeseries.csv", "mpc.csv", "summary.json", "scenario.resolved.toml", "scenario.resolved.json", "pids.json"] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary")).expect("json");
    assert_eq!(summary["agents"], 3);
    assert_eq!(summary["prefix"], prefix.as_str());
    let rows = timeseries(&out);
    assert_eq!(rows.len(), 3 * 801, "one row per agent per tick");
    for agent in 1..=3 {
        let mine: Vec<_> = rows.iter().filter(|(a, _)| *a == agent).map(|(_, r)| r).collect();
        let (first, last) = (mine[0], mine[mine.len() - 1]);
        for col in ["form_err", "xi_err"] {
            assert!(last[col] < 0.1 * first[col], "agent {agent}: {col} {} → {} does not fall", first[col], last[col]);
        }
        assert!(mine.iter().all(|r| r["u_violation"] == 0.0), "agent {agent} violates its input bounds");
    }
    assert!(leftovers(&prefix).is_empty(), "leftovers: {:?}", leftovers(&prefix));
}
