//! `coordinator --in-process`: the same run with every agent in this process, as the baseline of
//! the multi-process lockstep.
//!
//! One deterministic loop over the ticks, with the world's and the agents' code unchanged: the
//! plant (`swarm_core::plant::Plant`) and the leader as in `world`, each agent's tick through
//! `agent::step` (observer + LMPC of `swarm_core::agent::AgentCore`, weights picked by
//! `agent::InEdges` as in the agent's transport), the weights from `LinkSchedule`. The lockstep
//! semantics are the multi-process ones: at tick k every agent sees x_i(t_k), the estimates its
//! in-neighbours published for t_k at the end of tick k−1 (as wire `Estimate`s, row-major Ŝ) and
//! the weights of tick k. Each tick's samples go to the same [`Collector`] in the same order as in
//! the multi-process run, so `timeseries.csv` is byte-identical for the same scenario and seed
//! (asserted by `tests/issue_4_inprocess_identical.rs`).

use std::time::Instant;

use agent::{InEdges, TickInput};
use swarm_core::agent::{AgentCore, AgentError};
use swarm_core::graph::Graph;
use swarm_core::leader::Leader;
use swarm_core::links::LinkSchedule;
use swarm_core::plant::Plant;
use swarm_core::Scenario;
use swarm_msgs::{pack, Estimate, Measurement, TickHeader, MAX_U};

use crate::cli::RunArgs;
use crate::collect::{Collector, TickRow};
use crate::session::Counters;
use crate::setup::Prepared;
use crate::{summary, write_json, CoordError, RunOutcome};

/// Wall-clock figures of an in-process run (the bench reads them).
#[derive(Debug, Clone, Default)]
pub struct InProcessTiming {
    /// Wall time of the whole loop, s.
    pub wall: f64,
    /// Per tick: the agents' compute (sum of every `agent::step`), µs.
    pub compute_us: Vec<f64>,
    /// Per tick: the slowest agent's `agent::step`, µs.
    pub compute_max_us: Vec<f64>,
}

/// Every agent of the run with what its transport would hold.
struct Swarm {
    cores: Vec<AgentCore>,
    edges: Vec<InEdges>,
    nx: Vec<usize>,
    /// Estimates valid at the current tick (published at the end of the previous one).
    current: Vec<Estimate>,
}

impl Swarm {
    fn new(scenario: &Scenario) -> Result<Self, AgentError> {
        let graph = Graph::from_spec(&scenario.graph);
        let m = scenario.n_agents();
        let cores = (1..=m).map(|i| AgentCore::new(scenario, i)).collect::<Result<Vec<_>, _>>()?;
        let current = cores.iter().map(|c| agent::estimate_message(c, 0, 0.0)).collect();
        Ok(Swarm {
            edges: (1..=m).map(|i| InEdges::new(&graph, i)).collect(),
            nx: scenario.agents.iter().map(|a| a.x0.len()).collect(),
            cores,
            current,
        })
    }
}

/// The world's side: plant, leader, held inputs.
struct WorldState {
    plant: Plant,
    leader: Leader,
    u_prev: Vec<[f64; MAX_U]>,
}

impl WorldState {
    fn header(&self, scenario: &Scenario, k: u64) -> TickHeader {
        let xi0 = self.leader.state_at_tick(k);
        TickHeader {
            tick: k,
            t: scenario.tick_time(k),
            n_agents: self.plant.states.len() as u32,
            nx: xi0.len() as u32,
            xi0: pack(xi0.as_slice()),
            ..TickHeader::default()
        }
    }

    fn measurements(&self) -> Vec<Measurement> {
        self.plant.states.iter().zip(&self.u_prev).map(|(x, u)| Measurement { x: pack(x.as_slice()), u_prev: *u, checksum: 0 }).collect()
    }

    fn advance(&mut self, i: usize, u: &[f64; MAX_U]) {
        let nu = self.plant.models[i].nu();
        self.plant.advance_agent(i, &u[..nu]);
        self.u_prev[i] = *u;
    }
}

/// Runs every tick of `scenario`, feeding `collector` exactly as the coordinator's session does.
pub fn run_lockstep(scenario: &Scenario, collector: &mut Collector) -> Result<InProcessTiming, CoordError> {
    if !scenario.faults.is_empty() {
        // Drops, delays, corruption, crashes and hangs act in the transports and processes this
        // mode does not have; only the seed's link-weight faults ([links]) are reproduced.
        return Err(CoordError::BadInput(format!(
            "--in-process reproduces the link-weight faults ([links]) only; this scenario has {} [[faults]] entries (drop/delay/crash/...), which need the multi-process run",
            scenario.faults.len()
        )));
    }
    let mut swarm = Swarm::new(scenario).map_err(|e| CoordError::BadInput(e.to_string()))?;
    let m = scenario.n_agents();
    let mut world = WorldState {
        plant: Plant::new(scenario),
        leader: Leader::new(&scenario.leader, scenario.timing.comm_dt),
        u_prev: vec![[0.0; MAX_U]; m],
    };
    let mut schedule = LinkSchedule::new(scenario);
    let (last, comm_dt) = (scenario.ticks(), scenario.timing.comm_dt);
    let mut timing = InProcessTiming::default();
    let start = Instant::now();
    for k in 0..=last {
        let tick_start = Instant::now();
        let header = world.header(scenario, k);
        let measurements = world.measurements();
        let weights = schedule.weights_at(scenario.tick_time(k));
        let mut next = Vec::with_capacity(m);
        let mut commands = Vec::with_capacity(m);
        let (mut compute, mut slowest) = (0.0, 0.0f64);
        for (i, meas) in measurements.iter().enumerate() {
            let neighbours: Vec<Option<Estimate>> = swarm.edges[i].neighbours.iter().map(|&(j, _)| Some(swarm.current[j - 1])).collect();
            let input = TickInput { header: &header, x: &meas.x[..swarm.nx[i]], weights: &weights, neighbours: &neighbours };
            let t0 = Instant::now();
            let out = agent::step(&mut swarm.cores[i], &swarm.edges[i], comm_dt, &input);
            let us = t0.elapsed().as_secs_f64() * 1e6;
            compute += us;
            slowest = slowest.max(us);
            if k < last {
                world.advance(i, &out.command.u);
            }
            next.push(out.estimate);
            commands.push(Some(out.command));
        }
        let estimates: Vec<Option<&Estimate>> = swarm.current.iter().map(Some).collect();
        collector
            .add(&TickRow { header: &header, measurements: &measurements, estimates: &estimates, commands: &commands })
            .map_err(|e| CoordError::Io { path: "timeseries.csv".into(), source: e })?;
        swarm.current = next;
        collector.tick_wall_us.push(tick_start.elapsed().as_secs_f64() * 1e6);
        timing.compute_us.push(compute);
        timing.compute_max_us.push(slowest);
    }
    timing.wall = start.elapsed().as_secs_f64();
    Ok(timing)
}

/// `coordinator --in-process ...`: validate, run in this process, write the same outputs.
pub fn run(cli: &RunArgs) -> Result<RunOutcome, CoordError> {
    let p = crate::setup::prepare(cli)?;
    if !cli.quiet {
        eprintln!("in-process: {}", crate::limits::header(&p.scenario, None));
    }
    let (outcome, _) = run_prepared(&p)?;
    if cli.report {
        report::render(&outcome.out_dir, &report::Options::default())
            .map_err(|e| CoordError::Failed(format!("the run completed but its report failed: {e}")))?;
    }
    Ok(outcome)
}

/// Runs a prepared scenario in this process and writes `timeseries.csv`, `mpc.csv`, `summary.json`.
pub fn run_prepared(p: &Prepared) -> Result<(RunOutcome, InProcessTiming), CoordError> {
    let mut collector = Collector::create(&p.scenario, &p.out_dir).map_err(|e| CoordError::io(&p.out_dir, e))?;
    let timing = run_lockstep(&p.scenario, &mut collector)?;
    collector.flush().map_err(|e| CoordError::io(&p.out_dir, e))?;
    let t = summary::Timing { wall: timing.wall, simulated: p.scenario.tick_time(p.scenario.ticks()) };
    let mut doc = summary::summary(&p.scenario, "in-process", &collector, &Counters::default(), t);
    doc["mode"] = serde_json::json!("in-process");
    doc["graph"] = crate::limits::graph_report(&p.scenario);
    write_json(&p.out_dir.join("summary.json"), &doc)?;
    let outcome = RunOutcome {
        out_dir: p.out_dir.clone(),
        table: summary::table(&collector, t),
        summary: doc,
        tick_wall_us: collector.tick_wall_us.clone(),
    };
    Ok((outcome, timing))
}
