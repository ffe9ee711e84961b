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

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use iceoryx2::waitset::WaitSetRunResult;
use indicatif::ProgressBar;
use swarm_core::faults::ProcessFault;
use swarm_core::graph::Graph;
use swarm_core::links::LinkSchedule;
use swarm_core::Scenario;
use swarm_msgs::topology::PubSub;
use swarm_msgs::{
    create_node, lookahead_for, run_config, Command, EdgeHealth, Estimate, HealthHeader, LinkHeader, Measurement, RuntimeError, TickHeader,
    Topology, VerdictHeader,
};

use crate::children::{describe, Children, Role};
use crate::collect::{Collector, TickRow};
use crate::health::HealthLog;
use crate::process_faults::ProcessFaults;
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
    /// Boxed: an estimate is 1.4 kB, and a B-tree moves its values when nodes split.
    estimates: Vec<BTreeMap<u64, Box<Estimate>>>,
    commands: Vec<BTreeMap<u64, Command>>,
    /// Highest command tick seen per agent.
    last_command: Vec<Option<u64>>,
    latest_tick: Option<u64>,
    /// Health reports by tick per agent: (isolated ticks, per-edge counters).
    health: Vec<BTreeMap<u64, (u64, Vec<EdgeHealth>)>>,
    /// Published (weights, roster) by tick, until the row is final.
    published: BTreeMap<u64, (Vec<f64>, Vec<u32>)>,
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
    /// Per agent: the incarnation the world gave up on (0 = none).
    verdict: Vec<u32>,
    /// The roster of the last row written.
    row_roster: Vec<u32>,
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
    pub faults: ProcessFaults,
    /// Link health log (`links.csv`), when the caller attached one.
    pub health: Option<HealthLog>,
    /// Per agent: ticks the world applied the missing-input policy (absent or given up).
    pub held: Vec<u64>,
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
        let lookahead = lookahead_for(scenario.ticks_per_mpc());
        let topo = Topology::from_edges(m, graph.edges().iter().map(|e| (e.from, e.to)), lookahead);
        let cfg = run_config(prefix)?;
        let node = create_node::<Ipc>(&cfg, "coordinator")?;
        // Install the SIGINT/SIGTERM handler now (iceoryx2 does it on the first wait).
        let _ = node.wait(Duration::ZERO);
        let tick_sub = ipc("world/tick subscriber", topo.world_tick(&node)?.subscriber_builder().buffer_size(topo.buffer()).create())?;
        let progress_listener = ipc("world/progress listener", topo.world_progress_event(&node)?.listener_builder().create())?;
        let verdicts =
            ipc("world/verdict subscriber", topo.world_verdict(&node)?.subscriber_builder().buffer_size(topo.buffer()).create())?;
        let (estimates, commands, command_svcs) = agent_subscribers(&node, &topo)?;
        let links_svc = topo.links(&node)?;
        let links = ipc("links publisher", links_svc.publisher_builder().initial_max_slice_len(topo.n_edges + m).create())?;
        let links_event = topo.links_event(&node)?;
        let links_notifier = ipc("links notifier", links_event.notifier_builder().create())?;
        let store = Store {
            estimates: vec![BTreeMap::new(); m],
            commands: vec![BTreeMap::new(); m],
            last_command: vec![None; m],
            health: vec![BTreeMap::new(); m],
            ..Store::default()
        };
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
            verdict: vec![0; m],
            row_roster: Vec::new(),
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
            faults: ProcessFaults::new(scenario),
            health: None,
            held: vec![0; m],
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
            self.node.wait(Duration::from_millis(1)).map_err(|_| CoordError::Interrupted)?;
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
            self.store.published.insert(k, (w, roster));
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
                self.store.latest_tick = Some(h.tick);
                self.store.ticks.insert(h.tick, (h, s.payload().to_vec()));
            }
        }
        for (i, sub) in self.estimates.iter().enumerate() {
            while let Some(s) = ipc("estimate receive", sub.receive())? {
                self.counters.received += 1;
                self.store.estimates[i].insert(s.tick, Box::new(*s));
            }
        }
        for (i, sub) in self.commands.iter().enumerate() {
            while let Some(s) = ipc("command receive", sub.receive())? {
                self.counters.received += 1;
                if s.check(i + 1, None).is_err() {
                    continue;
                }
                self.store.last_command[i] = Some(s.tick);
                self.store.commands[i].insert(s.tick, *s);
            }
        }
        while let Some(s) = ipc("world/verdict receive", self.verdicts.receive())? {
            self.counters.received += 1;
            let h = *s.user_header();
            if h.check(s.payload(), self.last_verdict_seq).is_ok() {
                self.last_verdict_seq = Some(h.seq);
                for (g, v) in self.verdict.iter_mut().zip(s.payload()) {
                    if *v != 0 {
                        *g = *v;
                    }
                }
            }
        }
        for (i, sub) in self.health_subs.iter().enumerate() {
            while let Some(s) = ipc("health receive", sub.receive())? {
                self.counters.received += 1;
                let h = *s.user_header();
                if h.is_intact(s.payload()) {
                    self.store.health[i].insert(h.tick, (h.isolated_ticks, s.payload().to_vec()));
                }
            }
        }
        Ok(self.counters.received > before)
    }

    /// Writes every row whose successor tick is in; publishes the weights it unlocks.
    fn finalize(&mut self, children: &mut Children, collector: &mut Collector, bar: Option<&ProgressBar>) -> Result<(), CoordError> {
        while self.next_row <= self.last {
            let k = self.next_row;
            let Some(wall_ns) = self.store.ticks.get(&(k + 1)).map(|(h, _)| h.wall_ns_prev) else { break };
            if !self.row_complete(k) {
                break;
            }
            collector.tick_wall_us.push(wall_ns as f64 / 1000.0);
            let Some((header, measurements)) = self.store.ticks.remove(&k) else {
                collector.lost += self.m as u64;
                self.next_row += 1;
                continue;
            };
            let estimates: Vec<Option<Estimate>> = self.store.estimates.iter_mut().map(|e| e.remove(&k).map(|b| *b)).collect();
            let commands: Vec<Option<Command>> = self.store.commands.iter_mut().map(|c| c.remove(&k)).collect();
            let (weights, roster) = self.store.published.remove(&k).unwrap_or_default();
            collector.absent = self.absent_at(children, k, &roster, &estimates, &commands)?;
            self.row_roster = roster.clone();
            let row = TickRow { header: &header, measurements: &measurements, estimates: &estimates, commands: &commands };
            collector.add(&row).map_err(|e| CoordError::Io { path: "timeseries.csv".into(), source: e })?;
            self.health_rows(k, header.t, &weights)?;
            self.store.estimates.iter_mut().for_each(|e| e.retain(|&t, _| t > k));
            self.store.commands.iter_mut().for_each(|c| c.retain(|&t, _| t > k));
            self.next_row += 1;
            self.publish_weights(k + self.lookahead + 1)?;
            if let Some(bar) = bar {
                bar.set_position(self.next_row);
            }
        }
        Ok(())
    }

    /// Whether every agent of tick k's roster sent its estimate valid at t_k (none on its first
    /// tick) and its command of tick k, or was given up. Waiting for both keeps the estimate
    /// queues as short as the command queues (an agent can run ahead while a drain is under way).
    fn row_complete(&self, k: u64) -> bool {
        let Some((_, roster)) = self.store.published.get(&k) else { return true };
        (0..self.m).all(|i| {
            let r = roster[i];
            let first = self.row_roster.get(i).is_none_or(|&p| p != r);
            let sent = self.store.commands[i].contains_key(&k) && (first || self.store.estimates[i].contains_key(&k));
            r == 0 || sent || self.verdict[i] == r || self.faults.given_up[i] == Some(r)
        })
    }

    /// Which agents have no row at tick k. An agent listed in the roster whose command is missing
    /// although the world moved on was given up by the world (it missed the tick deadline).
    fn absent_at(
        &mut self,
        children: &mut Children,
        k: u64,
        roster: &[u32],
        estimates: &[Option<Estimate>],
        commands: &[Option<Command>],
    ) -> Result<Vec<bool>, CoordError> {
        let mut absent = vec![false; self.m];
        for i in 0..self.m {
            let r = roster.get(i).copied().unwrap_or(1);
            if r != 0 && commands[i].is_none() && self.faults.given_up[i] != Some(r) {
                self.given_up(children, i + 1, k, r)?;
            }
            let gone = r == 0 || self.faults.given_up[i] == Some(r);
            self.held[i] += u64::from(gone);
            if let Some(h) = self.health.as_mut() {
                h.absent_ticks[i] += u64::from(gone);
            }
            // A rejoined agent's first tick has its command but no estimate yet.
            absent[i] = gone || (estimates[i].is_none() && self.faults.fates[i].restarts > 0);
        }
        Ok(absent)
    }

    /// The world gave up on agent `i` at tick k: a planned hang is detected (SIGKILL, treated as
    /// crashed); anything else fails the run.
    fn given_up(&mut self, children: &mut Children, i: usize, k: u64, incarnation: u32) -> Result<(), CoordError> {
        let Some(stopped) = self.faults.stopped[i - 1].take() else {
            let label = children.agent(i).map_or(format!("agent {i}"), |n| children.procs[n].label());
            return Err(CoordError::Failed(format!(
                "{label} hangs: no command for tick {k} within the tick deadline of {:.1} s (not a fault of the scenario)",
                self.scenario.timing.tick_deadline
            )));
        };
        let detected_after = stopped.elapsed().as_secs_f64();
        children.kill_agent(i);
        self.cleanup_dead_nodes();
        self.faults.given_up[i - 1] = Some(incarnation);
        self.faults.incarnation[i - 1] = 0;
        let extra = serde_json::json!({ "detected_tick": k, "detected_after_s": detected_after, "deadline_s": self.scenario.timing.tick_deadline, "treated_as": "crashed" });
        if let Some(ev) = self.faults.fates[i - 1].events.last_mut().and_then(|e| e.as_object_mut()) {
            if let serde_json::Value::Object(extra) = extra {
                ev.extend(extra);
            }
        }
        tracing::warn!(agent = i, tick = k, detected_after, "hung agent detected and killed");
        Ok(())
    }

    fn health_rows(&mut self, k: u64, t: f64, weights: &[f64]) -> Result<(), CoordError> {
        let Some(log) = self.health.as_mut() else { return Ok(()) };
        for (i, reports) in self.store.health.iter_mut().enumerate() {
            if let Some((iso, edges)) = reports.remove(&k) {
                log.add(t, i + 1, iso, &edges, weights).map_err(|e| CoordError::Io { path: "links.csv".into(), source: e })?;
            }
            reports.retain(|&t, _| t > k);
        }
        Ok(())
    }

    /// Executes every process fault whose tick has come (see `process_faults` for the order).
    fn apply_process_faults(&mut self, children: &mut Children) -> Result<bool, CoordError> {
        let mut any = false;
        while let Some(ev) = self.faults.due(self.next_weights) {
            let i = ev.agent;
            let finished = ev.tick == 0 || self.store.last_command[i - 1].is_some_and(|c| c + 1 >= ev.tick);
            let alive = children.agent(i).is_some();
            match ev.fault {
                ProcessFault::Crash | ProcessFault::Hang if alive && !finished => break,
                ProcessFault::Crash if alive => {
                    children.kill_agent(i);
                    self.cleanup_dead_nodes();
                    self.faults.incarnation[i - 1] = 0;
                    self.faults.record(i, ev.tick, ev.fault, serde_json::json!({}));
                }
                ProcessFault::Hang if alive => {
                    children.stop_agent(i);
                    self.faults.stopped[i - 1] = Some(Instant::now());
                    self.faults.record(i, ev.tick, ev.fault, serde_json::json!({}));
                }
                ProcessFault::Restart if alive && self.faults.stopped[i - 1].is_some() => break, // hang not detected yet
                ProcessFault::Restart if !alive => {
                    if self.store.latest_tick.is_none_or(|t| t < ev.tick) {
                        break;
                    }
                    self.restart(children, i, ev.tick)?;
                }
                _ => {
                    tracing::warn!(agent = i, tick = ev.tick, fault = ?ev.fault, "process fault skipped (the agent is not in a state it applies to)")
                }
            }
            self.faults.done();
            any = true;
        }
        if any {
            self.publish_weights(self.next_row + self.lookahead)?;
        }
        Ok(any)
    }

    /// Starts agent `i` again at tick k: it serves from k+1 and is in the roster from k+1.
    fn restart(&mut self, children: &mut Children, i: usize, k: u64) -> Result<(), CoordError> {
        self.cleanup_dead_nodes();
        children.respawn_agent(i, k + 1).map_err(|e| CoordError::Failed(e.to_string()))?;
        let start = Instant::now();
        // The rejoined agent says hello (a health report of tick k) once it listens to world/tick.
        while self.store.health[i - 1].range(k..).next().is_none() {
            self.drain()?;
            if let Some(n) = children.poll() {
                return Err(self.child_failed(children, n));
            }
            if start.elapsed() > STARTUP_TIMEOUT {
                return Err(CoordError::Failed(format!("restarted agent {i} did not connect within {} s", STARTUP_TIMEOUT.as_secs())));
            }
            self.node.wait(Duration::from_millis(1)).map_err(|_| CoordError::Interrupted)?;
        }
        self.store.health[i - 1].retain(|&t, _| t > k);
        if let Some(log) = self.health.as_mut() {
            log.restarted(i);
        }
        let n = self.faults.fates[i - 1].restarts + 2;
        self.faults.rejoin_at[i - 1] = Some((k + 1, n));
        self.faults.given_up[i - 1] = None;
        self.faults.record(
            i,
            k,
            ProcessFault::Restart,
            serde_json::json!({ "first_tick": k + 1, "connect_s": start.elapsed().as_secs_f64() }),
        );
        Ok(())
    }

    /// Runs the lockstep to its end (or to the first failure).
    pub fn run(&mut self, children: &mut Children, collector: &mut Collector, bar: Option<&ProgressBar>) -> Result<(), CoordError> {
        let start = Instant::now();
        self.await_agents(children)?;
        tracing::debug!(after = ?start.elapsed(), "every agent connected");
        self.publish_weights(self.lookahead)?;
        let listener = self.progress_listener.take().ok_or_else(|| RuntimeError::ipc("world/progress listener", "run called twice"))?;
        let waitset = ipc("waitset", WaitSetBuilder::new().create::<Ipc>())?;
        let g_tick = ipc("waitset attach", waitset.attach_notification(&listener))?;
        let _g_supervise = ipc("waitset attach", waitset.attach_interval(SUPERVISION))?;
        let (mut last_progress, mut last_poll) = (Instant::now(), Instant::now());
        loop {
            if self.drain()? {
                last_progress = Instant::now();
            }
            self.finalize(children, collector, bar)?;
            if self.apply_process_faults(children)? {
                last_progress = Instant::now();
            }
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
        if status.code() == Some(130)
            || std::os::unix::process::ExitStatusExt::signal(&status) == Some(libc::SIGINT)
            || self.node.wait(Duration::ZERO).is_err()
        {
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
