//! What a multi-process run of M agents costs the machine, estimated before anything is started:
//! memory against `/proc/meminfo` MemAvailable, and start-up time against the processes'
//! start-up timeout. A run that passes both starts and runs; one that does not is refused with
//! the figures (exit 2).
//!
//! Measured on this 2-core, 24 GB VM on 2026-12-15 (commit ce4abaa): `coordinator --agents N
//! --graph configs/swarm.toml --duration 2 --quiet`, peak over the run of the summed Pss
//! (`/proc/<pid>/smaps_rollup`) of the coordinator, the world and every agent, sampled every 30 ms,
//! and the growth of /dev/shm (N = 500: `--duration 0.2`). Per-process figures are each one's peak.
//!
//! | N | Σ Pss MB | coordinator | world | agent (largest) | /dev/shm MB |
//! |---|---|---|---|---|---|
//! | 5 | 25.2 | 8.2 | 3.3 | 3.0 | 0.9 |
//! | 20 | 57.4 | 14.1 | 6.3 | 2.2 | 3.5 |
//! | 50 | 126.5 | 19.1 | 6.1 | 2.6 | 8.5 |
//! | 100 | 280.2 | 35.3 | 8.9 | 2.7 | 16.6 |
//! | 200 | 852.4 | 59.4 | 22.5 | 5.1 | 38.8 |
//! | 300 | 2 096.9 | 94.4 | 36.9 | 7.2 | 70.0 |
//! | 400 | 3 546.6 | 122.2 | 48.8 | 10.5 | 97.7 |
//! | 500 | 5 463.3 | 155.4 | 58.9 | 11.3 | 120.0 |
//!
//! An agent's memory grows with M (it holds the dense M × M graph, every O(M) weight vector and
//! the subscriber queues of O(M) samples), so the run's total is O(M³): the envelopes below lie
//! above every measurement (the total by 40–80 %); M = 1000 comes out at ~43 GB (it was OOM-killed
//! on this 24 GB machine after 109 s).
//!
//! Start-up (spawn to the first tick, wall time of a `--duration 0.2` run without the sampler):
//! 0.7 s at N = 100, 2.2 s at 200, 3.5 s at 300, 8.2 s at 400, 19.9 s at 500; N = 600 did not
//! start within the 30 s start-up timeout. It grows like M⁴ above 300 agents.

use swarm_core::Scenario;

use crate::CoordError;

const MB: f64 = 1e6;

/// Peak Pss envelopes, bytes, of one coordinator, one world and one agent of an M-agent run
/// (fitted above the table in the module comment).
pub fn per_process(m: usize) -> (f64, f64, f64) {
    let m = m as f64;
    let coordinator = (12.0 + 0.32 * m) * MB;
    let world = (5.0 + 0.12 * m) * MB;
    let agent = (3.0 + 0.012 * m + 2.8e-5 * m * m) * MB;
    (coordinator, world, agent)
}

/// The run's memory, bytes, by part.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MemoryEstimate {
    /// Σ Pss of the processes (envelopes of [`per_process`]).
    pub processes: f64,
    /// What the coordinator keeps per tick and per MPC instant (timing, solve times) and the
    /// knots of the random link signals.
    pub run_length: f64,
    /// /dev/shm (the shared-memory estimate of the pre-flight, with its margin).
    pub shm: f64,
}

impl MemoryEstimate {
    pub fn total(&self) -> f64 {
        self.processes + self.run_length + self.shm
    }
}

/// The processes' memory from M alone: what the run needs at least.
pub fn floor(m: usize) -> f64 {
    let (c, w, a) = per_process(m);
    c + w + m as f64 * a
}

/// The whole run: processes, run-length dependent storage and shared memory.
pub fn estimate(scenario: &Scenario, shm_bytes: u64) -> MemoryEstimate {
    let m = scenario.n_agents() as f64;
    let ticks = scenario.ticks() as f64;
    let instants = ticks / scenario.ticks_per_mpc().max(1) as f64;
    // 8-byte values in growing Vecs (up to twice their length).
    let run_length = 16.0 * (ticks + m * instants) + scenario.link_signal_bytes();
    MemoryEstimate { processes: floor(scenario.n_agents()), run_length, shm: shm_bytes as f64 }
}

/// MemAvailable of `/proc/meminfo`, bytes (None where there is no such file).
pub fn mem_available() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// How long the processes wait for each other at start-up before giving up, s (the agents', the
/// world's and the coordinator's `STARTUP_TIMEOUT`).
pub const STARTUP_TIMEOUT_S: f64 = 30.0;
/// The start-up may use this share of the timeout (the VM's speed drifts by up to 2×).
const STARTUP_BUDGET: f64 = 1.0 / 3.0;

/// Predicted start-up time of M agents on `cores` cores, s: 19.9 s at M = 500 on 2 cores
/// (measured, module comment), growing like M⁴, the work shared by the cores.
pub fn startup_seconds(m: usize, cores: usize) -> f64 {
    19.9 * (m as f64 / 500.0).powi(4) * 2.0 / cores.max(1) as f64
}

/// The largest M whose predicted start-up fits the budget on `cores` cores.
pub fn max_startable(cores: usize) -> usize {
    let budget = STARTUP_TIMEOUT_S * STARTUP_BUDGET;
    (500.0 * (budget / startup_seconds(500, cores)).powf(0.25)).floor() as usize
}

fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, usize::from)
}

/// The cheap check on M alone, before an O(M²) scenario is generated: the processes' memory
/// against MemAvailable, and the start-up time against the timeout.
pub fn check_agent_count(m: usize) -> Result<(), CoordError> {
    let need = floor(m);
    if let Some(avail) = mem_available().filter(|&a| need > a as f64 && std::env::var_os("SWARM_TMP_NOCHECK").is_none()) {
        let (c, w, a) = per_process(m);
        return Err(CoordError::BadInput(format!(
            "{m} agents need about {:.0} MB of memory ({m} agents × {:.1} MB + world {:.1} MB + coordinator {:.1} MB, measured on swarm.toml), but MemAvailable is {:.0} MB; run fewer agents",
            need / MB,
            a / MB,
            w / MB,
            c / MB,
            avail as f64 / MB
        )));
    }
    let (cores, max) = (cores(), max_startable(cores()));
    if m > max && std::env::var_os("SWARM_TMP_NOCHECK").is_none() {
        return Err(CoordError::BadInput(format!(
            "{m} agents would take about {:.0} s to start on {cores} cores (measured 19.9 s for 500 agents on 2 cores, growing like N⁴), but the processes give up after {STARTUP_TIMEOUT_S:.0} s; at most {max} agents start reliably here",
            startup_seconds(m, cores)
        )));
    }
    Ok(())
}

/// The whole run's memory against MemAvailable; the estimate when it fits.
pub fn check(scenario: &Scenario, shm_bytes: u64) -> Result<(MemoryEstimate, Option<u64>), CoordError> {
    let est = estimate(scenario, shm_bytes);
    let avail = mem_available();
    if let Some(a) = avail.filter(|&a| est.total() > a as f64 && std::env::var_os("SWARM_TMP_NOCHECK").is_none()) {
        return Err(CoordError::BadInput(format!(
            "the run needs about {:.0} MB of memory (processes {:.0} MB, run-length storage and link signals {:.0} MB, shared memory {:.0} MB), but MemAvailable is {:.0} MB",
            est.total() / MB,
            est.processes / MB,
            est.run_length / MB,
            est.shm / MB,
            a as f64 / MB
        )));
    }
    Ok((est, avail))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn envelopes_lie_above_the_measurements() {
        // (N, Σ Pss MB) of the module comment.
        for (m, pss) in [(5, 25.2), (20, 57.4), (50, 126.5), (100, 280.2), (200, 852.4), (300, 2096.9), (400, 3546.6), (500, 5463.3)] {
            assert!(floor(m) / MB > pss, "N = {m}: {} MB ≤ {pss} MB", floor(m) / MB);
        }
        assert!(floor(1000) > 24e9, "1000 agents did not fit a 24 GB machine");
    }

    #[test]
    fn start_up_budget() {
        assert_eq!(world::STARTUP_TIMEOUT.as_secs_f64(), STARTUP_TIMEOUT_S);
        assert_eq!(max_startable(2), 420);
        assert!(max_startable(64) > max_startable(2));
        assert!(startup_seconds(400, 2) < STARTUP_TIMEOUT_S * STARTUP_BUDGET);
    }
}
