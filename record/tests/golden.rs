//! The run record against committed text: a small fixed summary serialised and compared with
//! `golden/summary.json`, then parsed back; the CSV headers against literal lines.
//!
//! A change of the schema changes these files: update the golden (run with
//! `SWARM_RECORD_BLESS=1` and review the diff) and raise `SCHEMA_VERSION` in the same commit.

use std::path::Path;

use serde_json::json;
use swarm_record::columns::{links, mpc, timeseries};
use swarm_record::summary::{
    AgentFate, AgentSummary, Condition, Cost, DeadRun, Errors, Fate, FaultOutcome, Faults, LinkTotals, Lockstep, Messages, MpcTotals,
    Results, RunEnd, Spread,
};
use swarm_record::{Outcome, RunStatus, Summary, SCHEMA_VERSION};

fn errors(scale: f64) -> Errors {
    Errors { form_err: 0.5 * scale, xi_err: 0.25 * scale, s_err: 0.125 * scale, delta_err: 1e-3 * scale }
}

fn results() -> Results {
    let spread = Spread { p50: 110.5, p99: 250.0, max: 300.25 };
    let cpu = Some(Spread { p50: 100.25, p99: 180.0, max: 200.5 });
    let agent = AgentSummary {
        agent: 1,
        last: errors(0.01),
        initial: errors(2.0),
        worst: errors(2.0),
        max_u_violation: 0.0,
        mpc_solves: 20,
        fallbacks: 1,
        solve_us: spread,
        solve_cpu_us: cpu,
        msgs_sent: 200,
        msgs_received: 400,
        six_dof: None,
        chapter3: None,
    };
    let fate = AgentFate {
        agent: 1,
        fate: Fate::Crashed,
        events: vec![json!({ "fault": "crash", "tick": 30, "t": 0.3 })],
        removed: 1,
        restarts: 0,
        isolated_time: 0.0,
        absent_time: 1.7,
        inputs_held_by_world: 170,
    };
    let link = LinkTotals {
        from: 0,
        to: 1,
        sent: 200,
        delivered: 198,
        dropped: 2,
        left_out_ticks: 3,
        left_out_time: 0.03,
        ..LinkTotals::default()
    };
    Results {
        ticks: 201,
        wall_time: 0.5,
        real_time_factor: 4.0,
        lockstep: Lockstep { tick_wall_us_p50: 900.0, tick_wall_us_p99: 2000.0, tick_wall_us_max: f64::NAN, ticks_measured: 200 },
        per_agent: vec![agent],
        max_u_violation: 0.0,
        mpc: MpcTotals { solves: 20, fallbacks: 1, solve_us: spread, solve_cpu_us: cpu },
        messages: Messages { agents_sent: 200, agents_received: 400, lost_rows: 0, ..Messages::default() },
        cost: Cost { j: 12.5, j_settled: 0.75, settled_from: 5.0 },
        scenario_resolved: json!({ "name": "golden", "seed": 7 }),
        graph: json!({ "spectrum_L_plus_B": { "min_re": 0.38 } }),
        preflight: None,
        memory: Some(
            serde_json::json!({ "peak_bytes": 3_844_000_000u64, "peak_processes_bytes": 3_488_000_000u64, "peak_shm_bytes": 356_000_000u64, "samples": 300, "period_ms": 500 }),
        ),
        faults: Faults {
            agents: vec![fate],
            links: Some(vec![link]),
            rejected_total: 0,
            inputs_held_by_world: 170,
            absent_rows: 170,
            staleness_ticks: 5,
            outcome: FaultOutcome::new(vec!["a process fault removed an agent".into()]),
        },
        conditions: vec![Condition {
            name: "lemma_2_5_nominal".into(),
            source: "Lemma 2.5".into(),
            statement: "min Re λ(L + B) > 0 at the nominal weights".into(),
            value: 0.38,
            bound: 0.0,
            margin: 0.38,
            holds: true,
        }],
    }
}

fn summary() -> Summary {
    Summary {
        schema_version: SCHEMA_VERSION,
        end: RunEnd::new(Outcome::Degraded, None),
        scenario: "golden".into(),
        seed: 7,
        agents: 1,
        prefix: "in-process".into(),
        simulated_time: 2.0,
        mode: Some("in-process".into()),
        results: Some(Box::new(results())),
    }
}

#[test]
fn summary_matches_the_golden_and_reads_back() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/summary.json");
    let text = summary().to_json_pretty().expect("serialise");
    if std::env::var_os("SWARM_RECORD_BLESS").is_some() {
        std::fs::write(&path, &text).expect("bless");
    }
    let golden = std::fs::read_to_string(&path).expect("golden/summary.json");
    assert_eq!(text, golden, "summary.json changed: update the golden and SCHEMA_VERSION together");
    let back = Summary::from_json(&golden).expect("parse the golden");
    let results = back.results.as_deref().expect("results");
    assert!(results.lockstep.tick_wall_us_max.is_nan(), "NaN is written as null and read back as NaN");
    let mut expected = summary();
    let mut got = back.clone();
    for s in [&mut expected, &mut got] {
        s.results.as_deref_mut().expect("results").lockstep.tick_wall_us_max = 0.0;
    }
    assert_eq!(got, expected);
    assert_eq!((back.outcome(), back.outcome().exit_code()), (Outcome::Degraded, 3));
    assert_eq!(results.faults.outcome.outcome(), Outcome::Degraded);
}

#[test]
fn a_run_that_collected_nothing_has_no_results() {
    let mut s = summary();
    s.results = None;
    s.mode = None;
    s.end = RunEnd::new(Outcome::BadInput, Some("bad input: no agents".into()));
    let v: serde_json::Value = serde_json::from_str(&s.to_json_pretty().expect("json")).expect("parse");
    assert_eq!((v["status"].clone(), v["exit_code"].clone(), v["complete"].clone()), ("failed".into(), 2.into(), false.into()));
    let back = Summary::from_json(&v.to_string()).expect("read back");
    assert_eq!((back.results.is_none(), back.outcome()), (true, Outcome::BadInput));
}

#[test]
fn a_summary_older_than_the_record_reads_as_complete() {
    let old = r#"{"scenario": "x", "seed": 1, "agents": 2, "prefix": "p_", "simulated_time": 1.0}"#;
    let s = Summary::from_json(old).expect("parse");
    assert_eq!((s.schema_version, s.end.complete, s.end.status, s.outcome()), (0, true, RunStatus::Completed, Outcome::Completed));
}

#[test]
fn a_dead_run_says_only_why() {
    let dead = DeadRun::new("p_".into(), RunEnd::new(Outcome::Failed, Some("the coordinator died".into())));
    let v: serde_json::Value = serde_json::from_str(&dead.to_json_pretty().expect("json")).expect("parse");
    let expected = json!({
        "schema_version": SCHEMA_VERSION, "prefix": "p_", "complete": false, "status": "failed", "exit_code": 1,
        "incomplete_reason": "the coordinator died",
    });
    assert_eq!(v, expected);
    assert!(Summary::from_json(&v.to_string()).is_err(), "a dead run is not a summary of a run");
}

#[test]
fn csv_headers() {
    assert_eq!(timeseries::header(3, 1), "t,agent,form_err,xi_err,S_err,delta_err,u_violation,x0,x1,x2,u0");
    assert_eq!(timeseries::header(0, 0), "t,agent,form_err,xi_err,S_err,delta_err,u_violation");
    assert_eq!(mpc::header(), "t,agent,status,solve_us,solve_cpu_us,iterations,cost");
    assert_eq!(links::header(), "t,from,to,weight,delivered,dropped,corrupted,rejected,stale,left_out,health");
}
