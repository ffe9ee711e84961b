//! `summary.json` and the table on stdout.

use serde_json::{json, Value};
use swarm_core::metrics::percentile;
use swarm_core::Scenario;

use swarm_lockstep::health::HealthLog;
use swarm_lockstep::rows::{AgentStats, Collector, Errors};

use crate::process_faults::ProcessFaults;
use crate::session::Counters;

/// Exit code of a run that completed but was degraded: a process fault removed an agent, a
/// receiver rejected data (corrupted, duplicated, stale-by-sequence, non-finite, malformed), or
/// a wall-clock solver limit ended a solve (`max_time`).
pub const EXIT_DEGRADED: u8 = 3;

/// Timing of a finished run.
#[derive(Debug, Clone, Copy)]
pub struct Timing {
    /// Wall time from spawning the children to their exit, s.
    pub wall: f64,
    /// Simulated time t_K, s.
    pub simulated: f64,
}

fn errors(e: &Errors) -> Value {
    json!({ "form_err": e.form_err, "xi_err": e.xi_err, "S_err": e.s_err, "delta_err": e.delta_err })
}

fn spread(v: &[f64]) -> Value {
    json!({ "p50": percentile(v, 50.0), "p99": percentile(v, 99.0), "max": v.iter().copied().fold(f64::NAN, f64::max) })
}

fn agent(i: usize, s: &AgentStats) -> Value {
    json!({
        "agent": i + 1,
        "final": errors(&s.last),
        "initial": errors(&s.initial),
        "worst": errors(&s.worst),
        "max_u_violation": s.max_u_violation,
        "mpc_solves": s.solves,
        "fallbacks": s.fallbacks,
        "solve_us": spread(&s.solve_us),
        "msgs_sent": s.msgs_sent,
        "msgs_received": s.msgs_received,
    })
}

/// The whole summary document.
pub fn summary(scenario: &Scenario, prefix: &str, c: &Collector, counters: &Counters, t: Timing) -> Value {
    let all_solves: Vec<f64> = c.stats.iter().flat_map(|s| s.solve_us.iter().copied()).collect();
    let walls: Vec<f64> = c.tick_wall_us.iter().copied().skip(1).collect();
    json!({
        "scenario": scenario.name,
        "seed": scenario.seed,
        "agents": scenario.n_agents(),
        "prefix": prefix,
        "ticks": scenario.ticks() + 1,
        "simulated_time": t.simulated,
        "wall_time": t.wall,
        "real_time_factor": t.simulated / t.wall.max(1e-9),
        "lockstep": {
            "tick_wall_us_p50": percentile(&walls, 50.0),
            "tick_wall_us_p99": percentile(&walls, 99.0),
            "tick_wall_us_max": walls.iter().copied().fold(f64::NAN, f64::max),
            "ticks_measured": walls.len(),
        },
        "per_agent": c.stats.iter().enumerate().map(|(i, s)| agent(i, s)).collect::<Vec<_>>(),
        "max_u_violation": c.stats.iter().map(|s| s.max_u_violation).fold(0.0, f64::max),
        "mpc": {
            "solves": c.stats.iter().map(|s| s.solves).sum::<u64>(),
            "fallbacks": c.stats.iter().map(|s| s.fallbacks).sum::<u64>(),
            "solve_us": spread(&all_solves),
        },
        "messages": {
            "agents_sent": c.stats.iter().map(|s| s.msgs_sent).sum::<u64>(),
            "agents_received": c.stats.iter().map(|s| s.msgs_received).sum::<u64>(),
            "world_sent": counters.world_sent,
            "world_received": counters.world_received,
            "coordinator_sent": counters.sent,
            "coordinator_received": counters.received,
            "lost_rows": c.lost,
        },
        "cost": { "J": c.cost.total, "J_settled": c.cost.settled, "settled_from": c.cost.settled_from },
        "scenario_resolved": serde_json::to_value(scenario).unwrap_or(Value::Null),
    })
}

/// The short table printed on stdout.
pub fn table(c: &Collector, t: Timing) -> String {
    let mut out = String::from("agent  final form_err  worst form_err  final xi_err  fallbacks  p99 solve µs\n");
    for (i, s) in c.stats.iter().enumerate() {
        out.push_str(&format!(
            "{:>5}  {:>14.4e}  {:>14.4e}  {:>12.4e}  {:>9}  {:>12.0}\n",
            i + 1,
            s.last.form_err,
            s.worst.form_err,
            s.last.xi_err,
            s.fallbacks,
            percentile(&s.solve_us, 99.0)
        ));
    }
    let walls: Vec<f64> = c.tick_wall_us.iter().copied().skip(1).collect();
    out.push_str(&format!("J = {:.6e}   (from t = {} s: {:.6e})\n", c.cost.total, c.cost.settled_from, c.cost.settled));
    out.push_str(&format!(
        "simulated {:.2} s in {:.3} s wall (real-time factor {:.1}); lockstep tick p50 {:.0} µs, p99 {:.0} µs\n",
        t.simulated,
        t.wall,
        t.simulated / t.wall.max(1e-9),
        percentile(&walls, 50.0),
        percentile(&walls, 99.0)
    ));
    out
}

/// What a run's supervisor knows of the agents' fates: the executed process faults, and per
/// agent the ticks it had no command of its own; the world's count of held inputs.
pub struct FateRecord<'a> {
    pub faults: &'a ProcessFaults,
    pub held: &'a [u64],
    pub world_held_inputs: u64,
}

/// `summary.json` → `faults`: each agent's fate, each edge's counters, and the run's outcome
/// (`outcome.exit_code`: 0 clean, 3 degraded). The same for the processes and in process.
pub fn faults_json(scenario: &Scenario, fates: &FateRecord<'_>, c: &Collector, health: Option<&HealthLog>) -> Value {
    let m = scenario.n_agents();
    let (isolated, absent) = health.map_or((vec![0; m], vec![0; m]), |h| (h.isolated_ticks.clone(), h.absent_ticks.clone()));
    let agents = fates.faults.json(&isolated, &absent, fates.held);
    let rejected = health.map_or(0, HealthLog::rejected);
    let mut reasons = Vec::new();
    if fates.faults.any_removed() {
        reasons.push("a process fault removed an agent".to_string());
    }
    reasons.extend(degraded_reasons(scenario, c, rejected, &isolated));
    json!({
        "agents": agents,
        "links": health.map_or(Value::Null, |h| h.edges_json(scenario.timing.comm_dt)),
        "rejected_total": rejected,
        "inputs_held_by_world": fates.world_held_inputs,
        "absent_rows": c.absent_rows,
        "staleness_ticks": scenario.degraded.staleness_ticks,
        "outcome": outcome(reasons),
    })
}

fn outcome(reasons: Vec<String>) -> Value {
    let code = if reasons.is_empty() { 0 } else { EXIT_DEGRADED };
    json!({ "exit_code": code, "degraded": code != 0, "reasons": reasons })
}

/// Why a run that completed is still degraded, besides removed agents: rejected data,
/// non-finite metrics, an agent cut off from the leader for the whole run, a wall-clock limit.
fn degraded_reasons(scenario: &Scenario, c: &Collector, rejected: u64, isolated: &[u64]) -> Vec<String> {
    let mut reasons = Vec::new();
    if rejected > 0 {
        reasons.push("receivers rejected data".into());
    }
    let non_finite: u64 = c.stats.iter().map(|s| s.non_finite_rows).sum();
    if non_finite > 0 || !c.cost.total.is_finite() || !c.cost.settled.is_finite() {
        reasons.push(format!(
            "non-finite metrics ({non_finite} rows; J = {}, J from t = {} s = {})",
            c.cost.total, c.cost.settled_from, c.cost.settled
        ));
    }
    let ticks = scenario.ticks() + 1;
    let cut_off: Vec<String> = isolated.iter().enumerate().filter(|&(_, &t)| t >= ticks).map(|(i, _)| (i + 1).to_string()).collect();
    if !cut_off.is_empty() {
        reasons.push(format!("agent(s) {} isolated from the leader for the whole run", cut_off.join(", ")));
    }
    // A wall-clock limit makes results depend on machine load (controller.solver.time_limit).
    let timed_out: u64 = c.stats.iter().map(|s| s.max_time).sum();
    if timed_out > 0 {
        reasons.push(format!("a wall-clock solver limit decided {timed_out} solves"));
    }
    reasons
}

/// Top-level `complete`, `status`, `exit_code` and `incomplete_reason` of `summary.json`: a
/// completed run is `completed` (exit 0) or `degraded` (exit 3, reasons in
/// `faults.outcome.reasons`); a run that ended early is `failed` (1) or `interrupted` (130).
pub fn set_status(doc: &mut Value, error: Option<&crate::CoordError>) {
    let (complete, status, code, reason) = match error {
        None => {
            let code = doc["faults"]["outcome"]["exit_code"].as_u64().unwrap_or(0);
            (true, if code == 0 { "completed" } else { "degraded" }, code, Value::Null)
        }
        Some(e) => {
            let code = u64::from(e.exit_code());
            (false, if code == 130 { "interrupted" } else { "failed" }, code, json!(e.to_string()))
        }
    };
    doc["complete"] = json!(complete);
    doc["status"] = json!(status);
    doc["exit_code"] = json!(code);
    doc["incomplete_reason"] = reason;
}

/// The summary of a run that ended before it could collect anything (or whose collector could
/// not be built): the scenario, and why it did not complete.
pub fn incomplete(scenario: &Scenario, prefix: &str, error: &crate::CoordError) -> Value {
    let mut doc =
        json!({ "scenario": scenario.name, "seed": scenario.seed, "agents": scenario.n_agents(), "prefix": prefix, "simulated_time": 0.0 });
    set_status(&mut doc, Some(error));
    doc
}

/// Extra table lines when faults happened.
pub fn faults_table(faults: &Value) -> String {
    let mut out = String::new();
    for a in faults["agents"].as_array().into_iter().flatten().filter(|a| a["fate"] != "ok" || a["removed"] != 0) {
        out.push_str(&format!(
            "agent {} fate: {} ({} removal(s), {} restart(s))\n",
            a["agent"],
            a["fate"].as_str().unwrap_or("?"),
            a["removed"],
            a["restarts"]
        ));
    }
    if faults["rejected_total"].as_u64().unwrap_or(0) > 0 {
        out.push_str(&format!("rejected samples: {}\n", faults["rejected_total"]));
    }
    if faults["outcome"]["degraded"] == true {
        let reasons: Vec<&str> = faults["outcome"]["reasons"].as_array().into_iter().flatten().filter_map(Value::as_str).collect();
        out.push_str(&format!("degraded run (exit {EXIT_DEGRADED}): {}\n", reasons.join("; ")));
    }
    out
}
