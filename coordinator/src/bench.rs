//! `coordinator bench`: the multi-process run against the in-process baseline, for each agent
//! count, in one invocation, repeated; medians go to `bench.json`, `bench.csv`, `bench.svg`.
//!
//! Repeats are interleaved (repeat 1 of every N and mode, then repeat 2, ...) so a slow phase of a
//! shared machine hits both modes alike. Definitions of every figure: docs/scaling/README.md.
//!
//! *Sync period* (issue 2): the world waits for the agents only at sync ticks (MPC instants), so
//! its per-tick wall time is tiny between them and carries a whole period's agent work at them.
//! The lockstep's latency is therefore taken per MPC period δ: the world's wall time summed over
//! the ticks of the period (p50/p99 over the periods).
//!
//! *Lockstep overhead*: per period, that latency minus the sum over its ticks of the slowest
//! agent's compute (`AgentStep::step`, timed in the in-process run of the same repeat: same scenario,
//! same seed, same arithmetic), divided by the ticks of the period. It is what IPC, wake-ups and
//! sharing 2 cores between the processes add per tick to the critical path; p50 and mean.
//!
//! *CPU per agent-tick* (issue 15): a run's user + system CPU ÷ (agents × ticks), see
//! [`crate::bench_cpu`]. The in-process baseline runs on one thread: its CPU per agent-tick is the
//! *floor* (the agents' and the world's arithmetic without any process boundary, and no thread
//! waiting for another), and its wall is the denominator of the processes/one-process ratio. The
//! processes' *CPU overhead* per agent-tick is their CPU minus the floor's, within one repeat.

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use serde::Serialize;
use swarm_core::metrics::percentile;

use crate::bench_cpu::{agent_ticks, overhead_us, per_agent_tick_us, CpuClock};
use crate::cli::RunArgs;
use crate::probe::{reset_own_peak, status_kb, Watcher};
use crate::{bench_report, inprocess, CoordError};

/// Threads of the in-process baseline: one, so its CPU is the floor (no waiting thread spins).
pub const IN_PROCESS_THREADS: usize = 1;

/// `coordinator bench ...`.
#[derive(Debug, Clone, Args)]
pub struct BenchArgs {
    /// Scenario file; a generated one (`[generate]`) takes every --agents value.
    #[arg(long, value_name = "FILE", default_value = "configs/swarm.toml")]
    pub graph: PathBuf,
    /// Agent counts, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "1,5,10,20,50,100")]
    pub agents: Vec<usize>,
    /// Simulated duration, s (default: the scenario's).
    #[arg(long)]
    pub duration: Option<f64>,
    /// Repeats of every (N, mode); medians are reported.
    #[arg(long, default_value_t = 3)]
    pub repeat: usize,
    /// Output directory of bench.json, bench.csv, bench.svg.
    #[arg(long, value_name = "DIR", default_value = "docs/scaling/swarm")]
    pub out: PathBuf,
    /// Scenario overrides, as for a run (repeatable).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
    /// Seed (same as --set seed=S).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Skip the in-process baseline (no ratios, no overhead).
    #[arg(long)]
    pub multi_only: bool,
    /// Also run every (N, repeat) over Zenoh (`--transport zenoh`, mode `zenoh`), beside the
    /// shared-memory processes; needs `--features zenoh`.
    #[arg(long)]
    pub zenoh: bool,
    /// The Zenoh runs placed with this --hosts file (launchers must be up); implies --zenoh.
    #[arg(long, value_name = "FILE")]
    pub hosts: Option<PathBuf>,
}

/// How a run was executed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    Multi,
    InProcess,
    /// The processes over Zenoh (one host, or placed with --hosts).
    Zenoh,
}

/// One measured run.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Sample {
    pub agents: usize,
    pub repeat: usize,
    pub wall_s: f64,
    pub simulated_s: f64,
    pub tick_p50_us: f64,
    pub tick_p99_us: f64,
    /// Wall time per MPC period δ, p50 / p99, µs.
    pub period_p50_us: f64,
    pub period_p99_us: f64,
    pub solve_p50_us: f64,
    pub solve_p99_us: f64,
    /// The solves' thread CPU time, p50 / p99, µs (NaN for a run recorded without it).
    pub solve_cpu_p50_us: f64,
    pub solve_cpu_p99_us: f64,
    /// Lockstep overhead per tick, p50 / mean over the periods, µs (multi only, needs the
    /// in-process run of the repeat).
    pub overhead_p50_us: Option<f64>,
    pub overhead_mean_us: Option<f64>,
    pub rss_coordinator_kb: u64,
    pub rss_world_kb: u64,
    pub rss_agent_max_kb: u64,
    pub rss_agent_median_kb: u64,
    pub rss_total_kb: u64,
    pub shm_bytes: u64,
    pub shm_files: u64,
    pub max_fds: u64,
    pub messages: u64,
    /// Largest form_err of any agent over the last 10 s.
    pub tail_form_err: f64,
    #[serde(rename = "J")]
    pub cost_j: f64,
    /// `summary.json` → `memory.peak_bytes` (processes); the coordinator's peak RSS (in process).
    pub peak_memory_bytes: u64,
    /// Ticks executed (0..=T/Δt).
    pub ticks: u64,
    /// User + system CPU of the run, s (None for processes on other hosts: not measurable here).
    pub cpu_s: Option<f64>,
    pub cpu_per_agent_tick_us: Option<f64>,
    /// The in-process run's CPU per agent-tick of the same repeat (process rows).
    pub floor_us_per_agent_tick: Option<f64>,
    /// (CPU of this run − CPU of the in-process run of the same repeat) ÷ agent-ticks, µs.
    pub overhead_cpu_us_per_agent_tick: Option<f64>,
    #[serde(skip)]
    pub tick_wall_us: Vec<f64>,
    #[serde(skip)]
    pub ticks_per_mpc: usize,
}

/// Sums of `v` over consecutive chunks of `n` (the last one may be short; index 0 = tick 0).
fn per_period(v: &[f64], n: usize) -> Vec<f64> {
    v.chunks(n.max(1)).map(|c| c.iter().sum()).collect()
}

fn run_args(b: &BenchArgs, n: usize, out: PathBuf, prefix: String, mode: Mode) -> RunArgs {
    let zenoh = mode == Mode::Zenoh;
    RunArgs {
        agents: Some(n),
        graph: Some(b.graph.clone()),
        report: false,
        set: b.set.clone(),
        seed: b.seed,
        duration: b.duration,
        out: Some(out),
        quiet: true,
        force: false,
        prefix: Some(prefix),
        in_process: mode == Mode::InProcess,
        threads: None,
        transport: if zenoh { crate::cli::TransportKind::Zenoh } else { crate::cli::TransportKind::Shm },
        hosts: if zenoh { b.hosts.clone() } else { None },
    }
}

/// Fills the fields every mode has from a finished run's summary and files.
fn common(s: &mut Sample, outcome: &crate::RunOutcome) {
    let sum = &outcome.summary;
    let Some(r) = sum.results.as_deref() else { return };
    let f = |v: &serde_json::Value| v.as_f64().unwrap_or(f64::NAN);
    s.wall_s = r.wall_time;
    s.simulated_s = sum.simulated_time;
    s.tick_p50_us = r.lockstep.tick_wall_us_p50;
    s.tick_p99_us = r.lockstep.tick_wall_us_p99;
    s.solve_p50_us = r.mpc.solve_us.p50;
    s.solve_p99_us = r.mpc.solve_us.p99;
    (s.solve_cpu_p50_us, s.solve_cpu_p99_us) = r.mpc.solve_cpu_us.map_or((f64::NAN, f64::NAN), |c| (c.p50, c.p99));
    s.cost_j = r.cost.j;
    s.peak_memory_bytes = r.memory.as_ref().and_then(|m| m["peak_bytes"].as_u64()).unwrap_or(0);
    s.ticks = r.ticks;
    s.tail_form_err = bench_report::tail_form_err(&outcome.out_dir.join(swarm_record::columns::timeseries::FILE), s.simulated_s - 10.0);
    s.tick_wall_us = outcome.tick_wall_us.clone();
    let timing = &r.scenario_resolved["timing"];
    s.ticks_per_mpc = (f(&timing["mpc_dt"]) / f(&timing["comm_dt"])).round().max(1.0) as usize;
    // Tick 0 carries the start-up wait of every agent: periods start at tick 1.
    let periods = per_period(s.tick_wall_us.get(1..).unwrap_or(&[]), s.ticks_per_mpc);
    s.period_p50_us = percentile(&periods, 50.0);
    s.period_p99_us = percentile(&periods, 99.0);
}

fn own_peak_kb() -> u64 {
    status_kb("self", "VmHWM").unwrap_or(0)
}

/// One run of the processes, over shared memory (`Mode::Multi`) or Zenoh (`Mode::Zenoh`).
fn multi(b: &BenchArgs, n: usize, r: usize, dir: PathBuf, mode: Mode) -> Result<Sample, CoordError> {
    let prefix = format!("b{}{}r{r}n{n}_", if mode == Mode::Zenoh { "z" } else { "n" }, std::process::id());
    reset_own_peak();
    let clock = CpuClock::start();
    let watcher = Watcher::start(dir.clone(), prefix.clone());
    let outcome = crate::run(&run_args(b, n, dir, prefix, mode));
    let peaks = watcher.finish();
    // Every child is reaped once `crate::run` returns, so RUSAGE_CHILDREN holds them all.
    let (own, children) = clock.elapsed();
    let outcome = outcome?;
    let mut s = Sample { agents: n, repeat: r, ..Sample::default() };
    common(&mut s, &outcome);
    let remote = mode == Mode::Zenoh && b.hosts.is_some();
    if !remote {
        set_cpu(&mut s, own - peaks.watcher_cpu_s + children);
    }
    let mut agents: Vec<u64> = peaks.agents_kb.values().copied().collect();
    agents.sort_unstable();
    s.rss_coordinator_kb = own_peak_kb();
    s.rss_world_kb = peaks.world_kb;
    s.rss_agent_max_kb = agents.last().copied().unwrap_or(0);
    s.rss_agent_median_kb = agents.get(agents.len() / 2).copied().unwrap_or(0);
    s.rss_total_kb = s.rss_coordinator_kb + s.rss_world_kb + agents.iter().sum::<u64>();
    (s.shm_bytes, s.shm_files, s.max_fds) = (peaks.shm_bytes, peaks.shm_files, peaks.max_fds);
    let m = outcome.summary.results.as_deref().map(|r| r.messages).unwrap_or_default();
    s.messages = m.agents_sent + m.world_sent + m.coordinator_sent;
    Ok(s)
}

fn in_process(b: &BenchArgs, n: usize, r: usize, dir: PathBuf) -> Result<(Sample, swarm_lockstep::InProcessRun), CoordError> {
    let clock = CpuClock::start();
    let p = crate::setup::prepare(&run_args(b, n, dir, format!("bi{}_", std::process::id()), Mode::InProcess))?;
    reset_own_peak();
    let (outcome, timing) = inprocess::run_prepared(&p, IN_PROCESS_THREADS)?;
    let (own, _) = clock.elapsed();
    let mut s = Sample { agents: n, repeat: r, ..Sample::default() };
    common(&mut s, &outcome);
    set_cpu(&mut s, own);
    s.rss_coordinator_kb = own_peak_kb();
    s.rss_total_kb = s.rss_coordinator_kb;
    s.peak_memory_bytes = s.rss_coordinator_kb * 1024;
    Ok((s, timing))
}

fn set_cpu(s: &mut Sample, cpu_s: f64) {
    s.cpu_s = cpu_s.is_finite().then_some(cpu_s);
    s.cpu_per_agent_tick_us = per_agent_tick_us(cpu_s, agent_ticks(s.agents, s.ticks));
}

/// The processes' CPU against the in-process run of the same repeat (the floor), per agent-tick.
pub fn cpu_over_floor(multi: &mut Sample, base: &Sample) {
    multi.floor_us_per_agent_tick = base.cpu_per_agent_tick_us;
    let same_work = multi.agents == base.agents && multi.ticks == base.ticks;
    if let (Some(m), Some(b), true) = (multi.cpu_s, base.cpu_s, same_work) {
        multi.overhead_cpu_us_per_agent_tick = overhead_us(m, b, agent_ticks(multi.agents, multi.ticks));
    }
}

/// One finished run on stderr, so a long sweep shows progress.
fn progress(mode: &str, s: &Sample) {
    let cpu = s.cpu_s.map_or(String::new(), |c| format!(", CPU {c:.2} s"));
    eprintln!("bench:   {mode}, {} agents: wall {:.2} s{cpu}", s.agents, s.wall_s);
}

/// Per MPC period: multi-process latency minus the slowest agent's compute, per tick.
fn overhead(multi: &mut Sample, timing: &swarm_lockstep::InProcessRun) {
    let n = multi.ticks_per_mpc;
    let wall = per_period(multi.tick_wall_us.get(1..).unwrap_or(&[]), n);
    let compute = per_period(timing.compute_max_us.get(1..).unwrap_or(&[]), n);
    let d: Vec<f64> = wall.iter().zip(&compute).map(|(w, c)| (w - c) / n as f64).collect();
    if d.is_empty() {
        return;
    }
    multi.overhead_p50_us = Some(percentile(&d, 50.0));
    multi.overhead_mean_us = Some(d.iter().sum::<f64>() / d.len() as f64);
}

/// Runs the whole bench and writes its outputs; returns the Markdown table printed on stdout.
pub fn run(b: &BenchArgs) -> Result<String, CoordError> {
    if b.agents.is_empty() || b.repeat == 0 {
        return Err(CoordError::BadInput("bench: --agents needs at least one count and --repeat ≥ 1".into()));
    }
    let scratch = std::env::temp_dir().join(format!("swarm-bench-{}", std::process::id()));
    let started = Instant::now();
    let mut samples: Vec<(Mode, Sample)> = Vec::new();
    for r in 0..b.repeat {
        for &n in &b.agents {
            eprintln!("bench: repeat {}/{}, {n} agents ...", r + 1, b.repeat);
            let mut m = multi(b, n, r, scratch.join(format!("m{n}-{r}")), Mode::Multi)?;
            progress("processes", &m);
            let mut z =
                (b.zenoh || b.hosts.is_some()).then(|| multi(b, n, r, scratch.join(format!("z{n}-{r}")), Mode::Zenoh)).transpose()?;
            if let Some(z) = &z {
                progress("processes over Zenoh", z);
            }
            if !b.multi_only {
                let (ip, timing) = in_process(b, n, r, scratch.join(format!("i{n}-{r}")))?;
                progress("in-process, 1 thread", &ip);
                for p in std::iter::once(&mut m).chain(z.as_mut()) {
                    overhead(p, &timing);
                    cpu_over_floor(p, &ip);
                }
                samples.push((Mode::InProcess, ip));
            }
            samples.push((Mode::Multi, m));
            samples.extend(z.map(|z| (Mode::Zenoh, z)));
            let _ = std::fs::remove_dir_all(&scratch);
        }
    }
    let doc = bench_report::Doc::new(b, &samples, started.elapsed().as_secs_f64());
    doc.write(&b.out)?;
    Ok(doc.markdown())
}
