//! The run's peak memory, measured while it runs: the proportional set size (Pss, from
//! `/proc/<pid>/smaps_rollup`: shared pages such as the executable's are split among the
//! processes that map them, so the sum is what the machine holds) of the coordinator, the world
//! and every agent on this host, plus the run's files in /dev/shm. Written to `summary.json` →
//! `memory`.
//!
//! One sample reads a file per process (~50 µs each), so the period grows with the number of
//! agents: 250 ms, or 0.5 ms per agent above 500 agents (0.5 s at 1000; a sample then costs
//! about a tenth of one core).

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Duration;

use serde_json::{json, Value};

/// Pss of one process, bytes (None once it is gone).
pub fn pss_bytes(pid: &str) -> Option<u64> {
    let text = std::fs::read_to_string(format!("/proc/{pid}/smaps_rollup")).ok()?;
    let line = text.lines().find(|l| l.starts_with("Pss:"))?;
    Some(line.split_whitespace().nth(1)?.parse::<u64>().ok()? * 1024)
}

/// The largest total seen, with its parts at that sample.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PeakMemory {
    pub total: u64,
    pub processes: u64,
    pub shm: u64,
    pub samples: u64,
    pub period_ms: u64,
}

impl PeakMemory {
    /// `summary.json` → `memory`.
    pub fn to_json(&self) -> Value {
        json!({
            "peak_bytes": self.total,
            "peak_processes_pss_bytes": self.processes,
            "peak_shm_bytes": self.shm,
            "samples": self.samples,
            "period_ms": self.period_ms,
        })
    }
}

fn period(agents: usize) -> Duration {
    Duration::from_millis(250.max(agents as u64 / 2))
}

/// Every local pid of `pids.json` (world and agents).
fn read_pids(path: &Path) -> Option<Vec<String>> {
    let v: Value = serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()?;
    let mut pids: Vec<String> = v["world"].as_u64().map(|p| p.to_string()).into_iter().collect();
    pids.extend(v["agents"].as_object()?.values().filter_map(|p| p.as_u64()).map(|p| p.to_string()));
    Some(pids)
}

fn sample(peak: &mut PeakMemory, pids: &[String], prefix: &str) {
    let own = pss_bytes("self").unwrap_or(0);
    let processes = own + pids.iter().filter_map(|p| pss_bytes(p)).sum::<u64>();
    let shm = crate::probe::shm_usage(prefix).0;
    peak.samples += 1;
    if processes + shm > peak.total {
        (peak.total, peak.processes, peak.shm) = (processes + shm, processes, shm);
    }
}

/// A thread sampling the run until [`Sampler::finish`].
pub struct Sampler {
    stop: Arc<AtomicBool>,
    handle: JoinHandle<PeakMemory>,
}

impl Sampler {
    /// Starts sampling the run whose `pids.json` is in `out_dir` (read once it exists);
    /// `children: false` (processes placed on other hosts, whose pids mean nothing here): the
    /// coordinator and /dev/shm only.
    pub fn start(out_dir: PathBuf, prefix: String, agents: usize, children: bool) -> Sampler {
        let stop = Arc::new(AtomicBool::new(false));
        let flag = stop.clone();
        let every = period(agents);
        let handle = std::thread::spawn(move || {
            let mut peak = PeakMemory { period_ms: every.as_millis() as u64, ..PeakMemory::default() };
            let mut pids = None;
            while !flag.load(Ordering::Relaxed) {
                if pids.is_none() && children {
                    pids = read_pids(&out_dir.join("pids.json"));
                }
                sample(&mut peak, pids.as_deref().unwrap_or(&[]), &prefix);
                // Short naps, so `finish` does not wait a whole period.
                let t0 = std::time::Instant::now();
                while t0.elapsed() < every && !flag.load(Ordering::Relaxed) {
                    std::thread::sleep(Duration::from_millis(20));
                }
            }
            peak
        });
        Sampler { stop, handle }
    }

    /// Stops the thread and returns the peak.
    pub fn finish(self) -> PeakMemory {
        self.stop.store(true, Ordering::Relaxed);
        self.handle.join().unwrap_or_default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn own_pss_is_read_and_the_period_grows_with_the_agents() {
        assert!(pss_bytes("self").is_some_and(|b| b > 0));
        assert_eq!(period(5), Duration::from_millis(250));
        assert_eq!(period(1000), Duration::from_millis(500));
    }
}
