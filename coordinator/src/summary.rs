//! `summary.json` and the table on stdout.

use swarm_core::metrics::percentile;
use swarm_core::Scenario;
use swarm_record::summary::{
    AgentSummary, Chapter3Summary, Cost, Fate, FaultOutcome, FaultResponse, Faults, Lockstep, Messages, MpcTotals, Results, RunEnd,
    SixDofSummary, Spread,
};
use swarm_record::{Outcome, Summary, SCHEMA_VERSION};

use swarm_lockstep::health::HealthLog;
use swarm_lockstep::rows::{AgentStats, Collector, SixDofStats};

use crate::process_faults::ProcessFaults;
use crate::session::Counters;

/// Timing of a finished run.
#[derive(Debug, Clone, Copy)]
pub struct Timing {
    /// Wall time from spawning the children to their exit, s.
    pub wall: f64,
    /// Simulated time t_K, s.
    pub simulated: f64,
}

fn spread(v: &[f64]) -> Spread {
    Spread { p50: percentile(v, 50.0), p99: percentile(v, 99.0), max: v.iter().copied().fold(f64::NAN, f64::max) }
}

fn six_dof(s: &SixDofStats) -> SixDofSummary {
    SixDofSummary {
        rotor_saturation_s: s.rotor_saturation_s,
        rotor_saturation_after_2s: s.rotor_saturation_after_2s,
        thrust_min: s.thrust_min,
        thrust_max: s.thrust_max,
        actuator_faults: s
            .faults
            .iter()
            .map(|f| FaultResponse { t_fault: f.t_fault, peak_pos_err: f.peak_pos_err, returned_within_0_1m_at: f.returned_at })
            .collect(),
    }
}

fn chapter3(s: &swarm_lockstep::rows::Chapter3Stats) -> Chapter3Summary {
    Chapter3Summary {
        track_err_initial: s.track_err_initial,
        track_err_final: s.track_err_final,
        track_err_mean_last_10s: s.mean_last_10s(),
        track_err_peak_after_fault: s.peak_after_fault,
        max_uc_violation: s.max_uc_violation,
        max_ua_violation: s.max_ua_violation,
        theta_hat_final: s.theta_hat.clone(),
        offset_hat_final: s.offset_hat.clone(),
    }
}

fn agent(i: usize, s: &AgentStats, six: Option<&SixDofStats>, c3: Option<&swarm_lockstep::rows::Chapter3Stats>) -> AgentSummary {
    AgentSummary {
        agent: i + 1,
        last: s.last.into(),
        initial: s.initial.into(),
        worst: s.worst.into(),
        max_u_violation: s.max_u_violation,
        mpc_solves: s.solves,
        fallbacks: s.fallbacks,
        solve_us: spread(&s.solve_us),
        solve_cpu_us: Some(spread(&s.solve_cpu_us)),
        msgs_sent: s.msgs_sent,
        msgs_received: s.msgs_received,
        six_dof: six.map(six_dof),
        chapter3: c3.map(chapter3),
    }
}

/// The summary header every run has, even one that collected nothing; `end` is set last
/// ([`set_status`]).
fn header(scenario: &Scenario, prefix: &str, simulated: f64) -> Summary {
    Summary {
        schema_version: SCHEMA_VERSION,
        end: RunEnd::new(Outcome::Completed, None),
        scenario: scenario.name.clone(),
        seed: scenario.seed,
        agents: scenario.n_agents(),
        prefix: prefix.to_string(),
        simulated_time: simulated,
        mode: None,
        results: None,
    }
}

/// The whole summary document of a run that collected rows, the same for the processes and in
/// process (the caller adds `mode` and `preflight`, then [`set_status`]).
pub fn summary(scenario: &Scenario, prefix: &str, c: &Collector, counters: &Counters, t: Timing, faults: Faults) -> Summary {
    let all_solves: Vec<f64> = c.stats.iter().flat_map(|s| s.solve_us.iter().copied()).collect();
    let all_solves_cpu: Vec<f64> = c.stats.iter().flat_map(|s| s.solve_cpu_us.iter().copied()).collect();
    let walls: Vec<f64> = c.tick_wall_us.iter().copied().skip(1).collect();
    let results = Results {
        ticks: scenario.ticks() + 1,
        wall_time: t.wall,
        real_time_factor: t.simulated / t.wall.max(1e-9),
        lockstep: Lockstep {
            tick_wall_us_p50: percentile(&walls, 50.0),
            tick_wall_us_p99: percentile(&walls, 99.0),
            tick_wall_us_max: walls.iter().copied().fold(f64::NAN, f64::max),
            ticks_measured: walls.len(),
        },
        per_agent: c.stats.iter().enumerate().map(|(i, s)| agent(i, s, c.six_dof_stats(i), c.chapter3_stats(i))).collect(),
        max_u_violation: c.stats.iter().map(|s| s.max_u_violation).fold(0.0, f64::max),
        mpc: MpcTotals {
            solves: c.stats.iter().map(|s| s.solves).sum(),
            fallbacks: c.stats.iter().map(|s| s.fallbacks).sum(),
            solve_us: spread(&all_solves),
            solve_cpu_us: Some(spread(&all_solves_cpu)),
        },
        messages: Messages {
            agents_sent: c.stats.iter().map(|s| s.msgs_sent).sum(),
            agents_received: c.stats.iter().map(|s| s.msgs_received).sum(),
            world_sent: counters.world_sent,
            world_received: counters.world_received,
            coordinator_sent: counters.sent,
            coordinator_received: counters.received,
            lost_rows: c.lost,
        },
        cost: Cost { j: c.cost.total, j_settled: c.cost.settled, settled_from: c.cost.settled_from },
        scenario_resolved: serde_json::to_value(scenario).unwrap_or(serde_json::Value::Null),
        graph: crate::limits::graph_report(scenario),
        preflight: None,
        memory: None,
        faults,
        conditions: swarm_core::conditions::evaluate(scenario).into_iter().map(condition).collect(),
    };
    Summary { results: Some(Box::new(results)), ..header(scenario, prefix, t.simulated) }
}

/// A condition in the run record's form.
fn condition(c: swarm_core::conditions::Condition) -> swarm_record::summary::Condition {
    swarm_record::summary::Condition {
        name: c.name,
        source: c.source,
        statement: c.statement,
        value: c.value,
        bound: c.bound,
        margin: c.margin,
        holds: c.holds,
    }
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
/// (degraded or not). The same for the processes and in process.
pub fn faults(scenario: &Scenario, fates: &FateRecord<'_>, c: &Collector, health: Option<&HealthLog>) -> Faults {
    let m = scenario.n_agents();
    let (isolated, absent) = health.map_or((vec![0; m], vec![0; m]), |h| (h.isolated_ticks.clone(), h.absent_ticks.clone()));
    let agents = fates.faults.records(&isolated, &absent, fates.held);
    let rejected = health.map_or(0, HealthLog::rejected);
    let mut reasons = Vec::new();
    if fates.faults.any_removed() {
        reasons.push("a process fault removed an agent".to_string());
    }
    reasons.extend(degraded_reasons(scenario, c, rejected, &isolated));
    Faults {
        agents,
        links: health.map(|h| h.edge_totals(scenario.timing.comm_dt)),
        rejected_total: rejected,
        inputs_held_by_world: fates.world_held_inputs,
        absent_rows: c.absent_rows,
        staleness_ticks: scenario.degraded.staleness_ticks,
        outcome: FaultOutcome::new(reasons),
    }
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
/// `faults.outcome.reasons`); a run that ended early is `failed` (1, or 2 for bad input) or
/// `interrupted` (130).
pub fn set_status(doc: &mut Summary, error: Option<&crate::CoordError>) {
    doc.end = match error {
        None => RunEnd::new(doc.results.as_ref().map_or(Outcome::Completed, |r| r.faults.outcome.outcome()), None),
        Some(e) => RunEnd::new(e.outcome(), Some(e.to_string())),
    };
}

/// The summary of a run that ended before it could collect anything (or whose collector could
/// not be built): the scenario, and why it did not complete.
pub fn incomplete(scenario: &Scenario, prefix: &str, error: &crate::CoordError) -> Summary {
    let mut doc = header(scenario, prefix, 0.0);
    set_status(&mut doc, Some(error));
    doc
}

/// Extra table lines when faults happened.
pub fn faults_table(faults: &Faults) -> String {
    let mut out = String::new();
    for a in faults.agents.iter().filter(|a| a.fate != Fate::Ok || a.removed != 0) {
        out.push_str(&format!("agent {} fate: {} ({} removal(s), {} restart(s))\n", a.agent, a.fate.name(), a.removed, a.restarts));
    }
    if faults.rejected_total > 0 {
        out.push_str(&format!("rejected samples: {}\n", faults.rejected_total));
    }
    if faults.outcome.degraded {
        out.push_str(&format!("degraded run (exit {}): {}\n", faults.outcome.exit_code, faults.outcome.reasons.join("; ")));
    }
    out
}
