//! Times every LMPC instant of an in-process run (wall clock lives here, not in the core):
//! `cargo run --release -p swarm-core --example mpc_timing -- configs/ch6.toml [path=value ...]`

use swarm_core::agent::AgentCore;
use swarm_core::Scenario;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let path = args.next().ok_or("usage: mpc_timing FILE [path=value ...]")?;
    let overrides: Vec<(String, String)> = args.filter_map(|a| a.split_once('=').map(|(p, v)| (p.to_string(), v.to_string()))).collect();
    let s = Scenario::from_file(std::path::Path::new(&path), &overrides)?;
    // Replay the closed loop once to collect realistic states, timing each agent's control call.
    let run = swarm_core::sim::run_in_process(&s)?;
    let mut agents: Vec<AgentCore> = (1..=s.n_agents()).map(|i| AgentCore::new(&s, i)).collect::<Result<_, _>>()?;
    let mut us = Vec::new();
    for row in run.rows.iter().filter(|r| r.tick % s.ticks_per_mpc() == 0) {
        let a = &mut agents[row.agent - 1];
        let t0 = std::time::Instant::now();
        let _ = a.control(row.tick, &row.x);
        us.push(t0.elapsed().as_secs_f64() * 1e6);
    }
    let p = |q: f64| swarm_core::metrics::percentile(&us, q);
    println!(
        "{} solves: p50 {:.0} µs, p90 {:.0} µs, p99 {:.0} µs, max {:.0} µs; J(t≥5) {:.4}",
        us.len(),
        p(50.0),
        p(90.0),
        p(99.0),
        p(100.0),
        run.cost.settled
    );
    Ok(())
}
