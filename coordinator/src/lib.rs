//! The coordinator: validates a scenario, spawns the world and one process per agent, publishes
//! the time-varying link weights, supervises everyone, collects the metrics and writes the
//! outputs (`timeseries.csv`, `mpc.csv`, `summary.json`). See [`cli::Cli`] for the command line
//! and exit codes.

pub mod bench;
pub mod bench_cpu;
pub mod bench_plot;
pub mod bench_report;
pub mod child_handle;
pub mod children;
pub mod clean;
pub mod cli;
pub mod conditions;
pub mod hosts;
pub mod inprocess;
pub mod launch_protocol;
#[cfg(feature = "zenoh")]
pub mod launcher;
pub mod limits;
pub mod memory;
pub mod memory_peak;
pub mod out_dir;
pub mod probe;
pub mod process_faults;
#[cfg(feature = "zenoh")]
pub mod remote;
pub mod session;
pub mod setup;
pub mod summary;
pub mod sweep;
mod sweep_probe;
mod sweep_table;
#[cfg(feature = "zenoh")]
mod zenoh_router;

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};
use swarm_msgs::{RunLock, RuntimeError};
use swarm_record::{Outcome, Summary};
use thiserror::Error;

use children::{ChildEnv, Children};
use cli::RunArgs;
use iceoryx2::prelude::ipc;
use session::Session;
use setup::Prepared;
use swarm_lockstep::law::NeighbourPayload;
use swarm_lockstep::rows::Collector;
use swarm_lockstep::rows::PayloadRow;
use swarm_transport::{Iox, Transport, Wire};

/// Why a run did not complete.
#[derive(Debug, Error)]
pub enum CoordError {
    #[error("bad input: {0}")]
    BadInput(String),
    #[error("{}: {source}", path.display())]
    Io { path: PathBuf, source: std::io::Error },
    #[error(transparent)]
    Runtime(#[from] RuntimeError),
    #[error("run failed: {0}")]
    Failed(String),
    #[error("interrupted")]
    Interrupted,
}

impl CoordError {
    pub fn io(path: &Path, source: std::io::Error) -> Self {
        CoordError::Io { path: path.to_path_buf(), source }
    }

    /// How a run that ends with this error ended: bad input (nothing started, or refused late),
    /// interrupted, or failed.
    pub fn outcome(&self) -> Outcome {
        match self {
            CoordError::BadInput(_) => Outcome::BadInput,
            CoordError::Interrupted | CoordError::Runtime(RuntimeError::Interrupted) => Outcome::Interrupted,
            _ => Outcome::Failed,
        }
    }

    /// 2 bad input, 130 interrupted, 1 any other failure (from [`CoordError::outcome`]).
    pub fn exit_code(&self) -> u8 {
        self.outcome().exit_code()
    }
}

/// A completed run.
pub struct RunOutcome {
    pub out_dir: PathBuf,
    pub table: String,
    /// What `summary.json` holds; its outcome is the exit code.
    pub summary: Summary,
    /// Lockstep wall time of every tick k (index k), µs (the bench reads it).
    pub tick_wall_us: Vec<f64>,
}

/// Grace period between SIGTERM and SIGKILL when stopping children.
const STOP_GRACE: Duration = Duration::from_secs(1);
/// How long children may take to exit after the last row.
const EXIT_GRACE: Duration = Duration::from_secs(5);

fn progress_bar(ticks: u64, quiet: bool) -> Option<ProgressBar> {
    if quiet || !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = ProgressBar::new(ticks);
    if let Ok(style) = ProgressStyle::with_template("{bar:40} {pos}/{len} ticks {elapsed_precise}") {
        bar.set_style(style);
    }
    Some(bar)
}

fn write_json(path: &Path, value: &serde_json::Value) -> Result<(), CoordError> {
    let text = serde_json::to_string_pretty(value).map_err(|e| CoordError::io(path, std::io::Error::other(e)))?;
    write_atomic(path, &(text + "\n"))
}

/// `summary.json`, through the record's own writer.
fn write_summary(dir: &Path, summary: &Summary) -> Result<(), CoordError> {
    let path = dir.join(swarm_record::summary::FILE);
    let text = summary.to_json_pretty().map_err(|e| CoordError::io(&path, std::io::Error::other(e)))?;
    write_atomic(&path, &text)
}

/// Writes `text` to a temporary file beside `path`, then renames it: a reader never sees half.
fn write_atomic(path: &Path, text: &str) -> Result<(), CoordError> {
    let tmp = path.with_extension("json.tmp");
    std::fs::write(&tmp, text).map_err(|e| CoordError::io(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| CoordError::io(path, e))
}

/// Runs the lockstep with the children started; stops them on any failure.
fn supervise<T: Transport, P: Wire + PayloadRow + NeighbourPayload>(
    p: &Prepared,
    env: &ChildEnv,
    session: &mut Session<T, P>,
    collector: &mut Collector,
    quiet: bool,
) -> Result<(Children, f64), CoordError> {
    let start = Instant::now();
    let mut children = Children::spawn(env, p.scenario.n_agents()).map_err(|e| CoordError::Failed(e.to_string()))?;
    write_json(&p.out_dir.join("pids.json"), &children.pids_json(&p.prefix))?;
    let bar = progress_bar(p.scenario.ticks() + 1, quiet);
    let result = session.run(&mut children, collector, bar.as_ref());
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }
    if let Err(e) = result {
        children.stop(STOP_GRACE);
        return Err(e);
    }
    if !children.wait_all(EXIT_GRACE) {
        children.stop(STOP_GRACE);
        return Err(CoordError::Failed(format!("children did not exit within {} s after the last tick", EXIT_GRACE.as_secs())));
    }
    tracing::debug!(after = ?start.elapsed(), "every child exited");
    if let Some(bad) = children.procs.iter().find(|c| !c.retired && !c.status.is_some_and(|s| s.success())) {
        let status = bad.status.map_or("is gone".into(), children::describe);
        return Err(CoordError::Failed(format!("{} {status} at the end of the run", bad.label())));
    }
    Ok((children, start.elapsed().as_secs_f64()))
}

/// The whole run: validate, prepare outputs, spawn, supervise, write, clean up.
pub fn run(cli: &RunArgs) -> Result<RunOutcome, CoordError> {
    if cli.in_process {
        return inprocess::run(cli);
    }
    // Before any child or shared memory exists: the children inherit the ignored job-control
    // signals, and only SIGINT/SIGTERM interrupt the run (swarm_msgs::signals).
    swarm_msgs::signals::install()?;
    // The pre-flight runs inside `validate`, before anything is written.
    let (scenario, prefix, launcher, preflight) = setup::validate(cli)?;
    // The prefix is taken (or refused) before anything is written.
    let mut lock = RunLock::acquire(&prefix, None).map_err(|e| CoordError::BadInput(e.to_string()))?;
    let result = setup::write_inputs(cli, scenario, prefix, launcher, preflight).and_then(|p| {
        lock.set_out_dir(&p.out_dir).map_err(|e| CoordError::Failed(e.to_string()))?;
        if !cli.quiet {
            eprintln!("{}", limits::header(&p.scenario, p.preflight.as_ref()));
        }
        let result = run_prepared(&p, &lock, cli.quiet);
        ensure_summary(&p, result.as_ref().err());
        result
    });
    // Every child is reaped by now (`Children` stops and reaps on every path out).
    let prefix = lock.record().prefix.clone();
    let removed = lock.release();
    tracing::debug!(removed, prefix, "removed the run's shared memory");
    let outcome = result?;
    if cli.report {
        report::render(&outcome.out_dir, &report::Options::default())
            .map_err(|e| CoordError::Failed(format!("the run completed but its report failed: {e}")))?;
    }
    Ok(outcome)
}

/// A run that failed before its collector could write one still gets a `summary.json`.
pub(crate) fn ensure_summary(p: &Prepared, error: Option<&CoordError>) {
    if let (Some(e), false) = (error, p.out_dir.join(swarm_record::summary::FILE).exists()) {
        if let Err(w) = write_summary(&p.out_dir, &summary::incomplete(&p.scenario, &p.prefix, e)) {
            tracing::warn!(error = %w, "cannot write the summary of a failed run");
        }
    }
}

/// The run with the law its scenario selects: the session reads that law's payload.
fn run_prepared(p: &Prepared, lock: &RunLock, quiet: bool) -> Result<RunOutcome, CoordError> {
    match p.scenario.law() {
        swarm_core::scenario::Law::Chapter3 => run_prepared_with::<swarm_msgs::AdaptiveEstimate>(p, lock, quiet),
        swarm_core::scenario::Law::Chapter5 => run_prepared_with::<swarm_msgs::SharedPlan>(p, lock, quiet),
        swarm_core::scenario::Law::Chapter4 => run_prepared_with::<swarm_msgs::FlightEstimate>(p, lock, quiet),
        swarm_core::scenario::Law::Chapter6 => run_prepared_with::<swarm_msgs::Estimate>(p, lock, quiet),
    }
}

/// The run over the transport `--transport` names (the session is opened before any child).
fn run_prepared_with<P: Wire + PayloadRow + NeighbourPayload>(p: &Prepared, lock: &RunLock, quiet: bool) -> Result<RunOutcome, CoordError> {
    let env = ChildEnv {
        launcher: p.launcher.clone(),
        scenario: p.scenario_path.clone(),
        prefix: p.prefix.clone(),
        root: lock.root().to_path_buf(),
        lock_fd: lock.raw_fd(),
        zenoh: None,
        remote: None,
    };
    match p.transport {
        cli::TransportKind::Shm => {
            let session = Session::<Iox<ipc::Service>, P>::open(&p.scenario, &p.prefix, lock.root())?;
            let restricted = lock.restrict_modes();
            tracing::debug!(restricted, "segments made private");
            run_session(p, &env, session, quiet)
        }
        cli::TransportKind::Zenoh => run_over_zenoh::<P>(p, env, quiet),
    }
}

/// The run over Zenoh: the router, the placement, and `network.json` at the end.
#[cfg(feature = "zenoh")]
fn run_over_zenoh<P: Wire + PayloadRow + NeighbourPayload>(p: &Prepared, mut env: ChildEnv, quiet: bool) -> Result<RunOutcome, CoordError> {
    let (transport, router, remote) = zenoh_router::open(p)?;
    let network = zenoh_router::NetSink::open(&transport, &p.prefix)?;
    env.zenoh = Some(router);
    env.remote = remote;
    let outcome = run_session(p, &env, Session::<_, P>::open_with(transport, &p.scenario)?, quiet);
    if let Err(e) = network.write(p) {
        tracing::warn!(error = %e, "cannot write network.json");
    }
    outcome
}

#[cfg(not(feature = "zenoh"))]
#[allow(clippy::extra_unused_type_parameters)] // the same signature as with the feature
fn run_over_zenoh<P: Wire + PayloadRow + NeighbourPayload>(_: &Prepared, _: ChildEnv, _: bool) -> Result<RunOutcome, CoordError> {
    // Validation refuses `--transport zenoh` and `--hosts` in such a build before this.
    Err(CoordError::BadInput(format!("--transport zenoh: {}", swarm_transport::NO_ZENOH)))
}

/// Supervises the children over the opened session, then writes every output of the run.
fn run_session<T: Transport, P: Wire + PayloadRow + NeighbourPayload>(
    p: &Prepared,
    env: &ChildEnv,
    mut session: Session<T, P>,
    quiet: bool,
) -> Result<RunOutcome, CoordError> {
    let mut collector = Collector::create(&p.scenario, &p.out_dir).map_err(|e| CoordError::io(&p.out_dir, e))?;
    session.health = Some(swarm_lockstep::health::HealthLog::create(&p.scenario, &p.out_dir).map_err(|e| CoordError::io(&p.out_dir, e))?);
    let started = Instant::now();
    let sampler = memory_peak::Sampler::start(p.out_dir.clone(), p.prefix.clone(), p.scenario.n_agents(), env.remote.is_none());
    let outcome = supervise(p, env, &mut session, &mut collector, quiet);
    let peak_memory = sampler.finish();
    session.cleanup_dead_nodes();
    let counters = session.counters;
    let mut health_log = session.take_health();
    if let Some(log) = health_log.as_mut() {
        log.flush().map_err(|e| CoordError::io(&p.out_dir, e))?;
    }
    let fates = summary::FateRecord { faults: &session.faults, held: session.held(), world_held_inputs: counters.world_held_inputs };
    let faults = summary::faults(&p.scenario, &fates, &collector, health_log.as_ref());
    let fault_lines = summary::faults_table(&faults);
    drop(session);
    collector.flush().map_err(|e| CoordError::io(&p.out_dir, e))?;
    // Every way out writes a summary; a partial run's covers the rows it finalised.
    let (wall, simulated) = match &outcome {
        Ok((_, wall)) => (*wall, p.scenario.tick_time(p.scenario.ticks())),
        Err(_) => {
            (started.elapsed().as_secs_f64(), (collector.tick_wall_us.len() as u64).checked_sub(1).map_or(0.0, |k| p.scenario.tick_time(k)))
        }
    };
    let timing = summary::Timing { wall, simulated };
    let mut summary = summary::summary(&p.scenario, &p.prefix, &collector, &counters, timing, faults);
    if let Some(results) = summary.results.as_deref_mut() {
        results.preflight = p.preflight.as_ref().map(|pre| pre.to_json());
        results.memory = Some(peak_memory.to_json());
    }
    summary::set_status(&mut summary, outcome.as_ref().err());
    write_summary(&p.out_dir, &summary)?;
    let _children = outcome?;
    Ok(RunOutcome {
        out_dir: p.out_dir.clone(),
        table: summary::table(&collector, timing) + &fault_lines,
        summary,
        tick_wall_us: collector.tick_wall_us.clone(),
    })
}
