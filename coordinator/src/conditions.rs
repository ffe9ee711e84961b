//! `coordinator conditions --graph FILE`: the seed's sufficient conditions for a scenario
//! (`swarm_core::conditions`), printed with their margins before anything runs.

use std::path::PathBuf;

use clap::Args;
use swarm_core::conditions::{evaluate, Condition};
use swarm_core::scenario::ScenarioSource;

/// Arguments of `coordinator conditions`.
#[derive(Debug, Clone, Args)]
pub struct ConditionsArgs {
    /// Scenario file.
    #[arg(long, value_name = "FILE")]
    pub graph: PathBuf,
    /// Agent count of a generated graph (a `[generate]` table); an explicit graph keeps its own.
    #[arg(long)]
    pub agents: Option<usize>,
    /// Override any field, as for a run: `--set chapter5.c_eta=[20,20,20,20]`.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub set: Vec<String>,
    /// Print the conditions as JSON (the form summary.json carries) instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// The scenario's conditions, validated first (a bad field is an error naming it).
pub fn conditions_of(args: &ConditionsArgs) -> Result<Vec<Condition>, String> {
    let source = ScenarioSource::read(&args.graph).map_err(|e| e.to_string())?;
    let mut overrides = Vec::new();
    if let (Some(n), true) = (args.agents, source.is_generated()) {
        overrides.push(("generate.agents".to_string(), n.to_string()));
    }
    overrides.extend(crate::cli::parse_sets(&args.set)?);
    let scenario = source.parse(&overrides).and_then(|p| p.resolve()).map_err(|e| source.in_file(e).to_string())?;
    Ok(evaluate(&scenario))
}

/// The table (or JSON) `coordinator conditions` prints.
pub fn run(args: &ConditionsArgs) -> Result<String, String> {
    let all = conditions_of(args)?;
    if args.json {
        return serde_json::to_string_pretty(&all).map(|s| s + "\n").map_err(|e| e.to_string());
    }
    Ok(table(&args.graph.display().to_string(), &all))
}

/// One line per condition: holds or not, source, statement, value against bound, margin.
pub fn table(file: &str, all: &[Condition]) -> String {
    let mut out = format!("{file}: {} conditions (the seed's sufficient conditions; not necessary ones)\n", all.len());
    for c in all {
        out.push_str(&format!(
            "{:<5} {:<24} {:<22} value {:>12.5}  bound {:>12.5}  margin {:>+12.5}  {}\n",
            if c.holds { "holds" } else { "FAILS" },
            c.name,
            c.source,
            c.value,
            c.bound,
            c.margin,
            c.statement
        ));
    }
    if all.iter().any(|c| !c.holds) {
        out.push_str("some conditions fail: the seed's proof does not cover this scenario (the run may still work)\n");
    }
    out
}
