//! Command line of the coordinator.

use std::path::PathBuf;

use clap::Parser;

/// Runs one fault-tolerant distributed-MPC swarm experiment: one OS process per agent plus a
/// world process, talking over iceoryx2 shared memory in lockstep.
///
/// The scenario file is validated (with every --set applied) before anything is started. Outputs
/// go to --out (default runs/<scenario>-<UTC timestamp>/): scenario.resolved.toml,
/// timeseries.csv, mpc.csv, summary.json, pids.json.
///
/// Exit codes: 0 run completed, 1 run failed (a process died, hung or missed a deadline),
/// 2 bad input (nothing was started), 130 interrupted (Ctrl-C / SIGTERM).
#[derive(Debug, Clone, Parser)]
#[command(name = "coordinator", version, verbatim_doc_comment)]
pub struct Cli {
    /// Number of followers; must equal the number of agents of the graph in --graph.
    #[arg(long)]
    pub agents: usize,
    /// Scenario file (TOML), e.g. configs/ch6.toml.
    #[arg(long, value_name = "FILE")]
    pub graph: PathBuf,
    /// Override one scenario field, e.g. --set observer.c_xi=2.0 (repeatable, applied in order).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
    /// Seed of every random draw (same as --set seed=S).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Simulated duration in seconds (same as --set duration=D).
    #[arg(long)]
    pub duration: Option<f64>,
    /// Output directory (created with its parents).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// No progress bar and no table on stdout.
    #[arg(long)]
    pub quiet: bool,
    /// Directory holding the `world` and `agent` binaries (default: next to this executable).
    #[arg(long, value_name = "DIR")]
    pub bin_dir: Option<PathBuf>,
    /// iceoryx2 prefix of this run's shared memory (default sw<pid>_; keep it short).
    #[arg(long)]
    pub prefix: Option<String>,
}

impl Cli {
    /// Every override in application order: --set ..., then --seed, then --duration.
    pub fn overrides(&self) -> Result<Vec<(String, String)>, String> {
        let mut out = Vec::new();
        for s in &self.set {
            let (path, value) = s.split_once('=').ok_or_else(|| format!("--set `{s}`: expected PATH=VALUE"))?;
            if path.trim().is_empty() {
                return Err(format!("--set `{s}`: empty PATH"));
            }
            out.push((path.trim().to_string(), value.trim().to_string()));
        }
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
        let cli = Cli::parse_from(["coordinator", "--agents", "5", "--graph", "g.toml", "--set", "observer.c_xi = 2", "--seed", "9", "--duration", "3"]);
        let o = cli.overrides().expect("overrides");
        assert_eq!(o, vec![("observer.c_xi".into(), "2".into()), ("seed".into(), "9".into()), ("duration".into(), "3.0".into())]);
        let bad = Cli::parse_from(["coordinator", "--agents", "5", "--graph", "g.toml", "--set", "novalue"]);
        assert!(bad.overrides().is_err());
    }
}
