//! A crashed agent is noticed within about a second: the coordinator stops everyone, names the
//! agent, exits non-zero and leaves nothing in shared memory.

#[path = "support.rs"]
mod support;

use std::time::{Duration, Instant};

use support::*;

#[test]
fn killed_agent_is_named_and_everything_stops() {
    let (out, prefix) = unique("kill");
    let (child, pids) = start_ch6(&out, &prefix, "600"); // ends only by a failure
    std::thread::sleep(Duration::from_millis(500));
    let victim = pids["agents"]["3"].as_u64().expect("pid of agent 3");
    let status = std::process::Command::new("kill").args(["-9", &victim.to_string()]).status().expect("kill");
    assert!(status.success());
    let killed_at = Instant::now();
    let output = wait_output(child, Duration::from_secs(60));
    let took = killed_at.elapsed();
    let stderr = text(&output.stderr);
    assert!(!output.status.success(), "coordinator must fail: {stderr}");
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(took < Duration::from_secs(5), "noticed only after {took:?}");
    assert!(stderr.contains("agent 3"), "stderr does not name agent 3: {stderr}");
    let mut others: Vec<u64> = pids["agents"].as_object().expect("agents").values().filter_map(|v| v.as_u64()).collect();
    others.extend(pids["world"].as_u64());
    assert!(others.iter().all(|&p| !alive(p)), "a child survived");
    assert!(leftovers(&prefix).is_empty(), "leftovers: {:?}", leftovers(&prefix));
}

#[test]
fn stopped_agent_is_named_as_the_one_that_did_not_serve_its_tick() {
    let (out, prefix) = unique("hang");
    let (child, pids) = start_ch6(&out, &prefix, "600");
    std::thread::sleep(Duration::from_millis(500));
    let victim = pids["agents"]["2"].as_u64().expect("pid of agent 2");
    let status = std::process::Command::new("kill").args(["-STOP", &victim.to_string()]).status().expect("kill");
    assert!(status.success());
    let stopped_at = Instant::now();
    let output = wait_output(child, Duration::from_secs(60));
    let took = stopped_at.elapsed();
    let stderr = text(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    // tick_deadline (1 s) + stop grace (1 s) + supervision; generous for loaded machines.
    assert!(took < Duration::from_secs(10), "noticed only after {took:?}");
    assert!(stderr.contains("agent 2"), "stderr does not name agent 2: {stderr}");
    assert!(!alive(victim), "the stopped agent survived");
    assert!(leftovers(&prefix).is_empty(), "leftovers: {:?}", leftovers(&prefix));
}
