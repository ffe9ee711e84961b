//! The agent's receiving and sending side, over any `swarm_transport::Transport`.
//!
//! Faulty link weights are applied here: the coordinator's weight vector of tick k is read, the
//! in-edges are picked out and handed to the observer with the samples; the link faults of
//! `[[faults]]` and the integrity filter act in `links` on what this layer hands over. The world
//! tick and the weight vector are checked here too (a rejected one is counted and skipped). Every
//! wait blocks in the transport's waiter (world tick event, link-weight event, the in-neighbours'
//! estimate events, a 1 s interval for the supervisor check, termination requests).
//!
//! Tick k is served once its world tick, its weights and the estimate valid at t_k of every
//! expected in-neighbour are in; which ones are expected is the lockstep's agent schedule
//! (`swarm_lockstep::protocol::AgentSchedule`: rosters and `world/verdict`). The world does not wait for this
//! agent between sync ticks, so agents pace each other through their estimates alone; the
//! command is published (and notifies the world) only at the ticks the world waits for it: sync
//! ticks and the first tick served. Between them the input is held ((6.16)), so the world and
//! the rows take the last one; the agent publishes its latest command once before each wait as
//! well, so the world can tell whom a late agent is waiting for. The estimate event is raised
//! once before each wait (a batch of ticks costs one wake-up downstream).

use std::collections::{BTreeMap, VecDeque};
use std::time::Duration;

use swarm_core::graph::Graph;
use swarm_core::Scenario;
use swarm_lockstep::law::NeighbourPayload;
use swarm_lockstep::protocol::AgentSchedule;
use swarm_lockstep::{TickInput, TickOutput};
use swarm_msgs::{
    AssumedPlan, Command, EdgeHealth, HealthHeader, LinkHeader, Measurement, RosterHeader, RuntimeError, TickHeader, TickStats,
    VerdictHeader,
};
use swarm_transport::{lookahead_for, NoItems, Notify, Publish, Topology, Transport, Wait, Wire};

use crate::{AgentArgs, AgentProcessError};

/// How long the agent waits for its out-neighbours to connect.
const STARTUP_TIMEOUT: Duration = Duration::from_secs(30);
/// Wake-up period of the supervisor check while idle.
const IDLE_CHECK: Duration = Duration::from_secs(1);
/// Index of the links listener in the waiter: `world/tick` comes first, then links, then one
/// estimate listener per in-neighbour.
const LINKS: usize = 1;
/// Index of the `world/tick` listener.
const TICK: usize = 0;

/// How long an agent leaves its world wake-up to an in-neighbour: a burst's round through every
/// agent (1 ms per agent is ample on 2 cores: 100 agents take 40 ms), within a quarter of the tick
/// deadline.
fn upstream_bound(scenario: &Scenario) -> Duration {
    let round = Duration::from_millis(2 + scenario.n_agents() as u64);
    round.min(Duration::from_secs_f64(scenario.timing.tick_deadline / 4.0))
}

/// What one served tick returns: outputs, in-edge counters, isolated ticks so far.
pub type Served<P> = (TickOutput<P>, Vec<EdgeHealth>, u64);

/// What the serve loop does next.
enum Next {
    Served,
    Shutdown,
    NeedWeights,
    NeedTick,
    NeedNeighbours,
}

/// All ports of one agent, over the transport `T`, for a law whose neighbour payload is `P`.
pub struct AgentPorts<T: Transport, P: Wire + NeighbourPayload> {
    id: usize,
    nx: usize,
    topo: Topology,
    links: T::Subscriber<LinkHeader, f64>,
    /// `world/tick`, links, then the in-neighbours' estimate events; taken by `serve` (the
    /// waiter borrows them while `self` is mutated).
    listeners: Vec<T::Listener>,
    estimate: T::Publisher<P, NoItems>,
    estimate_notifier: T::Notifier,
    /// Estimates published since the last notification.
    unnotified: bool,
    /// In-neighbour ids, in the order of `neighbours`.
    in_ids: Vec<usize>,
    neighbours: Vec<T::Subscriber<P, NoItems>>,
    neighbour_buf: Vec<VecDeque<P>>,
    verdicts: T::Subscriber<VerdictHeader, u32>,
    last_verdict_seq: Option<u64>,
    /// Which in-neighbour estimates each tick needs (rosters, verdicts): the lockstep's agent
    /// schedule.
    schedule: AgentSchedule,
    scenario: Scenario,
    plan: T::Publisher<AssumedPlan, NoItems>,
    command: T::Publisher<Command, NoItems>,
    command_notifier: T::Notifier,
    /// The command of the last tick served, when it was not published (a tick between sync
    /// ticks): it goes out before the next wait, as this agent's progress.
    unsent_command: Option<Command>,
    health: T::Publisher<HealthHeader, EdgeHealth>,
    /// By tick: the weights of the in-edges (`in_edge_index` order) and the roster entries of
    /// the in-neighbours (`in_ids` order); a tick is usable once both are in. Only these are
    /// kept: the whole vector is O(N) per tick, and copying it was 4 % of an agent's CPU at
    /// N = 100. Served and skipped ticks are popped from the front (no scan of the lookahead).
    weights: BTreeMap<u64, Vec<f64>>,
    rosters: BTreeMap<u64, Vec<u32>>,
    roster: T::Subscriber<RosterHeader, u32>,
    last_roster_seq: Option<u64>,
    /// Edge indices (in `Graph::edges()`) of this agent's in-edges, the pinning edge included.
    in_edge_index: Vec<usize>,
    /// A whole weight vector for `TickInput` (zero but at the in-edges of the tick served).
    weights_scratch: Vec<f64>,
    /// World ticks: header, own state, and the whole slice when the agent is pinned (the
    /// pinning edge's fault injection re-checks the tick's checksum) or its law assembles its
    /// in-neighbours' messages with their measurements (`NeighbourPayload::ASSEMBLED`).
    pending: VecDeque<(TickHeader, Vec<f64>, Vec<Measurement>)>,
    keep_slice: bool,
    last_tick_seq: Option<u64>,
    last_links_seq: Option<u64>,
    /// World ticks and weight vectors rejected by the integrity check.
    pub rejected: u64,
    /// Wall time spent in the tick computation (observer + MPC), for the start-up/served log.
    t_step: Duration,
    /// Its CPU time, taken only when the served log is on (`cpu_step`: a system call per tick).
    cpu_step: Option<Duration>,
    sent: u64,
    received: u64,
    // Last: ports must be dropped before their node.
    transport: T,
}

mod drain;
mod serve_log;

use serve_log::ServeLog;

impl<T: Transport, P: Wire + NeighbourPayload> AgentPorts<T, P> {
    /// Opens every port except the world tick subscription (that one signals readiness) and waits
    /// until every out-neighbour (and the coordinator) subscribed to this agent's estimates.
    pub fn open(transport: T, scenario: &Scenario, graph: &Graph, args: &AgentArgs) -> Result<Self, RuntimeError> {
        let id = args.id;
        let t = &transport;
        let topo = Topology::from_edges(
            scenario.n_agents(),
            graph.edges().iter().map(|e| (e.from, e.to)),
            lookahead_for(scenario.ticks_per_mpc()),
        );
        let links = t.subscriber(&topo.links())?;
        let roster = t.subscriber(&topo.roster())?;
        let mut listeners = vec![t.listener(&topo.world_tick_event())?, t.listener(&topo.links_event())?];
        let in_ids = graph.in_neighbours(id);
        let mut neighbours = Vec::with_capacity(in_ids.len());
        for &j in &in_ids {
            neighbours.push(t.subscriber(&topo.estimate::<P>(j))?);
            listeners.push(t.listener(&topo.estimate_event(j))?);
        }
        let verdicts = t.subscriber(&topo.world_verdict())?;
        let estimate = t.publisher(&topo.estimate::<P>(id))?;
        let estimate_notifier = t.notifier(&topo.estimate_event(id))?;
        let plan = t.publisher(&topo.plan(id))?;
        let command = t.publisher(&topo.command(id))?;
        let command_notifier = t.notifier(&topo.command_event())?;
        let health = t.publisher(&topo.health(id))?;
        let readers = graph.out_neighbours(id).len() + 1;
        t.wait_until("out-neighbours to subscribe to this agent's estimates", STARTUP_TIMEOUT, || estimate.readers() >= readers)?;
        let nx = scenario.agents[id - 1].x0.len();
        let neighbour_buf = vec![VecDeque::new(); neighbours.len()];
        let in_edges = swarm_lockstep::InEdges::new(graph, id);
        let in_edge_index = in_edges.neighbours.iter().map(|&(_, e)| e).chain(in_edges.pin).collect();
        Ok(AgentPorts {
            id,
            nx,
            topo,
            links,
            listeners,
            estimate,
            estimate_notifier,
            unnotified: false,
            in_ids,
            neighbours,
            neighbour_buf,
            verdicts,
            last_verdict_seq: None,
            schedule: AgentSchedule::new(graph.in_neighbours(id), scenario.n_agents(), args.rejoin.unwrap_or(0)),
            scenario: scenario.clone(),
            plan,
            command,
            command_notifier,
            unsent_command: None,
            health,
            weights: BTreeMap::new(),
            rosters: BTreeMap::new(),
            roster,
            last_roster_seq: None,
            in_edge_index,
            weights_scratch: vec![0.0; graph.edges().len()],
            pending: VecDeque::new(),
            keep_slice: graph.pinning[id - 1] > 0.0 || P::ASSEMBLED,
            last_tick_seq: None,
            last_links_seq: None,
            rejected: 0,
            t_step: Duration::ZERO,
            cpu_step: tracing::enabled!(tracing::Level::DEBUG).then_some(Duration::ZERO),
            sent: 0,
            received: 0,
            transport,
        })
    }

    pub fn publish_estimate(&mut self, est: &P) -> Result<(), RuntimeError> {
        self.estimate.publish(est, &[])?;
        self.sent += 1;
        self.unnotified = true;
        Ok(())
    }

    /// Before a wait: wakes the out-neighbours once for every estimate published since the last
    /// call, and publishes the last command if it was held back (the world reads it as this
    /// agent's progress, without a wake-up).
    fn before_wait(&mut self) -> Result<(), RuntimeError> {
        if std::mem::take(&mut self.unnotified) {
            self.estimate_notifier.notify()?;
        }
        if let Some(command) = self.unsent_command.take() {
            self.command.publish(&command, &[])?;
            self.sent += 1;
        }
        Ok(())
    }

    /// Subscribes to the world tick (the world starts once everyone did), then calls `on_tick`
    /// for every tick from `first_tick` until the shutdown header (a rejoined agent skips the
    /// ticks before its first). `on_tick` returns the outputs, the in-edge counters and the
    /// isolated ticks so far. Returns the number of ticks served.
    pub fn serve(
        &mut self,
        first_tick: u64,
        mut on_tick: impl FnMut(&TickInput<'_, P>, &[Measurement]) -> Served<P>,
    ) -> Result<u64, AgentProcessError> {
        let listeners = std::mem::take(&mut self.listeners);
        if listeners.is_empty() {
            return Err(RuntimeError::ipc("listeners", "serve called twice").into());
        }
        let ws = self.transport.wait_set()?;
        // The link weights come in batches far ahead of need: their event wakes the agent only
        // while it waits for them.
        let mut watched = vec![true; listeners.len()];
        watched[LINKS] = false;
        let mut waiter = T::waiter(&ws, &listeners, &watched, Some(IDLE_CHECK))?;
        let mut tick_sub = self.transport.subscriber(&self.topo.world_tick())?;
        if first_tick > 0 {
            // Rejoin hello: the coordinator lists this agent in the roster once it listens.
            self.publish_health(first_tick - 1, &[], 0, TickStats::default())?;
        }
        let mut log = ServeLog::start(self.cpu_step.is_some());
        // In burst mode an agent waiting for a world tick leaves its wake-up to a smaller-id
        // in-neighbour when it has one (`AgentSchedule::upstream_wakes`): that one's estimate
        // comes only after the tick is out. The wait is bounded (a dead in-neighbour still in
        // the roster), and after a bound that passed the world wakes it again.
        let burst = swarm_lockstep::protocol::burst_mode(self.schedule.n_agents());
        let upstream_bound = upstream_bound(&self.scenario);
        let mut upstream_missed = false;
        loop {
            let next = self.drain_and_serve(&mut tick_sub, first_tick, &mut on_tick)?;
            let lean = burst && !upstream_missed && matches!(next, Next::NeedTick) && self.schedule.upstream_wakes(self.id);
            let need_weights = match next {
                Next::Served => {
                    log.served += 1;
                    upstream_missed = false;
                    continue;
                }
                Next::Shutdown => {
                    self.before_wait()?;
                    log.log(self.id, self.t_step, self.cpu_step);
                    return Ok(log.served);
                }
                Next::NeedWeights => true,
                Next::NeedTick | Next::NeedNeighbours => false,
            };
            self.before_wait()?;
            log.before_wait();
            waiter.watch(LINKS, need_weights)?;
            waiter.watch(TICK, !lean)?;
            let w0 = std::time::Instant::now();
            // An early return (a signal, the interval) only means "look again".
            let fired = waiter.wait(if lean { Some(upstream_bound) } else { None })?;
            if lean && !fired.iter().any(|&f| f) {
                upstream_missed = true;
                log.upstream_timeouts += 1;
            }
            log.after_wait(w0);
            if !self.transport.supervisor_alive() {
                return Err(AgentProcessError::Orphaned);
            }
            // The links and tick listeners' queues must not fill while they are not watched.
            if log.wakes.is_multiple_of(16) {
                if !need_weights {
                    waiter.consume(LINKS)?;
                }
                if lean {
                    waiter.consume(TICK)?;
                }
            }
        }
    }

    /// Serves the oldest pending tick if its weights and its in-neighbours' estimates are in.
    fn serve_pending(
        &mut self,
        first_tick: u64,
        on_tick: &mut impl FnMut(&TickInput<'_, P>, &[Measurement]) -> Served<P>,
    ) -> Result<Next, RuntimeError> {
        let Some((header, _, _)) = self.pending.front() else { return Ok(Next::NeedTick) };
        if header.shutdown != 0 {
            return Ok(Next::Shutdown);
        }
        let k = header.tick;
        let (Some(roster), true) = (self.rosters.get(&k), self.weights.contains_key(&k)) else { return Ok(Next::NeedWeights) };
        let expected = self.schedule.expected(k, roster);
        let Some(neighbours) = self.neighbour_estimates(k, &expected)? else { return Ok(Next::NeedNeighbours) };
        let (Some(weights), Some(roster)) = (self.weights.remove(&k), self.rosters.remove(&k)) else { return Ok(Next::NeedWeights) };
        let Some((header, x, payload)) = self.pending.pop_front() else { return Ok(Next::NeedTick) };
        for (&e, &w) in self.in_edge_index.iter().zip(&weights) {
            self.weights_scratch[e] = w;
        }
        let s0 = std::time::Instant::now();
        let c0 = self.cpu_step.map(|_| swarm_msgs::thread_cpu());
        let (output, health, isolated_ticks) =
            on_tick(&TickInput { header: &header, x: &x, weights: &self.weights_scratch, neighbours: &neighbours }, &payload);
        self.t_step += s0.elapsed();
        if let (Some(c), Some(c0)) = (&mut self.cpu_step, c0) {
            *c += swarm_msgs::thread_cpu().saturating_sub(c0);
        }
        let notify_world = self.scenario.is_sync_tick(k) || k == first_tick;
        let stats = output.stats;
        self.publish_outputs(output, notify_world)?;
        self.publish_health(k, &health, isolated_ticks, stats)?;
        self.forget_before(k + 1);
        self.schedule.served(roster);
        Ok(Next::Served)
    }

    /// Drops the weights and rosters of ticks before `tick` (served, or before a rejoin).
    fn forget_before(&mut self, tick: u64) {
        while self.weights.first_key_value().is_some_and(|(&t, _)| t < tick) {
            self.weights.pop_first();
        }
        while self.rosters.first_key_value().is_some_and(|(&t, _)| t < tick) {
            self.rosters.pop_first();
        }
    }

    fn publish_health(&mut self, tick: u64, health: &[EdgeHealth], isolated_ticks: u64, stats: TickStats) -> Result<(), RuntimeError> {
        let stats = TickStats { msgs_sent: self.sent + 1, msgs_received: self.received, ..stats };
        let mut header = HealthHeader {
            tick,
            seq: tick,
            isolated_ticks,
            agent: self.id as u32,
            n_edges: health.len() as u32,
            stats,
            ..HealthHeader::default()
        };
        header.seal(health);
        self.health.publish(&header, health)?;
        self.sent += 1;
        Ok(())
    }

    fn publish_outputs(&mut self, out: TickOutput<P>, notify_world: bool) -> Result<(), RuntimeError> {
        if let Some(plan) = out.plan {
            self.plan.publish(&plan, &[])?;
            self.sent += 1;
        }
        self.publish_estimate(&out.estimate)?;
        // The world waits for this tick's command: publish it now. Otherwise it is held back:
        // the input cannot change before the next sync tick.
        let command = out.command.sealed();
        if notify_world {
            self.command.publish(&command, &[])?;
            self.sent += 1;
            self.command_notifier.notify()?;
            self.unsent_command = None;
        } else {
            self.unsent_command = Some(command);
        }
        Ok(())
    }
}
