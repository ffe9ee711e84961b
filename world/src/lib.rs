//! The world process: integrates every follower's plant and paces the lockstep.
//!
//! Per tick k = 0..=K: publish `TickHeader{k, t_k, ξ₀(t_k)}` + every x_i(t_k) on `world/tick` and
//! notify; read the coordinator's roster of tick k (`links/roster`); integrate each
//! agent over [t_k, t_{k+1}) with its input held. At sync ticks (`Scenario::is_sync_tick`: MPC
//! instants and the last tick) and at an agent's first tick the world first blocks (WaitSet,
//! deadline `timing.tick_deadline`) until the command of tick k of every agent present in the
//! roster is in; between them an agent's input cannot change ((6.16): it is held over δ), so the
//! world uses the last one and runs ahead, up to one MPC period. After tick K a header with
//! `shutdown = 1` ends the run.
//!
//! Degraded operation (issue 3): an agent absent from the roster (crashed, not yet rejoined), or
//! one that missed the deadline (hung: from then on it is treated as crashed until a new
//! incarnation appears in the roster), gets `[degraded].missing_input` — its last input or the
//! hover input — and the world counts every held input. A rejected command (integrity check)
//! counts as missing. Nothing waits for an absent agent, so a dead agent costs at most one
//! deadline.

use std::time::{Duration, Instant};

use iceoryx2::prelude::ipc;
use swarm_core::graph::Graph;
use swarm_core::Scenario;
use swarm_lockstep::actuator::RotorActuators;
use swarm_lockstep::protocol::WorldSchedule;
use swarm_lockstep::{WireCounters, WorldStep};
use swarm_msgs::{RuntimeError, VerdictHeader};
use swarm_transport::{lookahead_for, Drain, Iox, Notify, Publish, Topology, Transport, Wait};
use tracing::{debug, info};

/// How long the world waits for every agent to connect.
pub const STARTUP_TIMEOUT: Duration = Duration::from_secs(30);
/// Upper bound of the linger after the shutdown header (until every reader disconnected).
const LINGER: Duration = Duration::from_secs(3);

mod ports;
mod process;

use ports::{open_ports, Ports, COMMANDS, ROSTER};
pub use process::{load_scenario, WorldArgs, WorldError, WorldReport};

/// The world's loop state.
struct World {
    scenario: Scenario,
    /// Plant, leader and applied inputs (the lockstep's world step).
    step: WorldStep<RotorActuators>,
    sent: u64,
    received: u64,
    wall_ns_prev: u64,
    /// Rosters by tick (agent incarnations, 0 = absent), from the coordinator (`links/roster`).
    rosters: std::collections::BTreeMap<u64, Vec<u32>>,
    last_roster_seq: Option<u64>,
    last_command_seq: Vec<Option<u64>>,
    /// Whom the world waits for, and whom it gave up on (the lockstep's world schedule).
    schedule: WorldSchedule,
    verdicts_sent: u64,
    /// Ticks published since the agents were last woken.
    unnotified: std::cell::Cell<bool>,
    /// Wake the agents once per burst of ticks rather than every tick (see `publish`;
    /// `swarm_lockstep::protocol::burst_mode`).
    burst: bool,
    /// Number of agents.
    m: usize,
    /// Commands rejected by the integrity check.
    rejected: u64,
}

impl World {
    fn publish<T: Transport>(&mut self, ports: &mut Ports<T>, k: u64, shutdown: bool) -> Result<(), RuntimeError> {
        let counters = WireCounters { wall_ns_prev: self.wall_ns_prev, sent: self.sent + 1, received: self.received };
        let (header, payload) = self.step.tick(k, shutdown, counters);
        ports.tick.publish(&header, &payload)?;
        self.sent += 1;
        // With few agents per core, agents are woken every tick and run alongside the world. With
        // many, the cores are busy anyway and every wake-up is pure cost: they are woken once,
        // before the world next waits (`wait`), for the whole burst of ticks. (An early wake at
        // the first tick after a sync tick, to start on the period's observer work sooner, cost
        // 9 % at N = 100: `swarm.toml` 40 s 10.0 → 9.0 s, same bytes.)
        let after_sync = k == 0 || self.scenario.is_sync_tick(k - 1);
        if shutdown || !self.burst {
            ports.tick_notifier.notify()?;
            self.unnotified.set(false);
        } else {
            self.unnotified.set(true);
        }
        // The rows up to the last sync tick can be final now (every command of it is in).
        if shutdown || after_sync {
            ports.progress_notifier.notify()?;
        }
        Ok(())
    }

    /// Moves every roster that came in into `rosters`.
    fn drain_rosters<T: Transport>(&mut self, ports: &mut Ports<T>) -> Result<(), RuntimeError> {
        ports.roster.drain(|h, payload| match swarm_msgs::checked(payload, self.m, |p| h.check(p, self.last_roster_seq)) {
            Ok(p) if p.len() == self.m => {
                self.last_roster_seq = Some(h.seq);
                self.rosters.insert(h.tick, p.to_vec());
            }
            Ok(_) => tracing::warn!(tick = h.tick, agents = h.n_agents, "roster of another graph rejected"),
            Err(r) => tracing::warn!(tick = h.tick, reason = r.name(), "roster rejected"),
        })?;
        Ok(())
    }

    /// Blocks until the roster of tick k is in (the coordinator publishes it with the weights).
    fn roster<T: Transport>(&mut self, ports: &mut Ports<T>, waiter: &mut impl Wait, k: u64) -> Result<Vec<u32>, WorldError> {
        let deadline = Instant::now() + STARTUP_TIMEOUT;
        loop {
            self.drain_rosters(ports)?;
            if let Some(r) = self.rosters.remove(&k) {
                self.rosters.retain(|&t, _| t > k);
                return Ok(r);
            }
            let now = Instant::now();
            if now >= deadline {
                return Err(RuntimeError::Timeout { what: format!("the roster of tick {k}"), secs: STARTUP_TIMEOUT.as_secs_f64() }.into());
            }
            // The coordinator publishes rosters as rows become final: make sure it looks. Rosters
            // wake this wait only: they come far ahead of need.
            ports.progress_notifier.notify()?;
            waiter.watch(COMMANDS, false)?;
            waiter.watch(ROSTER, true)?;
            let waited = self.wait(ports, waiter, deadline - now);
            waiter.watch(ROSTER, false)?;
            waiter.watch(COMMANDS, true)?;
            waited?;
        }
    }

    fn wait<T: Transport>(&self, ports: &Ports<T>, waiter: &mut impl Wait, timeout: Duration) -> Result<(), WorldError> {
        if self.unnotified.replace(false) {
            ports.tick_notifier.notify()?;
        }
        // An early return (a signal, an interval) is fine: the callers loop.
        waiter.wait(Some(timeout))?;
        // Both queues are kept short, whichever is watched.
        waiter.consume(COMMANDS)?;
        waiter.consume(ROSTER)?;
        Ok(())
    }

    /// At a sync tick of an agent (see the module doc), blocks until its command of tick k
    /// arrived, or the deadline passed and it is not merely waiting for a hung in-neighbour (it
    /// is given up, i.e. treated as crashed, and a verdict says so). Each agent is integrated
    /// over [t_k, t_{k+1}) as soon as its input is known (when `advance`), which overlaps the
    /// world's work with the agents still computing. Absent and given-up agents get the
    /// missing-input policy.
    fn collect<T: Transport>(
        &mut self,
        ports: &mut Ports<T>,
        waiter: &mut impl Wait,
        roster: &[u32],
        k: u64,
        advance: bool,
    ) -> Result<(), WorldError> {
        let m = ports.commands.len();
        let wait = self.schedule.begin(roster, self.scenario.is_sync_tick(k));
        let mut got = vec![false; m];
        for i in 0..m {
            if self.schedule.present(i, roster) && !wait[i] {
                got[i] = true;
                if advance {
                    self.step.keep(i);
                }
            }
        }
        let mut deadline = Instant::now() + Duration::from_secs_f64(self.scenario.timing.tick_deadline);
        let mut extensions = 0;
        loop {
            self.drain_commands(ports, k, &wait, &mut got, advance)?;
            let missing: Vec<usize> = (0..m).filter(|&i| wait[i] && !got[i]).collect();
            let now = Instant::now();
            if !missing.is_empty() && now >= deadline {
                let hung = self.schedule.give_up(&missing, roster, extensions);
                for &i in &hung {
                    tracing::warn!(agent = i + 1, tick = k, "no command within the tick deadline: treated as crashed");
                }
                if !hung.is_empty() {
                    self.publish_verdict(ports, k)?;
                }
                if hung.len() < missing.len() {
                    // The others wait for the hung ones' estimates: the verdict frees them.
                    extensions += 1;
                    deadline = now + Duration::from_secs_f64(self.scenario.timing.tick_deadline);
                    continue;
                }
            }
            if missing.is_empty() || now >= deadline {
                for i in (0..m).filter(|&i| !got[i]) {
                    self.step.hold(i, advance);
                }
                self.schedule.end(roster);
                return Ok(());
            }
            self.wait(ports, waiter, deadline - now)?;
        }
    }

    /// Reads every command that came in; takes tick k's from the agents it waits for.
    fn drain_commands<T: Transport>(
        &mut self,
        ports: &mut Ports<T>,
        k: u64,
        wait: &[bool],
        got: &mut [bool],
        advance: bool,
    ) -> Result<(), WorldError> {
        for (i, sub) in ports.commands.iter_mut().enumerate() {
            sub.drain(|s, _| {
                self.received += 1;
                if let Err(r) = s.check(i + 1, self.last_command_seq[i]) {
                    self.rejected += 1;
                    return tracing::warn!(agent = i + 1, tick = s.tick, reason = r.name(), "command rejected");
                }
                self.last_command_seq[i] = Some(s.seq);
                self.schedule.note_command(i, s.tick);
                if s.tick == k && wait[i] && !got[i] {
                    got[i] = true;
                    if advance {
                        self.step.apply(i, &s.u);
                    }
                }
            })?;
        }
        Ok(())
    }

    fn publish_verdict<T: Transport>(&mut self, ports: &mut Ports<T>, k: u64) -> Result<(), RuntimeError> {
        let gave_up = self.schedule.gave_up();
        let mut header = VerdictHeader { tick: k, seq: self.verdicts_sent, ..VerdictHeader::default() };
        header.seal(gave_up);
        ports.verdict.publish(&header, gave_up)?;
        self.verdicts_sent += 1;
        self.sent += 1;
        // Agents waiting for a given-up neighbour listen to the tick event.
        ports.tick_notifier.notify()?;
        ports.progress_notifier.notify()?;
        Ok(())
    }
}

/// Runs the world until the shutdown header is out.
pub fn run(args: &WorldArgs) -> Result<WorldReport, WorldError> {
    swarm_msgs::signals::install()?;
    let scenario = load_scenario(&args.scenario)?;
    match &args.zenoh {
        None => run_with(&Iox::<ipc::Service>::open(&args.prefix, &args.root, "world")?, scenario),
        Some(router) => run_over_zenoh(&args.prefix, router, scenario),
    }
}

#[cfg(feature = "zenoh")]
fn run_over_zenoh(prefix: &str, router: &str, scenario: Scenario) -> Result<WorldReport, WorldError> {
    run_with(&swarm_transport_zenoh::Zenoh::client(prefix, "world", router)?, scenario)
}

#[cfg(not(feature = "zenoh"))]
fn run_over_zenoh(_: &str, _: &str, _: Scenario) -> Result<WorldReport, WorldError> {
    Err(RuntimeError::ipc("--zenoh", swarm_transport::NO_ZENOH).into())
}

/// Runs the world of `scenario` over `transport`.
pub fn run_with<T: Transport>(transport: &T, scenario: Scenario) -> Result<WorldReport, WorldError> {
    let graph = Graph::from_spec(&scenario.graph);
    let topo =
        Topology::from_edges(scenario.n_agents(), graph.edges().iter().map(|e| (e.from, e.to)), lookahead_for(scenario.ticks_per_mpc()));
    let (mut ports, listeners) = open_ports(transport, &topo)?;
    let ws = transport.wait_set()?;
    // The coordinator publishes rosters far ahead: they wake only a wait for a missing roster,
    // never the command wait.
    let mut waiter = T::waiter(&ws, &listeners, &[true, false], None)?;
    let m = scenario.n_agents();
    let mut world = World {
        step: WorldStep::from_scenario(&scenario)?,
        sent: 0,
        received: 0,
        wall_ns_prev: 0,
        rosters: std::collections::BTreeMap::new(),
        last_roster_seq: None,
        last_command_seq: vec![None; m],
        schedule: WorldSchedule::new((1..=m).map(|i| graph.in_neighbours(i)).collect()),
        verdicts_sent: 0,
        unnotified: std::cell::Cell::new(false),
        burst: swarm_lockstep::protocol::burst_mode(m),
        m,
        rejected: 0,
        scenario,
    };
    let last = world.scenario.ticks();
    info!(agents = m, ticks = last + 1, "world running");
    for k in 0..=last {
        let start = Instant::now();
        world.publish(&mut ports, k, false)?;
        let roster = world.roster(&mut ports, &mut waiter, k)?;
        world.collect(&mut ports, &mut waiter, &roster, k, k < last)?;
        world.wall_ns_prev = start.elapsed().as_nanos() as u64;
    }
    world.publish(&mut ports, last + 1, true)?;
    debug!("shutdown published, lingering until every reader disconnected");
    let _ = transport.wait_until("readers to disconnect", LINGER, || ports.tick.readers() == 0);
    info!(held_inputs = world.step.held_inputs, rejected = world.rejected, "world done");
    Ok(WorldReport { ticks: last + 1, non_finite_states: world.step.non_finite_states(), held_inputs: world.step.held_inputs })
}
