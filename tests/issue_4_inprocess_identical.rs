//! Issue 4: the in-process baseline (`coordinator --in-process`) writes the same
//! `timeseries.csv`, byte for byte, as the multi-process run of the same scenario and seed, for
//! every shipped scenario without `[[faults]]` (the in-process run refuses those: issue 11) and
//! both controllers.

#[path = "support.rs"]
mod support;

use std::time::Duration;

use support::*;

/// `threads`: None = the multi-process run, Some(t) = --in-process with t agent threads.
fn timeseries(graph: &str, agents: &str, duration: &str, threads: Option<&str>, extra: &[&str]) -> Vec<u8> {
    let (out, prefix) = unique(if threads.is_some() { "ipi" } else { "ipm" });
    let out_s = out.to_string_lossy().into_owned();
    let mut args =
        vec!["--agents", agents, "--graph", graph, "--duration", duration, "--seed", "11", "--quiet", "--out", &out_s, "--prefix", &prefix];
    if let Some(t) = threads {
        args.extend(["--in-process", "--threads", t]);
    }
    args.extend_from_slice(extra);
    let output = run(coordinator(&args), Duration::from_secs(300));
    assert!(output.status.success(), "coordinator {args:?} failed: {:?}\n{}", output.status, text(&output.stderr));
    assert!(leftovers(&prefix).is_empty(), "leftovers: {:?}", leftovers(&prefix));
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).expect("summary.json")).expect("summary json");
    assert!(
        summary["graph"]["spectrum_L_plus_B"]["min_re"].as_f64().is_some_and(|re| re > 0.0),
        "summary.json lacks a positive min Re λ(L+B)"
    );
    let ts = std::fs::read(out.join("timeseries.csv")).expect("timeseries.csv");
    let _ = std::fs::remove_dir_all(&out);
    ts
}

fn assert_identical(graph: &str, agents: &str, duration: &str, rows: usize, extra: &[&str]) {
    let multi = timeseries(graph, agents, duration, None, extra);
    let in_process = timeseries(graph, agents, duration, Some("2"), extra);
    let lines = multi.iter().filter(|&&b| b == b'\n').count();
    assert_eq!(lines, rows + 1, "{graph}: unexpected number of rows");
    if multi != in_process {
        let (a, b) = (text(&multi), text(&in_process));
        let first = a.lines().zip(b.lines()).position(|(x, y)| x != y);
        panic!("{graph} --agents {agents}: in-process and multi-process timeseries.csv differ (first differing line {first:?})");
    }
}

#[test]
fn ch6_in_process_equals_multi_process() {
    // 2 s at comm_dt 0.01: ticks 0..=200, 5 agents.
    assert_identical("configs/ch6.toml", "5", "2", 201 * 5, &[]);
}

#[test]
fn ch6_with_the_feasible_law_in_process_equals_multi_process() {
    assert_identical("configs/ch6.toml", "5", "2", 201 * 5, &["--set", "controller.kind=fallback"]);
}

#[test]
fn ch6_numerical_in_process_equals_multi_process() {
    // Section 6.5.1: 3 third-order followers, 3 s.
    assert_identical("configs/ch6-numerical.toml", "3", "3", 301 * 3, &[]);
}

#[test]
fn generated_swarm_of_10_in_process_equals_multi_process() {
    assert_identical("configs/swarm.toml", "10", "3", 301 * 10, &[]);
}

#[test]
fn in_process_bytes_do_not_depend_on_the_thread_count() {
    let one = timeseries("configs/swarm.toml", "7", "1", Some("1"), &[]);
    let three = timeseries("configs/swarm.toml", "7", "1", Some("3"), &[]);
    assert!(one == three, "--threads 1 and --threads 3 wrote different timeseries.csv");
}
