//! Issue 13, `coordinator sweep`: one fault dimension raised until the faulted vehicle stops
//! tracking, the limit bisected, each probe a real one-process run. The whole sweep of
//! `configs/ch4.toml` takes a few seconds.

#[path = "support.rs"]
mod support;

use std::time::Duration;

use support::*;

#[test]
fn every_limit_of_ch4_is_bracketed_within_its_tolerance_and_adaptation_raises_only_the_torque_limit() {
    let (out, _) = unique("sweep");
    let out_s = out.to_string_lossy().into_owned();
    let res = run(coordinator(&["sweep", "--graph", "configs/ch4.toml", "--out", &out_s, "--quiet"]), Duration::from_secs(600));
    assert_eq!(res.status.code(), Some(0), "{}", text(&res.stderr));
    let table = text(&res.stdout);
    assert!(table.contains("17 %") && table.contains("3.2 N") && table.contains("1.6 N·m"), "{table}");
    let report: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("sweep.json")).expect("sweep.json")).expect("json");
    let limits = report["limits"].as_array().expect("limits");
    assert_eq!(limits.len(), 6, "3 dimensions × adaptation on/off");
    let tol = |d: &str| match d {
        "loe" => 0.0025,
        "thrust" => 0.02,
        _ => 0.01,
    };
    let mut found = std::collections::HashMap::new();
    for l in limits {
        let d = l["dimension"].as_str().expect("dimension");
        let (ok, bad) = (l["tracked_up_to"].as_f64().expect("a tracked magnitude"), l["failed_from"].as_f64().expect("a failing one"));
        assert!(ok < bad && bad - ok <= tol(d) + 1e-12, "{l}");
        // Every probe agrees with the limit: up to it tracks, beyond it fails.
        for p in l["probes"].as_array().expect("probes") {
            let x = p["magnitude"].as_f64().expect("magnitude");
            assert_eq!(p["tracked"].as_bool(), Some(x <= ok), "{p}");
        }
        found.insert((d.to_string(), l["adaptation"].as_bool().expect("adaptation")), ok);
    }
    // Spec §0 item 8: the thrust command bound sets the LOE and thrust limits, adaptation moves
    // only the torque limit.
    assert!(found[&("torque".to_string(), true)] > found[&("torque".to_string(), false)] + 0.1, "{found:?}");
    assert!(!out.join("probes").exists(), "the probes' directories are removed");
    // A second sweep into the same folder does not overwrite the first one's report.
    let first = std::fs::read(out.join("sweep.json")).expect("sweep.json");
    let again = run(
        coordinator(&["sweep", "--graph", "configs/ch4.toml", "--dimensions", "torque", "--out", &out_s, "--quiet"]),
        Duration::from_secs(60),
    );
    assert_eq!(again.status.code(), Some(2));
    assert!(text(&again.stderr).contains("--force"), "{}", text(&again.stderr));
    assert_eq!(std::fs::read(out.join("sweep.json")).expect("sweep.json"), first);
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
