//! Issue 10, signals: only SIGINT/SIGTERM to the coordinator interrupt a run. Stopping and
//! continuing any process for less than the tick deadline changes nothing (same exit code, same
//! bytes), job-control stops are ignored, and a child killed by a signal is reported as that
//! child's failure, by name and signal.
//!
//! The tests run one at a time (`SERIAL`): each starts 7 processes, and the stop test must not
//! compete for the 2 cores with the others.

#[path = "support.rs"]
mod support;

use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Stdio};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use support::*;

static SERIAL: Mutex<()> = Mutex::new(());

/// SIGSTOP/SIGCONT pairs per process, and how long each stop lasts (tick deadline: 1 s).
const PAIRS: usize = 20;
const STOP: Duration = Duration::from_millis(300);
/// Between a continue and the next stop: one process is stopped at a time. The run advances
/// mostly in these gaps, so they are short (the `--duration` must outlast all the stops).
const GAP: Duration = Duration::from_millis(5);

fn serial() -> std::sync::MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|e| e.into_inner())
}

fn args(out: &Path, prefix: &str, duration: &str) -> Vec<String> {
    let out = out.to_string_lossy().into_owned();
    ["--agents", "5", "--graph", "configs/ch6.toml", "--duration", duration, "--quiet", "--out", &out, "--prefix", prefix]
        .iter()
        .map(|s| s.to_string())
        .collect()
}

fn start(out: &Path, prefix: &str, duration: &str, own_group: bool) -> Child {
    let a = args(out, prefix, duration);
    let a: Vec<&str> = a.iter().map(String::as_str).collect();
    let mut cmd = coordinator(&a);
    if own_group {
        cmd.process_group(0);
    }
    cmd.stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("spawn coordinator")
}

fn agent_pid(p: &serde_json::Value, i: usize) -> u64 {
    p["agents"][i.to_string()].as_u64().expect("agent pid")
}

fn children(p: &serde_json::Value) -> Vec<u64> {
    let mut out: Vec<u64> = p["agents"].as_object().expect("agents").values().filter_map(|v| v.as_u64()).collect();
    out.extend(p["world"].as_u64());
    out
}

/// The outputs compared byte for byte.
fn outputs(dir: &Path) -> (Vec<u8>, Vec<u8>) {
    let read = |f: &str| std::fs::read(dir.join(f)).unwrap_or_else(|e| panic!("{}: {e}", dir.join(f).display()));
    (read("timeseries.csv"), read("links.csv"))
}

/// md5 of a file for the log, if `md5sum` is there.
fn md5(path: PathBuf) -> String {
    std::process::Command::new("md5sum")
        .arg(&path)
        .output()
        .ok()
        .and_then(|o| text(&o.stdout).split_whitespace().next().map(str::to_string))
        .unwrap_or_default()
}

fn assert_same_outputs(disturbed: &Path, undisturbed: &Path) {
    let (ts, links) = outputs(disturbed);
    let (ts0, links0) = outputs(undisturbed);
    eprintln!(
        "timeseries.csv md5 {} vs {} ({} bytes), links.csv md5 {} vs {}",
        md5(disturbed.join("timeseries.csv")),
        md5(undisturbed.join("timeseries.csv")),
        ts.len(),
        md5(disturbed.join("links.csv")),
        md5(undisturbed.join("links.csv"))
    );
    assert!(ts.len() > 1000);
    assert!(ts == ts0, "timeseries.csv differs from the undisturbed run");
    assert!(links == links0, "links.csv differs from the undisturbed run");
}

fn finish(child: Child, limit: Duration) -> (Option<i32>, String) {
    let output = wait_output(child, limit);
    (output.status.code(), text(&output.stderr))
}

/// 20 SIGSTOP/SIGCONT pairs of 0.3 s on each of the 7 processes, one stopped at a time,
/// round-robin. The order (world, coordinator, agents 5 … 1: downstream before upstream) keeps
/// any sync tick from waiting for more than about two stops in a row, well inside the 1 s
/// deadline; with upstream first, stops could chain along the graph.
#[test]
fn stop_and_continue_of_every_process_changes_nothing() {
    let _serial = serial();
    // Long enough to outlast 140 stops: the run advances only between and around them (on
    // 2026-12-15, at load 5, about 12 % of a 600 s run was done when the last pair ended).
    let duration = "300";
    let (base_out, base_prefix) = unique("sigbase");
    let base = start(&base_out, &base_prefix, duration, false);
    let (out, prefix) = unique("sigstop");
    let started = Instant::now();
    let mut child = start(&out, &prefix, duration, false);
    let p = pids_json(&out, Duration::from_secs(60));
    let mut order = vec![p["world"].as_u64().expect("world pid"), u64::from(child.id())];
    order.extend((1..=5).rev().map(|i| agent_pid(&p, i)));
    let mut pairs = vec![0usize; order.len()];
    'rounds: for _ in 0..PAIRS {
        for (n, &pid) in order.iter().enumerate() {
            if child.try_wait().expect("try_wait").is_some() {
                break 'rounds;
            }
            let stopped = kill("STOP", &pid.to_string());
            std::thread::sleep(STOP);
            kill("CONT", &pid.to_string());
            if stopped {
                pairs[n] += 1;
            }
            std::thread::sleep(GAP);
        }
    }
    let stops_done = started.elapsed();
    // How far the run had come (timeseries.csv is written as rows become final).
    let written_then = std::fs::metadata(out.join("timeseries.csv")).map_or(0, |m| m.len());
    let (code, stderr) = finish(child, Duration::from_secs(600));
    let (base_code, base_stderr) = finish(base, Duration::from_secs(600));
    let written = std::fs::metadata(out.join("timeseries.csv")).map_or(0, |m| m.len());
    eprintln!(
        "pairs per process (world, coordinator, agents 5..1): {pairs:?}; stops took {stops_done:?}, the run {:?}; \
         {:.0} % of timeseries.csv was written when the last pair ended",
        started.elapsed(),
        100.0 * written_then as f64 / written.max(1) as f64
    );
    assert_eq!(base_code, Some(0), "undisturbed run: {base_stderr}");
    assert_eq!(code, Some(0), "disturbed run: {stderr}");
    assert!(pairs.iter().all(|&n| n == PAIRS), "the run ended before every pair was sent: {pairs:?}");
    assert_same_outputs(&out, &base_out);
    assert!(leftovers(&prefix).is_empty(), "leftovers: {:?}", leftovers(&prefix));
    // About 50 MB each.
    let _ = std::fs::remove_dir_all(&out);
    let _ = std::fs::remove_dir_all(&base_out);
}

/// Ctrl-Z (SIGTSTP), SIGTTIN and SIGTTOU to the coordinator's process group: ignored, the run
/// completes with the same bytes.
#[test]
fn job_control_stops_to_the_group_are_ignored() {
    let _serial = serial();
    let duration = "120";
    let (base_out, base_prefix) = unique("tstpbase");
    let base = start(&base_out, &base_prefix, duration, false);
    let (out, prefix) = unique("tstp");
    let mut child = start(&out, &prefix, duration, true);
    let _ = pids_json(&out, Duration::from_secs(60));
    let group = format!("-{}", child.id());
    let mut sent = 0;
    for _ in 0..5 {
        std::thread::sleep(Duration::from_millis(100));
        if child.try_wait().expect("try_wait").is_some() {
            break;
        }
        for sig in ["TSTP", "TTIN", "TTOU"] {
            sent += usize::from(kill(sig, &group));
        }
    }
    let (code, stderr) = finish(child, Duration::from_secs(300));
    let (base_code, base_stderr) = finish(base, Duration::from_secs(300));
    eprintln!("{sent} job-control signals sent to the group");
    assert!(sent >= 3, "the run ended before the signals were sent");
    assert_eq!(base_code, Some(0), "undisturbed run: {base_stderr}");
    assert_eq!(code, Some(0), "{stderr}");
    assert_same_outputs(&out, &base_out);
    assert!(leftovers(&prefix).is_empty(), "leftovers: {:?}", leftovers(&prefix));
}

/// Kills agents of a long run with the given signals; returns (exit code, stderr, pids).
fn kill_agents(tag: &str, victims: &[(usize, &str)]) -> (Option<i32>, String, serde_json::Value, String) {
    let (out, prefix) = unique(tag);
    let child = start(&out, &prefix, "600", false);
    let p = pids_json(&out, Duration::from_secs(60));
    std::thread::sleep(Duration::from_millis(300));
    for &(i, sig) in victims {
        assert!(kill(sig, &agent_pid(&p, i).to_string()), "kill -{sig} agent {i}");
    }
    let (code, stderr) = finish(child, Duration::from_secs(60));
    (code, stderr, p, prefix)
}

fn assert_stopped_cleanly(p: &serde_json::Value, prefix: &str) {
    assert!(children(p).iter().all(|&pid| !alive(pid)), "a child survived");
    assert!(leftovers(prefix).is_empty(), "leftovers: {:?}", leftovers(prefix));
}

#[test]
fn agent_killed_by_sigsegv_or_sigabrt_is_named_with_its_signal() {
    let _serial = serial();
    for (sig, number) in [("SEGV", libc_number("SEGV")), ("ABRT", libc_number("ABRT"))] {
        let (code, stderr, p, prefix) = kill_agents(&format!("sig{}", sig.to_lowercase()), &[(3, sig)]);
        let expected = format!("agent 3 (pid {}) was killed by signal {number} (SIG{sig})", agent_pid(&p, 3));
        assert_eq!(code, Some(1), "{sig}: {stderr}");
        assert!(stderr.contains(&expected), "{sig}: stderr does not say `{expected}`: {stderr}");
        assert!(!stderr.contains("interrupted"), "{sig}: {stderr}");
        assert_stopped_cleanly(&p, &prefix);
    }
}

#[test]
fn two_agents_killed_at_once_are_both_named() {
    let _serial = serial();
    let (code, stderr, p, prefix) = kill_agents("sigtwo", &[(2, "SEGV"), (4, "ABRT")]);
    assert_eq!(code, Some(1), "{stderr}");
    for (i, sig) in [(2, "SIGSEGV"), (4, "SIGABRT")] {
        let expected = format!("agent {i} (pid {})", agent_pid(&p, i));
        assert!(stderr.contains(&expected) && stderr.contains(sig), "stderr does not name {expected} and {sig}: {stderr}");
    }
    assert!(!stderr.contains("interrupted"), "{stderr}");
    assert_stopped_cleanly(&p, &prefix);
}

/// SIGTERM to one agent alone is that agent's failure, not the run's interruption.
#[test]
fn sigterm_to_an_agent_alone_is_its_failure() {
    let _serial = serial();
    let (code, stderr, p, prefix) = kill_agents("sigtermagent", &[(2, "TERM")]);
    assert_eq!(code, Some(1), "{stderr}");
    assert!(stderr.contains(&format!("agent 2 (pid {})", agent_pid(&p, 2))), "{stderr}");
    assert_stopped_cleanly(&p, &prefix);
}

/// SIGTERM and SIGINT to the coordinator, and SIGINT to its process group (Ctrl-C).
#[test]
fn sigterm_and_sigint_to_the_coordinator_interrupt_the_run() {
    let _serial = serial();
    for (sig, group) in [("TERM", false), ("INT", false), ("INT", true)] {
        let (out, prefix) = unique(&format!("sigc{}{}", sig.to_lowercase(), u8::from(group)));
        let child = start(&out, &prefix, "600", group);
        let p = pids_json(&out, Duration::from_secs(60));
        std::thread::sleep(Duration::from_millis(300));
        let target = if group { format!("-{}", child.id()) } else { child.id().to_string() };
        assert!(kill(sig, &target));
        let (code, stderr) = finish(child, Duration::from_secs(60));
        assert_eq!(code, Some(130), "SIG{sig} (group: {group}): {stderr}");
        assert!(stderr.contains("interrupted"), "SIG{sig} (group: {group}): {stderr}");
        assert_stopped_cleanly(&p, &prefix);
    }
}

/// Linux signal numbers (the test crate has no libc).
fn libc_number(sig: &str) -> i32 {
    match sig {
        "SEGV" => 11,
        "ABRT" => 6,
        _ => panic!("no number for {sig}"),
    }
}
