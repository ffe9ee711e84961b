//! The coordinator's side of the lockstep: link weights out, every sample in, rows finalized,
//! children supervised.
//!
//! Row k is finalized when world tick k+1 (or the shutdown header after tick K) is seen: by then
//! x(t_k), ξ₀(t_k), every estimate valid at t_k and every command of tick k have been published.
//! After row k the weights of tick k+L+1 go out, which keeps every process at most L ticks ahead
//! of the coordinator, so the (L+4)-sample subscriber buffers never overflow.

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

use indicatif::ProgressBar;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use iceoryx2::waitset::WaitSetRunResult;
use swarm_core::graph::Graph;
use swarm_core::links::LinkSchedule;
use swarm_core::Scenario;
use swarm_msgs::topology::PubSub;
use swarm_msgs::{create_node, run_config, Command, Estimate, LinkHeader, Measurement, RuntimeError, TickHeader, Topology, LOOKAHEAD};

use crate::children::{describe, Children, Role};
use crate::collect::{Collector, TickRow};
use crate::CoordError;

type Ipc = ipc::Service;

/// Child exit checks happen at least this often.
const SUPERVISION: Duration = Duration::from_millis(100);
/// How long all agents may take to connect.
const STARTUP_TIMEOUT: Duration = Duration::from_secs(30);

fn ipc<T, E: std::fmt::Debug>(what: &str, r: Result<T, E>) -> Result<T, RuntimeError> {
    r.map_err(|e| RuntimeError::ipc(what, e))
}

/// Samples received but not yet turned into rows.
#[derive(Default)]
struct Store {
    ticks: BTreeMap<u64, (TickHeader, Vec<Measurement>)>,
    estimates: Vec<BTreeMap<u64, Estimate>>,
    commands: Vec<BTreeMap<u64, Command>>,
    /// Highest command tick seen per agent.
    last_command: Vec<Option<u64>>,
    latest_tick: Option<u64>,
}

/// Message counters of the coordinator and the world's last report.
#[derive(Debug, Clone, Copy, Default)]
pub struct Counters {
    pub sent: u64,
    pub received: u64,
    pub world_sent: u64,
    pub world_received: u64,
}

/// The coordinator's ports and run state.
pub struct Session {
    m: usize,
    last: u64,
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
    store: Store,
    next_row: u64,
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
    pub fn open(scenario: &Scenario, prefix: &str) -> Result<Self, RuntimeError> {
        let m = scenario.n_agents();
        let graph = Graph::from_spec(&scenario.graph);
        let topo = Topology::from_edges(m, graph.edges().iter().map(|e| (e.from, e.to)), LOOKAHEAD);
        let cfg = run_config(prefix)?;
        let node = create_node::<Ipc>(&cfg, "coordinator")?;
        // Install the SIGINT/SIGTERM handler now (iceoryx2 does it on the first wait).
        let _ = node.wait(Duration::ZERO);
        let tick_sub = ipc("world/tick subscriber", topo.world_tick(&node)?.subscriber_builder().buffer_size(topo.buffer()).create())?;
        let progress_listener = ipc("world/progress listener", topo.world_progress_event(&node)?.listener_builder().create())?;
        let (estimates, commands, command_svcs) = agent_subscribers(&node, &topo)?;
        let links_svc = topo.links(&node)?;
        let links = ipc("links publisher", links_svc.publisher_builder().initial_max_slice_len(topo.n_edges.max(1)).create())?;
        let links_event = topo.links_event(&node)?;
        let links_notifier = ipc("links notifier", links_event.notifier_builder().create())?;
        let store = Store { estimates: vec![BTreeMap::new(); m], commands: vec![BTreeMap::new(); m], last_command: vec![None; m], ..Store::default() };
        Ok(Session {
            m,
            last: scenario.ticks(),
            hang_limit: Duration::from_secs_f64(scenario.timing.tick_deadline + 0.5),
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
            store,
            next_row: 0,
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
            if dc.number_of_subscribers() >= self.m && self.links_event.dynamic_config().number_of_listeners() >= self.m {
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
                return Err(CoordError::Failed(format!("start-up timed out after {:.0} s; not connected: {}", STARTUP_TIMEOUT.as_secs_f64(), missing.join(", "))));
            }
            self.node.wait(Duration::from_millis(1)).map_err(|_| CoordError::Interrupted)?;
        }
    }

    fn publish_weights(&mut self, upto: u64) -> Result<(), RuntimeError> {
        let mut any = false;
        while self.next_weights <= upto.min(self.last) {
            let k = self.next_weights;
            let w = self.schedule.weights_at(self.scenario.tick_time(k));
            let mut sample = ipc("links loan", self.links.loan_slice_uninit(w.len()))?;
            *sample.user_header_mut() = LinkHeader { tick: k, n_edges: w.len() as u32, _pad: 0 };
            ipc("links send", sample.write_from_slice(&w).send())?;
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
                self.store.latest_tick = Some(h.tick);
                self.store.ticks.insert(h.tick, (h, s.payload().to_vec()));
            }
        }
        for (i, sub) in self.estimates.iter().enumerate() {
            while let Some(s) = ipc("estimate receive", sub.receive())? {
                self.counters.received += 1;
                self.store.estimates[i].insert(s.tick, *s);
            }
        }
        for (i, sub) in self.commands.iter().enumerate() {
            while let Some(s) = ipc("command receive", sub.receive())? {
                self.counters.received += 1;
                self.store.last_command[i] = Some(s.tick);
                self.store.commands[i].insert(s.tick, *s);
            }
        }
        Ok(self.counters.received > before)
    }

    /// Writes every row whose successor tick is in; publishes the weights it unlocks.
    fn finalize(&mut self, collector: &mut Collector, bar: Option<&ProgressBar>) -> Result<(), CoordError> {
        while self.next_row <= self.last {
            let k = self.next_row;
            let Some(wall_ns) = self.store.ticks.get(&(k + 1)).map(|(h, _)| h.wall_ns_prev) else { break };
            collector.tick_wall_us.push(wall_ns as f64 / 1000.0);
            let Some((header, measurements)) = self.store.ticks.remove(&k) else {
                collector.lost += self.m as u64;
                self.next_row += 1;
                continue;
            };
            let estimates: Vec<Option<Estimate>> = self.store.estimates.iter_mut().map(|e| e.remove(&k)).collect();
            let commands: Vec<Option<Command>> = self.store.commands.iter_mut().map(|c| c.remove(&k)).collect();
            let row = TickRow { header: &header, measurements: &measurements, estimates: &estimates, commands: &commands };
            collector.add(&row).map_err(|e| CoordError::Io { path: "timeseries.csv".into(), source: e })?;
            self.store.estimates.iter_mut().for_each(|e| e.retain(|&t, _| t > k));
            self.store.commands.iter_mut().for_each(|c| c.retain(|&t, _| t > k));
            self.next_row += 1;
            self.publish_weights(k + LOOKAHEAD as u64 + 1)?;
            if let Some(bar) = bar {
                bar.set_position(self.next_row);
            }
        }
        Ok(())
    }

    /// Runs the lockstep to its end (or to the first failure).
    pub fn run(&mut self, children: &mut Children, collector: &mut Collector, bar: Option<&ProgressBar>) -> Result<(), CoordError> {
        self.await_agents(children)?;
        self.publish_weights(LOOKAHEAD as u64)?;
        let listener = self.progress_listener.take().ok_or_else(|| RuntimeError::ipc("world/progress listener", "run called twice"))?;
        let waitset = ipc("waitset", WaitSetBuilder::new().create::<Ipc>())?;
        let g_tick = ipc("waitset attach", waitset.attach_notification(&listener))?;
        let _g_supervise = ipc("waitset attach", waitset.attach_interval(SUPERVISION))?;
        let (mut last_progress, mut last_poll) = (Instant::now(), Instant::now());
        loop {
            if self.drain()? {
                last_progress = Instant::now();
            }
            self.finalize(collector, bar)?;
            if self.next_row > self.last {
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
            let limit = if self.store.latest_tick.is_none() { STARTUP_TIMEOUT } else { self.hang_limit };
            if last_progress.elapsed() > limit {
                return Err(CoordError::Failed(self.hang_report(children, limit)));
            }
            let r = ipc(
                "waitset",
                waitset.wait_and_process_once(|id| {
                    if id.has_event_from(&g_tick) {
                        let _ = listener.try_wait(|_| {});
                    }
                    CallbackProgression::Continue
                }),
            )?;
            if matches!(r, WaitSetRunResult::Interrupt | WaitSetRunResult::TerminationRequest) {
                return Err(CoordError::Interrupted);
            }
        }
    }

    fn saw_shutdown(&self) -> bool {
        self.store.latest_tick.is_some_and(|t| t > self.last)
    }

    /// Agents whose command of the pending tick is missing.
    fn missing_commands(&self) -> Vec<usize> {
        let Some(p) = self.store.latest_tick else { return Vec::new() };
        (0..self.m).filter(|&i| self.store.last_command[i].is_none_or(|c| c < p)).map(|i| i + 1).collect()
    }

    fn hang_report(&self, children: &Children, limit: Duration) -> String {
        let label = |role: Role| children.procs.iter().find(|p| p.role == role).map_or(role.to_string(), |p| p.label());
        let secs = limit.as_secs_f64();
        let Some(p) = self.store.latest_tick else {
            return format!("{} hangs: no tick 0 within {secs:.1} s of start-up", label(Role::World));
        };
        let missing = self.missing_commands();
        if missing.is_empty() {
            return format!("{} hangs: every command of tick {p} is in but no tick {} within {secs:.1} s", label(Role::World), p + 1);
        }
        let names: Vec<String> = missing.iter().map(|&i| label(Role::Agent(i))).collect();
        format!("{} hang(s): no command for tick {p} within {secs:.1} s", names.join(", "))
    }

    /// The failure report for child `i`, which just exited.
    fn child_failed(&self, children: &Children, i: usize) -> CoordError {
        let p = &children.procs[i];
        let Some(status) = p.status else { return CoordError::Failed(format!("{} ended", p.label())) };
        if status.code() == Some(130) || std::os::unix::process::ExitStatusExt::signal(&status) == Some(libc::SIGINT) || self.node.wait(Duration::ZERO).is_err() {
            return CoordError::Interrupted;
        }
        let mut msg = format!("{} {} before the run ended", p.label(), describe(status));
        if status.code() == Some(2) {
            msg.push_str(" (it rejected the resolved scenario or its arguments: are the world/agent binaries stale? rebuild with `cargo build --release --workspace`)");
        }
        if p.role == Role::World && status.code() == Some(3) {
            let names: Vec<String> = self.missing_commands().iter().map(|i| format!("agent {i}")).collect();
            msg.push_str(&format!(" (tick deadline missed; no command from {})", names.join(", ")));
        }
        CoordError::Failed(msg)
    }

    /// Removes what crashed processes left behind (call after every child was reaped).
    pub fn cleanup_dead_nodes(&self) {
        let state = self.node.try_cleanup_dead_nodes();
        tracing::debug!(?state, "dead-node cleanup");
    }
}
