//! Issue 10: what a same-user process writes into a run's data segments cannot crash the
//! coordinator, and the run says what happened. The scribbler overwrites every aligned word that
//! looks like a slice length (iceoryx2 reads a slice's length from the sample header in shared
//! memory) with a huge value; before the bounds checks (`swarm_msgs::bounded`) the coordinator
//! died of SIGSEGV on the first read past the chunk (2 of 2 runs).
//!
//! Not guaranteed, and so not asserted: that every child survives. The same words also hit
//! iceoryx2's own bookkeeping (its allocator's chunk counters live in the data segments, its
//! queues in `.connection`, its service state in `.dynamic`), which iceoryx2 trusts; an agent
//! can then panic inside iceoryx2 ("allocated chunk is already in use"), and the coordinator
//! reports it as that agent's failure. Every segment is mode 0600: only the same user can write.

#[path = "support.rs"]
mod support;

use std::os::unix::fs::FileExt;
use std::time::{Duration, Instant};

use support::*;

/// Overwrites, for `secs`, every aligned u64 of the prefix's data segments that equals one of
/// the run's slice lengths (5 agents; 7 edges + 5 roster entries) with 2^36. Returns the hits.
fn scribble(prefix: &str, secs: f64) -> usize {
    let start = Instant::now();
    let mut hits = 0;
    while start.elapsed().as_secs_f64() < secs {
        for e in std::fs::read_dir("/dev/shm").expect("shm").flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if !name.starts_with(prefix) || !name.ends_with(".data") {
                continue;
            }
            let Ok(file) = std::fs::OpenOptions::new().read(true).write(true).open(e.path()) else { continue };
            let Ok(bytes) = std::fs::read(e.path()) else { continue };
            for (k, word) in bytes.chunks_exact(8).enumerate() {
                let v = u64::from_le_bytes(word.try_into().expect("8 bytes"));
                if [5, 7, 12].contains(&v) && file.write_at(&(1u64 << 36).to_le_bytes(), 8 * k as u64).is_ok() {
                    hits += 1;
                }
            }
        }
    }
    hits
}

#[test]
fn huge_slice_lengths_in_the_data_segments_crash_no_process() {
    let (out, prefix) = unique("scrib");
    let (child, _) = start_ch6(&out, &prefix, "200");
    std::thread::sleep(Duration::from_millis(300));
    let hits = scribble(&prefix, 1.0);
    assert!(hits > 10, "the scribbler found only {hits} slice lengths");
    assert!(kill("INT", &child.id().to_string()));
    let output = wait_output(child, Duration::from_secs(60));
    let stderr = text(&output.stderr);
    // Interrupted, or failed because rejected data stalled the lockstep or a child died: either
    // way the coordinator ends with an exit code, not a signal, and says why.
    assert!(matches!(output.status.code(), Some(0 | 1 | 3 | 130)), "coordinator: {:?}\n{stderr}", output.status);
    let completed = matches!(output.status.code(), Some(0 | 3));
    assert!(completed || stderr.lines().any(|l| l.starts_with("coordinator: ")), "no verdict: {stderr}");
    assert!(out.join("summary.json").exists(), "a summary on every way out");
    assert!(leftovers(&prefix).is_empty(), "{:?}", leftovers(&prefix));
    eprintln!("{hits} slice lengths overwritten; coordinator exit {:?}", output.status.code());
}
