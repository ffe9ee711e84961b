//! The world process: integrates every follower's plant and paces the lockstep.
//!
//! Per tick k = 0..=K: publish `TickHeader{k, t_k, ξ₀(t_k)}` + every x_i(t_k) on `world/tick` and
//! notify; read the coordinator's roster of tick k (it rides on `links/weights`); block (WaitSet,
//! deadline `timing.tick_deadline`) until the command of tick k of every agent present in the
//! roster is in; integrate each agent over [t_k, t_{k+1}) with its input held. After tick K a
//! header with `shutdown = 1` ends the run.
//!
//! Degraded operation (issue 3): an agent absent from the roster (crashed, not yet rejoined), or
//! one that missed the deadline (hung: from then on it is treated as crashed until a new
//! incarnation appears in the roster), gets `[degraded].missing_input` — its last input or the
//! hover input — and the world counts every held input. A rejected command (integrity check)
//! counts as missing. Nothing waits for an absent agent, so a dead agent costs at most one
//! deadline.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use iceoryx2::waitset::WaitSetRunResult;
use swarm_core::graph::Graph;
use swarm_core::leader::Leader;
use swarm_core::plant::Plant;
use swarm_core::scenario::MissingInput;
use swarm_core::{Scenario, ScenarioError};
use swarm_msgs::{
    create_node, pack, run_config, wait_until, Command, LinkHeader, Measurement, RuntimeError, TickHeader, Topology, LOOKAHEAD, MAX_U,
    PROGRESS_EVERY,
};
use thiserror::Error;
use tracing::{debug, info};

/// How long the world waits for every agent to connect.
pub const STARTUP_TIMEOUT: Duration = Duration::from_secs(30);
/// Upper bound of the linger after the shutdown header (until every reader disconnected).
const LINGER: Duration = Duration::from_secs(3);

/// Command line of the world process.
#[derive(Debug, Clone)]
pub struct WorldArgs {
    /// The resolved scenario written by the coordinator.
    pub scenario: PathBuf,
    /// iceoryx2 prefix of the run.
    pub prefix: String,
}

#[derive(Debug, Error)]
pub enum WorldError {
    #[error("cannot read scenario {path}: {source}")]
    Read { path: PathBuf, source: std::io::Error },
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    #[error(transparent)]
    Runtime(#[from] RuntimeError),
    #[error("tick {tick}: no command within {secs} s from agent(s) {missing:?}")]
    Deadline { tick: u64, secs: f64, missing: Vec<usize> },
}

impl WorldError {
    /// Process exit code: 2 bad input, 3 tick deadline missed, 130 interrupted, 1 otherwise.
    pub fn exit_code(&self) -> i32 {
        match self {
            WorldError::Read { .. } | WorldError::Scenario(_) => 2,
            WorldError::Deadline { .. } => 3,
            WorldError::Runtime(RuntimeError::Interrupted) => 130,
            WorldError::Runtime(_) => 1,
        }
    }
}

/// What a finished run reports.
#[derive(Debug, Clone, Default)]
pub struct WorldReport {
    pub ticks: u64,
    pub non_finite_states: u64,
    pub held_inputs: u64,
}

/// Reads and validates a resolved scenario file.
pub fn load_scenario(path: &PathBuf) -> Result<Scenario, WorldError> {
    let text = std::fs::read_to_string(path).map_err(|source| WorldError::Read { path: path.clone(), source })?;
    Ok(Scenario::from_toml_str(&text, &[])?)
}

/// The world's ports.
struct Ports<S: Service = ipc::Service> {
    tick: Publisher<S, [Measurement], TickHeader>,
    tick_notifier: Notifier<S>,
    progress_notifier: Notifier<S>,
    commands: Vec<Subscriber<S, Command, ()>>,
    command_listener: Listener<S>,
    links: Subscriber<S, [f64], LinkHeader>,
    links_listener: Listener<S>,
}

fn open_ports<S: Service>(node: &Node<S>, topo: &Topology) -> Result<Ports<S>, RuntimeError> {
    let tick_svc = topo.world_tick(node)?;
    let tick =
        tick_svc.publisher_builder().initial_max_slice_len(topo.m).create().map_err(|e| RuntimeError::ipc("world/tick publisher", e))?;
    let tick_event = topo.world_tick_event(node)?;
    let tick_notifier = tick_event.notifier_builder().create().map_err(|e| RuntimeError::ipc("world/tick notifier", e))?;
    let progress_notifier =
        topo.world_progress_event(node)?.notifier_builder().create().map_err(|e| RuntimeError::ipc("world/progress notifier", e))?;
    let mut commands = Vec::with_capacity(topo.m);
    for i in 1..=topo.m {
        let svc = topo.command(node, i)?;
        commands.push(svc.subscriber_builder().buffer_size(4).create().map_err(|e| RuntimeError::ipc("command subscriber", e))?);
    }
    let command_listener =
        topo.command_event(node)?.listener_builder().create().map_err(|e| RuntimeError::ipc("agents/command listener", e))?;
    let links =
        topo.links(node)?.subscriber_builder().buffer_size(topo.buffer()).create().map_err(|e| RuntimeError::ipc("links subscriber", e))?;
    let links_listener = topo.links_event(node)?.listener_builder().create().map_err(|e| RuntimeError::ipc("links listener", e))?;
    // Ready when every agent (and the coordinator) listens: agents subscribe to world/tick last.
    wait_until(node, "all agents to subscribe to world/tick", STARTUP_TIMEOUT, || {
        tick_svc.dynamic_config().number_of_subscribers() > topo.m && tick_event.dynamic_config().number_of_listeners() >= topo.m
    })?;
    Ok(Ports { tick, tick_notifier, progress_notifier, commands, command_listener, links, links_listener })
}

/// The world's loop state.
struct World {
    scenario: Scenario,
    plant: Plant,
    leader: Leader,
    u_prev: Vec<[f64; MAX_U]>,
    sent: u64,
    received: u64,
    wall_ns_prev: u64,
    /// Rosters by tick (agent incarnations, 0 = absent), from the coordinator.
    rosters: std::collections::BTreeMap<u64, Vec<u32>>,
    last_links_seq: Option<u64>,
    last_command_seq: Vec<Option<u64>>,
    /// The incarnation of each agent the world gave up on (missed a deadline), 0 = none.
    gave_up: Vec<u32>,
    /// Inputs applied with the missing-input policy, summed over agents.
    held_inputs: u64,
    /// Commands rejected by the integrity check.
    rejected: u64,
}

impl World {
    fn publish<S: Service>(&mut self, ports: &Ports<S>, k: u64, shutdown: bool) -> Result<(), RuntimeError> {
        let xi0 = self.leader.state_at_tick(k);
        let header = TickHeader {
            tick: k,
            t: self.scenario.tick_time(k),
            wall_ns_prev: self.wall_ns_prev,
            world_sent: self.sent + 1,
            world_received: self.received,
            shutdown: u32::from(shutdown),
            n_agents: self.plant.states.len() as u32,
            nx: xi0.len() as u32,
            xi0: pack(xi0.as_slice()),
            seq: k,
            held_inputs: self.held_inputs,
            ..TickHeader::default()
        };
        let payload: Vec<Measurement> = (0..self.plant.states.len())
            .map(|i| Measurement { x: pack(self.plant.states[i].as_slice()), u_prev: self.u_prev[i] })
            .collect();
        let mut header = header;
        header.seal(&payload);
        // A restarted agent subscribes late: connect it before sending.
        let _ = iceoryx2::port::update_connections::UpdateConnections::update_connections(&ports.tick);
        let mut sample = ports.tick.loan_slice_uninit(self.plant.states.len()).map_err(|e| RuntimeError::ipc("world/tick loan", e))?;
        *sample.user_header_mut() = header;
        let sample = sample.write_from_fn(|i| payload[i]);
        sample.send().map_err(|e| RuntimeError::ipc("world/tick send", e))?;
        self.sent += 1;
        ports.tick_notifier.notify().map_err(|e| RuntimeError::ipc("world/tick notify", e))?;
        if shutdown || k.checked_rem(PROGRESS_EVERY) == Some(0) {
            ports.progress_notifier.notify().map_err(|e| RuntimeError::ipc("world/progress notify", e))?;
        }
        Ok(())
    }

    /// Moves every link-weight vector into `rosters` (the world needs only the roster part).
    fn drain_rosters<S: Service>(&mut self, ports: &Ports<S>) -> Result<(), RuntimeError> {
        while let Some(s) = ports.links.receive().map_err(|e| RuntimeError::ipc("links receive", e))? {
            let h = *s.user_header();
            if let Err(r) = h.check(s.payload(), self.last_links_seq) {
                tracing::warn!(tick = h.tick, reason = r.name(), "link weights rejected");
                continue;
            }
            self.last_links_seq = Some(h.seq);
            let roster = (1..=h.n_agents as usize).map(|i| h.incarnation(s.payload(), i)).collect();
            self.rosters.insert(h.tick, roster);
        }
        Ok(())
    }

    /// Blocks until the roster of tick k is in (the coordinator publishes it with the weights).
    fn roster(&mut self, ports: &Ports, waitset: &WaitSet<ipc::Service>, k: u64) -> Result<Vec<u32>, WorldError> {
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
            self.wait(ports, waitset, deadline - now)?;
        }
    }

    fn wait(&self, ports: &Ports, waitset: &WaitSet<ipc::Service>, timeout: Duration) -> Result<(), WorldError> {
        let r = waitset
            .wait_and_process_once_with_timeout(|_| CallbackProgression::Continue, timeout)
            .map_err(|e| RuntimeError::ipc("waitset", e))?;
        let _ = ports.command_listener.try_wait(|_| {});
        let _ = ports.links_listener.try_wait(|_| {});
        if matches!(r, WaitSetRunResult::Interrupt | WaitSetRunResult::TerminationRequest) {
            return Err(RuntimeError::Interrupted.into());
        }
        Ok(())
    }

    /// Blocks until the command of tick k of every agent expected by `roster` arrived (or the
    /// deadline passed: the late ones are given up, i.e. treated as crashed); each agent is
    /// integrated over [t_k, t_{k+1}) as soon as its command is in (when `advance`), which
    /// overlaps the world's work with the agents still computing. The others get the
    /// missing-input policy.
    fn collect(&mut self, ports: &Ports, waitset: &WaitSet<ipc::Service>, roster: &[u32], k: u64, advance: bool) -> Result<(), WorldError> {
        let m = ports.commands.len();
        let expected: Vec<bool> = (0..m).map(|i| roster.get(i).is_some_and(|&r| r != 0 && self.gave_up[i] != r)).collect();
        let mut got = vec![false; m];
        let deadline = Instant::now() + Duration::from_secs_f64(self.scenario.timing.tick_deadline);
        loop {
            for (i, sub) in ports.commands.iter().enumerate() {
                while let Some(s) = sub.receive().map_err(|e| RuntimeError::ipc("command receive", e))? {
                    self.received += 1;
                    if let Err(r) = s.check(i + 1, self.last_command_seq[i]) {
                        self.rejected += 1;
                        tracing::warn!(agent = i + 1, tick = s.tick, reason = r.name(), "command rejected");
                        continue;
                    }
                    self.last_command_seq[i] = Some(s.seq);
                    if s.tick == k && expected[i] && !got[i] {
                        got[i] = true;
                        if advance {
                            self.advance(i, &s.u);
                        }
                    }
                }
            }
            let missing: Vec<usize> = (0..m).filter(|&i| expected[i] && !got[i]).collect();
            let now = Instant::now();
            if missing.is_empty() || now >= deadline {
                for &i in &missing {
                    self.gave_up[i] = roster[i];
                    tracing::warn!(agent = i + 1, tick = k, "no command within the tick deadline: treated as crashed");
                }
                for i in (0..m).filter(|&i| !got[i]) {
                    self.hold(i, advance);
                }
                return Ok(());
            }
            self.wait(ports, waitset, deadline - now)?;
        }
    }

    /// Integrates an agent without a command of this tick with `[degraded].missing_input`.
    fn hold(&mut self, i: usize, advance: bool) {
        self.held_inputs += 1;
        if !advance {
            return;
        }
        let u = match self.scenario.degraded.missing_input {
            MissingInput::Last => self.u_prev[i],
            MissingInput::Hover => {
                let a = &self.scenario.agents[i];
                let hover: Vec<f64> = a.u_min.iter().zip(&a.u_max).map(|(l, h)| 0.0f64.clamp(*l, *h)).collect();
                pack(&hover)
            }
        };
        self.advance(i, &u);
    }

    fn advance(&mut self, i: usize, u: &[f64; MAX_U]) {
        let nu = self.plant.models[i].nu();
        self.plant.advance_agent(i, &u[..nu]);
        self.u_prev[i] = *u;
    }
}

/// Runs the world until the shutdown header is out.
pub fn run(args: &WorldArgs) -> Result<WorldReport, WorldError> {
    let scenario = load_scenario(&args.scenario)?;
    let graph = Graph::from_spec(&scenario.graph);
    let topo = Topology::from_edges(scenario.n_agents(), graph.edges().iter().map(|e| (e.from, e.to)), LOOKAHEAD);
    let cfg = run_config(&args.prefix)?;
    let node = create_node::<ipc::Service>(&cfg, "world")?;
    let ports = open_ports(&node, &topo)?;
    let waitset = WaitSetBuilder::new().create::<ipc::Service>().map_err(|e| RuntimeError::ipc("waitset", e))?;
    let _g1 = waitset.attach_notification(&ports.command_listener).map_err(|e| RuntimeError::ipc("waitset attach", e))?;
    // The roster rides on the coordinator's link weights, published far ahead: wait on them only
    // when a tick's roster is missing, so their notifications never wake the command wait.
    let roster_waitset = WaitSetBuilder::new().create::<ipc::Service>().map_err(|e| RuntimeError::ipc("waitset", e))?;
    let _g2 = roster_waitset.attach_notification(&ports.links_listener).map_err(|e| RuntimeError::ipc("waitset attach", e))?;
    let m = scenario.n_agents();
    let mut world = World {
        plant: Plant::new(&scenario),
        leader: Leader::new(&scenario.leader, scenario.timing.comm_dt),
        u_prev: vec![[0.0; MAX_U]; m],
        sent: 0,
        received: 0,
        wall_ns_prev: 0,
        rosters: std::collections::BTreeMap::new(),
        last_links_seq: None,
        last_command_seq: vec![None; m],
        gave_up: vec![0; m],
        held_inputs: 0,
        rejected: 0,
        scenario,
    };
    let last = world.scenario.ticks();
    info!(agents = m, ticks = last + 1, "world running");
    for k in 0..=last {
        let start = Instant::now();
        world.publish(&ports, k, false)?;
        let roster = world.roster(&ports, &roster_waitset, k)?;
        world.collect(&ports, &waitset, &roster, k, k < last)?;
        world.wall_ns_prev = start.elapsed().as_nanos() as u64;
    }
    world.publish(&ports, last + 1, true)?;
    debug!("shutdown published, lingering until every reader disconnected");
    let tick_svc = topo.world_tick(&node)?;
    let _ = wait_until(&node, "readers to disconnect", LINGER, || tick_svc.dynamic_config().number_of_subscribers() == 0);
    info!(held_inputs = world.held_inputs, rejected = world.rejected, "world done");
    Ok(WorldReport { ticks: last + 1, non_finite_states: world.plant.non_finite_states, held_inputs: world.held_inputs })
}
