//! Runs a scenario through the shipped lockstep on one thread and prints error summaries: a
//! tuning aid.
//! `cargo run --release -p swarm-lockstep --example closed_loop -- configs/ch6.toml [path=value ...]`

use swarm_core::Scenario;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let path = args.next().ok_or("usage: closed_loop FILE [path=value ...]")?;
    let overrides: Vec<(String, String)> = args.filter_map(|a| a.split_once('=').map(|(p, v)| (p.to_string(), v.to_string()))).collect();
    let s = Scenario::from_file(std::path::Path::new(&path), &overrides)?;
    let dir = std::env::temp_dir().join(format!("closed-loop-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let t0 = std::time::Instant::now();
    let (collector, _) = swarm_lockstep::run_into(&s, &dir, 1)?;
    let wall = t0.elapsed().as_secs_f64();
    // (t, [form, xi, S, Δ, u_violation]) of every row.
    let mut rows: Vec<(f64, [f64; 5])> = Vec::new();
    for line in std::fs::read_to_string(dir.join("timeseries.csv"))?.lines().skip(1) {
        let v: Vec<f64> = line.split(',').take(7).map(|x| x.parse().unwrap_or(f64::NAN)).collect();
        rows.push((v[0], [v[2], v[3], v[4], v[5], v[6]]));
    }
    std::fs::remove_dir_all(&dir).ok();
    println!("wall {wall:.3} s for {} s simulated", s.duration);
    let window = |from: f64, c: usize| rows.iter().filter(|r| r.0 >= from - 1e-9).map(|r| r.1[c]).fold(0.0, f64::max);
    for probe in [1.0, 5.0, 6.0, 8.0, 10.0, 12.0, 15.0, 20.0, 25.0] {
        if probe > s.duration {
            break;
        }
        println!(
            "t≥{probe:>4}: form {:.2e} xi {:.2e} S {:.2e} Δ {:.2e} uviol {:.1e}",
            window(probe, 0),
            window(probe, 1),
            window(probe, 2),
            window(probe, 3),
            window(0.0, 4)
        );
    }
    let solves: u64 = collector.stats.iter().map(|a| a.solves).sum();
    let fallbacks: u64 = collector.stats.iter().map(|a| a.fallbacks).sum();
    println!(
        "mpc solves {solves} fallbacks {fallbacks} ; J total {:.4} J(t≥5) {:.4} ; agents {}",
        collector.cost.total,
        collector.cost.settled,
        s.n_agents()
    );
    Ok(())
}
