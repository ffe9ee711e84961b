//! Writes a run directory from the in-process simulator, in the coordinator's output contract
//! (for benchmarks and docs figures until/unless a real coordinator run is used):
//!
//! `cargo run --release -p report --example fixture_run -- configs/ch6.toml runs/ch6-fixture [key=value ...]`

#[path = "../../tests/report_fixture.rs"]
mod fixture;

use std::path::PathBuf;

use anyhow::Context;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [config, out, overrides @ ..] = args.as_slice() else {
        anyhow::bail!("usage: fixture_run CONFIG OUT_DIR [key=value ...]");
    };
    let overrides: Vec<(&str, &str)> =
        overrides.iter().map(|o| o.split_once('=').context("overrides are key=value")).collect::<Result<_, _>>()?;
    let start = std::time::Instant::now();
    let s = fixture::write_fixture_run(&PathBuf::from(config), &overrides, &PathBuf::from(out))?;
    eprintln!("{}: {} ticks x {} agents in {:.1} s -> {out}", s.name, s.ticks() + 1, s.n_agents(), start.elapsed().as_secs_f64());
    Ok(())
}
