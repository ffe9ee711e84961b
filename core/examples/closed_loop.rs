//! Runs a scenario in one thread and prints error summaries: a tuning aid.
//! `cargo run --release -p swarm-core --example closed_loop -- configs/ch6.toml [path=value ...]`

use swarm_core::sim::run_in_process;
use swarm_core::Scenario;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let path = args.next().ok_or("usage: closed_loop FILE [path=value ...]")?;
    let overrides: Vec<(String, String)> = args.filter_map(|a| a.split_once('=').map(|(p, v)| (p.to_string(), v.to_string()))).collect();
    let s = Scenario::from_file(std::path::Path::new(&path), &overrides)?;
    let t0 = std::time::Instant::now();
    let run = run_in_process(&s)?;
    let wall = t0.elapsed().as_secs_f64();
    let m = s.n_agents();
    println!("wall {wall:.3} s for {} s simulated", s.duration);
    let window =
        |from: f64, f: &dyn Fn(&swarm_core::sim::Row) -> f64| run.rows.iter().filter(|r| r.t >= from - 1e-9).map(f).fold(0.0, f64::max);
    for probe in [1.0, 5.0, 6.0, 8.0, 10.0, 12.0, 15.0, 20.0, 25.0] {
        if probe > s.duration {
            break;
        }
        println!(
            "t≥{probe:>4}: form {:.2e} xi {:.2e} S {:.2e} Δ {:.2e} uviol {:.1e}",
            window(probe, &|r| r.form_err),
            window(probe, &|r| r.xi_err),
            window(probe, &|r| r.s_err),
            window(probe, &|r| r.delta_err),
            window(0.0, &|r| r.u_violation)
        );
    }
    let at = |t: f64| run.rows.iter().filter(|r| (r.t - t).abs() < 1e-9).map(|r| r.form_err).fold(0.0, f64::max);
    println!("form_err at t=10: {:.3e}", at(10.0));
    let fallbacks = run.mpc.iter().filter(|r| !r.status.is_solution() && r.status != swarm_core::mpc::MpcStatus::Baseline).count();
    println!(
        "mpc solves {} fallbacks {} ; J total {:.4} J(t≥5) {:.4} ; agents {m}",
        run.mpc.len(),
        fallbacks,
        run.cost.total,
        run.cost.settled
    );
    Ok(())
}
