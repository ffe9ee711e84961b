//! Issues 4 and 11: the in-process baseline (`coordinator --in-process`) writes the same
//! `timeseries.csv` and `links.csv`, byte for byte, as the multi-process run of the same
//! scenario and seed, with one agent thread or several, for every shipped scenario it can run:
//! all of `configs/` and the link faults of `configs/faults/`. The exceptions are the process
//! faults (`crash3`, `hang2`, `restart3`): the in-process run has no processes to kill, stop or
//! restart and refuses them (exit 2) — not yet a physical necessity, the fates could be
//! scheduled in the lockstep (issue 11).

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
    // 3: completed degraded (corrupt10: receivers rejected data); compared between modes below.
    let code = output.status.code();
    assert!(matches!(code, Some(0 | 3)), "coordinator {args:?} failed: {:?}\n{}", output.status, text(&output.stderr));
    assert!(leftovers(&prefix).is_empty(), "leftovers: {:?}", leftovers(&prefix));
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).expect("summary.json")).expect("summary json");
    assert!(
        summary["graph"]["spectrum_L_plus_B"]["min_re"].as_f64().is_some_and(|re| re > 0.0),
        "summary.json lacks a positive min Re λ(L+B)"
    );
    let ts = std::fs::read(out.join("timeseries.csv")).expect("timeseries.csv");
    let links = std::fs::read(out.join("links.csv")).expect("links.csv");
    let _ = std::fs::remove_dir_all(&out);
    [ts, links, format!("exit {code:?}\n").into_bytes()].concat()
}

/// The processes, one thread and two threads give the same bytes (`timeseries.csv` then
/// `links.csv`); `rows` is the number of timeseries rows expected.
fn assert_identical(graph: &str, agents: &str, duration: &str, rows: usize, extra: &[&str]) {
    let multi = timeseries(graph, agents, duration, None, extra);
    let ts_lines = text(&multi).lines().take_while(|l| !l.starts_with("t,from,")).count();
    assert_eq!(ts_lines, rows + 1, "{graph}: unexpected number of rows");
    for threads in ["1", "2"] {
        let in_process = timeseries(graph, agents, duration, Some(threads), extra);
        if multi != in_process {
            let (a, b) = (text(&multi), text(&in_process));
            let first = a.lines().zip(b.lines()).position(|(x, y)| x != y);
            panic!("{graph} --agents {agents}: --in-process --threads {threads} and the processes differ (first differing line {first:?} of timeseries.csv + links.csv)");
        }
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

/// Every link fault of `configs/faults/`, over the whole 30 s run (their windows lie in it).
#[test]
fn link_fault_scenarios_in_process_equal_multi_process() {
    for name in ["corrupt10", "drop", "pin_cut"] {
        assert_identical(&format!("configs/faults/{name}.toml"), "5", "30", 3001 * 5, &[]);
    }
}

#[test]
fn process_faults_are_refused_in_process_before_anything_starts() {
    for name in ["crash3", "hang2", "restart3"] {
        let (out, prefix) = unique("ipr");
        let graph = format!("configs/faults/{name}.toml");
        let args = ["--agents", "5", "--graph", &graph, "--in-process", "--quiet", "--out", &out.to_string_lossy(), "--prefix", &prefix];
        let output = run(coordinator(&args), Duration::from_secs(60));
        assert_eq!(output.status.code(), Some(2), "{name}: {}", text(&output.stderr));
        assert!(text(&output.stderr).contains("process fault"), "{name}: {}", text(&output.stderr));
        assert!(!out.exists(), "{name}: a refused run writes nothing");
    }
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
