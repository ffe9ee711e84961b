//! The accuracy targets of Section 6.5 on the in-process closed loop (same agent code, same
//! sampled-data semantics as the multi-process run; `tests/` at the root checks that the two agree).

use swarm_core::mpc::MpcStatus;
use swarm_core::sim::{run_in_process, Row, RunData};
use swarm_core::Scenario;

const CH6: &str = include_str!("../../configs/ch6.toml");
const NUMERICAL: &str = include_str!("../../configs/ch6-numerical.toml");

fn run(text: &str, overrides: &[(&str, &str)]) -> RunData {
    let o: Vec<(String, String)> = overrides.iter().map(|(a, b)| (a.to_string(), b.to_string())).collect();
    run_in_process(&Scenario::from_toml_str(text, &o).expect("scenario")).expect("run")
}

fn worst(run: &RunData, from: f64, f: impl Fn(&Row) -> f64) -> f64 {
    run.rows.iter().filter(|r| r.t >= from - 1e-9).map(f).fold(0.0, f64::max)
}

fn estimation(r: &Row) -> f64 {
    r.xi_err.max(r.s_err).max(r.delta_err)
}

#[test]
fn ch6_meets_the_issue_targets_and_beats_the_feasible_law_after_5s() {
    let lmpc = run(CH6, &[]);
    let at10 = lmpc.rows.iter().filter(|r| (r.t - 10.0).abs() < 1e-9).map(|r| r.form_err).fold(0.0, f64::max);
    assert!(at10 <= 0.1, "form_err at 10 s = {at10}");
    assert!(worst(&lmpc, 15.0, |r| r.form_err) <= 0.01, "form_err after 15 s");
    assert!(worst(&lmpc, 12.0, estimation) <= 1e-3, "estimation after 12 s");
    assert_eq!(worst(&lmpc, 0.0, |r| r.u_violation), 0.0);
    let fallbacks = lmpc.mpc.iter().filter(|m| !m.status.is_solution()).count();
    assert!(fallbacks * 100 <= lmpc.mpc.len(), "{fallbacks} fallbacks of {}", lmpc.mpc.len());
    let law = run(CH6, &[("controller.kind", "fallback")]);
    assert!(law.mpc.iter().all(|m| m.status == MpcStatus::Baseline));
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
    assert_eq!(a.rows, b.rows);
    let c = run(NUMERICAL, &[("duration", "4.0"), ("seed", "2")]);
    assert_ne!(a.rows, c.rows);
}
