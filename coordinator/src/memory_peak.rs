//! The run's peak memory, measured while it runs, from `/proc/<pid>/status` of the coordinator,
//! the world and every agent on this host: Σ `RssAnon` (each process's private memory) + the
//! largest `RssFile` (the executable and libraries, one set of pages shared by every process,
//! counted once) + the run's files in /dev/shm (the segments, counted once however many map
//! them). Written to `summary.json` → `memory`.
//!
//! Not Pss: `smaps_rollup` walks every mapping, and an agent maps the world's 8 GB (sparse)
//! tick segment at N = 1000, so one sample of 1000 agents took 0.8 s of a core. `status` takes
//! ~20 µs per process. The period grows with the number of agents: 250 ms, or 0.5 ms per agent
//! above 500 agents.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Duration;

use serde_json::{json, Value};

/// `RssAnon` and `RssFile` of one process, bytes (None once it is gone).
pub fn rss_bytes(pid: &str) -> Option<(u64, u64)> {
    let text = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let field = |name: &str| -> Option<u64> {
        let line = text.lines().find(|l| l.starts_with(name))?;
        Some(line[name.len()..].split_whitespace().next()?.parse::<u64>().ok()? * 1024)
    };
    Some((field("RssAnon:")?, field("RssFile:")?))
}

/// The largest total seen, with its parts at that sample.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PeakMemory {
    pub total: u64,
    /// Σ RssAnon + the largest RssFile at that sample.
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
            "peak_processes_bytes": self.processes,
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
    let all = std::iter::once("self").chain(pids.iter().map(String::as_str)).filter_map(rss_bytes);
    let (anon, file) = all.fold((0, 0), |(a, f), (anon, file)| (a + anon, f.max(file)));
    let processes = anon + file;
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
    fn own_rss_is_read_and_the_period_grows_with_the_agents() {
        assert!(rss_bytes("self").is_some_and(|(anon, file)| anon > 0 && file > 0));
        assert_eq!(period(5), Duration::from_millis(250));
        assert_eq!(period(1000), Duration::from_millis(500));
    }
}
