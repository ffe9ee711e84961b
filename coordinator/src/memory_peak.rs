//! The run's peak memory, measured while it runs, from `/proc/<pid>/status` of the coordinator,
//! the world and every agent on this host: Σ `RssAnon` (each process's private memory) + the
//! largest `RssFile` (the executable and libraries, one set of pages shared by every process,
//! counted once) + the run's files in /dev/shm (the segments, counted once however many map
//! them). Written to `summary.json` → `memory`.
//!
//! Not Pss: `smaps_rollup` walks every mapping, and an agent maps the world's 8 GB (sparse)
//! tick segment at N = 1000, so one sample of 1000 agents took 0.8 s of a core. `status` takes
//! ~20 µs per process. The period grows with the number of agents: 50 ms, or 0.5 ms per agent
//! above 100 agents (a sample then costs ~4 % of one core); /dev/shm is listed every
//! `probe::SHM_EVERY` samples (it only grows during a run).

use std::path::PathBuf;
use std::time::Duration;

use crate::probe::{RunPids, Sampling};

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
    /// /dev/shm at its last listing (every `probe::SHM_EVERY` samples).
    last_shm: u64,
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
    Duration::from_millis(50.max(agents as u64 / 2))
}

fn sample(peak: &mut PeakMemory, pids: Option<&RunPids>, prefix: &str) {
    let (world, agents) = pids.map_or((None, &[][..]), |(w, a)| (Some(w.as_str()), a.as_slice()));
    let all = std::iter::once("self").chain(world).chain(agents.iter().map(|(_, p)| p.as_str())).filter_map(rss_bytes);
    let (anon, file) = all.fold((0, 0), |(a, f), (anon, file)| (a + anon, f.max(file)));
    let processes = anon + file;
    peak.samples += 1;
    if crate::probe::lists_shm(peak.samples) {
        peak.last_shm = crate::probe::shm_usage(prefix).0;
    }
    let shm = peak.last_shm;
    if processes + shm > peak.total {
        (peak.total, peak.processes, peak.shm) = (processes + shm, processes, shm);
    }
}

/// A thread sampling the run until [`Sampler::finish`].
pub struct Sampler(Sampling<PeakMemory>);

impl Sampler {
    /// Starts sampling the run whose `pids.json` is in `out_dir` (read once it exists);
    /// `children: false` (processes placed on other hosts, whose pids mean nothing here): the
    /// coordinator and /dev/shm only.
    pub fn start(out_dir: PathBuf, prefix: String, agents: usize, children: bool) -> Sampler {
        let first = PeakMemory { period_ms: period(agents).as_millis() as u64, ..PeakMemory::default() };
        Sampler(Sampling::start(out_dir, children, first, period, move |peak, pids| sample(peak, pids, &prefix)))
    }

    /// Stops the thread and returns the peak.
    pub fn finish(self) -> PeakMemory {
        self.0.finish().0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn own_rss_is_read_and_the_period_grows_with_the_agents() {
        assert!(rss_bytes("self").is_some_and(|(anon, file)| anon > 0 && file > 0));
        assert_eq!(period(5), Duration::from_millis(50));
        assert_eq!(period(1000), Duration::from_millis(500));
        let listed: Vec<u64> = (1..=40).filter(|&n| crate::probe::lists_shm(n)).collect();
        assert_eq!(listed, [1, 2, 3, 4, 5, 6, 7, 8, 16, 24, 32, 40]);
    }
}
