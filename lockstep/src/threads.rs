//! The in-process scheduler: one lockstep over the ticks with every agent in this process, on
//! one thread or on k worker threads (agents dealt round-robin, inputs and outputs over crossbeam
//! channels). It drives the same agent step, world step, fates and row assembly as the
//! processes, with the lockstep semantics of the processes: at tick k every agent sees x_i(t_k),
//! the estimates its in-neighbours published for t_k at the end of tick k−1 (as wire
//! `Estimate`s) and the weights of tick k. The rows are assembled in agent order, so the bytes do
//! not depend on the thread count or on scheduling.

use std::sync::Arc;
use std::time::Instant;

use swarm_core::agent::AgentCore;
use swarm_core::agent::AgentError;
use swarm_core::chapter4::Chapter4Agent;
use swarm_core::chapter5::Chapter5Agent;
use swarm_core::links::LinkSchedule;
use swarm_core::scenario::Law;
use swarm_core::Scenario;
use swarm_msgs::{Measurement, RuntimeError, TickHeader};
use swarm_record::columns::{links, timeseries};
use thiserror::Error;

use crate::actuator::{RotorActuators, RotorStageError};
use crate::fates::Fates;
use crate::health::HealthLog;
use crate::law::ControlLaw;
use crate::protocol::WorldSchedule;
use crate::rows::{Collector, PayloadRow, TickRow};
use crate::worker::{AgentTick, Worker};
use crate::world_step::{WireCounters, WorldStep};

/// Why an in-process run stopped.
#[derive(Debug, Error)]
pub enum LockstepError {
    /// An agent could not be built (bad scenario for this model).
    #[error(transparent)]
    Agent(#[from] AgentError),
    /// An output file could not be written.
    #[error("{what}: {source}")]
    Io {
        /// Which file.
        what: &'static str,
        /// Why.
        source: std::io::Error,
    },
    /// A worker thread stopped (it panicked).
    #[error("an in-process agent thread stopped")]
    Stopped,
    /// SIGINT/SIGTERM.
    #[error(transparent)]
    Runtime(#[from] RuntimeError),
    /// The world's actuator stage could not be built (bad rotors or actuator fault).
    #[error("world actuators: {0}")]
    Actuators(#[from] RotorStageError),
}

/// What an in-process run reports besides its rows.
#[derive(Debug, Clone, Default)]
pub struct InProcessRun {
    /// Wall time of the whole loop, s.
    pub wall: f64,
    /// Per tick: the agents' compute (sum of every agent step), µs.
    pub compute_us: Vec<f64>,
    /// Per tick: the slowest agent step, µs.
    pub compute_max_us: Vec<f64>,
    /// The process faults as they were executed, and each agent's final life.
    pub fates: Option<Fates>,
    /// Inputs the world applied with the missing-input policy.
    pub world_held_inputs: u64,
    /// States that went non-finite and were frozen.
    pub non_finite_states: u64,
}

/// What every worker reads at tick k; `P` is the law's neighbour payload.
pub(crate) struct TickShared<P> {
    pub k: u64,
    pub header: TickHeader,
    pub measurements: Vec<Measurement>,
    pub weights: Vec<f64>,
    /// Every agent's estimate valid at t_k (published at the end of tick k − 1), None where it
    /// published none.
    pub current: Vec<Option<P>>,
    /// The roster of tick k (incarnations, 0 = absent).
    pub roster: Vec<u32>,
    /// Whether each agent serves tick k.
    pub serving: Vec<bool>,
    /// Agents whose new incarnation starts at tick k.
    pub fresh: Vec<usize>,
}

/// `rx.recv()` after polling it for a short while: the threads are at most one per core and
/// their shares of a tick take about as long, so the wait is short; a blocking wait costs a
/// wake-up of ~0.1 ms on a small VM (as much as a tick's work at N = 20).
fn recv_soon<T>(rx: &crossbeam::channel::Receiver<T>) -> Result<T, LockstepError> {
    const SPIN: std::time::Duration = std::time::Duration::from_micros(200);
    let start = Instant::now();
    loop {
        match rx.try_recv() {
            Ok(v) => return Ok(v),
            Err(crossbeam::channel::TryRecvError::Disconnected) => return Err(LockstepError::Stopped),
            Err(crossbeam::channel::TryRecvError::Empty) if start.elapsed() < SPIN => std::hint::spin_loop(),
            Err(crossbeam::channel::TryRecvError::Empty) => return rx.recv().map_err(|_| LockstepError::Stopped),
        }
    }
}

/// The default number of agent threads: one per core.
pub fn default_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Runs every tick of a validated `scenario` with the agents on `threads` worker threads,
/// feeding `collector` and `health` exactly as the coordinator's session does for the processes;
/// the law is the one the scenario selects.
pub fn run_lockstep(
    scenario: &Scenario,
    collector: &mut Collector,
    health: &mut HealthLog,
    threads: usize,
) -> Result<InProcessRun, LockstepError> {
    match scenario.law() {
        Law::Chapter3 => run_lockstep_with::<swarm_core::chapter3::Chapter3Agent>(scenario, collector, health, threads),
        Law::Chapter5 => run_lockstep_with::<Chapter5Agent>(scenario, collector, health, threads),
        Law::Chapter4 => run_lockstep_with::<Chapter4Agent>(scenario, collector, health, threads),
        Law::Chapter6 => run_lockstep_with::<AgentCore>(scenario, collector, health, threads),
    }
}

/// [`run_lockstep`] with the law `C`.
pub fn run_lockstep_with<C>(
    scenario: &Scenario,
    collector: &mut Collector,
    health: &mut HealthLog,
    threads: usize,
) -> Result<InProcessRun, LockstepError>
where
    C: ControlLaw + Send,
    C::Payload: PayloadRow + Send + Sync,
{
    let workers = Worker::<C>::deal(scenario, threads)?;
    let mut current = vec![None; scenario.n_agents()];
    workers.iter().for_each(|w| w.initial_payloads(&mut current));
    let mut workers = workers.into_iter();
    // The first share runs on this thread (with one thread, no hand-off at all).
    let Some(mut own) = workers.next() else { return Ok(InProcessRun::default()) };
    std::thread::scope(|scope| {
        // A channel pair per worker: a worker that panics drops its sender, so the wait for its
        // share ends in an error instead of blocking for ever.
        let mut links = Vec::new();
        for mut w in workers {
            let (tx, rx) = crossbeam::channel::bounded::<Arc<TickShared<C::Payload>>>(1);
            let (done, done_rx) = crossbeam::channel::bounded::<Result<Vec<AgentTick<C::Payload>>, AgentError>>(1);
            links.push((tx, done_rx));
            scope.spawn(move || {
                while let Ok(shared) = recv_soon(&rx) {
                    if done.send(w.tick(&shared)).is_err() {
                        return;
                    }
                }
            });
        }
        let mut run = Loop::new(scenario, collector, health, current)?;
        let start = Instant::now();
        for k in 0..=scenario.ticks() {
            // Set only where a process installed the handler (bench): Ctrl-C then ends this
            // loop too.
            swarm_msgs::signals::check()?;
            let tick_start = Instant::now();
            let shared = Arc::new(run.begin(k));
            for (tx, _) in &links {
                tx.send(Arc::clone(&shared)).map_err(|_| LockstepError::Stopped)?;
            }
            let mut outs = own.tick(&shared)?;
            for (_, done_rx) in &links {
                outs.extend(recv_soon(done_rx)??);
            }
            run.end(&shared, outs)?;
            run.collector.tick_wall_us.push(tick_start.elapsed().as_secs_f64() * 1e6);
        }
        run.out.wall = start.elapsed().as_secs_f64();
        drop(links); // ends the workers
        Ok(run.finish())
    })
}

/// The scheduler's state between ticks: the world, the fates, the payloads in flight.
struct Loop<'a, P> {
    scenario: &'a Scenario,
    collector: &'a mut Collector,
    health: &'a mut HealthLog,
    world: WorldStep<RotorActuators>,
    fates: Fates,
    /// Whom the world waits for and gives up, as in the world process.
    world_schedule: WorldSchedule,
    schedule: LinkSchedule,
    current: Vec<Option<P>>,
    out: InProcessRun,
}

impl<'a, P: PayloadRow + Clone> Loop<'a, P> {
    fn new(
        scenario: &'a Scenario,
        collector: &'a mut Collector,
        health: &'a mut HealthLog,
        current: Vec<Option<P>>,
    ) -> Result<Self, RotorStageError> {
        Ok(Loop {
            world: WorldStep::from_scenario(scenario)?,
            fates: Fates::new(scenario),
            world_schedule: WorldSchedule::new(crate::worker::in_neighbours(scenario)),
            schedule: LinkSchedule::new(scenario),
            current,
            out: InProcessRun::default(),
            scenario,
            collector,
            health,
        })
    }

    /// Tick k's inputs: the faults of tick k, the world tick, the weights, the roster.
    fn begin(&mut self, k: u64) -> TickShared<P> {
        let fresh = self.fates.begin_tick(k);
        for &i in &fresh {
            self.health.restarted(i);
        }
        let (header, measurements) = self.world.tick(k, false, WireCounters::default());
        let m = self.scenario.n_agents();
        TickShared {
            k,
            header,
            measurements,
            weights: self.schedule.weights_at(self.scenario.tick_time(k)),
            current: std::mem::take(&mut self.current),
            roster: self.fates.roster(),
            serving: (1..=m).map(|i| self.fates.serves(i)).collect(),
            fresh,
        }
    }

    /// Tick k's outputs, in agent order: the world advances, the rows and links rows are
    /// written, the estimates valid at t_{k+1} go in flight.
    fn end(&mut self, shared: &TickShared<P>, outs: Vec<AgentTick<P>>) -> Result<(), LockstepError> {
        let (k, m) = (shared.k, self.scenario.n_agents());
        let mut outs = outs;
        outs.sort_by_key(|t| t.agent);
        let (mut commands, mut stats) = (vec![None; m], vec![None; m]);
        let mut next = vec![None; m];
        let (mut compute, mut slowest) = (0.0, 0.0f64);
        for t in &outs {
            commands[t.agent - 1] = Some(t.output.command);
            stats[t.agent - 1] = Some(t.output.stats);
            next[t.agent - 1] = Some(t.output.estimate.clone());
            compute += t.us;
            slowest = slowest.max(t.us);
        }
        self.world_tick(k, &shared.roster, &commands);
        for (i, command) in commands.iter().enumerate() {
            let gone = command.is_none();
            self.health.absent_ticks[i] += u64::from(gone);
            // A rejoined agent's first tick has its command but no estimate yet: no row.
            self.collector.absent[i] = gone || shared.current[i].is_none();
        }
        let estimates: Vec<Option<&P>> = shared.current.iter().map(Option::as_ref).collect();
        let row = TickRow {
            header: &shared.header,
            measurements: &shared.measurements,
            estimates: &estimates,
            commands: &commands,
            stats: &stats,
        };
        self.collector.add(&row).map_err(|source| LockstepError::Io { what: timeseries::FILE, source })?;
        for t in &outs {
            self.health
                .add(shared.header.t, t.agent, t.isolated_ticks, &t.edges, &shared.weights)
                .map_err(|source| LockstepError::Io { what: links::FILE, source })?;
        }
        self.current = next;
        self.out.compute_us.push(compute);
        self.out.compute_max_us.push(slowest);
        Ok(())
    }

    /// The world's side of tick k, as the world process does it: every command applied; an
    /// agent it does not wait for this tick flies its last input; one it waits for in vain (a
    /// hang) is given up, blamed as the world blames, and gets the missing-input policy like an
    /// absent one.
    fn world_tick(&mut self, k: u64, roster: &[u32], commands: &[Option<swarm_msgs::Command>]) {
        let advance = k < self.scenario.ticks();
        let wait = self.world_schedule.begin(roster, self.scenario.is_sync_tick(k));
        let mut missing = Vec::new();
        for (i, command) in commands.iter().enumerate() {
            match command {
                Some(c) => {
                    self.world_schedule.note_command(i, k);
                    if advance {
                        self.world.apply(i, &c.u);
                    }
                }
                None if wait[i] => missing.push(i),
                None if self.world_schedule.present(i, roster) && advance => self.world.keep(i),
                None if self.world_schedule.present(i, roster) => {}
                None => self.world.hold(i, advance),
            }
        }
        // Every deadline extension blames at least the agents nobody waits for; the last blames all.
        let mut extensions = 0;
        while !missing.is_empty() {
            let hung = self.world_schedule.give_up(&missing, roster, extensions);
            for &i in &hung {
                self.fates.given_up(i + 1, k);
                self.world.hold(i, advance);
            }
            missing.retain(|i| !hung.contains(i));
            extensions += 1;
        }
        self.world_schedule.end(roster);
    }

    fn finish(mut self) -> InProcessRun {
        self.out.world_held_inputs = self.world.held_inputs;
        self.out.non_finite_states = self.world.non_finite_states();
        self.out.fates = Some(self.fates);
        self.out
    }
}

/// Runs a validated `scenario` on `threads` threads and writes `timeseries.csv`, `mpc.csv` and
/// `links.csv` into the existing directory `dir`: the rows of `coordinator --in-process` without
/// its summary (for tests, examples and tuning).
pub fn run_into(scenario: &Scenario, dir: &std::path::Path, threads: usize) -> Result<(Collector, InProcessRun), LockstepError> {
    let io = |what| move |source| LockstepError::Io { what, source };
    let mut collector = Collector::create(scenario, dir).map_err(io(timeseries::FILE))?;
    let mut health = HealthLog::create(scenario, dir).map_err(io(links::FILE))?;
    let run = run_lockstep(scenario, &mut collector, &mut health, threads)?;
    collector.flush().map_err(io(timeseries::FILE))?;
    health.flush().map_err(io(links::FILE))?;
    Ok((collector, run))
}
