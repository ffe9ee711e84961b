//! The agent's receiving and sending transport layer over iceoryx2.
//!
//! Faulty link weights are applied here: the coordinator's weight vector of tick k is read, the
//! in-edges are picked out and handed to the observer with the samples; the link faults of
//! `[[faults]]` and the integrity filter act in `links` on what this layer hands over. The world
//! tick and the weight vector are checked here too (a rejected one is counted and skipped). Every
//! wait blocks in a WaitSet (world tick event, link-weight event, the in-neighbours' estimate
//! events, a 1 s interval for the orphan check, the termination wake-up of `signals`).
//!
//! Tick k is served once its world tick, its weights and the estimate valid at t_k of every
//! expected in-neighbour are in; which ones are expected is the lockstep's agent schedule
//! (`swarm_lockstep::protocol::AgentSchedule`: rosters and `world/verdict`). The world does not wait for this
//! agent between sync ticks, so agents pace each other through their estimates alone; the
//! command notifies the world only at sync ticks, and the estimate event is raised once before
//! each wait (a batch of ticks costs one wake-up downstream).

use std::collections::{BTreeMap, VecDeque};
use std::time::Duration;

use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::prelude::*;
use swarm_core::graph::Graph;
use swarm_core::Scenario;
use swarm_msgs::{
    create_node, create_waitset, lookahead_for, run_config, signals, wait_until, AssumedPlan, Command, EdgeHealth, Estimate, HealthHeader,
    LinkHeader, Measurement, RuntimeError, TickHeader, Topology, VerdictHeader,
};

use crate::{AgentArgs, AgentProcessError};
use swarm_lockstep::protocol::AgentSchedule;
use swarm_lockstep::{TickInput, TickOutput};

type Ipc = ipc::Service;

/// How long the agent waits for its out-neighbours to connect.
const STARTUP_TIMEOUT: Duration = Duration::from_secs(30);
/// Wake-up period of the orphan check while idle.
const IDLE_CHECK: Duration = Duration::from_secs(1);

/// What one served tick returns: outputs, in-edge counters, isolated ticks so far.
pub type Served = (TickOutput, Vec<EdgeHealth>, u64);

/// What the serve loop does next.
enum Next {
    Served,
    Shutdown,
    NeedWeights,
    NeedTick,
    NeedNeighbours,
}

/// All ports of one agent.
pub struct Transport {
    id: usize,
    nx: usize,
    topo: Topology,
    links: Subscriber<Ipc, [f64], LinkHeader>,
    /// Taken by `serve` (the WaitSet borrows it while `self` is mutated).
    links_listener: Option<Listener<Ipc>>,
    estimate: Publisher<Ipc, Estimate, ()>,
    estimate_notifier: Notifier<Ipc>,
    /// Estimates published since the last notification.
    unnotified: bool,
    /// In-neighbour ids, in the order of `neighbours`.
    in_ids: Vec<usize>,
    neighbours: Vec<Subscriber<Ipc, Estimate, ()>>,
    /// Taken by `serve`, like `links_listener`.
    neighbour_listeners: Vec<Listener<Ipc>>,
    neighbour_buf: Vec<VecDeque<Estimate>>,
    verdicts: Subscriber<Ipc, [u32], VerdictHeader>,
    last_verdict_seq: Option<u64>,
    /// Which in-neighbour estimates each tick needs (rosters, verdicts): the lockstep's agent
    /// schedule.
    schedule: AgentSchedule,
    scenario: Scenario,
    plan: Publisher<Ipc, AssumedPlan, ()>,
    command: Publisher<Ipc, Command, ()>,
    command_notifier: Notifier<Ipc>,
    health: Publisher<Ipc, [EdgeHealth], HealthHeader>,
    /// By tick: the weights of the in-edges (`in_edge_index` order) and the roster entries of
    /// the in-neighbours (`in_ids` order). Only these are kept: the whole vector is O(N) per
    /// tick, and copying it was 4 % of an agent's CPU at N = 100.
    weights: BTreeMap<u64, (Vec<f64>, Vec<u32>)>,
    /// Edge indices (in `Graph::edges()`) of this agent's in-edges, the pinning edge included.
    in_edge_index: Vec<usize>,
    /// A whole weight vector for `TickInput` (zero but at the in-edges of the tick served).
    weights_scratch: Vec<f64>,
    /// World ticks: header, own state, and the whole slice when the agent is pinned (the
    /// pinning edge's fault injection re-checks the tick's checksum).
    pending: VecDeque<(TickHeader, Vec<f64>, Vec<Measurement>)>,
    pinned: bool,
    last_tick_seq: Option<u64>,
    last_links_seq: Option<u64>,
    /// World ticks and weight vectors rejected by the integrity check.
    pub rejected: u64,
    /// Wall time spent in the tick computation (observer + MPC), for the start-up/served log.
    t_step: Duration,
    sent: u64,
    received: u64,
    parent: u32,
    // Last: ports must be dropped before their node.
    node: Node<Ipc>,
}

fn ipc_err(what: &'static str) -> impl FnOnce(String) -> RuntimeError {
    move |e| RuntimeError::Ipc { what: what.into(), detail: e }
}

macro_rules! ipc {
    ($what:expr, $e:expr) => {
        $e.map_err(|e| ipc_err($what)(format!("{e:?}")))
    };
}

mod drain;

impl Transport {
    /// Opens every port except the world tick subscription (that one signals readiness) and waits
    /// until every out-neighbour (and the coordinator) subscribed to this agent's estimates.
    pub fn open(scenario: &Scenario, graph: &Graph, args: &AgentArgs) -> Result<Self, RuntimeError> {
        let id = args.id;
        let lookahead = lookahead_for(scenario.ticks_per_mpc());
        let topo = Topology::from_edges(scenario.n_agents(), graph.edges().iter().map(|e| (e.from, e.to)), lookahead);
        let cfg = run_config(&args.prefix, &args.root)?;
        let node = create_node::<Ipc>(&cfg, &format!("agent-{id}"))?;
        let links = ipc!("links subscriber", topo.links(&node)?.subscriber_builder().buffer_size(topo.buffer()).create())?;
        let links_listener = ipc!("links listener", topo.links_event(&node)?.listener_builder().create())?;
        let (mut neighbours, mut neighbour_listeners) = (Vec::new(), Vec::new());
        let in_ids = graph.in_neighbours(id);
        for &j in &in_ids {
            neighbours
                .push(ipc!("estimate subscriber", topo.estimate(&node, j)?.subscriber_builder().buffer_size(topo.buffer()).create())?);
            neighbour_listeners.push(ipc!("estimate listener", topo.estimate_event(&node, j)?.listener_builder().create())?);
        }
        let verdicts =
            ipc!("world/verdict subscriber", topo.world_verdict(&node)?.subscriber_builder().buffer_size(topo.buffer()).create())?;
        let est_svc = topo.estimate(&node, id)?;
        let estimate = ipc!("estimate publisher", est_svc.publisher_builder().create())?;
        let estimate_notifier = ipc!("estimate notifier", topo.estimate_event(&node, id)?.notifier_builder().create())?;
        let plan = ipc!("plan publisher", topo.plan(&node, id)?.publisher_builder().create())?;
        let command = ipc!("command publisher", topo.command(&node, id)?.publisher_builder().create())?;
        let command_notifier = ipc!("command notifier", topo.command_event(&node)?.notifier_builder().create())?;
        let n_in = graph.edges().iter().filter(|e| e.to == id).count();
        let health = ipc!("health publisher", topo.health(&node, id)?.publisher_builder().initial_max_slice_len(n_in.max(1)).create())?;
        let readers = graph.out_neighbours(id).len() + 1;
        wait_until(&node, "out-neighbours to subscribe to this agent's estimates", STARTUP_TIMEOUT, || {
            est_svc.dynamic_config().number_of_subscribers() >= readers
        })?;
        ipc!("estimate connections", estimate.update_connections())?;
        let nx = scenario.agents[id - 1].x0.len();
        let neighbour_buf = vec![VecDeque::new(); neighbours.len()];
        let in_edges = swarm_lockstep::InEdges::new(graph, id);
        let in_edge_index = in_edges.neighbours.iter().map(|&(_, e)| e).chain(in_edges.pin).collect();
        Ok(Transport {
            id,
            nx,
            topo,
            links,
            links_listener: Some(links_listener),
            estimate,
            estimate_notifier,
            unnotified: false,
            in_ids,
            neighbours,
            neighbour_listeners,
            neighbour_buf,
            verdicts,
            last_verdict_seq: None,
            schedule: AgentSchedule::new(graph.in_neighbours(id), scenario.n_agents(), args.rejoin.unwrap_or(0)),
            scenario: scenario.clone(),
            plan,
            command,
            command_notifier,
            health,
            weights: BTreeMap::new(),
            in_edge_index,
            weights_scratch: vec![0.0; graph.edges().len()],
            pending: VecDeque::new(),
            pinned: graph.pinning[id - 1] > 0.0,
            last_tick_seq: None,
            last_links_seq: None,
            rejected: 0,
            t_step: Duration::ZERO,
            sent: 0,
            received: 0,
            parent: std::os::unix::process::parent_id(),
            node,
        })
    }

    pub fn publish_estimate(&mut self, est: &Estimate) -> Result<(), RuntimeError> {
        // A restarted out-neighbour subscribes late.
        ipc!("estimate connections", self.estimate.update_connections())?;
        ipc!("estimate send", self.estimate.send_copy(*est))?;
        self.sent += 1;
        self.unnotified = true;
        Ok(())
    }

    /// Wakes the out-neighbours once for every estimate published since the last call.
    fn notify_estimates(&mut self) -> Result<(), RuntimeError> {
        if std::mem::take(&mut self.unnotified) {
            ipc!("estimate notify", self.estimate_notifier.notify())?;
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
        mut on_tick: impl FnMut(&TickInput<'_>, &[Measurement]) -> Served,
    ) -> Result<u64, AgentProcessError> {
        let tick_listener = ipc!("world/tick listener", self.topo.world_tick_event(&self.node)?.listener_builder().create())?;
        let tick_sub =
            ipc!("world/tick subscriber", self.topo.world_tick(&self.node)?.subscriber_builder().buffer_size(self.topo.buffer()).create())?;
        let links_listener = self.links_listener.take().ok_or_else(|| RuntimeError::ipc("links listener", "serve called twice"))?;
        let neighbour_listeners = std::mem::take(&mut self.neighbour_listeners);
        let waitset = create_waitset::<Ipc>()?;
        let _g1 = ipc!("waitset attach", waitset.attach_notification(&tick_listener))?;
        let _g3 = ipc!("waitset attach", waitset.attach_interval(IDLE_CHECK))?;
        let _g_term = signals::attach_wake(&waitset)?;
        let mut _neighbour_guards = Vec::with_capacity(neighbour_listeners.len());
        for l in &neighbour_listeners {
            _neighbour_guards.push(ipc!("waitset attach", waitset.attach_notification(l))?);
        }
        if first_tick > 0 {
            // Rejoin hello: the coordinator lists this agent in the roster once it listens.
            self.publish_health(first_tick - 1, &[], 0)?;
        }
        let mut served = 0;
        let (mut t_wait, mut wakes) = (Duration::ZERO, 0u64);
        let t_start = std::time::Instant::now();
        loop {
            let need_weights = match self.drain_and_serve(&tick_sub, first_tick, &mut on_tick)? {
                Next::Served => {
                    served += 1;
                    continue;
                }
                Next::Shutdown => {
                    self.notify_estimates()?;
                    let t_step = self.t_step;
                    tracing::debug!(agent = self.id, served, wakes, ?t_wait, ?t_step, total = ?t_start.elapsed(), "served");
                    return Ok(served);
                }
                Next::NeedWeights => true,
                Next::NeedTick | Next::NeedNeighbours => false,
            };
            self.notify_estimates()?;
            // The link weights come in batches far ahead of need: their event wakes the agent
            // only while it waits for them.
            let links_guard = if need_weights { Some(ipc!("waitset attach", waitset.attach_notification(&links_listener))?) } else { None };
            let w0 = std::time::Instant::now();
            let (mut tick_fired, mut links_fired) = (false, false);
            let mut neighbours_fired = vec![false; neighbour_listeners.len()];
            signals::check()?;
            // `Interrupt` (a stop and continue, any handled signal) only means "look again".
            ipc!(
                "waitset",
                waitset.wait_and_process_once(|id| {
                    tick_fired |= id.has_event_from(&_g1);
                    links_fired |= links_guard.as_ref().is_some_and(|g| id.has_event_from(g));
                    for (f, g) in neighbours_fired.iter_mut().zip(&_neighbour_guards) {
                        *f |= id.has_event_from(g);
                    }
                    CallbackProgression::Continue
                })
            )?;
            t_wait += w0.elapsed();
            wakes += 1;
            signals::check()?;
            if std::os::unix::process::parent_id() != self.parent {
                return Err(AgentProcessError::Orphaned);
            }
            drop(links_guard);
            // Consume the wake-ups before draining again: a notification for data published
            // after this point stays pending and wakes the next wait at once, so none is lost.
            // Only the listeners that fired are drained (each try_wait is a syscall); the links
            // listener now and then while detached, so its socket never fills.
            let fired = [(&tick_listener, tick_fired), (&links_listener, links_fired || wakes.is_multiple_of(16))];
            for (l, _) in fired.into_iter().chain(neighbour_listeners.iter().zip(neighbours_fired)).filter(|(_, f)| *f) {
                ipc!("listener", l.try_wait(|_| {}))?;
            }
        }
    }

    /// Drains every input, drops what precedes `first_tick`, and serves the oldest pending tick
    /// if it is ready.
    fn drain_and_serve(
        &mut self,
        tick_sub: &Subscriber<Ipc, [Measurement], TickHeader>,
        first_tick: u64,
        on_tick: &mut impl FnMut(&TickInput<'_>, &[Measurement]) -> Served,
    ) -> Result<Next, RuntimeError> {
        self.drain_ticks(tick_sub)?;
        self.drain_weights()?;
        self.drain_verdicts()?;
        while self.pending.front().is_some_and(|(h, _, _)| h.tick < first_tick && h.shutdown == 0) {
            self.pending.pop_front();
        }
        self.weights.retain(|&t, _| t >= first_tick);
        self.serve_pending(first_tick, on_tick)
    }

    /// Serves the oldest pending tick if its weights and its in-neighbours' estimates are in.
    fn serve_pending(
        &mut self,
        first_tick: u64,
        on_tick: &mut impl FnMut(&TickInput<'_>, &[Measurement]) -> Served,
    ) -> Result<Next, RuntimeError> {
        let Some((header, _, _)) = self.pending.front() else { return Ok(Next::NeedTick) };
        if header.shutdown != 0 {
            return Ok(Next::Shutdown);
        }
        let k = header.tick;
        let Some((_, roster)) = self.weights.get(&k) else { return Ok(Next::NeedWeights) };
        let expected = self.schedule.expected(k, roster);
        let Some(neighbours) = self.neighbour_estimates(k, &expected)? else { return Ok(Next::NeedNeighbours) };
        let Some((weights, roster)) = self.weights.remove(&k) else { return Ok(Next::NeedWeights) };
        let Some((header, x, payload)) = self.pending.pop_front() else { return Ok(Next::NeedTick) };
        for (&e, &w) in self.in_edge_index.iter().zip(&weights) {
            self.weights_scratch[e] = w;
        }
        let s0 = std::time::Instant::now();
        let (output, health, isolated_ticks) =
            on_tick(&TickInput { header: &header, x: &x, weights: &self.weights_scratch, neighbours: &neighbours }, &payload);
        self.t_step += s0.elapsed();
        let notify_world = self.scenario.is_sync_tick(k) || k == first_tick;
        self.publish_outputs(output, notify_world)?;
        self.publish_health(k, &health, isolated_ticks)?;
        self.weights.retain(|&t, _| t > k);
        self.schedule.served(roster);
        Ok(Next::Served)
    }

    fn publish_health(&mut self, tick: u64, health: &[EdgeHealth], isolated_ticks: u64) -> Result<(), RuntimeError> {
        let mut sample = ipc!("health loan", self.health.loan_slice_uninit(health.len()))?;
        let mut header = HealthHeader {
            tick,
            seq: tick,
            isolated_ticks,
            agent: self.id as u32,
            n_edges: health.len() as u32,
            ..HealthHeader::default()
        };
        header.seal(health);
        *sample.user_header_mut() = header;
        ipc!("health send", sample.write_from_slice(health).send())?;
        self.sent += 1;
        Ok(())
    }

    fn publish_outputs(&mut self, out: TickOutput, notify_world: bool) -> Result<(), RuntimeError> {
        if let Some(plan) = out.plan {
            let sample = ipc!("plan loan", self.plan.loan_uninit())?;
            ipc!("plan send", sample.write_payload(plan).send())?;
            self.sent += 1;
        }
        self.publish_estimate(&out.estimate)?;
        self.sent += 1;
        let command = Command { msgs_sent: self.sent, msgs_received: self.received, ..out.command }.sealed();
        ipc!("command send", self.command.send_copy(command))?;
        if notify_world {
            ipc!("command notify", self.command_notifier.notify())?;
        }
        Ok(())
    }
}
