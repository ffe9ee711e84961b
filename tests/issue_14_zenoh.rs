//! Issue 14: the Zenoh transport gives the shared-memory bytes. `--transport zenoh` puts a
//! Zenoh router in the coordinator and makes every child its client over loopback TCP; the
//! lockstep is the same, so `timeseries.csv`, `links.csv` and the exit code must be the same
//! as over iceoryx2, for the faults of the plan (corruption, a crash) as for the plain runs.
//! These tests need the `zenoh` feature (`cargo test --release --features zenoh --test
//! issue_14_zenoh`, which `.ci/run` runs); without it, only the refusal is tested.

#[path = "support.rs"]
mod support;

use std::time::Duration;

use support::*;

/// timeseries.csv, links.csv and the exit code of one run over `transport`.
#[cfg(feature = "zenoh")]
fn outputs(graph: &str, agents: &str, transport: &str, extra: &[&str]) -> Vec<u8> {
    let (out, prefix) = unique("zen");
    let out_s = out.to_string_lossy().into_owned();
    let mut args = vec![
        "--agents",
        agents,
        "--graph",
        graph,
        "--seed",
        "3",
        "--quiet",
        "--out",
        &out_s,
        "--prefix",
        &prefix,
        "--transport",
        transport,
    ];
    args.extend_from_slice(extra);
    let output = run(coordinator(&args), Duration::from_secs(300));
    let code = output.status.code();
    assert!(matches!(code, Some(0 | 3)), "coordinator {args:?} failed: {:?}\n{}", output.status, text(&output.stderr));
    assert!(leftovers(&prefix).is_empty(), "leftovers: {:?}", leftovers(&prefix));
    let read = |f: &str| std::fs::read(out.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
    let bytes = [read("timeseries.csv"), read("links.csv"), format!("exit {code:?}\n").into_bytes()].concat();
    let _ = std::fs::remove_dir_all(&out);
    bytes
}

#[cfg(feature = "zenoh")]
fn same_bytes(graph: &str, agents: &str, extra: &[&str]) {
    let shm = outputs(graph, agents, "shm", extra);
    let zenoh = outputs(graph, agents, "zenoh", extra);
    assert!(shm.len() > 1000, "{graph}: too little output to compare");
    assert!(shm == zenoh, "{graph}: Zenoh and shared memory differ ({} against {} bytes)", zenoh.len(), shm.len());
}

#[cfg(feature = "zenoh")]
#[test]
fn ch6_over_zenoh_gives_the_shared_memory_bytes() {
    same_bytes("configs/ch6.toml", "5", &[]);
}

#[cfg(feature = "zenoh")]
#[test]
fn the_n20_swarm_over_zenoh_gives_the_shared_memory_bytes() {
    same_bytes("configs/swarm.toml", "20", &[]);
}

#[cfg(feature = "zenoh")]
#[test]
fn corruption_and_a_crash_over_zenoh_give_the_shared_memory_bytes() {
    same_bytes("configs/faults/corrupt10.toml", "5", &[]);
    same_bytes("configs/faults/crash3.toml", "5", &[]);
}

#[cfg(not(feature = "zenoh"))]
#[test]
fn without_the_feature_zenoh_is_refused_by_name_before_anything_starts() {
    let (out, prefix) = unique("nozen");
    let out_s = out.to_string_lossy().into_owned();
    let args = ["--agents", "5", "--graph", "configs/ch6.toml", "--quiet", "--out", &out_s, "--prefix", &prefix, "--transport", "zenoh"];
    let output = run(coordinator(&args), Duration::from_secs(60));
    let err = text(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "bad input: {err}");
    assert!(err.contains("--transport zenoh") && err.contains("--features zenoh"), "the refusal names the flag and the fix: {err}");
    assert!(!out.exists(), "nothing was written");
    assert!(leftovers(&prefix).is_empty());
}
