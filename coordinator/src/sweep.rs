//! `coordinator sweep`: raises one actuator-fault dimension at a time (loss of effectiveness,
//! thrust jump, roll-torque jump) from the scenario's own fault, the rest of that fault kept,
//! until the faulted vehicle stops tracking by a stated criterion, and bisects the limit. Every
//! (dimension, adaptation) pair is an independent bisection; they share `--jobs` worker threads,
//! each probe a one-process run with one agent thread.

use std::collections::VecDeque;
use std::path::PathBuf;
use std::sync::Mutex;
use std::time::Instant;

use clap::Args;
use indicatif::{MultiProgress, ProgressBar, ProgressStyle};
use serde::Serialize;
use swarm_core::scenario::ScenarioSource;

pub use crate::sweep_probe::{BaseFault, Criterion, Dimension, Probe};

/// Arguments of `coordinator sweep`.
#[derive(Debug, Clone, Args)]
pub struct SweepArgs {
    /// Scenario file with an actuator fault (`[[faults]] kind = "actuator"` on an agent).
    #[arg(long, value_name = "FILE")]
    pub graph: PathBuf,
    /// Which `[[faults]]` entry to vary (from 0).
    #[arg(long, default_value_t = 0)]
    pub fault: usize,
    /// Dimensions to sweep, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "loe,thrust,torque")]
    pub dimensions: Vec<Dimension>,
    /// Adaptation settings to sweep each dimension with (`adaptation.enabled`), comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "true,false")]
    pub adaptation: Vec<bool>,
    /// Criterion: tracking fails when the faulted agent's pos_err (form_err without one)
    /// exceeds this over the final window, m; a non-finite value or a failed run fails too.
    #[arg(long, default_value_t = 0.5)]
    pub threshold: f64,
    /// The final window of the criterion, s.
    #[arg(long, default_value_t = 5.0)]
    pub window: f64,
    /// Worker threads (each runs one probe at a time).
    #[arg(long, default_value_t = crate::sweep::default_jobs())]
    pub jobs: usize,
    /// Scenario overrides for every probe, as for a run (repeatable).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
    /// Output directory: sweep.json (limits and every probe), probes in DIR/probes while they run.
    #[arg(long, value_name = "DIR", default_value = "runs/sweep")]
    pub out: PathBuf,
    /// No progress bars.
    #[arg(long)]
    pub quiet: bool,
    /// Replace an earlier sweep's sweep.json in --out.
    #[arg(long)]
    pub force: bool,
}

/// One core per job by default.
pub fn default_jobs() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// One bisected limit.
#[derive(Debug, Clone, Serialize)]
pub struct Limit {
    /// What was raised.
    pub dimension: Dimension,
    /// `adaptation.enabled`.
    pub adaptation: bool,
    /// Where the sweep started: the scenario's own magnitude.
    pub start: f64,
    /// Largest magnitude that tracked (None: not even the scenario's own fault).
    pub tracked_up_to: Option<f64>,
    /// Smallest magnitude that failed (None: the bracket's top still tracked).
    pub failed_from: Option<f64>,
    /// Every probe, in order.
    pub probes: Vec<Probe>,
}

/// What `sweep.json` holds.
#[derive(Debug, Serialize)]
pub struct SweepReport {
    /// The scenario file.
    pub scenario: String,
    /// The agent whose fault was varied.
    pub agent: usize,
    /// The criterion.
    pub criterion: Criterion,
    /// The fault's loss and bias the other dimensions keep.
    pub base_loss: [f64; 4],
    /// Bias per rotor, N.
    pub base_bias: [f64; 4],
    /// One limit per (dimension, adaptation).
    pub limits: Vec<Limit>,
    /// Wall time of the whole sweep, s.
    pub wall_s: f64,
}

/// Runs the sweep; returns the report (also written to DIR/sweep.json) and its table.
pub fn run(args: &SweepArgs) -> Result<(SweepReport, String), String> {
    let start = Instant::now();
    let source = ScenarioSource::read(&args.graph).map_err(|e| e.to_string())?;
    let overrides = crate::cli::parse_sets(&args.set)?;
    let scenario = source.parse(&overrides).and_then(|p| p.resolve()).map_err(|e| source.in_file(e).to_string())?;
    let base = BaseFault::of(&scenario, args.fault)?;
    if !(args.threshold > 0.0 && args.window > 0.0 && args.jobs > 0) {
        return Err("--threshold and --window must be > 0 and --jobs ≥ 1".into());
    }
    let report_path = args.out.join("sweep.json");
    if report_path.exists() && !args.force {
        return Err(format!("{} exists (an earlier sweep): choose another --out, or pass --force to replace it", report_path.display()));
    }
    let probes_dir = args.out.join("probes");
    if probes_dir.exists() {
        return Err(format!(
            "{} exists (another sweep running, or one interrupted): remove it or choose another --out",
            probes_dir.display()
        ));
    }
    std::fs::create_dir_all(&probes_dir).map_err(|e| format!("{}: {e}", probes_dir.display()))?;
    let crit = Criterion { threshold: args.threshold, window: args.window };
    let jobs: VecDeque<(Dimension, bool)> = args.dimensions.iter().flat_map(|d| args.adaptation.iter().map(move |a| (*d, *a))).collect();
    let bars = MultiProgress::new();
    if args.quiet {
        bars.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    let queue = Mutex::new(jobs.into_iter().enumerate().collect::<VecDeque<_>>());
    let done = Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..args.jobs {
            s.spawn(|| loop {
                let Some((n, (dim, adapt))) = queue.lock().ok().and_then(|mut q| q.pop_front()) else { return };
                let bar = bars.add(bar_for(dim, adapt, base.magnitude(dim)));
                let limit = bisect(args, scenario.declared_agents(), &base, &crit, dim, adapt, &probes_dir, &bar);
                bar.finish();
                if let Ok(mut d) = done.lock() {
                    d.push((n, limit));
                }
            });
        }
    });
    let _ = std::fs::remove_dir(&probes_dir);
    let mut limits = done.into_inner().map_err(|_| "a sweep worker panicked".to_string())?;
    limits.sort_by_key(|(n, _)| *n);
    let report = SweepReport {
        scenario: args.graph.display().to_string(),
        agent: base.agent,
        criterion: crit,
        base_loss: base.loss,
        base_bias: base.bias,
        limits: limits.into_iter().map(|(_, l)| l).collect(),
        wall_s: start.elapsed().as_secs_f64(),
    };
    let json = serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?;
    std::fs::write(&report_path, json + "\n").map_err(|e| format!("{}: {e}", report_path.display()))?;
    let table = crate::sweep_table::table(&report);
    Ok((report, table))
}

fn bar_for(dim: Dimension, adapt: bool, lo: f64) -> ProgressBar {
    let (hi, tol) = dim.bracket();
    let steps = 2 + ((hi - lo) / tol).log2().ceil() as u64;
    let bar = ProgressBar::new(steps);
    let style = ProgressStyle::with_template("{prefix:>22} [{bar:30}] {pos}/{len} {msg}").unwrap_or_else(|_| ProgressStyle::default_bar());
    bar.set_style(style.progress_chars("=> "));
    bar.set_prefix(format!("{dim:?} adaptation={adapt}"));
    bar
}

/// Bisects one limit: both ends of the bracket first, then halves until the tolerance.
#[allow(clippy::too_many_arguments)]
fn bisect(
    args: &SweepArgs,
    agents: usize,
    base: &BaseFault,
    crit: &Criterion,
    dim: Dimension,
    adapt: bool,
    dir: &std::path::Path,
    bar: &ProgressBar,
) -> Limit {
    let (mut hi, tol) = dim.bracket();
    let mut lo = base.magnitude(dim);
    let mut probes = Vec::new();
    let at = |x: f64, probes: &mut Vec<Probe>| {
        let mut set = args.set.clone();
        set.push(format!("adaptation.enabled={adapt}"));
        set.extend(base.overrides(dim, x));
        let tag = format!("{dim:?}-{adapt}-{}", probes.len()).to_lowercase();
        let p = crate::sweep_probe::probe(&args.graph, agents, &set, dir.join(tag), crit, base.agent, x);
        bar.inc(1);
        bar.set_message(format!("{x:.4} {}: {}", dim.unit(), if p.tracked { "tracks" } else { "fails" }));
        let ok = p.tracked;
        probes.push(p);
        ok
    };
    if !at(lo, &mut probes) {
        return Limit { dimension: dim, adaptation: adapt, start: base.magnitude(dim), tracked_up_to: None, failed_from: Some(lo), probes };
    }
    if at(hi, &mut probes) {
        return Limit { dimension: dim, adaptation: adapt, start: base.magnitude(dim), tracked_up_to: Some(hi), failed_from: None, probes };
    }
    while hi - lo > tol {
        let mid = 0.5 * (lo + hi);
        if at(mid, &mut probes) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Limit { dimension: dim, adaptation: adapt, start: base.magnitude(dim), tracked_up_to: Some(lo), failed_from: Some(hi), probes }
}
