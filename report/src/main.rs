//! `report RUN_DIR` and `report compare RUN_A RUN_B ... --out DIR`.

use std::path::PathBuf;

use anyhow::Context;
use clap::{Parser, Subcommand};

fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Some(Command::Compare { runs, out }) => {
            let paths = report::compare(&runs, &out).with_context(|| format!("comparing {} runs", runs.len()))?;
            println!("{}", paths.html.display());
        }
        None => {
            let run_dir = cli.run_dir.context("give a RUN_DIR (or `report compare ...`); see --help")?;
            let options = report::Options { out_dir: cli.out, animation_fps: cli.fps };
            let start = std::time::Instant::now();
            let paths = report::render(&run_dir, &options).with_context(|| format!("rendering the report of {}", run_dir.display()))?;
            eprintln!("{} figures in {:.2} s", paths.figures.len(), start.elapsed().as_secs_f64());
            println!("{}", paths.html.display());
        }
    }
    Ok(())
}

/// Figures (PNG + SVG) and a self-contained HTML report of a swarm run directory.
#[derive(Debug, Parser)]
#[command(
    version,
    args_conflicts_with_subcommands = true,
    after_help = "Examples:\n  report runs/ch6\n  report compare runs/lmpc runs/fallback --out runs/compare"
)]
struct Cli {
    /// Run directory written by the coordinator (timeseries.csv, mpc.csv, summary.json, scenario.resolved.toml).
    run_dir: Option<PathBuf>,
    /// Output directory [default: RUN_DIR/report].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Frames per second of simulated time embedded in the HTML animation.
    #[arg(long, default_value_t = 20.0)]
    fps: f64,
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Overlays several runs (one line style per run, one colour per agent) with a table of differences in J and errors.
    Compare {
        /// Two or more run directories; the first is the reference of the differences.
        #[arg(required = true, num_args = 1..)]
        runs: Vec<PathBuf>,
        /// Output directory for compare.html and the figures.
        #[arg(long)]
        out: PathBuf,
    },
}
