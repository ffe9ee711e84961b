//! `coordinator --in-process`: the same run with every agent in this process, as the baseline of
//! the multi-process lockstep.
//!
//! One deterministic lockstep over the ticks, with the agents on worker threads (one per core
//! by default, `--threads`; agents dealt round-robin, inputs and outputs over crossbeam
//! channels) and the world's and the agents' code unchanged: the plant
//! (`swarm_core::plant::Plant`) and the leader as in `world`, the world tick sealed as the world
//! seals it, each agent's tick through `agent::GuardedStep` as in the agent process (its link
//! faults and integrity filter, then the observer + LMPC of `swarm_core::agent::AgentCore`), the
//! weights from `LinkSchedule`. The lockstep semantics are the multi-process ones: at tick k
//! every agent sees x_i(t_k), the estimates its in-neighbours published for t_k at the end of
//! tick k−1 (as wire `Estimate`s, row-major Ŝ) and the weights of tick k. Each tick's samples and
//! link-health reports go to the same [`Collector`] and `HealthLog` in the same order as in the
//! multi-process run, so `timeseries.csv` and `links.csv` are byte-identical for the same
//! scenario and seed, link faults included (`tests/issue_4_inprocess_identical.rs`). Process
//! faults (crash, hang, restart) are refused: this mode has no processes.

use std::sync::Arc;
use std::time::Instant;

use agent::{GuardedStep, InEdges, TickInput, TickOutput};
use swarm_core::agent::{AgentCore, AgentError};
use swarm_core::graph::Graph;
use swarm_core::leader::Leader;
use swarm_core::links::LinkSchedule;
use swarm_core::plant::Plant;
use swarm_core::Scenario;
use swarm_msgs::{pack, EdgeHealth, Estimate, Measurement, TickHeader, MAX_U};

use crate::cli::RunArgs;
use crate::collect::{Collector, TickRow};
use crate::health::HealthLog;
use crate::session::Counters;
use crate::setup::Prepared;
use crate::{summary, write_json, CoordError, RunOutcome};

/// Wall-clock figures of an in-process run (the bench reads them).
#[derive(Debug, Clone, Default)]
pub struct InProcessTiming {
    /// Wall time of the whole loop, s.
    pub wall: f64,
    /// Per tick: the agents' compute (sum of every agent's `GuardedStep::step`), µs.
    pub compute_us: Vec<f64>,
    /// Per tick: the slowest agent's `GuardedStep::step`, µs.
    pub compute_max_us: Vec<f64>,
}

/// One worker thread's agents with what their transports would hold.
#[derive(Default)]
struct Worker {
    /// Agent ids (from 1), ascending.
    ids: Vec<usize>,
    cores: Vec<AgentCore>,
    edges: Vec<InEdges>,
    /// Each agent's receive side, as in its process: link faults and the integrity filter.
    guards: Vec<GuardedStep>,
    nx: Vec<usize>,
}

/// What every worker reads at tick k: the world tick, the weights, and every agent's estimate
/// valid at t_k (published at the end of tick k − 1).
struct TickShared {
    header: TickHeader,
    measurements: Vec<Measurement>,
    weights: Vec<f64>,
    current: Vec<Estimate>,
}

/// One agent's tick: (agent id, outputs, compute µs, link health, ticks isolated).
type AgentTick = (usize, TickOutput, f64, Vec<EdgeHealth>, u64);

impl Worker {
    fn tick(&mut self, shared: &TickShared) -> Vec<AgentTick> {
        let mut out = Vec::with_capacity(self.ids.len());
        for (n, &i) in self.ids.iter().enumerate() {
            let neighbours: Vec<Option<Estimate>> = self.edges[n].neighbours.iter().map(|&(j, _)| Some(shared.current[j - 1])).collect();
            let meas = &shared.measurements[i - 1];
            let input = TickInput { header: &shared.header, x: &meas.x[..self.nx[n]], weights: &shared.weights, neighbours: &neighbours };
            let t0 = Instant::now();
            let guard = &mut self.guards[n];
            let output = guard.step(&mut self.cores[n], &self.edges[n], &input, &shared.measurements);
            out.push((i, output, t0.elapsed().as_secs_f64() * 1e6, guard.health(), guard.isolated_ticks));
        }
        out
    }
}

/// How long a thread polls for the next hand-off before it blocks. The threads are at most one
/// per core and their shares of a tick take about as long, so the wait is short; a blocking
/// wait costs a wake-up of ~0.1 ms on this VM (as much as a tick's work at N = 20).
const SPIN: std::time::Duration = std::time::Duration::from_micros(200);

/// `rx.recv()` after polling it for up to [`SPIN`].
fn recv_soon<T>(rx: &crossbeam::channel::Receiver<T>) -> Result<T, crossbeam::channel::RecvError> {
    let start = Instant::now();
    loop {
        match rx.try_recv() {
            Ok(v) => return Ok(v),
            Err(crossbeam::channel::TryRecvError::Disconnected) => return Err(crossbeam::channel::RecvError),
            Err(crossbeam::channel::TryRecvError::Empty) if start.elapsed() < SPIN => std::hint::spin_loop(),
            Err(crossbeam::channel::TryRecvError::Empty) => return rx.recv(),
        }
    }
}

fn stopped() -> CoordError {
    CoordError::Failed("an in-process agent thread stopped".into())
}

/// Deals agents 1..=m round-robin to `threads` workers.
fn workers(scenario: &Scenario, threads: usize) -> Result<Vec<Worker>, AgentError> {
    let graph = Graph::from_spec(&scenario.graph);
    let m = scenario.n_agents();
    let threads = threads.clamp(1, m.max(1));
    let mut out: Vec<Worker> = (0..threads).map(|_| Worker::default()).collect();
    for i in 1..=m {
        let w = &mut out[(i - 1) % threads];
        w.ids.push(i);
        w.cores.push(AgentCore::new(scenario, i)?);
        w.edges.push(InEdges::new(&graph, i));
        w.guards.push(GuardedStep::new(scenario, &graph, i, false));
        w.nx.push(scenario.agents[i - 1].x0.len());
    }
    Ok(out)
}

/// The world's side: plant, leader, held inputs.
struct WorldState {
    plant: Plant,
    leader: Leader,
    u_prev: Vec<[f64; MAX_U]>,
}

impl WorldState {
    /// World tick k as the world process publishes it, sealed (the pinned agent's receive side
    /// checks it as it checks the world's).
    fn tick(&self, scenario: &Scenario, k: u64) -> (TickHeader, Vec<Measurement>) {
        let xi0 = self.leader.state_at_tick(k);
        let mut header = TickHeader {
            tick: k,
            t: scenario.tick_time(k),
            n_agents: self.plant.states.len() as u32,
            nx: xi0.len() as u32,
            xi0: pack(xi0.as_slice()),
            seq: k,
            ..TickHeader::default()
        };
        let mut measurements: Vec<Measurement> = self
            .plant
            .states
            .iter()
            .zip(&self.u_prev)
            .map(|(x, u)| Measurement { x: pack(x.as_slice()), u_prev: *u, checksum: 0 })
            .collect();
        header.seal(&mut measurements);
        (header, measurements)
    }

    fn advance(&mut self, i: usize, u: &[f64; MAX_U]) {
        let nu = self.plant.models[i].nu();
        self.plant.advance_agent(i, &u[..nu]);
        self.u_prev[i] = *u;
    }
}

/// The default number of agent threads: one per core.
pub fn default_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Runs every tick of `scenario` with the agents on `threads` worker threads, feeding
/// `collector` exactly as the coordinator's session does. Each tick's agent steps are
/// independent (every input is of t_k), so the workers run them in parallel; the rows are then
/// assembled in agent order, so the bytes do not depend on the thread count or scheduling.
/// Link faults act in each agent's receive side (`GuardedStep`), which this mode runs as the
/// processes do; crashes, hangs and restarts act on processes, which it does not have.
pub fn check_runnable(scenario: &Scenario) -> Result<(), CoordError> {
    match scenario.faults.iter().find(|f| !f.fault.is_link_fault()) {
        Some(f) => Err(CoordError::BadInput(format!(
            "--in-process runs every link fault but no process fault; this scenario has a `{}` fault, which needs the multi-process run",
            f.fault.name()
        ))),
        None => Ok(()),
    }
}

pub fn run_lockstep(
    scenario: &Scenario,
    collector: &mut Collector,
    health: &mut HealthLog,
    threads: usize,
) -> Result<InProcessTiming, CoordError> {
    check_runnable(scenario)?;
    let workers = workers(scenario, threads).map_err(|e| CoordError::BadInput(e.to_string()))?;
    let m = scenario.n_agents();
    let mut world = WorldState {
        plant: Plant::new(scenario),
        leader: Leader::new(&scenario.leader, scenario.timing.comm_dt),
        u_prev: vec![[0.0; MAX_U]; m],
    };
    let mut current = vec![Estimate::default(); m];
    for w in &workers {
        for (n, &i) in w.ids.iter().enumerate() {
            current[i - 1] = agent::estimate_message(&w.cores[n], 0, 0.0);
        }
    }
    let mut schedule = LinkSchedule::new(scenario);
    let last = scenario.ticks();
    let mut workers = workers.into_iter();
    // The first share runs on this thread (with one thread, no hand-off at all); the others on
    // scoped threads.
    let Some(mut own) = workers.next() else { return Err(CoordError::BadInput("a scenario without agents".into())) };
    std::thread::scope(|scope| {
        // A channel pair per worker: a worker that panics drops its sender, so the wait for its
        // share ends in an error instead of blocking for ever.
        let mut links = Vec::new();
        for mut w in workers {
            let (tx, rx) = crossbeam::channel::bounded::<Arc<TickShared>>(1);
            let (done, done_rx) = crossbeam::channel::bounded::<Vec<AgentTick>>(1);
            links.push((tx, done_rx));
            scope.spawn(move || {
                while let Ok(shared) = recv_soon(&rx) {
                    if done.send(w.tick(&shared)).is_err() {
                        return;
                    }
                }
            });
        }
        let mut timing = InProcessTiming::default();
        let start = Instant::now();
        for k in 0..=last {
            // Set only where a multi-process run installed the handler (bench): Ctrl-C then
            // ends this loop too.
            swarm_msgs::signals::check()?;
            let tick_start = Instant::now();
            let (header, measurements) = world.tick(scenario, k);
            let shared = Arc::new(TickShared {
                header,
                measurements,
                weights: schedule.weights_at(scenario.tick_time(k)),
                current: std::mem::take(&mut current),
            });
            for (tx, _) in &links {
                tx.send(Arc::clone(&shared)).map_err(|_| stopped())?;
            }
            let mut outs: Vec<AgentTick> = own.tick(&shared);
            for (_, done_rx) in &links {
                outs.extend(recv_soon(done_rx).map_err(|_| stopped())?);
            }
            outs.sort_by_key(|(i, ..)| *i);
            let (mut compute, mut slowest) = (0.0, 0.0f64);
            let mut commands = Vec::with_capacity(m);
            let mut next = Vec::with_capacity(m);
            let mut reports = Vec::with_capacity(m);
            for (i, out, us, edges, isolated) in outs {
                reports.push((i, edges, isolated));
                compute += us;
                slowest = slowest.max(us);
                if k < last {
                    world.advance(i - 1, &out.command.u);
                }
                next.push(out.estimate);
                commands.push(Some(out.command));
            }
            let estimates: Vec<Option<&Estimate>> = shared.current.iter().map(Some).collect();
            collector
                .add(&TickRow { header: &shared.header, measurements: &shared.measurements, estimates: &estimates, commands: &commands })
                .map_err(|e| CoordError::Io { path: "timeseries.csv".into(), source: e })?;
            for (i, edges, isolated) in &reports {
                health
                    .add(shared.header.t, *i, *isolated, edges, &shared.weights)
                    .map_err(|e| CoordError::Io { path: "links.csv".into(), source: e })?;
            }
            current = next;
            collector.tick_wall_us.push(tick_start.elapsed().as_secs_f64() * 1e6);
            timing.compute_us.push(compute);
            timing.compute_max_us.push(slowest);
        }
        timing.wall = start.elapsed().as_secs_f64();
        drop(links); // ends the workers
        Ok(timing)
    })
}

/// `coordinator --in-process ...`: validate, run in this process, write the same outputs.
pub fn run(cli: &RunArgs) -> Result<RunOutcome, CoordError> {
    let (scenario, prefix, launcher, preflight) = crate::setup::validate(cli)?;
    check_runnable(&scenario)?; // before anything is written
    let p = crate::setup::write_inputs(cli, scenario, prefix, launcher, preflight)?;
    if !cli.quiet {
        eprintln!("in-process: {}", crate::limits::header(&p.scenario, None));
    }
    let result = run_prepared(&p, cli.threads.unwrap_or_else(default_threads));
    crate::ensure_summary(&p, result.as_ref().err());
    let (outcome, _) = result?;
    if cli.report {
        report::render(&outcome.out_dir, &report::Options::default())
            .map_err(|e| CoordError::Failed(format!("the run completed but its report failed: {e}")))?;
    }
    Ok(outcome)
}

/// Runs a prepared scenario in this process and writes `timeseries.csv`, `mpc.csv`, `summary.json`.
pub fn run_prepared(p: &Prepared, threads: usize) -> Result<(RunOutcome, InProcessTiming), CoordError> {
    let mut collector = Collector::create(&p.scenario, &p.out_dir).map_err(|e| CoordError::io(&p.out_dir, e))?;
    let mut health = HealthLog::create(&p.scenario, &p.out_dir).map_err(|e| CoordError::io(&p.out_dir, e))?;
    let timing = run_lockstep(&p.scenario, &mut collector, &mut health, threads)?;
    collector.flush().map_err(|e| CoordError::io(&p.out_dir, e))?;
    health.flush().map_err(|e| CoordError::io(&p.out_dir, e))?;
    let t = summary::Timing { wall: timing.wall, simulated: p.scenario.tick_time(p.scenario.ticks()) };
    let mut doc = summary::summary(&p.scenario, "in-process", &collector, &Counters::default(), t);
    doc["mode"] = serde_json::json!("in-process");
    doc["graph"] = crate::limits::graph_report(&p.scenario);
    doc["faults"] = summary::link_faults_json(&p.scenario, &collector, &health);
    summary::set_status(&mut doc, None);
    write_json(&p.out_dir.join("summary.json"), &doc)?;
    let outcome = RunOutcome {
        out_dir: p.out_dir.clone(),
        table: summary::table(&collector, t),
        summary: doc,
        tick_wall_us: collector.tick_wall_us.clone(),
    };
    Ok((outcome, timing))
}
