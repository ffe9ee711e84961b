//! The bench's outputs: medians per (mode, N), the multi/in-process ratio, `bench.json`,
//! `bench.csv`, `bench.svg` and the Markdown table for the README.

use std::io::BufRead;
use std::path::Path;

use serde::Serialize;
use serde_json::json;
use swarm_core::metrics::percentile;
use swarm_record::columns::timeseries;

use crate::bench::{BenchArgs, Mode, Sample};
use crate::{bench_plot, write_json, CoordError};

/// Convergence criterion of issue 4: every agent's form_err over the last 10 s.
pub const FORM_ERR_LIMIT: f64 = 0.01;

/// Medians over the repeats of one (mode, N).
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    pub mode: Mode,
    pub agents: usize,
    pub repeats: usize,
    pub wall_s: f64,
    pub wall_per_sim_s: f64,
    pub real_time_factor: f64,
    pub tick_p50_us: f64,
    pub tick_p99_us: f64,
    pub period_p50_us: f64,
    pub period_p99_us: f64,
    pub solve_p50_us: f64,
    pub solve_p99_us: f64,
    /// Thread CPU time of the solves: the wall time less preemption.
    pub solve_cpu_p50_us: f64,
    pub solve_cpu_p99_us: f64,
    pub overhead_p50_us: Option<f64>,
    pub overhead_mean_us: Option<f64>,
    pub rss_coordinator_mb: f64,
    pub rss_world_mb: f64,
    pub rss_agent_max_mb: f64,
    pub rss_total_mb: f64,
    pub shm_mb: f64,
    pub shm_files: f64,
    pub max_fds: f64,
    pub messages_per_s: f64,
    /// Worst over the repeats.
    pub tail_form_err: f64,
    pub converged: bool,
    #[serde(rename = "J")]
    pub cost_j: f64,
    /// Median wall of this mode over the in-process one at the same N (multi and zenoh rows).
    pub wall_ratio_vs_in_process: Option<f64>,
    /// Median wall over the shared-memory processes' at the same N (zenoh rows).
    pub wall_ratio_vs_shm: Option<f64>,
    /// User + system CPU of the run, s.
    pub cpu_s: Option<f64>,
    /// CPU ÷ (agents × ticks), µs.
    pub cpu_per_agent_tick_us: Option<f64>,
    /// The one-thread in-process run's CPU per agent-tick at the same N (process rows).
    pub floor_us_per_agent_tick: Option<f64>,
    /// (CPU of the processes − CPU in process) ÷ agent-ticks, µs (process rows).
    pub overhead_cpu_us_per_agent_tick: Option<f64>,
    /// Peak memory, MB: processes and shared memory, `summary.json` → `memory` (Σ RssAnon + RssFile once + /dev/shm);
    /// in process, the coordinator's peak RSS.
    pub peak_memory_mb: f64,
}

fn med(v: impl Iterator<Item = f64>) -> f64 {
    let v: Vec<f64> = v.filter(|x| x.is_finite()).collect();
    percentile(&v, 50.0)
}

fn aggregate(mode: Mode, n: usize, s: &[&Sample]) -> Row {
    let m = |f: &dyn Fn(&Sample) -> f64| med(s.iter().map(|x| f(x)));
    let opt = |f: &dyn Fn(&Sample) -> Option<f64>| {
        let v: Vec<f64> = s.iter().filter_map(|x| f(x)).collect();
        (!v.is_empty()).then(|| percentile(&v, 50.0))
    };
    let mb = |kb: u64| kb as f64 / 1024.0;
    let wall = m(&|x| x.wall_s);
    let sim = m(&|x| x.simulated_s);
    let tail = s.iter().map(|x| x.tail_form_err).fold(0.0, f64::max);
    Row {
        mode,
        agents: n,
        repeats: s.len(),
        wall_s: wall,
        wall_per_sim_s: wall / sim,
        real_time_factor: sim / wall,
        tick_p50_us: m(&|x| x.tick_p50_us),
        tick_p99_us: m(&|x| x.tick_p99_us),
        period_p50_us: m(&|x| x.period_p50_us),
        period_p99_us: m(&|x| x.period_p99_us),
        solve_p50_us: m(&|x| x.solve_p50_us),
        solve_p99_us: m(&|x| x.solve_p99_us),
        solve_cpu_p50_us: m(&|x| x.solve_cpu_p50_us),
        solve_cpu_p99_us: m(&|x| x.solve_cpu_p99_us),
        overhead_p50_us: opt(&|x| x.overhead_p50_us),
        overhead_mean_us: opt(&|x| x.overhead_mean_us),
        rss_coordinator_mb: m(&|x| mb(x.rss_coordinator_kb)),
        rss_world_mb: m(&|x| mb(x.rss_world_kb)),
        rss_agent_max_mb: m(&|x| mb(x.rss_agent_max_kb)),
        rss_total_mb: m(&|x| mb(x.rss_total_kb)),
        shm_mb: m(&|x| x.shm_bytes as f64 / 1e6),
        shm_files: m(&|x| x.shm_files as f64),
        max_fds: m(&|x| x.max_fds as f64),
        messages_per_s: m(&|x| x.messages as f64 / x.wall_s),
        tail_form_err: tail,
        converged: tail <= FORM_ERR_LIMIT,
        cost_j: m(&|x| x.cost_j),
        wall_ratio_vs_in_process: None,
        wall_ratio_vs_shm: None,
        // Each sample's figure is of one repeat (the overhead against that repeat's in-process
        // run): the median of those, not a ratio of medians.
        cpu_s: opt(&|x| x.cpu_s),
        cpu_per_agent_tick_us: opt(&|x| x.cpu_per_agent_tick_us),
        floor_us_per_agent_tick: opt(&|x| x.floor_us_per_agent_tick),
        overhead_cpu_us_per_agent_tick: opt(&|x| x.overhead_cpu_us_per_agent_tick),
        peak_memory_mb: m(&|x| x.peak_memory_bytes as f64 / 1e6),
    }
}

/// The bench's result document.
pub struct Doc {
    pub rows: Vec<Row>,
    meta: serde_json::Value,
    samples: Vec<(Mode, Sample)>,
}

impl Doc {
    pub fn new(b: &BenchArgs, samples: &[(Mode, Sample)], bench_wall: f64) -> Doc {
        let mut rows = Vec::new();
        for &n in &b.agents {
            for mode in [Mode::Multi, Mode::Zenoh, Mode::InProcess] {
                let s: Vec<&Sample> = samples.iter().filter(|(m, x)| *m == mode && x.agents == n).map(|(_, x)| x).collect();
                if !s.is_empty() {
                    rows.push(aggregate(mode, n, &s));
                }
            }
        }
        let wall_of =
            |rows: &[Row], mode| -> Vec<(usize, f64)> { rows.iter().filter(|r| r.mode == mode).map(|r| (r.agents, r.wall_s)).collect() };
        let (base, shm) = (wall_of(&rows, Mode::InProcess), wall_of(&rows, Mode::Multi));
        let ratio = |of: &[(usize, f64)], r: &Row| of.iter().find(|(n, _)| *n == r.agents).map(|(_, w)| r.wall_s / w);
        for r in rows.iter_mut().filter(|r| r.mode != Mode::InProcess) {
            r.wall_ratio_vs_in_process = ratio(&base, r);
            if r.mode == Mode::Zenoh {
                r.wall_ratio_vs_shm = ratio(&shm, r);
            }
        }
        let meta = json!({
            "command": std::env::args().collect::<Vec<_>>().join(" "),
            "graph": b.graph.display().to_string(),
            "duration": b.duration,
            "repeat": b.repeat,
            "cores": std::thread::available_parallelism().map(|n| n.get()).unwrap_or(0),
            "load_average": std::fs::read_to_string("/proc/loadavg").unwrap_or_default().trim(),
            "bench_wall_s": bench_wall,
        });
        Doc { rows, meta, samples: samples.to_vec() }
    }

    /// Writes bench.json, bench.csv, bench.svg into `dir`.
    pub fn write(&self, dir: &Path) -> Result<(), CoordError> {
        std::fs::create_dir_all(dir).map_err(|e| CoordError::io(dir, e))?;
        let samples: Vec<serde_json::Value> = self.samples.iter().map(|(m, s)| json!({ "mode": m, "sample": s })).collect();
        write_json(&dir.join("bench.json"), &json!({ "meta": self.meta, "rows": self.rows, "samples": samples }))?;
        let csv = dir.join("bench.csv");
        let mut w = csv::Writer::from_path(&csv).map_err(|e| CoordError::io(&csv, std::io::Error::other(e)))?;
        for r in &self.rows {
            w.serialize(r).map_err(|e| CoordError::io(&csv, std::io::Error::other(e)))?;
        }
        w.flush().map_err(|e| CoordError::io(&csv, e))?;
        let svg = dir.join("bench.svg");
        std::fs::write(&svg, bench_plot::svg(&self.rows)).map_err(|e| CoordError::io(&svg, e))
    }

    /// The table of medians, Markdown.
    pub fn markdown(&self) -> String {
        let mut out = String::from(
            "| mode | N | wall s | wall/sim s | RTF | δ-period p50 µs | δ-period p99 µs | solve p50 µs | solve p99 µs | solve CPU p50 / p99 µs | overhead/tick p50 µs | CPU s | CPU/agent-tick µs | CPU overhead/agent-tick µs | peak memory MB | RSS world MB | RSS agent MB | shm MB | msgs/s | /in-proc | zenoh/shm | max form_err last 10 s |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
        );
        let o = |v: Option<f64>, p: usize| v.map_or("–".into(), |x| format!("{x:.p$}"));
        for r in &self.rows {
            let mode = match r.mode {
                Mode::Multi => "multi",
                Mode::Zenoh => "zenoh",
                Mode::InProcess => "in-proc",
            };
            out.push_str(&format!(
                "| {mode} | {} | {:.3} | {:.4} | {:.1} | {:.0} | {:.0} | {:.0} | {:.0} | {:.0} / {:.0} | {} | {} | {} | {} | {:.1} | {:.1} | {:.1} | {:.2} | {:.0} | {} | {} | {:.2e} |\n",
                r.agents, r.wall_s, r.wall_per_sim_s, r.real_time_factor, r.period_p50_us, r.period_p99_us, r.solve_p50_us, r.solve_p99_us,
                r.solve_cpu_p50_us, r.solve_cpu_p99_us, o(r.overhead_p50_us, 0), o(r.cpu_s, 3), o(r.cpu_per_agent_tick_us, 1), o(r.overhead_cpu_us_per_agent_tick, 1), r.peak_memory_mb, r.rss_world_mb, r.rss_agent_max_mb, r.shm_mb, r.messages_per_s,
                o(r.wall_ratio_vs_in_process, 2), o(r.wall_ratio_vs_shm, 2), r.tail_form_err
            ));
        }
        out
    }
}

/// Largest form_err of any agent at t ≥ `from` in a `timeseries.csv` (NaN if unreadable).
pub fn tail_form_err(path: &Path, from: f64) -> f64 {
    let Ok(f) = std::fs::File::open(path) else { return f64::NAN };
    let at = |name| timeseries::position(name).unwrap_or(usize::MAX);
    let (t_at, e_at) = (at(timeseries::T), at(timeseries::FORM_ERR));
    let mut worst = 0.0f64;
    for line in std::io::BufReader::new(f).lines().skip(1).map_while(Result::ok) {
        let t: f64 = line.split(',').nth(t_at).and_then(|v| v.parse().ok()).unwrap_or(f64::NAN);
        if t + 1e-9 < from {
            continue;
        }
        let e: f64 = line.split(',').nth(e_at).and_then(|v| v.parse().ok()).unwrap_or(f64::INFINITY);
        worst = worst.max(e);
    }
    worst
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bench::cpu_over_floor;

    fn sample(repeat: usize, cpu_s: f64) -> Sample {
        let mut s = Sample { agents: 10, repeat, ticks: 100, wall_s: 1.0, simulated_s: 1.0, cpu_s: Some(cpu_s), ..Sample::default() };
        s.cpu_per_agent_tick_us = crate::bench_cpu::per_agent_tick_us(cpu_s, 1000.0);
        s
    }

    #[test]
    fn cpu_overhead_is_the_median_of_the_repeats_differences() {
        // 10 agents × 100 ticks = 1000 agent-ticks: 1 s of CPU is 1000 µs per agent-tick.
        let (multi_cpu, base_cpu) = ([1.0, 3.0, 2.0], [0.5, 2.5, 0.5]);
        let base: Vec<Sample> = base_cpu.iter().enumerate().map(|(r, &c)| sample(r, c)).collect();
        let multi: Vec<Sample> = multi_cpu
            .iter()
            .zip(&base)
            .enumerate()
            .map(|(r, (&c, b))| {
                let mut m = sample(r, c);
                cpu_over_floor(&mut m, b);
                m
            })
            .collect();
        let row = aggregate(Mode::Multi, 10, &multi.iter().collect::<Vec<_>>());
        // Per repeat 500, 500, 1500 µs: median 500 (the difference of the medians would be 1500).
        assert_eq!(row.overhead_cpu_us_per_agent_tick, Some(500.0));
        assert_eq!(row.cpu_s, Some(2.0));
        assert_eq!(row.cpu_per_agent_tick_us, Some(2000.0));
        assert_eq!(row.floor_us_per_agent_tick, Some(500.0));
        let floor = aggregate(Mode::InProcess, 10, &base.iter().collect::<Vec<_>>());
        assert_eq!((floor.cpu_per_agent_tick_us, floor.overhead_cpu_us_per_agent_tick), (Some(500.0), None));
    }

    #[test]
    fn no_overhead_between_runs_of_different_work() {
        let base = sample(0, 0.5);
        let mut multi = Sample { ticks: 50, ..sample(0, 1.0) };
        cpu_over_floor(&mut multi, &base);
        assert_eq!(multi.overhead_cpu_us_per_agent_tick, None);
        assert_eq!(multi.floor_us_per_agent_tick, Some(500.0));
    }
}
