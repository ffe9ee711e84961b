//! Issues 4 and 11, the determinism contract of the one closed loop: for every shipped scenario
//! (every file of `configs/`, `configs/faults/` and `configs/ch4/`, link and process faults included), one
//! thread, two threads and the processes give byte-identical `timeseries.csv` and `links.csv`
//! and the same exit code. There is no exception: a crash, hang or restart is a fate in the
//! lockstep schedule (`swarm_lockstep::fates`), executed at the same tick by both. A new file
//! in either folder fails `every_shipped_scenario_is_covered` until it has a case here.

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

/// Every shipped scenario with the agent count and duration its parity case runs: the fault
/// scenarios over their whole 30 s (their windows lie in it), the others shorter.
const CASES: &[(&str, &str, &str, usize)] = &[
    // Section 6.5.2: ticks 0..=200 at comm_dt 0.01, 5 agents.
    ("configs/ch6.toml", "5", "2", 201),
    // Section 6.5.1: 3 third-order followers.
    ("configs/ch6-numerical.toml", "3", "3", 301),
    // Section 5.5: 4 six-DOF quadrotors, ticks 0..=300 at comm_dt 0.1, the rotor fault at 15 s.
    ("configs/ch5.toml", "4", "30", 301),
    // Section 6.5.2 on 6-DOF vehicles: Chapter 6's outer layer over Chapter 5's onboard layers.
    ("configs/ch6-6dof.toml", "5", "3", 301),
    // Chapter 3, Sections 3.5.1 and 3.5.2: one vehicle pinned to its reference, over the
    // whole 30 s (the input faults at 10 s and 15 s).
    ("configs/ch3-numerical.toml", "1", "30", 3001),
    ("configs/ch3-kinematic.toml", "1", "30", 3001),
    // A generated graph takes any agent count.
    ("configs/swarm.toml", "10", "3", 301),
    ("configs/faults/corrupt10.toml", "5", "30", 3001),
    ("configs/faults/drop.toml", "5", "30", 3001),
    ("configs/faults/pin_cut.toml", "5", "30", 3001),
    ("configs/faults/crash3.toml", "5", "30", 3001),
    ("configs/faults/hang2.toml", "5", "30", 3001),
    ("configs/faults/restart3.toml", "5", "30", 3001),
    ("configs/faults/ch5-stress.toml", "4", "30", 301),
    // Section 4.5: one 6-DOF quadrotor, ticks 0..=1500 at δ = 0.02 s, the rotor fault at 15 s.
    ("configs/ch4.toml", "1", "30", 1501),
    // Its variants: a wind gust, a decreasing mass, a distant start (new world features in both modes).
    ("configs/ch4/gust.toml", "1", "30", 1501),
    ("configs/ch4/mass-loss.toml", "1", "30", 1501),
    ("configs/ch4/far-start.toml", "1", "30", 1501),
    ("configs/ch4/corners.toml", "1", "40", 2001),
];

/// The rows a case writes: every agent at every tick, less the ticks its process faults take.
fn rows(graph: &str, agents: &str, ticks: usize) -> usize {
    let m: usize = agents.parse().expect("agents");
    match graph {
        // Agent 3 gone from t = 10 s on.
        "configs/faults/crash3.toml" => ticks * m - 2001,
        // Agent 2 gone from t = 5 s on.
        "configs/faults/hang2.toml" => ticks * m - 2501,
        // Agent 3 gone over [10, 15] s, and its first tick back has no estimate yet.
        "configs/faults/restart3.toml" => ticks * m - 502,
        // UAV 3 gone over [10, 20] s at comm_dt 0.1, the same way.
        "configs/faults/ch5-stress.toml" => ticks * m - 102,
        _ => ticks * m,
    }
}

fn case(graph: &str) {
    let &(g, agents, duration, ticks) = CASES.iter().find(|c| c.0 == graph).expect("a case of CASES");
    assert_identical(g, agents, duration, rows(g, agents, ticks), &[]);
}

#[test]
fn every_shipped_scenario_is_covered() {
    for dir in ["configs", "configs/faults", "configs/ch4"] {
        for entry in std::fs::read_dir(root().join(dir)).expect("configs") {
            let path = entry.expect("entry").path();
            if path.extension().is_some_and(|e| e == "toml") {
                let name = format!("{dir}/{}", path.file_name().expect("name").to_string_lossy());
                assert!(CASES.iter().any(|c| c.0 == name), "{name} has no parity case in CASES");
            }
        }
    }
}

#[test]
fn ch6_in_process_equals_multi_process() {
    case("configs/ch6.toml");
}

#[test]
fn ch6_with_the_feasible_law_in_process_equals_multi_process() {
    assert_identical("configs/ch6.toml", "5", "2", 201 * 5, &["--set", "controller.kind=fallback"]);
}

#[test]
fn ch6_numerical_in_process_equals_multi_process() {
    case("configs/ch6-numerical.toml");
}

#[test]
fn ch3_numerical_in_process_equals_multi_process() {
    case("configs/ch3-numerical.toml");
}

#[test]
fn ch3_kinematic_in_process_equals_multi_process() {
    case("configs/ch3-kinematic.toml");
}

#[test]
fn ch5_in_process_equals_multi_process() {
    case("configs/ch5.toml");
}

#[test]
fn ch4_in_process_equals_multi_process() {
    case("configs/ch4.toml");
}

#[test]
fn ch4_variants_in_process_equal_multi_process() {
    for name in ["gust", "mass-loss", "far-start", "corners"] {
        case(&format!("configs/ch4/{name}.toml"));
    }
}

#[test]
fn ch4_without_adaptation_in_process_equals_multi_process() {
    assert_identical("configs/ch4.toml", "1", "30", 1501, &["--set", "adaptation.enabled=false"]);
}

#[test]
fn ch6_on_6dof_vehicles_in_process_equals_multi_process() {
    case("configs/ch6-6dof.toml");
}

#[test]
fn ch5_under_link_and_process_faults_in_process_equals_multi_process() {
    case("configs/faults/ch5-stress.toml");
}

#[test]
fn generated_swarm_of_10_in_process_equals_multi_process() {
    case("configs/swarm.toml");
}

#[test]
fn link_fault_scenarios_in_process_equal_multi_process() {
    for name in ["corrupt10", "drop", "pin_cut"] {
        case(&format!("configs/faults/{name}.toml"));
    }
}

#[test]
fn process_fault_scenarios_in_process_equal_multi_process() {
    for name in ["crash3", "hang2", "restart3"] {
        case(&format!("configs/faults/{name}.toml"));
    }
}

#[test]
fn in_process_bytes_do_not_depend_on_the_thread_count() {
    let one = timeseries("configs/swarm.toml", "7", "1", Some("1"), &[]);
    let three = timeseries("configs/swarm.toml", "7", "1", Some("3"), &[]);
    assert!(one == three, "--threads 1 and --threads 3 wrote different timeseries.csv");
}
