//! Resource limits a run at scale runs into, checked (and raised where the OS lets us) before any
//! process starts, and the graph facts of the run header.
//!
//! What grows with the number of agents M (measured, see docs/scaling/README.md):
//! * file descriptors: the world and the coordinator hold ~5 per agent (shared-memory segments,
//!   connections, event sockets); children inherit the coordinator's limits, so the soft
//!   `RLIMIT_NOFILE` is raised to the hard limit here, once, before spawning;
//! * processes: M + 1 children (`RLIMIT_NPROC`, raised soft → hard as well);
//! * shared memory in /dev/shm: one data segment per publisher, sized for every subscriber
//!   (the `world/tick` one is O(M²): 16.8 GB at M = 1000), of which only the samples in flight
//!   are ever touched, plus a queue per connection: O(M) in use ([`shm_estimate`]);
//! * iceoryx2 service limits (max_nodes/subscribers/listeners) are sized per run by
//!   `swarm_transport::Topology` from the graph, so they never cap M.

use std::path::Path;

use serde_json::{json, Value};
use swarm_core::graph::Graph;
use swarm_core::Scenario;
use swarm_msgs::{Estimate, Measurement, MAX_H, MAX_U, MAX_X};
use swarm_transport::lookahead_for;

use crate::memory::MemoryEstimate;
use crate::CoordError;

/// File descriptors one process of the run needs at most (world/coordinator), per agent and fixed.
const FDS_PER_AGENT: u64 = 6;
const FDS_FIXED: u64 = 64;
/// Safety factor on the shared-memory estimate.
const SHM_MARGIN: u64 = 2;

/// What the pre-flight found.
#[derive(Debug, Clone, PartialEq)]
pub struct Preflight {
    pub nofile: (u64, u64),
    pub nofile_needed: u64,
    pub shm_estimate: u64,
    pub shm_free: Option<u64>,
    /// The run's memory (processes, run-length storage, shared memory).
    pub memory: MemoryEstimate,
    /// MemAvailable when the pre-flight ran, bytes.
    pub mem_available: Option<u64>,
}

impl Preflight {
    /// The figures for `summary.json` → `preflight`.
    pub fn to_json(&self) -> Value {
        json!({
            "memory_estimate_bytes": self.memory.total().round(),
            "memory_processes_bytes": self.memory.processes.round(),
            "memory_run_length_bytes": self.memory.run_length.round(),
            "shm_estimate_bytes": self.shm_estimate,
            "mem_available_bytes": self.mem_available,
            "shm_free_bytes": self.shm_free,
            "open_files": self.nofile.0,
            "open_files_needed": self.nofile_needed,
        })
    }
}

/// Soft and hard limit of `resource`, after raising the soft one to the hard one.
#[allow(unsafe_code)]
fn raise(resource: libc::__rlimit_resource_t) -> (u64, u64) {
    let mut lim = libc::rlimit { rlim_cur: 0, rlim_max: 0 };
    // SAFETY: getrlimit/setrlimit only read/write the struct we pass by valid pointer.
    unsafe {
        if libc::getrlimit(resource, &mut lim) != 0 {
            return (0, 0);
        }
        if lim.rlim_cur < lim.rlim_max {
            let raised = libc::rlimit { rlim_cur: lim.rlim_max, rlim_max: lim.rlim_max };
            if libc::setrlimit(resource, &raised) == 0 {
                lim = raised;
            }
        }
    }
    (lim.rlim_cur, lim.rlim_max)
}

/// Free bytes of the file system at `path`.
#[allow(unsafe_code)]
fn free_bytes(path: &str) -> Option<u64> {
    let c = std::ffi::CString::new(path).ok()?;
    // SAFETY: statvfs writes into a zeroed struct we own; the path is a valid C string.
    unsafe {
        let mut s: libc::statvfs = std::mem::zeroed();
        (libc::statvfs(c.as_ptr(), &mut s) == 0).then(|| s.f_bavail * s.f_frsize)
    }
}

/// Shared memory the run's services touch, bytes: one data segment per publisher, of which only
/// the samples in flight are ever written (a writer is at most `lookahead + 4` messages ahead of
/// its slowest reader, and freed samples are reused first, so the pages of the rest of the
/// segment, sized subscribers × (buffer + borrowed) samples, stay unallocated), plus one queue
/// per connection (publisher → subscriber). Measured /dev/shm peaks, 2026-12-17 (`swarm.toml`,
/// lookahead of three MPC periods, `docs/scaling/floor-swarm`): 1.05 MB at N = 5, 3.8 MB at 20,
/// 26 MB at 100, 583 MB at 1000, each below this estimate; the segments' full size was 16.8 GB
/// at N = 1000 with a one-period lookahead.
pub fn shm_estimate(scenario: &Scenario) -> u64 {
    let m = scenario.n_agents() as u64;
    let all_edges = Graph::from_spec(&scenario.graph).edges();
    let edges = all_edges.len() as u64;
    let in_flight = (lookahead_for(scenario.ticks_per_mpc()) as u64 + 4) + 2;
    let sample = |payload: u64| 48 + payload;
    let segments = in_flight
        * (sample(152 + std::mem::size_of::<Measurement>() as u64 * m)
            + sample(16 + 8 * edges)
            + 2 * sample(16 + 4 * m)
            + m * (sample(std::mem::size_of::<Estimate>() as u64) + sample(24 + 8 * (MAX_H * (MAX_X + MAX_U)) as u64) + 2 * sample(96)));
    // Connections: world/tick, links/weights, links/roster, world/verdict to every agent and the
    // coordinator; each agent's estimate and plan to its out-neighbours and the coordinator (Σ of
    // the out-degrees is the number of follower edges), its command (2) and health (1).
    let follower_edges = all_edges.iter().filter(|e| !e.is_pinning()).count() as u64;
    let connections = 4 * (m + 1) + 2 * (follower_edges + m) + 3 * m;
    // Each queue and its management data with the event sockets' files: ~32 KB per connection
    // measured at N = 1000 (356 MB / ~11 000 connections), taken at 80 KB.
    const PER_CONNECTION: u64 = 80 * 1024;
    2 * (segments + connections * PER_CONNECTION)
}

/// Raises the soft limits and checks what the run needs; an error names the limit and the fix.
pub fn preflight(scenario: &Scenario) -> Result<Preflight, CoordError> {
    let m = scenario.n_agents() as u64;
    let nofile = raise(libc::RLIMIT_NOFILE);
    let nofile_needed = FDS_FIXED + FDS_PER_AGENT * m;
    if nofile.0 > 0 && nofile.0 < nofile_needed {
        return Err(CoordError::BadInput(format!(
            "{m} agents need about {nofile_needed} open files in the world and the coordinator, but RLIMIT_NOFILE is {} (hard {}); raise it (ulimit -Hn / limits.conf) or run fewer agents",
            nofile.0, nofile.1
        )));
    }
    let nproc = raise(libc::RLIMIT_NPROC);
    if nproc.0 > 0 && nproc.0 < m + 8 {
        return Err(CoordError::BadInput(format!(
            "{m} agents need {} processes, but RLIMIT_NPROC is {} (hard {})",
            m + 2,
            nproc.0,
            nproc.1
        )));
    }
    let shm_estimate = shm_estimate(scenario);
    let shm_free = free_bytes(swarm_msgs::runtime::SHM_DIR);
    if let Some(free) = shm_free.filter(|&f| f < shm_estimate * SHM_MARGIN) {
        return Err(CoordError::BadInput(format!(
            "{m} agents need up to {:.1} MB of shared memory, but {} has {:.1} MB free (containers: --shm-size)",
            shm_estimate as f64 / 1e6,
            swarm_msgs::runtime::SHM_DIR,
            free as f64 / 1e6
        )));
    }
    let (memory, mem_available) = crate::memory::check(scenario, shm_estimate)?;
    Ok(Preflight { nofile, nofile_needed, shm_estimate, shm_free, memory, mem_available })
}

/// Bytes the output files of a run take, estimated from the row sizes of a ch6 run (2026-12-15:
/// timeseries.csv 283 B per agent per tick, links.csv 38 B per edge per tick, mpc.csv 50 B per
/// agent per MPC instant) with margin, plus the two resolved scenario files (O(M): a generated
/// graph is its edge list).
pub fn output_bytes(scenario: &Scenario) -> f64 {
    let m = scenario.n_agents() as f64;
    let edges = Graph::from_spec(&scenario.graph).edges().len() as f64;
    let ticks = scenario.ticks() as f64 + 1.0;
    let instants = ticks / scenario.ticks_per_mpc().max(1) as f64;
    ticks * (400.0 * m + 64.0 * edges) + 80.0 * m * instants + 2.0 * (400.0 * (m + edges) + 65_536.0)
}

/// Whether the file system that will hold `out_dir` has room for the outputs.
pub fn check_disk(scenario: &Scenario, out_dir: &Path) -> Result<(), CoordError> {
    let need = output_bytes(scenario);
    let mut probe = out_dir;
    while !probe.exists() {
        probe = match probe.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        if probe == Path::new(".") {
            break;
        }
    }
    let Some(free) = probe.to_str().and_then(free_bytes) else { return Ok(()) };
    if need > free as f64 {
        return Err(CoordError::BadInput(format!(
            "--out {}: the outputs need about {:.0} MB ({} ticks × {} agents), but {} has {:.0} MB free",
            out_dir.display(),
            need / 1e6,
            scenario.ticks() + 1,
            scenario.n_agents(),
            probe.display(),
            free as f64 / 1e6
        )));
    }
    Ok(())
}

/// Graph facts for the run header and `summary.json`: size and the spectrum of L + B
/// (Lemma 2.5: the observer needs every eigenvalue in the open right half-plane).
pub fn graph_report(scenario: &Scenario) -> Value {
    let graph = Graph::from_spec(&scenario.graph);
    let Some(spectrum) = graph.spectrum() else {
        return json!({ "agents": scenario.n_agents(), "edges": graph.edges().len(), "generated": scenario.generate.is_some(), "spectrum_L_plus_B": "not converged" });
    };
    let min_re = spectrum.iter().map(|e| e.0).fold(f64::INFINITY, f64::min);
    let max_re = spectrum.iter().map(|e| e.0).fold(f64::NEG_INFINITY, f64::max);
    let max_im = spectrum.iter().map(|e| e.1.abs()).fold(0.0, f64::max);
    json!({
        "agents": scenario.n_agents(),
        "edges": graph.edges().len(),
        "generated": scenario.generate.is_some(),
        "spectrum_L_plus_B": { "min_re": min_re, "max_re": max_re, "max_abs_im": max_im },
    })
}

/// One header line: "100 agents, 100 edges (generated); spectrum of L + B: min Re 1.000 ...".
pub fn header(scenario: &Scenario, pre: Option<&Preflight>) -> String {
    let g = graph_report(scenario);
    let s = &g["spectrum_L_plus_B"];
    let mut line = format!(
        "{} agents, {} edges{}; spectrum of L + B: min Re λ = {:.4}, max Re λ = {:.4}",
        g["agents"],
        g["edges"],
        if scenario.generate.is_some() { " (generated)" } else { "" },
        s["min_re"].as_f64().unwrap_or(f64::NAN),
        s["max_re"].as_f64().unwrap_or(f64::NAN)
    );
    if let Some(p) = pre {
        line.push_str(&format!(
            "; open files {} (need ~{}), shm estimate {:.1} MB; memory estimate {:.1} MB (MemAvailable {:.0} MB)",
            p.nofile.0,
            p.nofile_needed,
            p.shm_estimate as f64 / 1e6,
            p.memory.total() / 1e6,
            p.mem_available.map_or(f64::NAN, |a| a as f64 / 1e6)
        ));
    }
    line
}
