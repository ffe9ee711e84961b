//! Issue 15: the world and the agents run in the `SCHED_BATCH` class (a woken process does not
//! preempt a running agent mid-solve), the coordinator, which gates everyone, in the normal one.

#[path = "support.rs"]
mod support;

use std::time::Duration;

use support::*;

/// `SCHED_BATCH` on Linux (the test crate has no libc).
const SCHED_BATCH: u64 = 3;

/// The scheduling policy of `pid` (`/proc/PID/stat` field 41: 0 normal, 3 batch).
fn policy(pid: u64) -> u64 {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).expect("stat");
    let after_name = stat.rsplit_once(") ").expect("stat fields").1;
    after_name.split_whitespace().nth(41 - 3).and_then(|f| f.parse().ok()).expect("policy field")
}

#[test]
fn the_world_and_the_agents_run_as_batch_and_the_coordinator_does_not() {
    let (out, prefix) = unique("sched");
    let (child, pids) = start_ch6(&out, &prefix, "600");
    // The children set their class first thing in `main`, before they open a port.
    std::thread::sleep(Duration::from_millis(500));
    let world = pids["world"].as_u64().expect("world pid");
    let agents: Vec<u64> = pids["agents"].as_object().expect("agents").values().filter_map(|v| v.as_u64()).collect();
    let seen: Vec<(u64, u64)> = std::iter::once(world).chain(agents.iter().copied()).map(|p| (p, policy(p))).collect();
    let coordinator_policy = policy(u64::from(child.id()));
    assert!(kill("INT", &child.id().to_string()), "SIGINT to the coordinator");
    let output = wait_output(child, Duration::from_secs(60));
    assert_eq!(agents.len(), 5);
    assert!(seen.iter().all(|&(_, p)| p == SCHED_BATCH), "world and agents (pid, policy): {seen:?}");
    assert_eq!(coordinator_policy, 0, "the coordinator stays in the normal class");
    assert_eq!(output.status.code(), Some(130), "interrupted: {}", text(&output.stderr));
    assert!(leftovers(&prefix).is_empty(), "leftovers: {:?}", leftovers(&prefix));
}
