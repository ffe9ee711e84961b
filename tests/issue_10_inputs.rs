//! Issue 10: inputs that cannot run are refused before any process starts — exit 2 within 1 s,
//! a message naming the field or resource with its figures, and nothing written (the `--out`
//! directory is not created). Each was reproduced before the fix: an OOM-killed coordinator, a
//! panic, children failing on JSON `null`, or every process started and declared hung 5 s later.
//! And a run that passes the pre-flight stays within the memory it predicted.

#[path = "support.rs"]
mod support;

use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::{Duration, Instant};

use support::*;

/// Runs the coordinator with `args` (plus `--out`, `--prefix`, `--quiet`) and asserts the
/// refusal; returns its stderr.
fn refused_at(graph: &str, out: &Path, args: &[&str]) -> String {
    bin_dir(); // builds the binaries on the first call: not part of the measured time
    let (_, prefix) = unique("i10");
    let out_s = out.to_string_lossy().into_owned();
    let mut all = vec!["--graph", graph, "--quiet", "--out", &out_s, "--prefix", &prefix];
    all.extend_from_slice(args);
    let start = Instant::now();
    let output = run(coordinator(&all), Duration::from_secs(60));
    let elapsed = start.elapsed();
    let stderr = text(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "stderr: {stderr}");
    assert!(elapsed < Duration::from_secs(1), "refused after {elapsed:?}, not within 1 s: {stderr}");
    assert!(!out.exists(), "nothing may be written for bad input: {}", out.display());
    assert!(leftovers(&prefix).is_empty());
    stderr
}

fn refused(graph: &str, args: &[&str]) -> String {
    let (out, _) = unique("i10");
    refused_at(graph, &out, args)
}

fn assert_names(stderr: &str, parts: &[&str]) {
    for p in parts {
        assert!(stderr.contains(p), "expected `{p}` in: {stderr}");
    }
}

const CH6: &str = "configs/ch6.toml";
const SWARM: &str = "configs/swarm.toml";

#[test]
fn tiny_rand_interval_of_the_link_rule_is_refused_with_the_memory_it_needs() {
    let e = refused(CH6, &["--agents", "5", "--set", "links.rule.rand_interval=1e-300"]);
    assert_names(&e, &["links.rule.rand_interval", "1e-300", "bytes", "knots", "1 GiB"]);
}

#[test]
fn tiny_rand_interval_of_a_listed_link_fault_is_refused() {
    let e = refused(CH6, &["--agents", "5", "--set", "links.faults.0.rand_interval=1e-300"]);
    assert_names(&e, &["links.faults[0].rand_interval", "knots"]);
}

#[test]
fn tiny_rand_interval_of_a_weight_fault_is_refused() {
    let fault = "faults=[{target={all_edges=true}, fault={kind='weight', amplitude=0.1, rand_interval=1e-300}}]";
    let e = refused(CH6, &["--agents", "5", "--set", fault]);
    assert_names(&e, &["faults[0].fault.rand_interval", "knots"]);
}

#[test]
fn two_thousand_agents_of_swarm_toml_are_refused_before_anything_starts() {
    // 1000 agents run since issue 15 (start-up 7.7 s, 3.9 GB); before it, 1000 passed the
    // pre-flight and were OOM-killed after 109 s. 2000 would take ~24 s to start on 2 cores.
    let e = refused(SWARM, &["--agents", "2000"]);
    assert_names(&e, &["2000 agents"]);
    assert!(e.contains("MemAvailable") || e.contains("to start"), "names the resource: {e}");
    assert!(e.contains(" MB") || e.contains(" s "), "gives the figures: {e}");
}

#[test]
fn five_thousand_agents_are_refused_from_the_count_alone() {
    // Before: refused after 13.5 s and 4.75 GB of generation, having written 217 MB.
    let e = refused(SWARM, &["--agents", "5000"]);
    assert_names(&e, &["5000 agents", "MB", "MemAvailable"]);
}

#[test]
fn huge_tick_deadline_is_refused_instead_of_overflowing_duration() {
    let e = refused(CH6, &["--agents", "5", "--set", "timing.tick_deadline=1e300"]);
    assert_names(&e, &["timing.tick_deadline", "1e300", "3600"]);
}

#[test]
fn nan_anywhere_is_refused_by_its_path() {
    for (set, field) in [
        ("links.rule.bias=nan", "links.rule.bias"),
        ("links.rule.phase=nan", "links.rule.phase"),
        ("faults=[{target={all_edges=true}, fault={kind='weight', amplitude=nan}}]", "faults[0].fault.amplitude"),
    ] {
        let e = refused(CH6, &["--agents", "5", "--set", set]);
        assert_names(&e, &[field, "NaN", "finite"]);
    }
}

#[test]
fn delay_that_overflowed_the_check_is_refused() {
    let fault = "faults=[{target={all_edges=true}, fault={kind='delay', ticks=4294967295, jitter=1}}]";
    let e = refused(CH6, &["--agents", "5", "--set", fault]);
    assert_names(&e, &["faults[0].fault.ticks", "4294967295", "1000"]);
}

#[test]
fn tiny_world_step_is_refused_with_the_steps_per_tick() {
    let e = refused(CH6, &["--agents", "5", "--set", "timing.world_dt=1e-9"]);
    assert_names(&e, &["timing.world_dt", "1e-9", "RK4 steps per tick", "5.000e7"]);
}

#[test]
fn huge_observer_substeps_are_refused() {
    let e = refused(CH6, &["--agents", "5", "--set", "observer.substeps=4000000000"]);
    assert_names(&e, &["observer.substeps", "4000000000", "1000"]);
}

#[test]
fn huge_quadrature_is_refused() {
    let e = refused(CH6, &["--agents", "5", "--set", "controller.quadrature=4000000000"]);
    assert_names(&e, &["controller.quadrature", "prediction points"]);
}

#[test]
fn out_under_a_regular_file_is_bad_input() {
    let (dir, _) = unique("i10file");
    std::fs::create_dir_all(&dir).expect("scratch dir");
    let file = dir.join("plain");
    std::fs::write(&file, "not a directory").expect("file");
    let out = file.join("run");
    let e = refused_at(CH6, &out, &["--agents", "5"]);
    assert_names(&e, &["--out", "is not a directory"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn out_in_an_unwritable_directory_is_bad_input() {
    // root may write into any mode-0500 directory; /proc/self is unwritable even for root.
    let is_root = std::fs::read_to_string("/proc/self/status")
        .is_ok_and(|s| s.lines().any(|l| l.starts_with("Uid:") && l.split_whitespace().nth(2) == Some("0")));
    let (dir, _) = unique("i10ro");
    let parent: PathBuf = if is_root {
        PathBuf::from("/proc/self")
    } else {
        std::fs::create_dir_all(&dir).expect("scratch dir");
        let mut perms = std::fs::metadata(&dir).expect("meta").permissions();
        std::os::unix::fs::PermissionsExt::set_mode(&mut perms, 0o500);
        std::fs::set_permissions(&dir, perms).expect("chmod");
        dir.clone()
    };
    let out = parent.join("run");
    let e = refused_at(CH6, &out, &["--agents", "5"]);
    assert_names(&e, &["--out", "is not writable"]);
    if !is_root {
        let mut perms = std::fs::metadata(&dir).expect("meta").permissions();
        std::os::unix::fs::PermissionsExt::set_mode(&mut perms, 0o700);
        let _ = std::fs::set_permissions(&dir, perms);
        let _ = std::fs::remove_dir_all(&dir);
    }
}

#[test]
fn outputs_larger_than_the_free_disk_are_refused() {
    // 5·10⁸ ticks: within the tick bound and the memory, but ~1 TB of timeseries.csv.
    let e = refused(CH6, &["--agents", "5", "--duration", "5e6"]);
    assert_names(&e, &["--out", "the outputs need about", "MB free"]);
}

/// Pss of one process, bytes (0 once it is gone).
fn pss(pid: u64) -> u64 {
    let Ok(text) = std::fs::read_to_string(format!("/proc/{pid}/smaps_rollup")) else { return 0 };
    let line = text.lines().find(|l| l.starts_with("Pss:"));
    line.and_then(|l| l.split_whitespace().nth(1)?.parse::<u64>().ok()).map_or(0, |kb| kb * 1024)
}

/// Apparent size of the run's shared-memory files (≥ what tmpfs holds for them), bytes.
fn shm_bytes(prefix: &str) -> u64 {
    fn size(p: &Path) -> u64 {
        match std::fs::symlink_metadata(p) {
            Ok(m) if m.is_dir() => std::fs::read_dir(p).map_or(0, |d| d.flatten().map(|e| size(&e.path())).sum()),
            Ok(m) => m.len(),
            Err(_) => 0,
        }
    }
    leftovers(prefix).iter().map(|p| size(p)).sum()
}

/// Every process id of `pids.json` (world and agents) once it exists.
fn child_pids(out: &Path) -> Vec<u64> {
    let Ok(text) = std::fs::read_to_string(out.join("pids.json")) else { return Vec::new() };
    let Ok(v) = serde_json::from_str::<serde_json::Value>(&text) else { return Vec::new() };
    let agents = v["agents"].as_object().map(|a| a.values().filter_map(|p| p.as_u64()).collect()).unwrap_or_else(Vec::new);
    v["world"].as_u64().into_iter().chain(agents).collect()
}

#[test]
fn a_run_that_passes_the_preflight_stays_within_its_predicted_memory() {
    bin_dir();
    let (out, prefix) = unique("i10mem");
    let out_s = out.to_string_lossy().into_owned();
    let args = ["--graph", SWARM, "--agents", "20", "--duration", "2", "--out", &out_s, "--prefix", &prefix];
    let mut child = coordinator(&args).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("spawn coordinator");
    let coordinator_pid = u64::from(child.id());
    let (mut peak, mut samples, mut pids) = (0u64, 0, Vec::new());
    let start = Instant::now();
    while child.try_wait().expect("try_wait").is_none() && start.elapsed() < Duration::from_secs(120) {
        if pids.is_empty() {
            pids = child_pids(&out);
        }
        let total: u64 = pss(coordinator_pid) + pids.iter().map(|&p| pss(p)).sum::<u64>() + shm_bytes(&prefix);
        peak = peak.max(total);
        samples += 1;
        std::thread::sleep(Duration::from_millis(10));
    }
    let output = wait_output(child, Duration::from_secs(10));
    let stderr = text(&output.stderr);
    assert_eq!(output.status.code(), Some(0), "stderr: {stderr}");
    assert!(stderr.contains("memory estimate") && stderr.contains("MemAvailable"), "the header names the estimate: {stderr}");
    assert!(!pids.is_empty() && samples > 3, "sampled the children ({samples} samples)");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary.json")).expect("json");
    let predicted = summary["preflight"]["memory_estimate_bytes"].as_f64().expect("preflight.memory_estimate_bytes");
    eprintln!("peak Σ Pss + /dev/shm {:.1} MB of the predicted {:.1} MB ({samples} samples)", peak as f64 / 1e6, predicted / 1e6);
    assert!(peak > 0 && (peak as f64) <= predicted, "peak Σ Pss + /dev/shm {peak} B above the prediction {predicted} B");
    let _ = std::fs::remove_dir_all(&out);
}
