//! Bad input is rejected with exit code 2 and a message naming the problem, before any process
//! is started.

#[path = "support.rs"]
mod support;

use std::time::Duration;

use support::*;

fn rejected(extra: &[&str]) -> (String, std::path::PathBuf) {
    let (out, prefix) = unique("bad");
    let out_s = out.to_string_lossy().into_owned();
    let mut args = vec!["--graph", "configs/ch6.toml", "--quiet", "--out", &out_s, "--prefix", &prefix];
    args.extend_from_slice(extra);
    let output = run(coordinator(&args), Duration::from_secs(60));
    assert_eq!(output.status.code(), Some(2), "stderr: {}", text(&output.stderr));
    assert!(!out.exists(), "nothing may be written (or started) for bad input");
    assert!(leftovers(&prefix).is_empty());
    (text(&output.stderr), out)
}

#[test]
fn agent_count_must_match_the_graph() {
    let (stderr, _) = rejected(&["--agents", "4"]);
    assert!(stderr.contains("--agents 4") && stderr.contains("5 agents"), "{stderr}");
}

#[test]
fn invalid_override_names_the_field() {
    let (stderr, _) = rejected(&["--agents", "5", "--set", "observer.c_xi=-1"]);
    assert!(stderr.contains("observer.c_xi"), "{stderr}");
}

#[test]
fn malformed_set_is_rejected() {
    let (stderr, _) = rejected(&["--agents", "5", "--set", "observer.c_xi"]);
    assert!(stderr.contains("PATH=VALUE"), "{stderr}");
}
