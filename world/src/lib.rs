//! The world process: integrates every follower's plant and paces the lockstep.
//!
//! Per tick k = 0..=K: publish `TickHeader{k, t_k, ξ₀(t_k)}` + every x_i(t_k) on `world/tick` and
//! notify; block (WaitSet, deadline `timing.tick_deadline`) until all M commands of tick k are in;
//! integrate each agent over [t_k, t_{k+1}) with its input held. After tick K a header with
//! `shutdown = 1` ends the run.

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
use swarm_core::{Scenario, ScenarioError};
use swarm_msgs::{create_node, pack, run_config, wait_until, Command, Measurement, RuntimeError, TickHeader, Topology, LOOKAHEAD, MAX_U, PROGRESS_EVERY};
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
}

fn open_ports<S: Service>(node: &Node<S>, topo: &Topology) -> Result<Ports<S>, RuntimeError> {
    let tick_svc = topo.world_tick(node)?;
    let tick = tick_svc.publisher_builder().initial_max_slice_len(topo.m).create().map_err(|e| RuntimeError::ipc("world/tick publisher", e))?;
    let tick_event = topo.world_tick_event(node)?;
    let tick_notifier = tick_event.notifier_builder().create().map_err(|e| RuntimeError::ipc("world/tick notifier", e))?;
    let progress_notifier = topo.world_progress_event(node)?.notifier_builder().create().map_err(|e| RuntimeError::ipc("world/progress notifier", e))?;
    let mut commands = Vec::with_capacity(topo.m);
    for i in 1..=topo.m {
        let svc = topo.command(node, i)?;
        commands.push(svc.subscriber_builder().buffer_size(4).create().map_err(|e| RuntimeError::ipc("command subscriber", e))?);
    }
    let command_listener = topo.command_event(node)?.listener_builder().create().map_err(|e| RuntimeError::ipc("agents/command listener", e))?;
    // Ready when every agent (and the coordinator) listens: agents subscribe to world/tick last.
    wait_until(node, "all agents to subscribe to world/tick", STARTUP_TIMEOUT, || {
        tick_svc.dynamic_config().number_of_subscribers() > topo.m && tick_event.dynamic_config().number_of_listeners() >= topo.m
    })?;
    Ok(Ports { tick, tick_notifier, progress_notifier, commands, command_listener })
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
            _pad: 0,
            xi0: pack(xi0.as_slice()),
        };
        let mut sample = ports.tick.loan_slice_uninit(self.plant.states.len()).map_err(|e| RuntimeError::ipc("world/tick loan", e))?;
        *sample.user_header_mut() = header;
        let sample = sample.write_from_fn(|i| Measurement { x: pack(self.plant.states[i].as_slice()), u_prev: self.u_prev[i] });
        sample.send().map_err(|e| RuntimeError::ipc("world/tick send", e))?;
        self.sent += 1;
        ports.tick_notifier.notify().map_err(|e| RuntimeError::ipc("world/tick notify", e))?;
        if shutdown || k.checked_rem(PROGRESS_EVERY) == Some(0) {
            ports.progress_notifier.notify().map_err(|e| RuntimeError::ipc("world/progress notify", e))?;
        }
        Ok(())
    }

    /// Blocks until every agent's command of tick k arrived (or the deadline passed); each agent
    /// is integrated over [t_k, t_{k+1}) as soon as its command is in (when `advance`), which
    /// overlaps the world's work with the agents still computing.
    fn collect(&mut self, ports: &Ports, waitset: &WaitSet<ipc::Service>, guard: &WaitSetGuard<ipc::Service>, k: u64, advance: bool) -> Result<(), WorldError> {
        let m = ports.commands.len();
        let mut got = vec![false; m];
        let secs = self.scenario.timing.tick_deadline;
        let deadline = Instant::now() + Duration::from_secs_f64(secs);
        loop {
            for (i, sub) in ports.commands.iter().enumerate() {
                while let Some(s) = sub.receive().map_err(|e| RuntimeError::ipc("command receive", e))? {
                    self.received += 1;
                    if s.tick == k && !got[i] {
                        got[i] = true;
                        if advance {
                            self.advance(i, &s.u);
                        }
                    }
                }
            }
            if got.iter().all(|g| *g) {
                return Ok(());
            }
            let now = Instant::now();
            if now >= deadline {
                let missing = got.iter().enumerate().filter(|(_, g)| !**g).map(|(i, _)| i + 1).collect();
                return Err(WorldError::Deadline { tick: k, secs, missing });
            }
            let r = waitset
                .wait_and_process_once_with_timeout(
                    |id| {
                        if id.has_event_from(guard) {
                            let _ = ports.command_listener.try_wait(|_| {});
                        }
                        CallbackProgression::Continue
                    },
                    deadline - now,
                )
                .map_err(|e| RuntimeError::ipc("waitset", e))?;
            if matches!(r, WaitSetRunResult::Interrupt | WaitSetRunResult::TerminationRequest) {
                return Err(RuntimeError::Interrupted.into());
            }
        }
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
    let guard = waitset.attach_notification(&ports.command_listener).map_err(|e| RuntimeError::ipc("waitset attach", e))?;
    let m = scenario.n_agents();
    let mut world = World {
        plant: Plant::new(&scenario),
        leader: Leader::new(&scenario.leader, scenario.timing.comm_dt),
        u_prev: vec![[0.0; MAX_U]; m],
        sent: 0,
        received: 0,
        wall_ns_prev: 0,
        scenario,
    };
    let last = world.scenario.ticks();
    info!(agents = m, ticks = last + 1, "world running");
    for k in 0..=last {
        let start = Instant::now();
        world.publish(&ports, k, false)?;
        world.collect(&ports, &waitset, &guard, k, k < last)?;
        world.wall_ns_prev = start.elapsed().as_nanos() as u64;
    }
    world.publish(&ports, last + 1, true)?;
    debug!("shutdown published, lingering until every reader disconnected");
    let tick_svc = topo.world_tick(&node)?;
    let _ = wait_until(&node, "readers to disconnect", LINGER, || tick_svc.dynamic_config().number_of_subscribers() == 0);
    Ok(WorldReport { ticks: last + 1, non_finite_states: world.plant.non_finite_states })
}
