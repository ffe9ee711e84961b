//! `agent --scenario FILE --prefix P --id I`: started by the coordinator.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use tracing_subscriber::EnvFilter;

/// One follower of a swarm run (observer + MPC). Started by `coordinator`; exit codes: 0 ok,
/// 1 error, 2 bad scenario or id, 4 the coordinator disappeared, 130 interrupted.
#[derive(Debug, Parser)]
#[command(version)]
struct Cli {
    /// Resolved scenario file (written by the coordinator).
    #[arg(long)]
    scenario: PathBuf,
    /// iceoryx2 prefix of the run.
    #[arg(long)]
    prefix: String,
    /// Agent id, from 1.
    #[arg(long)]
    id: usize,
    /// Restarted agent: the first tick it serves (seeds its estimates from its in-neighbours).
    #[arg(long, value_name = "TICK")]
    rejoin: Option<u64>,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let filter = EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new("warn"));
    tracing_subscriber::fmt().with_env_filter(filter).with_writer(std::io::stderr).init();
    let span = tracing::info_span!("agent", id = cli.id);
    let _enter = span.enter();
    match agent::run(&agent::AgentArgs { scenario: cli.scenario, prefix: cli.prefix, id: cli.id, rejoin: cli.rejoin }) {
        Ok(ticks) => {
            tracing::info!(ticks, "agent done");
            ExitCode::SUCCESS
        }
        Err(e) => {
            // Stopped by the coordinator (or Ctrl-C): not worth a line on stderr.
            if e.exit_code() != 130 {
                eprintln!("agent {}: {e}", cli.id);
            }
            ExitCode::from(e.exit_code() as u8)
        }
    }
}
