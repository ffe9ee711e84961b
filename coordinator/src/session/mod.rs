//! The coordinator's side of the lockstep: link weights out, every sample in, rows finalized,
//! children supervised.
//!
//! Row k is finalized when world tick k+1 (or the shutdown header after tick K) is seen and every
//! agent of the roster has sent its command of tick k (its estimate valid at t_k came before) or
//! was given up by the world (`world/verdict`). After row k the weights of tick k+L+1 go out,
//! which keeps every process at most L ticks ahead of the coordinator, so the (L+4)-sample
//! subscriber buffers never overflow (L from `lookahead_for`: the world runs up to one MPC
//! period ahead of the agents).
//!
//! Each weight vector carries the roster of its tick (who the world waits for); process faults
//! of the scenario are executed at their tick (see `process_faults`).

use std::time::{Duration, Instant};

use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use indicatif::ProgressBar;
use swarm_core::faults::ProcessFault;
use swarm_core::graph::Graph;
use swarm_core::links::LinkSchedule;
use swarm_core::Scenario;
use swarm_msgs::topology::PubSub;
use swarm_msgs::{
    create_node, create_waitset, lookahead_for, run_config, signals, Command, EdgeHealth, Estimate, HealthHeader, LinkHeader, Measurement,
    RuntimeError, TickHeader, Topology, VerdictHeader,
};

use crate::children::{describe, Children, Role};
use crate::process_faults::ProcessFaults;
use crate::CoordError;
use swarm_lockstep::health::HealthLog;
use swarm_lockstep::rows::{Collector, TickRow};

mod faults;
mod rows;

type Ipc = ipc::Service;

/// Child exit checks happen at least this often.
const SUPERVISION: Duration = Duration::from_millis(100);
/// How long all agents may take to connect.
const STARTUP_TIMEOUT: Duration = Duration::from_secs(30);
/// After a child's unplanned death, how long the others may take to be seen dead too (two
/// crashes at once, a signal to several children), so the report names all of them.
const DEATH_GRACE: Duration = Duration::from_millis(200);

/// `Err(Interrupted)` once SIGINT/SIGTERM arrived (checked around every wait).
fn interrupted() -> Result<(), CoordError> {
    signals::check().map_err(|_| CoordError::Interrupted)
}

fn ipc<T, E: std::fmt::Debug>(what: &str, r: Result<T, E>) -> Result<T, RuntimeError> {
    r.map_err(|e| RuntimeError::ipc(what, e))
}

/// Message counters of the coordinator and the world's last report.
#[derive(Debug, Clone, Copy, Default)]
pub struct Counters {
    pub sent: u64,
    pub received: u64,
    pub world_sent: u64,
    pub world_received: u64,
    /// Inputs the world held with `[degraded].missing_input` (its own count).
    pub world_held_inputs: u64,
}

/// The coordinator's ports and run state.
pub struct Session {
    m: usize,
    last: u64,
    lookahead: u64,
    verdicts: Subscriber<Ipc, [u32], VerdictHeader>,
    last_verdict_seq: Option<u64>,
    hang_limit: Duration,
    scenario: Scenario,
    schedule: LinkSchedule,
    tick_sub: Option<Subscriber<Ipc, [Measurement], TickHeader>>,
    progress_listener: Option<Listener<Ipc>>,
    estimates: Vec<Subscriber<Ipc, Estimate, ()>>,
    commands: Vec<Subscriber<Ipc, Command, ()>>,
    links: Publisher<Ipc, [f64], LinkHeader>,
    links_notifier: Notifier<Ipc>,
    links_svc: PubSub<Ipc, [f64], LinkHeader>,
    links_event: swarm_msgs::topology::Event<Ipc>,
    command_svcs: Vec<PubSub<Ipc, Command>>,
    health_subs: Vec<Subscriber<Ipc, [EdgeHealth], HealthHeader>>,
    /// Per agent: the most edge reports a health sample can hold (its in-edges).
    health_len: Vec<usize>,
    pub faults: ProcessFaults,
    /// Link health log (`links.csv`), when the caller attached one.
    pub health: Option<HealthLog>,
    /// The samples until their row is final, and when it is (`rows.rs`).
    rows: rows::Rows,
    next_weights: u64,
    pub counters: Counters,
    // Last: ports must be dropped before their node.
    node: Node<Ipc>,
}

/// The coordinator's subscriptions to every agent: estimates, commands (and the command services,
/// whose publisher counts tell which agent connected).
type AgentPorts = (Vec<Subscriber<Ipc, Estimate, ()>>, Vec<Subscriber<Ipc, Command, ()>>, Vec<PubSub<Ipc, Command>>);

fn agent_subscribers(node: &Node<Ipc>, topo: &Topology) -> Result<AgentPorts, RuntimeError> {
    let (mut estimates, mut commands, mut command_svcs) = (Vec::new(), Vec::new(), Vec::new());
    for i in 1..=topo.m {
        estimates.push(ipc("estimate subscriber", topo.estimate(node, i)?.subscriber_builder().buffer_size(topo.buffer()).create())?);
        let svc = topo.command(node, i)?;
        commands.push(ipc("command subscriber", svc.subscriber_builder().buffer_size(topo.buffer()).create())?);
        command_svcs.push(svc);
    }
    Ok((estimates, commands, command_svcs))
}

impl Session {
    /// Creates every service of the run and the coordinator's ports, before any child exists.
    pub fn open(scenario: &Scenario, prefix: &str, root: &std::path::Path) -> Result<Self, RuntimeError> {
        let m = scenario.n_agents();
        let graph = Graph::from_spec(&scenario.graph);
        let lookahead = lookahead_for(scenario.ticks_per_mpc());
        let topo = Topology::from_edges(m, graph.edges().iter().map(|e| (e.from, e.to)), lookahead);
        let cfg = run_config(prefix, root)?;
        let node = create_node::<Ipc>(&cfg, "coordinator")?;
        let tick_sub = ipc("world/tick subscriber", topo.world_tick(&node)?.subscriber_builder().buffer_size(topo.buffer()).create())?;
        let progress_listener = ipc("world/progress listener", topo.world_progress_event(&node)?.listener_builder().create())?;
        let verdicts =
            ipc("world/verdict subscriber", topo.world_verdict(&node)?.subscriber_builder().buffer_size(topo.buffer()).create())?;
        let (estimates, commands, command_svcs) = agent_subscribers(&node, &topo)?;
        let links_svc = topo.links(&node)?;
        let links = ipc("links publisher", links_svc.publisher_builder().initial_max_slice_len(topo.n_edges + m).create())?;
        let links_event = topo.links_event(&node)?;
        let links_notifier = ipc("links notifier", links_event.notifier_builder().create())?;
        let mut health_subs = Vec::with_capacity(m);
        for i in 1..=m {
            health_subs.push(ipc("health subscriber", topo.health(&node, i)?.subscriber_builder().buffer_size(topo.buffer()).create())?);
        }
        Ok(Session {
            m,
            last: scenario.ticks(),
            lookahead: lookahead as u64,
            verdicts,
            last_verdict_seq: None,
            // The world may wait one deadline for a hung agent before it moves on.
            hang_limit: Duration::from_secs_f64(2.0 * scenario.timing.tick_deadline + 1.0),
            scenario: scenario.clone(),
            schedule: LinkSchedule::new(scenario),
            tick_sub: Some(tick_sub),
            progress_listener: Some(progress_listener),
            estimates,
            commands,
            links,
            links_notifier,
            links_svc,
            links_event,
            command_svcs,
            health_subs,
            health_len: (1..=m).map(|i| graph.edges().iter().filter(|e| e.to == i).count().max(1)).collect(),
            faults: ProcessFaults::new(scenario),
            health: None,
            rows: rows::Rows::new(m, scenario.ticks()),
            next_weights: 0,
            counters: Counters::default(),
            node,
        })
    }

    /// Blocks until every agent subscribed to the link weights, supervising the children.
    fn await_agents(&mut self, children: &mut Children) -> Result<(), CoordError> {
        let start = Instant::now();
        loop {
            let dc = self.links_svc.dynamic_config();
            // Every agent and the world (it reads the roster).
            if dc.number_of_subscribers() > self.m && self.links_event.dynamic_config().number_of_listeners() > self.m {
                return Ok(());
            }
            if let Some(i) = children.poll() {
                return Err(self.child_failed(children, i));
            }
            if start.elapsed() > STARTUP_TIMEOUT {
                let missing: Vec<String> = (0..self.m)
                    .filter(|&i| self.command_svcs[i].dynamic_config().number_of_publishers() == 0)
                    .map(|i| format!("agent {}", i + 1))
                    .collect();
                return Err(CoordError::Failed(format!(
                    "start-up timed out after {:.0} s; not connected: {}",
                    STARTUP_TIMEOUT.as_secs_f64(),
                    missing.join(", ")
                )));
            }
            interrupted()?;
            // Interrupted (EINTR) or not, the loop checks again.
            let _ = self.node.wait(Duration::from_millis(1));
        }
    }

    fn publish_weights(&mut self, upto: u64) -> Result<(), RuntimeError> {
        let mut any = false;
        while self.next_weights <= upto.min(self.last).min(self.faults.gate()) {
            let k = self.next_weights;
            let w = self.schedule.weights_at(self.scenario.tick_time(k));
            let roster: Vec<u32> = (1..=self.m).map(|i| self.faults.roster_entry(i, k)).collect();
            let mut payload = w.clone();
            payload.extend(roster.iter().map(|&r| f64::from(r)));
            let mut header = LinkHeader {
                tick: k,
                seq: k,
                t: self.scenario.tick_time(k),
                n_edges: w.len() as u32,
                n_agents: self.m as u32,
                ..LinkHeader::default()
            };
            header.seal(&payload);
            let _ = iceoryx2::port::update_connections::UpdateConnections::update_connections(&self.links);
            let mut sample = ipc("links loan", self.links.loan_slice_uninit(payload.len()))?;
            *sample.user_header_mut() = header;
            ipc("links send", sample.write_from_slice(&payload).send())?;
            self.rows.published(k, w, roster);
            self.counters.sent += 1;
            self.next_weights += 1;
            any = true;
        }
        if any {
            ipc("links notify", self.links_notifier.notify())?;
        }
        Ok(())
    }

    /// Moves every available sample into the store; true if anything arrived.
    fn drain(&mut self) -> Result<bool, RuntimeError> {
        let before = self.counters.received;
        if let Some(sub) = &self.tick_sub {
            while let Some(s) = ipc("world/tick receive", sub.receive())? {
                let h = *s.user_header();
                self.counters.received += 1;
                self.counters.world_sent = h.world_sent;
                self.counters.world_received = h.world_received;
                self.counters.world_held_inputs = h.held_inputs;
                let Ok(payload) = swarm_msgs::bounded(s.payload(), self.m) else {
                    tracing::warn!(tick = h.tick, len = s.payload().len(), "world tick of another size ignored");
                    continue;
                };
                self.rows.tick_in(h.tick, (h, payload.to_vec()));
            }
        }
        for (i, sub) in self.estimates.iter().enumerate() {
            while let Some(s) = ipc("estimate receive", sub.receive())? {
                self.counters.received += 1;
                self.rows.estimate_in(i, s.tick, Box::new(*s));
            }
        }
        for (i, sub) in self.commands.iter().enumerate() {
            while let Some(s) = ipc("command receive", sub.receive())? {
                self.counters.received += 1;
                if s.check(i + 1, None).is_err() {
                    continue;
                }
                self.rows.command_in(i, s.tick, *s);
            }
        }
        while let Some(s) = ipc("world/verdict receive", self.verdicts.receive())? {
            self.counters.received += 1;
            let h = *s.user_header();
            if let Ok(payload) = swarm_msgs::checked(s.payload(), self.m, |p| h.check(p, self.last_verdict_seq)) {
                self.last_verdict_seq = Some(h.seq);
                self.rows.merge_verdict(payload);
            }
        }
        for (i, sub) in self.health_subs.iter().enumerate() {
            while let Some(s) = ipc("health receive", sub.receive())? {
                self.counters.received += 1;
                let h = *s.user_header();
                match swarm_msgs::bounded(s.payload(), self.health_len[i]) {
                    Ok(payload) if h.is_intact(payload) => {
                        self.rows.health_in(i, h.tick, (h.isolated_ticks, payload.to_vec()));
                    }
                    _ => tracing::warn!(agent = i + 1, tick = h.tick, "health report rejected"),
                }
            }
        }
        Ok(self.counters.received > before)
    }

    /// Runs the lockstep to its end (or to the first failure).
    pub fn run(&mut self, children: &mut Children, collector: &mut Collector, bar: Option<&ProgressBar>) -> Result<(), CoordError> {
        let start = Instant::now();
        self.await_agents(children)?;
        tracing::debug!(after = ?start.elapsed(), "every agent connected");
        self.publish_weights(self.lookahead)?;
        let listener = self.progress_listener.take().ok_or_else(|| RuntimeError::ipc("world/progress listener", "run called twice"))?;
        let waitset = create_waitset::<Ipc>()?;
        let g_tick = ipc("waitset attach", waitset.attach_notification(&listener))?;
        let _g_supervise = ipc("waitset attach", waitset.attach_interval(SUPERVISION))?;
        let _g_term = signals::attach_wake(&waitset)?;
        let (mut last_progress, mut last_poll) = (Instant::now(), Instant::now());
        loop {
            if self.drain()? {
                last_progress = Instant::now();
            }
            self.finalize(children, collector, bar)?;
            if self.apply_process_faults(children)? {
                last_progress = Instant::now();
            }
            if self.rows.done() {
                self.tick_sub = None; // lets the world's linger end
                return Ok(());
            }
            if last_poll.elapsed() >= SUPERVISION {
                last_poll = Instant::now();
                while let Some(i) = children.poll() {
                    // After the shutdown header, children exit 0 while the coordinator may still
                    // be catching up on rows: that is the normal end, not a failure.
                    if children.procs[i].status.is_some_and(|s| s.success()) {
                        self.drain()?;
                        if self.saw_shutdown() {
                            continue;
                        }
                    }
                    return Err(self.child_failed(children, i));
                }
            }
            let limit = if self.rows.latest_tick().is_none() { STARTUP_TIMEOUT } else { self.hang_limit };
            if last_progress.elapsed() > limit {
                return Err(CoordError::Failed(self.hang_report(children, limit)));
            }
            interrupted()?;
            // `Interrupt` (a stop and continue, any handled signal) only means "look again".
            ipc(
                "waitset",
                waitset.wait_and_process_once(|id| {
                    if id.has_event_from(&g_tick) {
                        let _ = listener.try_wait(|_| {});
                    }
                    CallbackProgression::Continue
                }),
            )?;
            interrupted()?;
        }
    }

    /// Removes what crashed processes left behind (call after every child was reaped).
    pub fn cleanup_dead_nodes(&self) {
        let state = self.node.try_cleanup_dead_nodes();
        tracing::debug!(?state, "dead-node cleanup");
    }
}
