//! Issue 10: no content of a data segment can crash a process. A same-user process overwrites
//! every slice length it can find in the run's data segments (iceoryx2 reads a slice's length
//! from the sample header in shared memory) with a huge value; before the bounds checks
//! (`swarm_msgs::bounded`) the coordinator died of SIGSEGV on the first read past the chunk.
//! Out of reach of this test: iceoryx2's own management segments (`.dynamic`, `.connection`),
//! whose lock-free queues trust their contents; they, like every segment, are mode 0600.

#[path = "support.rs"]
mod support;

use std::os::unix::fs::FileExt;
use std::process::Stdio;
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
    let out_s = out.to_string_lossy().into_owned();
    let args = ["--agents", "5", "--graph", "configs/ch6.toml", "--duration", "200", "--quiet", "--out", &out_s, "--prefix", &prefix];
    let child = coordinator(&args).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("spawn");
    pids_json(&out, Duration::from_secs(30));
    std::thread::sleep(Duration::from_millis(300));
    let hits = scribble(&prefix, 1.0);
    assert!(hits > 10, "the scribbler found only {hits} slice lengths");
    assert!(kill("INT", &child.id().to_string()));
    let output = wait_output(child, Duration::from_secs(60));
    let stderr = text(&output.stderr);
    // Interrupted, or failed because rejected data stalled the lockstep: either way an exit code,
    // not a signal, and no child killed by one.
    assert!(matches!(output.status.code(), Some(0 | 1 | 3 | 130)), "coordinator: {:?}\n{stderr}", output.status);
    assert!(!stderr.contains("killed by signal") && !stderr.contains("panicked"), "{stderr}");
    assert!(out.join("summary.json").exists(), "a summary on every way out");
    assert!(leftovers(&prefix).is_empty(), "{:?}", leftovers(&prefix));
    eprintln!("{hits} slice lengths overwritten; coordinator exit {:?}", output.status.code());
}
