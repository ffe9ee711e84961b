//! Command line of the coordinator.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

/// Runs one fault-tolerant distributed-MPC swarm experiment: one OS process per agent plus a
/// world process, talking over iceoryx2 shared memory in lockstep.
///
/// The scenario file is validated (with every --set applied) before anything is started. Outputs
/// go to --out (default `runs/<scenario>-<UTC timestamp>/`): scenario.resolved.toml (and .json,
/// what the children read), timeseries.csv, mpc.csv, links.csv, summary.json, pids.json.
///
/// Exit codes: 0 run completed cleanly, 3 run completed degraded (a process fault of the
/// scenario removed an agent, or receivers rejected data), 1 run failed (a process died or hung
/// outside the scenario's faults), 2 bad input (nothing was started), 130 interrupted.
#[derive(Debug, Clone, Parser)]
#[command(name = "coordinator", version, verbatim_doc_comment, subcommand_negates_reqs = true, args_conflicts_with_subcommands = true)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    #[command(flatten)]
    pub run: RunArgs,
}

/// Everything besides running a scenario.
#[derive(Debug, Clone, Subcommand)]
pub enum Command {
    /// Render the figures and a self-contained report.html of a run directory.
    Report {
        /// A run directory written by the coordinator.
        run_dir: PathBuf,
        /// Output directory (default RUN_DIR/report).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
    },
    /// Overlay several runs (e.g. LMPC against the fallback law) with a table of differences.
    Compare {
        /// Run directories; differences are taken against the first.
        #[arg(required = true, num_args = 2..)]
        runs: Vec<PathBuf>,
        /// Output directory for compare.html and the figures.
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
    },
    /// Measure the multi-process run against the in-process baseline for each agent count
    /// (wall time, real-time factor, tick latency, MPC solve time, memory, shared memory,
    /// messages) and write bench.json, bench.csv and bench.svg/png to --out.
    Bench(crate::bench::BenchArgs),
    /// Evaluate the seed's sufficient conditions for a scenario before it runs and print each
    /// with its margin (Lemma 2.5's spectrum, Chapter 5's rule (5.49), Chapter 4's (C1)-(C2),
    /// Chapter 3's tightening (3.4)); nothing is started. summary.json carries the same.
    Conditions(crate::conditions::ConditionsArgs),
    /// Raise one actuator-fault dimension at a time (loss of effectiveness, thrust jump, roll
    /// torque jump) until the faulted vehicle stops tracking, bisect each limit (with and
    /// without adaptation), and print them beside the seed's; sweep.json in --out.
    Sweep(crate::sweep::SweepArgs),
    /// List this user's runs in shared memory and remove what dead ones left (segments, the
    /// private iceoryx2 root, the prefix lock); live runs are listed and left alone.
    Clean,
    /// One host's launcher for runs placed with --hosts: starts, signals and reaps its share of
    /// their processes, and stops them when their coordinator is gone (needs --features zenoh).
    Launcher(LauncherArgs),
    /// The world process (started by the coordinator itself).
    #[command(hide = true)]
    World {
        #[arg(long)]
        scenario: PathBuf,
        #[arg(long)]
        prefix: String,
        /// The run's private iceoryx2 root.
        #[arg(long)]
        root: PathBuf,
        /// The run's Zenoh router (`--transport zenoh`).
        #[arg(long, value_name = "ENDPOINT")]
        zenoh: Option<String>,
    },
    /// An agent process (started by the coordinator itself).
    #[command(hide = true)]
    Agent {
        #[arg(long)]
        scenario: PathBuf,
        #[arg(long)]
        prefix: String,
        /// The run's private iceoryx2 root.
        #[arg(long)]
        root: PathBuf,
        /// The run's Zenoh router (`--transport zenoh`).
        #[arg(long, value_name = "ENDPOINT")]
        zenoh: Option<String>,
        #[arg(long)]
        id: usize,
        /// Restarted agent (process fault): the first tick it serves.
        #[arg(long, value_name = "TICK")]
        rejoin: Option<u64>,
    },
}

/// Running one scenario.
#[derive(Debug, Clone, Args)]
pub struct RunArgs {
    /// Number of followers; must equal the number of agents of the graph in --graph
    /// (a generated graph, `[generate]`, takes any number).
    #[arg(long, required = true)]
    pub agents: Option<usize>,
    /// Scenario file (TOML), e.g. configs/ch6.toml.
    #[arg(long, value_name = "FILE", required = true)]
    pub graph: Option<PathBuf>,
    /// Render report.html and the figures into OUT/report when the run ends.
    #[arg(long)]
    pub report: bool,
    /// Override one scenario field, e.g. --set observer.c_xi=2.0 (repeatable, applied in order).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
    /// Seed of every random draw (same as --set seed=S).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Simulated duration in seconds (same as --set duration=D).
    #[arg(long)]
    pub duration: Option<f64>,
    /// Output directory (created with its parents); it must be new or empty, and no other run
    /// may be writing into it.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Reuse a non-empty --out: the earlier run's outputs (timeseries.csv, mpc.csv, links.csv,
    /// summary.json, pids.json, scenario.resolved.*, report/) are removed first; nothing else is.
    #[arg(long)]
    pub force: bool,
    /// No progress bar and no table on stdout.
    #[arg(long)]
    pub quiet: bool,
    /// iceoryx2 prefix of this run's shared memory (default `sw<pid>x<random>_`; keep it short).
    /// A prefix held by a live run is refused.
    #[arg(long)]
    pub prefix: Option<String>,
    /// Run every agent in this process (deterministic lockstep on agent threads, same agent
    /// code, same outputs; timeseries.csv is byte-identical to the multi-process run).
    #[arg(long)]
    pub in_process: bool,
    /// Agent threads of --in-process (agents dealt round-robin; default: one per core).
    #[arg(long, value_name = "N", requires = "in_process", value_parser = clap::value_parser!(usize))]
    pub threads: Option<usize>,
    /// How the processes talk: `shm`, iceoryx2 shared memory; `zenoh`, a Zenoh router in the
    /// coordinator with every child its client over loopback TCP (same bytes; needs a build
    /// with `--features zenoh`).
    #[arg(long, value_enum, default_value_t = TransportKind::Shm, conflicts_with = "in_process")]
    pub transport: TransportKind,
    /// Place agents (and the world) on other hosts, each running `coordinator launcher`: a
    /// TOML file of `router = "tcp/ADDR:PORT"` and `[[host]]` tables (name, launcher, agents,
    /// world); every process then talks over Zenoh. Needs `--features zenoh`.
    #[arg(long, value_name = "FILE", conflicts_with = "in_process")]
    pub hosts: Option<PathBuf>,
}

/// Command line of `coordinator launcher`.
#[derive(Debug, Clone, Args)]
pub struct LauncherArgs {
    /// The endpoint to listen on for the coordinator's router, e.g. tcp/10.77.0.2:7450.
    #[arg(long, value_name = "ENDPOINT")]
    pub listen: String,
    /// This host's name, as `[[host]].name` in the coordinator's --hosts file.
    #[arg(long)]
    pub name: String,
}

/// How the processes of a run talk to each other.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum TransportKind {
    /// iceoryx2 zero-copy shared memory (one machine).
    #[default]
    Shm,
    /// Zenoh over TCP (any machines; here loopback).
    Zenoh,
}

/// `--set PATH=VALUE` arguments as (path, value) pairs.
pub fn parse_sets(set: &[String]) -> Result<Vec<(String, String)>, String> {
    let mut out = Vec::new();
    for s in set {
        let (path, value) = s.split_once('=').ok_or_else(|| format!("--set `{s}`: expected PATH=VALUE"))?;
        if path.trim().is_empty() {
            return Err(format!("--set `{s}`: empty PATH"));
        }
        out.push((path.trim().to_string(), value.trim().to_string()));
    }
    Ok(out)
}

impl RunArgs {
    /// Every override in application order: --set ..., then --seed, then --duration.
    pub fn overrides(&self) -> Result<Vec<(String, String)>, String> {
        let mut out = parse_sets(&self.set)?;
        if let Some(seed) = self.seed {
            out.push(("seed".into(), seed.to_string()));
        }
        if let Some(d) = self.duration {
            out.push(("duration".into(), format!("{d:?}")));
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seed_and_duration_are_sugar_for_set() {
        let cli = Cli::parse_from([
            "coordinator",
            "--agents",
            "5",
            "--graph",
            "g.toml",
            "--set",
            "observer.c_xi = 2",
            "--seed",
            "9",
            "--duration",
            "3",
        ]);
        let o = cli.run.overrides().expect("overrides");
        assert_eq!(o, vec![("observer.c_xi".into(), "2".into()), ("seed".into(), "9".into()), ("duration".into(), "3.0".into())]);
        let bad = Cli::parse_from(["coordinator", "--agents", "5", "--graph", "g.toml", "--set", "novalue"]);
        assert!(bad.run.overrides().is_err());
        let rep = Cli::parse_from(["coordinator", "report", "runs/x"]);
        assert!(matches!(rep.command, Some(Command::Report { .. })));
    }
}
