//! What the bench measures from outside a run: peak memory of every process (VmHWM from
//! `/proc/<pid>/status`) and the run's shared memory in /dev/shm, sampled by a watcher thread while
//! the run is in progress (the coordinator writes `pids.json` right after spawning).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Duration;

/// How often the watcher samples: every 20 ms, or 0.5 ms per agent (a sample reads a file per
/// process: at 1000 agents every 20 ms it took most of a core from the run it measures).
fn period(agents: usize) -> Duration {
    Duration::from_micros(20_000.max(500 * agents as u64))
}

/// Peaks seen over one run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Peaks {
    /// VmHWM of the world, kB.
    pub world_kb: u64,
    /// VmHWM of each agent (by id), kB.
    pub agents_kb: BTreeMap<u64, u64>,
    /// Bytes the run's files in /dev/shm occupy (allocated blocks), at the largest sample.
    pub shm_bytes: u64,
    /// Number of those files at that sample.
    pub shm_files: u64,
    /// Largest number of open file descriptors of one child (the world, normally).
    pub max_fds: u64,
    /// CPU the watcher thread itself used, s (the bench takes it out of the run's CPU).
    pub watcher_cpu_s: f64,
    /// Samples taken.
    pub samples: u64,
}

/// /dev/shm is listed at every this many samples only: a listing stats every file of the run
/// (21 000 at N = 1000, a quarter of the coordinator's CPU when done every sample), and the run's
/// shared memory only grows until its end (segments are made at start-up, their pages touched
/// as they are first used), so a late look loses little of the peak. The first `SHM_EVERY`
/// samples all list it (a short run has few).
pub const SHM_EVERY: u64 = 8;

/// Whether sample number `n` (from 1) lists /dev/shm.
pub fn lists_shm(n: u64) -> bool {
    n <= SHM_EVERY || n.is_multiple_of(SHM_EVERY)
}

/// A `kB` field of `/proc/<pid>/status` (`VmHWM`, `VmRSS`).
pub fn status_kb(pid: &str, field: &str) -> Option<u64> {
    let text = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let line = text.lines().find(|l| l.starts_with(field) && l[field.len()..].starts_with(':'))?;
    line[field.len() + 1..].split_whitespace().next()?.parse().ok()
}

/// Resets this process's VmHWM to its current RSS (Linux ≥ 4.0); false if not supported.
pub fn reset_own_peak() -> bool {
    std::fs::write("/proc/self/clear_refs", "5").is_ok()
}

/// Allocated bytes and count of the files in /dev/shm whose name contains `prefix`.
pub fn shm_usage(prefix: &str) -> (u64, u64) {
    use std::os::unix::fs::MetadataExt;
    let Ok(entries) = std::fs::read_dir(swarm_msgs::runtime::SHM_DIR) else { return (0, 0) };
    let (mut bytes, mut files) = (0, 0);
    for e in entries.flatten() {
        if e.file_name().to_string_lossy().contains(prefix) {
            if let Ok(md) = e.metadata() {
                bytes += md.blocks() * 512;
                files += 1;
            }
        }
    }
    (bytes, files)
}

fn fd_count(pid: &str) -> u64 {
    std::fs::read_dir(format!("/proc/{pid}/fd")).map(|d| d.count() as u64).unwrap_or(0)
}

/// The world's and the agents' pids from `pids.json`, once it exists.
fn read_pids(path: &Path) -> Option<RunPids> {
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()?;
    let world = v["world"].as_u64()?.to_string();
    let agents = v["agents"].as_object()?.iter().filter_map(|(id, pid)| Some((id.parse().ok()?, pid.as_u64()?.to_string()))).collect();
    Some((world, agents))
}

fn sample(peaks: &mut Peaks, pids: &RunPids, prefix: &str) {
    let (world, agents) = pids;
    if let Some(kb) = status_kb(world, "VmHWM") {
        peaks.world_kb = peaks.world_kb.max(kb);
        peaks.max_fds = peaks.max_fds.max(fd_count(world));
    }
    for (id, pid) in agents {
        if let Some(kb) = status_kb(pid, "VmHWM") {
            let e = peaks.agents_kb.entry(*id).or_default();
            *e = (*e).max(kb);
        }
    }
    peaks.samples += 1;
    if !lists_shm(peaks.samples) {
        return;
    }
    let (bytes, files) = shm_usage(prefix);
    if bytes > peaks.shm_bytes {
        peaks.shm_bytes = bytes;
        peaks.shm_files = files;
    }
}

/// The world's pid and every agent's (id, pid), from `pids.json`.
pub type RunPids = (String, Vec<(u64, String)>);

/// A thread that samples a run until [`Sampling::finish`]: `sample` gets the state and the run's
/// pids (`None` until `pids.json` exists, or when `children` is false), then the thread naps
/// `period(number of agents)`, parked: `finish` unparks it, so the end of a run waits for no nap
/// (a nap in 20 ms sleeps added 10 ms to every run's exit on average).
pub struct Sampling<T> {
    stop: Arc<AtomicBool>,
    handle: JoinHandle<(T, f64)>,
}

impl<T: Send + Default + 'static> Sampling<T> {
    pub fn start(
        out_dir: PathBuf,
        children: bool,
        mut state: T,
        period: fn(usize) -> Duration,
        mut sample: impl FnMut(&mut T, Option<&RunPids>) + Send + 'static,
    ) -> Sampling<T> {
        let stop = Arc::new(AtomicBool::new(false));
        let flag = stop.clone();
        let handle = std::thread::spawn(move || {
            let mut pids = None;
            while !flag.load(Ordering::Acquire) {
                if pids.is_none() && children {
                    pids = read_pids(&out_dir.join("pids.json"));
                }
                sample(&mut state, pids.as_ref());
                let (nap, t0) = (period(pids.as_ref().map_or(0, |p: &RunPids| p.1.len())), std::time::Instant::now());
                // Spurious wake-ups only shorten a nap: look again.
                while !flag.load(Ordering::Acquire) && t0.elapsed() < nap {
                    std::thread::park_timeout(nap.saturating_sub(t0.elapsed()));
                }
            }
            (state, crate::bench_cpu::cpu_s(libc::RUSAGE_THREAD))
        });
        Sampling { stop, handle }
    }

    /// Stops the thread; the state and the CPU the thread used, s.
    pub fn finish(self) -> (T, f64) {
        self.stop.store(true, Ordering::Release);
        self.handle.thread().unpark();
        self.handle.join().unwrap_or_default()
    }
}

/// The bench's watcher: per-process peaks of one multi-process run until [`Watcher::finish`].
pub struct Watcher(Sampling<Peaks>);

impl Watcher {
    /// Starts watching the run writing `out_dir/pids.json` with iceoryx2 prefix `prefix`.
    pub fn start(out_dir: PathBuf, prefix: String) -> Watcher {
        Watcher(Sampling::start(out_dir, true, Peaks::default(), period, move |peaks, pids| {
            if let Some(p) = pids {
                sample(peaks, p, &prefix);
            }
        }))
    }

    /// Stops the thread and returns the peaks.
    pub fn finish(self) -> Peaks {
        let (mut peaks, cpu) = self.0.finish();
        peaks.watcher_cpu_s = cpu;
        peaks
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_own_status() {
        let me = std::process::id().to_string();
        assert!(status_kb(&me, "VmHWM").is_some_and(|kb| kb > 0));
        assert!(status_kb(&me, "NoSuchField").is_none());
    }
}
