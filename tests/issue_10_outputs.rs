//! Issue 10: results that never lie by omission. `--out` is new or empty (or `--force`) and
//! locked against a second run; every way a run ends leaves a `summary.json` that says whether
//! it is complete and why not, with CSVs that end on a row boundary; `report` marks a partial
//! run; a run whose every agent was cut off from the leader is degraded, not clean.

#[path = "support.rs"]
mod support;

use std::path::Path;
use std::process::{Child, Stdio};
use std::time::Duration;

use support::*;
use swarm_record::columns::{links, mpc, timeseries};
use swarm_record::summary::DeadRun;
use swarm_record::{Outcome, Summary};

fn args<'a>(out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut a = vec!["--agents", "5", "--graph", "configs/ch6.toml", "--quiet", "--out", out];
    a.extend_from_slice(extra);
    a
}

fn spawn(out: &Path, extra: &[&str]) -> Child {
    let out_s = out.to_string_lossy().into_owned();
    coordinator(&args(&out_s, extra)).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("spawn")
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).expect("summary.json")).expect("json")
}

/// The same document read as the record: every summary a run leaves must parse as one.
fn outcome(dir: &Path) -> Outcome {
    Summary::from_json(&std::fs::read_to_string(dir.join("summary.json")).expect("summary.json")).expect("a typed summary").outcome()
}

/// Each CSV is empty or ends with a newline.
fn whole_rows(dir: &Path) {
    for name in [timeseries::FILE, mpc::FILE, links::FILE] {
        let bytes = std::fs::read(dir.join(name)).unwrap_or_default();
        assert!(bytes.last().is_none_or(|&b| b == b'\n'), "{name} ends mid-row");
    }
}

#[test]
fn a_second_run_on_one_out_is_refused() {
    let (out, prefix) = unique("out");
    let out_s = out.to_string_lossy().into_owned();
    let first = spawn(&out, &["--duration", "100", "--prefix", &prefix]);
    pids_json(&out, Duration::from_secs(30));
    let (_, p2) = unique("out");
    let concurrent = run(coordinator(&args(&out_s, &["--prefix", &p2, "--force"])), Duration::from_secs(30));
    assert_eq!(concurrent.status.code(), Some(2), "{}", text(&concurrent.stderr));
    assert!(text(&concurrent.stderr).contains("another run is writing into it"), "{}", text(&concurrent.stderr));
    let done = wait_output(first, Duration::from_secs(60));
    assert!(done.status.success(), "the first run is unaffected: {}", text(&done.stderr));
    let before = std::fs::read(out.join("timeseries.csv")).expect("timeseries");
    let again = run(coordinator(&args(&out_s, &["--prefix", &p2])), Duration::from_secs(30));
    assert_eq!(again.status.code(), Some(2), "{}", text(&again.stderr));
    assert!(text(&again.stderr).contains("not empty"), "{}", text(&again.stderr));
    assert_eq!(std::fs::read(out.join("timeseries.csv")).expect("timeseries"), before, "a refused run changes nothing");
    let forced = run(coordinator(&args(&out_s, &["--prefix", &p2, "--force", "--duration", "2"])), Duration::from_secs(60));
    assert!(forced.status.success(), "{}", text(&forced.stderr));
    assert_eq!(summary(&out)["simulated_time"], 2.0, "the forced run's summary, not the earlier one's");
}

#[test]
fn an_out_that_cannot_be_a_directory_is_bad_input() {
    let (file, prefix) = unique("outf");
    std::fs::create_dir_all(file.parent().expect("parent")).expect("parent");
    std::fs::write(&file, "a file").expect("file");
    let below = file.join("run");
    let out = run(coordinator(&args(&below.to_string_lossy(), &["--prefix", &prefix])), Duration::from_secs(30));
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("--out"), "{}", text(&out.stderr));
    std::fs::remove_file(&file).expect("clean");
}

#[test]
fn every_way_a_run_ends_leaves_a_summary_that_says_complete_or_not() {
    // Completed.
    let (out, prefix) = unique("sum");
    let done = run(coordinator(&args(&out.to_string_lossy(), &["--duration", "3", "--prefix", &prefix])), Duration::from_secs(60));
    assert_eq!(done.status.code(), Some(0), "{}", text(&done.stderr));
    let s = summary(&out);
    assert_eq!((s["complete"].clone(), s["status"].clone(), s["exit_code"].clone()), (true.into(), "completed".into(), 0.into()));
    assert_eq!(outcome(&out), Outcome::Completed);
    whole_rows(&out);

    // Degraded: every link dropped for the whole run, so every agent is cut off from the leader.
    let (out, prefix) = unique("sum");
    let out_s = out.to_string_lossy().into_owned();
    let cut = ["--agents", "5", "--graph", "configs/faults/drop.toml", "--set", "faults.0.fault.p=1.0", "--duration", "3", "--quiet"];
    let degraded = run(coordinator(&[&cut[..], &["--out", &out_s, "--prefix", &prefix]].concat()), Duration::from_secs(60));
    assert_eq!(degraded.status.code(), Some(3), "{}", text(&degraded.stderr));
    let s = summary(&out);
    assert_eq!((s["complete"].clone(), s["status"].clone()), (true.into(), "degraded".into()));
    assert_eq!(outcome(&out), Outcome::Degraded);
    let reasons = s["faults"]["outcome"]["reasons"].to_string();
    assert!(reasons.contains("isolated from the leader for the whole run"), "{reasons}");

    // Failed: an agent dies outside the scenario's faults.
    let (out, prefix) = unique("sum");
    let child = spawn(&out, &["--duration", "100", "--prefix", &prefix]);
    let pids = pids_json(&out, Duration::from_secs(30));
    std::thread::sleep(Duration::from_millis(300));
    assert!(kill("KILL", &pids["agents"]["2"].as_u64().expect("agent 2").to_string()));
    let failed = wait_output(child, Duration::from_secs(60));
    assert_eq!(failed.status.code(), Some(1), "{}", text(&failed.stderr));
    let s = summary(&out);
    assert_eq!((s["complete"].clone(), s["status"].clone(), s["exit_code"].clone()), (false.into(), "failed".into(), 1.into()));
    assert!(s["incomplete_reason"].as_str().is_some_and(|r| r.contains("agent 2")), "{}", s["incomplete_reason"]);
    assert_eq!(outcome(&out), Outcome::Failed);
    assert!(s["simulated_time"].as_f64().is_some_and(|t| t > 0.0 && t < 100.0), "{}", s["simulated_time"]);
    whole_rows(&out);

    // Interrupted; and the report says the run is partial.
    let (out, prefix) = unique("sum");
    let child = spawn(&out, &["--duration", "100", "--prefix", &prefix]);
    pids_json(&out, Duration::from_secs(30));
    std::thread::sleep(Duration::from_millis(300));
    assert!(kill("INT", &child.id().to_string()));
    let interrupted = wait_output(child, Duration::from_secs(60));
    assert_eq!(interrupted.status.code(), Some(130), "{}", text(&interrupted.stderr));
    let s = summary(&out);
    assert_eq!((s["complete"].clone(), s["status"].clone()), (false.into(), "interrupted".into()));
    assert_eq!(outcome(&out), Outcome::Interrupted);
    whole_rows(&out);
    let report = run(coordinator(&["report", &out.to_string_lossy()]), Duration::from_secs(120));
    assert!(report.status.success(), "{}", text(&report.stderr));
    let html = std::fs::read_to_string(out.join("report").join("report.html")).expect("report.html");
    assert!(html.contains("PARTIAL RUN"), "the report must say the run is partial");
    assert!(!html.contains("· 100 s simulated"), "a partial run does not claim the scenario's duration");
    assert!(leftovers(&prefix).is_empty(), "{:?}", leftovers(&prefix));
}

#[test]
fn a_dead_coordinators_outputs_are_marked_partial_by_clean() {
    let (out, prefix) = unique("dead");
    let child = spawn(&out, &["--duration", "100", "--prefix", &prefix]);
    pids_json(&out, Duration::from_secs(30));
    std::thread::sleep(Duration::from_millis(400));
    assert!(kill("KILL", &child.id().to_string()));
    let _ = wait_output(child, Duration::from_secs(10));
    assert!(!out.join("summary.json").exists());
    std::thread::sleep(Duration::from_millis(500)); // the children's SIGTERM from the kernel
    let clean = run(coordinator(&["clean"]), Duration::from_secs(30));
    assert!(clean.status.success(), "{}", text(&clean.stderr));
    assert!(text(&clean.stdout).contains("marked partial"), "{}", text(&clean.stdout));
    let s = summary(&out);
    assert_eq!((s["complete"].clone(), s["status"].clone()), (false.into(), "failed".into()));
    let dead: DeadRun = serde_json::from_value(s).expect("a typed dead-run summary");
    assert_eq!(dead.end.outcome(), Outcome::Failed);
    whole_rows(&out);
    assert!(leftovers(&prefix).is_empty(), "{:?}", leftovers(&prefix));
}
