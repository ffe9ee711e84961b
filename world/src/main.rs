//! `world --scenario FILE --prefix P`: started by the coordinator.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use tracing_subscriber::EnvFilter;

/// The world process of a swarm run: integrates every follower's plant and paces the lockstep.
/// Started by `coordinator`; exit codes: 0 ok, 1 error, 2 bad scenario, 3 a tick deadline was
/// missed (the missing agents are named on stderr), 130 interrupted.
#[derive(Debug, Parser)]
#[command(version)]
struct Cli {
    /// Resolved scenario file (written by the coordinator).
    #[arg(long)]
    scenario: PathBuf,
    /// iceoryx2 prefix of the run.
    #[arg(long)]
    prefix: String,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let filter = EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new("warn"));
    tracing_subscriber::fmt().with_env_filter(filter).with_writer(std::io::stderr).init();
    let span = tracing::info_span!("world");
    let _enter = span.enter();
    match world::run(&world::WorldArgs { scenario: cli.scenario, prefix: cli.prefix }) {
        Ok(report) => {
            tracing::info!(ticks = report.ticks, non_finite_states = report.non_finite_states, "world done");
            ExitCode::SUCCESS
        }
        Err(e) => {
            // Stopped by the coordinator (or Ctrl-C): not worth a line on stderr.
            if e.exit_code() != 130 {
                eprintln!("world: {e}");
            }
            ExitCode::from(e.exit_code() as u8)
        }
    }
}
