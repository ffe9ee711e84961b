//! `coordinator --in-process`: the same run with every agent in this process, as the baseline of
//! the multi-process lockstep: the lockstep's in-process scheduler (`swarm_lockstep::threads`,
//! one thread or `--threads k`) drives the same world step, agent steps, process fates and row
//! assembly as the processes, so `timeseries.csv` and `links.csv` are byte-identical for the same
//! scenario and seed, every fault kind included (`tests/issue_4_inprocess_identical.rs`).

use swarm_lockstep::health::HealthLog;
use swarm_lockstep::rows::Collector;
use swarm_lockstep::{run_lockstep, InProcessRun, LockstepError};
use swarm_msgs::RuntimeError;

use crate::cli::RunArgs;
use crate::process_faults::ProcessFaults;
use crate::session::Counters;
use crate::setup::Prepared;
use crate::{summary, write_summary, CoordError, RunOutcome};

pub use swarm_lockstep::default_threads;

impl From<LockstepError> for CoordError {
    fn from(e: LockstepError) -> Self {
        match e {
            LockstepError::Agent(e) => CoordError::BadInput(e.to_string()),
            LockstepError::Actuators(e) => CoordError::BadInput(e.to_string()),
            LockstepError::Io { what, source } => CoordError::Io { path: what.into(), source },
            LockstepError::Stopped => CoordError::Failed(e.to_string()),
            LockstepError::Runtime(RuntimeError::Interrupted) => CoordError::Interrupted,
            LockstepError::Runtime(e) => CoordError::Runtime(e),
        }
    }
}

/// `coordinator --in-process ...`: validate, run in this process, write the same outputs.
pub fn run(cli: &RunArgs) -> Result<RunOutcome, CoordError> {
    let (scenario, prefix, launcher, preflight) = crate::setup::validate(cli)?;
    let p = crate::setup::write_inputs(cli, scenario, prefix, launcher, preflight)?;
    if !cli.quiet {
        eprintln!("in-process: {}", crate::limits::header(&p.scenario, None));
    }
    let result = run_prepared(&p, cli.threads.unwrap_or_else(default_threads));
    crate::ensure_summary(&p, result.as_ref().err());
    let (outcome, _) = result?;
    if cli.report {
        report::render(&outcome.out_dir, &report::Options::default())
            .map_err(|e| CoordError::Failed(format!("the run completed but its report failed: {e}")))?;
    }
    Ok(outcome)
}

/// Runs a prepared scenario in this process and writes `timeseries.csv`, `mpc.csv`, `links.csv`
/// and `summary.json`.
pub fn run_prepared(p: &Prepared, threads: usize) -> Result<(RunOutcome, InProcessRun), CoordError> {
    let mut collector = Collector::create(&p.scenario, &p.out_dir).map_err(|e| CoordError::io(&p.out_dir, e))?;
    let mut health = HealthLog::create(&p.scenario, &p.out_dir).map_err(|e| CoordError::io(&p.out_dir, e))?;
    let run = run_lockstep(&p.scenario, &mut collector, &mut health, threads)?;
    collector.flush().map_err(|e| CoordError::io(&p.out_dir, e))?;
    health.flush().map_err(|e| CoordError::io(&p.out_dir, e))?;
    let t = summary::Timing { wall: run.wall, simulated: p.scenario.tick_time(p.scenario.ticks()) };
    let counters = Counters { world_held_inputs: run.world_held_inputs, ..Counters::default() };
    let faults = run.fates.as_ref().map_or_else(|| ProcessFaults::new(&p.scenario), |f| ProcessFaults::from_lockstep(&p.scenario, f));
    let fates = summary::FateRecord { faults: &faults, held: &health.absent_ticks, world_held_inputs: run.world_held_inputs };
    let faults = summary::faults(&p.scenario, &fates, &collector, Some(&health));
    let fault_lines = summary::faults_table(&faults);
    let mut doc = summary::summary(&p.scenario, "in-process", &collector, &counters, t, faults);
    doc.mode = Some("in-process".into());
    summary::set_status(&mut doc, None);
    write_summary(&p.out_dir, &doc)?;
    let outcome = RunOutcome {
        out_dir: p.out_dir.clone(),
        table: summary::table(&collector, t) + &fault_lines,
        summary: doc,
        tick_wall_us: collector.tick_wall_us.clone(),
    };
    Ok((outcome, run))
}
