//! What a multi-process run of M agents costs the machine, estimated before anything is started:
//! memory against `/proc/meminfo` MemAvailable, and start-up time against the processes'
//! start-up timeout. A run that passes both starts and runs; one that does not is refused with
//! the figures (exit 2).
//!
//! Measured on this 2-core, 24 GB VM on 2026-12-17: `coordinator --agents N --graph
//! configs/swarm.toml --duration 3 --quiet`, the peak over the run of the summed Pss
//! (`/proc/<pid>/smaps_rollup`) of the coordinator, the world and every agent, and of the run's
//! /dev/shm files, sampled every 250–500 ms by the first version of [`crate::memory_peak`] (which
//! now reads the cheaper `status`: 3.8 GB at N = 1000 in the 40 s sweep), and the spread of one
//! sample taken by hand at N = 1000 (40 s run).
//!
//! | N | Σ Pss MB | /dev/shm MB | coordinator | world | agent (mean / largest) |
//! |---|---|---|---|---|---|
//! | 5 | 14.3 | 0.1 | | | |
//! | 100 | 248.5 | 15.0 | | | |
//! | 500 | 1 506.5 | 126.9 | | | |
//! | 1000 | 3 588.9 | 346.2 | 288.5 | 84.8 | 3.1 / 8.3 |
//!
//! An agent's memory hardly grows with M now: the graph is an edge list (a dense M × M matrix
//! and its JSON were 16 MB per agent at M = 1000, 43 GB in all, and the run was OOM-killed), and
//! no agent state is O(M). The envelopes below lie above every measurement.
//!
//! Start-up (spawn to the world's first tick): 0.05 s at N = 5, 0.63 s at 100, 2.85 s at 500,
//! 7.65 s at 1000 (it grew like M⁴ before the children were spawned without a fork of the
//! coordinator and the start-up polls backed off: 19.9 s at 500, 1000 did not start).

use swarm_core::Scenario;

use crate::CoordError;

const MB: f64 = 1e6;

/// Peak Pss envelopes, bytes, of one coordinator, one world and one (mean) agent of an M-agent run
/// (fitted above the table in the module comment).
pub fn per_process(m: usize) -> (f64, f64, f64) {
    let m = m as f64;
    let coordinator = (12.0 + 0.32 * m) * MB;
    let world = (5.0 + 0.12 * m) * MB;
    let agent = (3.0 + 0.002 * m) * MB;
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
const STARTUP_BUDGET: f64 = 1.0 / 2.0;
/// Start-up grows like M^1.5 (measured 2.85 s at 500, 7.65 s at 1000).
const STARTUP_EXPONENT: f64 = 1.5;

/// Predicted start-up time of M agents on `cores` cores, s: an envelope of 8.5 s at M = 1000 on
/// 2 cores (measured 7.65 s, module comment), the work shared by the cores.
pub fn startup_seconds(m: usize, cores: usize) -> f64 {
    8.5 * (m as f64 / 1000.0).powf(STARTUP_EXPONENT) * 2.0 / cores.max(1) as f64
}

/// The largest M whose predicted start-up fits the budget on `cores` cores.
pub fn max_startable(cores: usize) -> usize {
    let budget = STARTUP_TIMEOUT_S * STARTUP_BUDGET;
    (1000.0 * (budget / startup_seconds(1000, cores)).powf(1.0 / STARTUP_EXPONENT)).floor() as usize
}

fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, usize::from)
}

/// The cheap check on M alone, before an O(M²) scenario is generated: the processes' memory
/// against MemAvailable, and the start-up time against the timeout.
pub fn check_agent_count(m: usize) -> Result<(), CoordError> {
    let need = floor(m);
    if let Some(avail) = mem_available().filter(|&a| need > a as f64) {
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
    if m > max {
        return Err(CoordError::BadInput(format!(
            "{m} agents would take about {:.0} s to start on {cores} cores (measured 7.65 s for 1000 agents on 2 cores, growing like N^1.5), but the processes give up after {STARTUP_TIMEOUT_S:.0} s; at most {max} agents start reliably here",
            startup_seconds(m, cores)
        )));
    }
    Ok(())
}

/// The whole run's memory against MemAvailable; the estimate when it fits.
pub fn check(scenario: &Scenario, shm_bytes: u64) -> Result<(MemoryEstimate, Option<u64>), CoordError> {
    let est = estimate(scenario, shm_bytes);
    let avail = mem_available();
    if let Some(a) = avail.filter(|&a| est.total() > a as f64) {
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
        for (m, pss) in [(5, 14.3), (100, 248.5), (500, 1506.5), (1000, 3588.9)] {
            assert!(floor(m) / MB > pss, "N = {m}: {} MB ≤ {pss} MB", floor(m) / MB);
        }
        assert!(floor(1000) < 8e9, "1000 agents fit the issue's 8 GB");
        let (_, _, agent) = per_process(1000);
        assert!(agent / MB > 3.1, "the mean agent measured at N = 1000");
    }

    #[test]
    fn start_up_budget() {
        assert_eq!(world::STARTUP_TIMEOUT.as_secs_f64(), STARTUP_TIMEOUT_S);
        assert_eq!(max_startable(2), 1460);
        assert!(max_startable(64) > max_startable(2));
        assert!(startup_seconds(1000, 2) > 7.65 && startup_seconds(500, 2) > 2.85);
    }
}
