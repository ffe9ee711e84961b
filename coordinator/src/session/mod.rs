//! The coordinator's side of the lockstep: link weights out, every sample in, rows finalized,
//! children supervised.
//!
//! Row k is finalized when world tick k+1 (or the shutdown header after tick K) is seen and every
//! agent of the roster has sent its health report of tick k (its estimate valid at t_k and, at
//! the ticks the world waits for, its command came before) or was given up by the world
//! (`world/verdict`). After row k the weights of tick k+L+1 go out,
//! which keeps every process at most L ticks ahead of the coordinator, so the (L+4)-sample
//! subscriber buffers never overflow (L from `lookahead_for`: the world runs up to one MPC
//! period ahead of the agents).
//!
//! Each weight vector carries the roster of its tick (who the world waits for); process faults
//! of the scenario are executed at their tick (see `process_faults`).

use std::time::{Duration, Instant};

use iceoryx2::prelude::ipc;
use indicatif::ProgressBar;
use swarm_core::faults::ProcessFault;
use swarm_core::graph::Graph;
use swarm_core::links::LinkSchedule;
use swarm_core::Scenario;
use swarm_msgs::{
    signals, Command, EdgeHealth, Estimate, HealthHeader, LinkHeader, Measurement, RosterHeader, RuntimeError, TickHeader, VerdictHeader,
};
use swarm_transport::{lookahead_for, Drain, Iox, NoItems, Notify, Publish, Topology, Transport, Wait, Wire};

use crate::children::{describe, Children, Role};
use crate::process_faults::ProcessFaults;
use crate::CoordError;
use swarm_lockstep::health::HealthLog;
use swarm_lockstep::law::NeighbourPayload;
use swarm_lockstep::rows::{Collector, PayloadRow, TickRow};

mod faults;
mod rows;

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

/// The coordinator's ports and run state, over the transport `T` (iceoryx2 between processes).
/// `P` is the law's neighbour payload, which the rows read (Chapter 6's [`Estimate`]).
pub struct Session<T: Transport = Iox<ipc::Service>, P: Wire + PayloadRow + NeighbourPayload = Estimate> {
    m: usize,
    last: u64,
    lookahead: u64,
    verdicts: T::Subscriber<VerdictHeader, u32>,
    last_verdict_seq: Option<u64>,
    hang_limit: Duration,
    scenario: Scenario,
    schedule: LinkSchedule,
    tick_sub: Option<T::Subscriber<TickHeader, Measurement>>,
    /// `world/progress`, taken by `run` (the waiter borrows it).
    progress_listener: Vec<T::Listener>,
    estimates: Vec<T::Subscriber<P, NoItems>>,
    commands: Vec<T::Subscriber<Command, NoItems>>,
    links: T::Publisher<LinkHeader, f64>,
    links_notifier: T::Notifier,
    roster: T::Publisher<RosterHeader, u32>,
    roster_notifier: T::Notifier,
    health_subs: Vec<T::Subscriber<HealthHeader, EdgeHealth>>,
    /// Per agent: the most edge reports a health sample can hold (its in-edges).
    health_len: Vec<usize>,
    pub faults: ProcessFaults,
    /// Link health log (`links.csv`), when the caller attached one.
    pub health: Option<HealthLog>,
    /// The samples until their row is final, and when it is (`rows.rs`).
    rows: rows::Rows<P>,
    next_weights: u64,
    pub counters: Counters,
    // Last: ports must be dropped before their node.
    transport: T,
}

impl<P: Wire + PayloadRow + NeighbourPayload> Session<Iox<ipc::Service>, P> {
    /// Creates every service of the run and the coordinator's ports, before any child exists.
    pub fn open(scenario: &Scenario, prefix: &str, root: &std::path::Path) -> Result<Self, RuntimeError> {
        Session::open_with(Iox::open(prefix, root, "coordinator")?, scenario)
    }
}

impl<T: Transport, P: Wire + PayloadRow + NeighbourPayload> Session<T, P> {
    /// The coordinator's ports over `transport`.
    pub fn open_with(transport: T, scenario: &Scenario) -> Result<Self, RuntimeError> {
        let m = scenario.n_agents();
        let graph = Graph::from_spec(&scenario.graph);
        let lookahead = lookahead_for(scenario.ticks_per_mpc());
        let topo = Topology::from_edges(m, graph.edges().iter().map(|e| (e.from, e.to)), lookahead);
        let t = &transport;
        let tick_sub = t.subscriber(&topo.world_tick())?;
        let progress_listener = vec![t.listener(&topo.world_progress_event())?];
        let verdicts = t.subscriber(&topo.world_verdict())?;
        let estimates = (1..=m).map(|i| t.subscriber(&topo.estimate::<P>(i))).collect::<Result<_, _>>()?;
        let commands = (1..=m).map(|i| t.subscriber(&topo.command(i))).collect::<Result<_, _>>()?;
        let links = t.publisher(&topo.links())?;
        let links_notifier = t.notifier(&topo.links_event())?;
        let roster = t.publisher(&topo.roster())?;
        let roster_notifier = t.notifier(&topo.roster_event())?;
        let health_subs = (1..=m).map(|i| t.subscriber(&topo.health(i))).collect::<Result<_, _>>()?;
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
            progress_listener,
            estimates,
            commands,
            links,
            links_notifier,
            roster,
            roster_notifier,
            health_subs,
            health_len: topo.in_degree.iter().map(|&d| d.max(1)).collect(),
            faults: ProcessFaults::new(scenario),
            health: None,
            rows: rows::Rows::new(m, scenario.ticks()),
            next_weights: 0,
            counters: Counters::default(),
            transport,
        })
    }

    /// Blocks until every agent subscribed to the link weights, supervising the children.
    fn await_agents(&mut self, children: &mut Children) -> Result<(), CoordError> {
        let start = Instant::now();
        loop {
            // Every agent reads the weights; they and the world read the roster.
            let (m, links, roster) = (self.m, &self.links, &self.roster);
            if links.readers() >= m && self.links_notifier.listeners() >= m && roster.readers() > m && self.roster_notifier.listeners() >= 1
            {
                return Ok(());
            }
            if let Some(i) = children.poll() {
                return Err(self.child_failed(children, i));
            }
            if start.elapsed() > STARTUP_TIMEOUT {
                let missing: Vec<String> =
                    (0..self.m).filter(|&i| self.commands[i].writers() == 0).map(|i| format!("agent {}", i + 1)).collect();
                return Err(CoordError::Failed(format!(
                    "start-up timed out after {:.0} s; not connected: {}",
                    STARTUP_TIMEOUT.as_secs_f64(),
                    missing.join(", ")
                )));
            }
            interrupted()?;
            // Interrupted (EINTR) or not, the loop checks again; 5 ms, not 1: each look polls
            // every child and counts the readers of services with M + 1 ports.
            self.transport.pause(Duration::from_millis(5));
        }
    }

    fn publish_weights(&mut self, upto: u64) -> Result<(), RuntimeError> {
        let mut any = false;
        while self.next_weights <= upto.min(self.last).min(self.faults.gate()) {
            let k = self.next_weights;
            let w = self.schedule.weights_at(self.scenario.tick_time(k));
            let roster: Vec<u32> = (1..=self.m).map(|i| self.faults.roster_entry(i, k)).collect();
            // The roster first: an agent woken by the weights finds both.
            let mut header = RosterHeader { tick: k, seq: k, ..RosterHeader::default() };
            header.seal(&roster);
            self.roster.publish(&header, &roster)?;
            let mut header = LinkHeader {
                tick: k,
                seq: k,
                t: self.scenario.tick_time(k),
                n_edges: w.len() as u32,
                n_agents: self.m as u32,
                ..LinkHeader::default()
            };
            header.seal(&w);
            self.links.publish(&header, &w)?;
            self.rows.published(k, w, roster);
            self.counters.sent += 2;
            self.next_weights += 1;
            any = true;
        }
        if any {
            self.roster_notifier.notify()?;
            self.links_notifier.notify()?;
        }
        Ok(())
    }

    /// Moves every available sample into the store; true if anything arrived.
    fn drain(&mut self) -> Result<bool, RuntimeError> {
        let before = self.counters.received;
        let (m, counters, rows) = (self.m, &mut self.counters, &mut self.rows);
        if let Some(sub) = &mut self.tick_sub {
            sub.drain(|h, payload| {
                counters.received += 1;
                counters.world_sent = h.world_sent;
                counters.world_received = h.world_received;
                counters.world_held_inputs = h.held_inputs;
                let Ok(payload) = swarm_msgs::bounded(payload, m) else {
                    return tracing::warn!(tick = h.tick, len = payload.len(), "world tick of another size ignored");
                };
                rows.tick_in(h.tick, (*h, payload.to_vec()));
            })?;
        }
        for (i, sub) in self.estimates.iter_mut().enumerate() {
            counters.received += sub.drain(|s, _| rows.estimate_in(i, s.tick(), *s))? as u64;
        }
        let last_verdict_seq = &mut self.last_verdict_seq;
        counters.received += self.verdicts.drain(|h, payload| {
            if let Ok(payload) = swarm_msgs::checked(payload, m, |p| h.check(p, *last_verdict_seq)) {
                *last_verdict_seq = Some(h.seq);
                rows.merge_verdict(payload);
            }
        })? as u64;
        for (i, sub) in self.health_subs.iter_mut().enumerate() {
            let len = self.health_len[i];
            counters.received += sub.drain(|h, payload| match swarm_msgs::bounded(payload, len) {
                Ok(payload) if h.is_intact(payload) => rows.health_in(i, h.tick, (h.stats, h.isolated_ticks, payload.to_vec())),
                _ => tracing::warn!(agent = i + 1, tick = h.tick, "health report rejected"),
            })? as u64;
        }
        // After the health reports: an agent publishes a tick's command before its report, so
        // every command of a reported tick is in (`RowFinaliser`).
        for (i, sub) in self.commands.iter_mut().enumerate() {
            counters.received += sub.drain(|s, _| {
                if s.check(i + 1, None).is_ok() {
                    rows.command_in(i, s.tick, *s);
                }
            })? as u64;
        }
        Ok(self.counters.received > before)
    }

    /// Runs the lockstep to its end (or to the first failure).
    pub fn run(&mut self, children: &mut Children, collector: &mut Collector, bar: Option<&ProgressBar>) -> Result<(), CoordError> {
        let start = Instant::now();
        self.await_agents(children)?;
        tracing::debug!(after = ?start.elapsed(), "every agent connected");
        self.publish_weights(self.lookahead)?;
        let listeners = std::mem::take(&mut self.progress_listener);
        if listeners.is_empty() {
            return Err(RuntimeError::ipc("world/progress listener", "run called twice").into());
        }
        let ws = self.transport.wait_set()?;
        let mut waiter = T::waiter(&ws, &listeners, &[true], Some(SUPERVISION))?;
        let (mut last_progress, mut last_poll) = (Instant::now(), Instant::now());
        loop {
            if self.drain_and_finalize(children, collector, bar)? {
                last_progress = Instant::now();
            }
            if self.apply_process_faults(children)? {
                last_progress = Instant::now();
            }
            if self.rows.done() {
                self.tick_sub = None; // lets the world's linger end
                return Ok(());
            }
            if last_poll.elapsed() >= SUPERVISION {
                last_poll = Instant::now();
                let mut drained = false;
                while let Some(i) = children.poll() {
                    if children.procs[i].lost {
                        self.lost_with_host(children, i)?;
                        continue;
                    }
                    // After the shutdown header, children exit 0 while the coordinator may still
                    // be catching up on rows: that is the normal end, not a failure. One drain per
                    // pass, not per child: at 1000 agents a drain per exit (4000 ports each) took
                    // longer than the hang limit, with no row written meanwhile.
                    if children.procs[i].status.is_some_and(|s| s.success()) {
                        if !drained && self.drain()? {
                            last_progress = Instant::now();
                        }
                        drained = true;
                        if self.saw_shutdown() {
                            continue;
                        }
                    }
                    return Err(self.child_failed(children, i));
                }
            }
            let limit = if self.rows.latest_tick().is_none() { STARTUP_TIMEOUT } else { self.hang_limit };
            if last_progress.elapsed() > limit {
                // The coordinator's own slow pass is no hang of anyone: at 1000 agents one pass
                // (the children exiting, a drain of 4000 ports whose writers are gone) took
                // seconds. Look once more before blaming a process.
                if self.drain_and_finalize(children, collector, bar)? {
                    last_progress = Instant::now();
                    continue;
                }
                return Err(CoordError::Failed(self.hang_report(children, limit)));
            }
            interrupted()?;
            // An early return (a signal, the supervision interval) only means "look again".
            match waiter.wait(None) {
                Err(RuntimeError::Interrupted) => return Err(CoordError::Interrupted),
                r => r?,
            };
        }
    }

    /// Drains every port and writes every final row; whether anything came in or was written
    /// (rows count: at 1000 agents a backlog of rows takes seconds to write).
    fn drain_and_finalize(
        &mut self,
        children: &mut Children,
        collector: &mut Collector,
        bar: Option<&ProgressBar>,
    ) -> Result<bool, CoordError> {
        let (drained, next_row) = (self.drain()?, self.rows.next_row());
        self.finalize(children, collector, bar)?;
        Ok(drained || self.rows.next_row() > next_row)
    }

    /// Removes what crashed processes left behind (call after every child was reaped).
    pub fn cleanup_dead_nodes(&self) {
        self.transport.reap_dead_peers();
    }
}
