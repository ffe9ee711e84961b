//! Issue 13, `coordinator sweep`: one fault dimension raised until the faulted vehicle stops
//! tracking, the limit bisected, each probe a real one-process run. On `configs/ch5.toml` (UAV
//! 1's rotor fault) it is quick enough for the test suite; the README gives the Chapter 4 sweep.

#[path = "support.rs"]
mod support;

use std::time::Duration;

use support::*;

#[test]
fn the_loss_of_effectiveness_limit_is_bracketed_within_the_tolerance_and_the_probes_are_cleaned_up() {
    let (out, _) = unique("sweep");
    let out_s = out.to_string_lossy().into_owned();
    let args = ["sweep", "--graph", "configs/ch5.toml", "--dimensions", "loe", "--adaptation", "true", "--out", &out_s, "--quiet"];
    let res = run(coordinator(&args), Duration::from_secs(300));
    assert_eq!(res.status.code(), Some(0), "{}", text(&res.stderr));
    let table = text(&res.stdout);
    assert!(table.contains("17 %"), "{table}");
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("sweep.json")).expect("sweep.json")).expect("json");
    let limit = &report["limits"][0];
    let (ok, bad) = (limit["tracked_up_to"].as_f64().expect("a tracked magnitude"), limit["failed_from"].as_f64().expect("a failing one"));
    assert!(ok < bad && bad - ok <= 0.0025 + 1e-12, "{limit}");
    // Every probe agrees with the limit: below tracks, at or above fails.
    for p in limit["probes"].as_array().expect("probes") {
        let x = p["magnitude"].as_f64().expect("magnitude");
        assert_eq!(p["tracked"].as_bool(), Some(x <= ok), "{p}");
    }
    assert!(!out.join("probes").exists(), "the probes' directories are removed");
    let _ = std::fs::remove_dir_all(out);
}

#[test]
fn a_fault_that_is_not_an_actuator_fault_is_refused() {
    let (out, _) = unique("sweepbad");
    let out_s = out.to_string_lossy().into_owned();
    let res = run(coordinator(&["sweep", "--graph", "configs/ch6.toml", "--out", &out_s, "--quiet"]), Duration::from_secs(60));
    assert_eq!(res.status.code(), Some(2));
    assert!(text(&res.stderr).contains("--fault 0"), "{}", text(&res.stderr));
    assert!(!out.exists(), "nothing written on bad input");
}
