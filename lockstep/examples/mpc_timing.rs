//! Times every LMPC instant of a run of the shipped lockstep on one thread (the solve times of
//! `mpc.csv`): `cargo run --release -p swarm-lockstep --example mpc_timing -- configs/ch6.toml [path=value ...]`

use swarm_core::Scenario;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let path = args.next().ok_or("usage: mpc_timing FILE [path=value ...]")?;
    let overrides: Vec<(String, String)> = args.filter_map(|a| a.split_once('=').map(|(p, v)| (p.to_string(), v.to_string()))).collect();
    let s = Scenario::from_file(std::path::Path::new(&path), &overrides)?;
    let dir = std::env::temp_dir().join(format!("mpc-timing-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let (collector, _) = swarm_lockstep::run_into(&s, &dir, 1)?;
    std::fs::remove_dir_all(&dir).ok();
    let us: Vec<f64> = collector.stats.iter().flat_map(|a| a.solve_us.iter().copied()).collect();
    let p = |q: f64| swarm_core::metrics::percentile(&us, q);
    println!(
        "{} solves: p50 {:.0} µs, p90 {:.0} µs, p99 {:.0} µs, max {:.0} µs; J(t≥5) {:.4}",
        us.len(),
        p(50.0),
        p(90.0),
        p(99.0),
        p(100.0),
        collector.cost.settled
    );
    Ok(())
}
