//! The accuracy targets of Section 6.5 on the shipped closed loop: the lockstep's in-process
//! scheduler, whose `timeseries.csv` is byte-identical to the multi-process run's
//! (`tests/issue_4_inprocess_identical.rs` at the root). The rows are read back from the files
//! the run wrote.

use std::path::PathBuf;

use swarm_core::metrics::ClosedLoopCost;
use swarm_core::mpc::MpcStatus;
use swarm_core::Scenario;
use swarm_lockstep::run_into;

const CH6: &str = include_str!("../../configs/ch6.toml");
const NUMERICAL: &str = include_str!("../../configs/ch6-numerical.toml");

/// One `timeseries.csv` row's errors.
#[derive(Debug, Clone, PartialEq)]
struct Row {
    t: f64,
    form_err: f64,
    xi_err: f64,
    s_err: f64,
    delta_err: f64,
    u_violation: f64,
}

struct Run {
    rows: Vec<Row>,
    /// `mpc.csv`'s status column.
    statuses: Vec<String>,
    cost: ClosedLoopCost,
    timeseries: Vec<u8>,
}

fn run(text: &str, overrides: &[(&str, &str)]) -> Run {
    let o: Vec<(String, String)> = overrides.iter().map(|(a, b)| (a.to_string(), b.to_string())).collect();
    let s = Scenario::from_toml_str(text, &o).expect("scenario");
    let dir = scratch();
    let (collector, _) = run_into(&s, &dir, 1).expect("run");
    let timeseries = std::fs::read(dir.join("timeseries.csv")).expect("timeseries.csv");
    let mut ts = csv::Reader::from_reader(timeseries.as_slice());
    let rows = ts
        .records()
        .map(|r| {
            let r = r.expect("row");
            let f = |n: usize| r[n].parse::<f64>().expect("number");
            Row { t: f(0), form_err: f(2), xi_err: f(3), s_err: f(4), delta_err: f(5), u_violation: f(6) }
        })
        .collect();
    let mut mpc = csv::Reader::from_path(dir.join("mpc.csv")).expect("mpc.csv");
    let statuses = mpc.records().map(|r| r.expect("row")[2].to_string()).collect();
    std::fs::remove_dir_all(&dir).ok();
    Run { rows, statuses, cost: collector.cost, timeseries }
}

fn scratch() -> PathBuf {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static N: AtomicUsize = AtomicUsize::new(0);
    let dir = std::env::temp_dir().join(format!("ch6-targets-{}-{}", std::process::id(), N.fetch_add(1, Ordering::Relaxed)));
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

fn worst(run: &Run, from: f64, f: impl Fn(&Row) -> f64) -> f64 {
    run.rows.iter().filter(|r| r.t >= from - 1e-9).map(f).fold(0.0, f64::max)
}

fn estimation(r: &Row) -> f64 {
    r.xi_err.max(r.s_err).max(r.delta_err)
}

fn is_solution(name: &str) -> bool {
    (0..=u8::MAX).filter_map(MpcStatus::from_code).find(|s| s.name() == name).is_some_and(MpcStatus::is_solution)
}

#[test]
fn ch6_meets_the_issue_targets_and_beats_the_feasible_law_after_5s() {
    let lmpc = run(CH6, &[]);
    let at10 = lmpc.rows.iter().filter(|r| (r.t - 10.0).abs() < 1e-9).map(|r| r.form_err).fold(0.0, f64::max);
    assert!(at10 <= 0.1, "form_err at 10 s = {at10}");
    assert!(worst(&lmpc, 15.0, |r| r.form_err) <= 0.01, "form_err after 15 s");
    assert!(worst(&lmpc, 12.0, estimation) <= 1e-3, "estimation after 12 s");
    assert_eq!(worst(&lmpc, 0.0, |r| r.u_violation), 0.0);
    let fallbacks = lmpc.statuses.iter().filter(|s| !is_solution(s)).count();
    assert!(fallbacks * 100 <= lmpc.statuses.len(), "{fallbacks} fallbacks of {}", lmpc.statuses.len());
    let law = run(CH6, &[("controller.kind", "fallback")]);
    assert!(law.statuses.iter().all(|s| s == "baseline"), "{:?}", law.statuses.first());
    assert!(lmpc.cost.settled <= law.cost.settled, "J(t≥5): LMPC {} vs law {}", lmpc.cost.settled, law.cost.settled);
}

#[test]
fn numerical_example_meets_the_issue_targets_and_beats_the_feasible_law_after_5s() {
    let lmpc = run(NUMERICAL, &[]);
    assert!(worst(&lmpc, 8.0, |r| r.form_err) <= 0.01, "form_err after 8 s = {}", worst(&lmpc, 8.0, |r| r.form_err));
    assert!(worst(&lmpc, 6.0, estimation) <= 1e-3, "estimation after 6 s = {}", worst(&lmpc, 6.0, estimation));
    assert_eq!(worst(&lmpc, 0.0, |r| r.u_violation), 0.0);
    let law = run(NUMERICAL, &[("controller.kind", "fallback")]);
    assert!(lmpc.cost.settled <= law.cost.settled, "J(t≥5): LMPC {} vs law {}", lmpc.cost.settled, law.cost.settled);
}

#[test]
fn zero_order_hold_leaves_the_documented_lag() {
    // The reason `observer.hold = "model"` is the default: a zero-order hold of the neighbours'
    // estimates leaves ξ̂ lagging by about |ξ̇₀|·comm_dt/2.
    let zoh = run(CH6, &[("observer.hold", "zoh"), ("duration", "15.0")]);
    let lag = worst(&zoh, 12.0, |r| r.xi_err);
    assert!(lag > 5e-3 && lag < 0.1, "ZOH lag {lag}");
}

#[test]
fn reruns_are_bitwise_identical_and_the_seed_matters() {
    let a = run(NUMERICAL, &[("duration", "4.0")]);
    let b = run(NUMERICAL, &[("duration", "4.0")]);
    assert_eq!(a.timeseries, b.timeseries);
    let c = run(NUMERICAL, &[("duration", "4.0"), ("seed", "2")]);
    assert_ne!(a.timeseries, c.timeseries);
}
