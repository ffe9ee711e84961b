//! `coordinator --agents N --graph FILE [--set path=value]... [--seed S] [--duration D] [--out DIR] [--quiet]`

use std::process::ExitCode;

use clap::Parser;
use coordinator::cli::Cli;
use tracing_subscriber::EnvFilter;

fn main() -> ExitCode {
    let cli = Cli::parse();
    let filter = EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new("warn"));
    tracing_subscriber::fmt().with_env_filter(filter).with_writer(std::io::stderr).init();
    let span = tracing::info_span!("coordinator");
    let _enter = span.enter();
    match coordinator::run(&cli) {
        Ok(outcome) => {
            if !cli.quiet {
                print!("{}", outcome.table);
                println!("outputs: {}", outcome.out_dir.display());
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("coordinator: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}
