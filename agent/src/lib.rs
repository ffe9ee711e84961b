//! The agent process: one follower's agent step (`swarm_lockstep::AgentStep` around the observer +
//! MPC of `swarm_core::agent::AgentCore`) behind its ports (`AgentPorts`, over iceoryx2 in the
//! process).
//!
//! Per world tick k: wait for the world's tick k and the coordinator's link weights of tick k;
//! read each in-neighbour's estimate valid at t_k; `control`; publish the plan (MPC instants);
//! `observe` with the faulty weights of the in-edges (applied here, never inside the observer);
//! publish the estimate valid at t_{k+1}; then, at the ticks the world waits for (sync ticks, the
//! first tick), publish the command of tick k and notify the world (between them the command is
//! held, (6.16), and goes out only before the agent waits, as its progress); then the health
//! report. Publishing the estimate before the command guarantees it exists before world tick k+1.

mod transport;

use std::path::PathBuf;
use std::time::Instant;

use swarm_core::agent::{AgentCore, AgentError};
use swarm_core::chapter4::Chapter4Agent;
use swarm_core::chapter5::Chapter5Agent;
use swarm_core::graph::Graph;
use swarm_core::scenario::Law;
use swarm_core::{Scenario, ScenarioError};
use swarm_lockstep::law::ControlLaw;
use swarm_lockstep::{AgentStep, InEdges, WallClock};
use swarm_msgs::RuntimeError;
use swarm_transport::Wire;
use thiserror::Error;

pub use transport::AgentPorts;

/// Command line of an agent process.
#[derive(Debug, Clone)]
pub struct AgentArgs {
    pub scenario: PathBuf,
    pub prefix: String,
    /// The run's private iceoryx2 root.
    pub root: PathBuf,
    /// Agent id, from 1.
    pub id: usize,
    /// A restarted agent: the first tick it serves (it seeds its estimates from its
    /// in-neighbours' first samples and takes its vehicle over from the world).
    pub rejoin: Option<u64>,
    /// The run's Zenoh router (`--transport zenoh`); `None`: shared memory.
    pub zenoh: Option<String>,
}

#[derive(Debug, Error)]
pub enum AgentProcessError {
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    #[error(transparent)]
    Core(#[from] AgentError),
    #[error(transparent)]
    Runtime(#[from] RuntimeError),
    #[error("the coordinator is gone (parent changed); exiting")]
    Orphaned,
}

impl AgentProcessError {
    /// Process exit code: 2 bad input, 4 orphaned, 130 interrupted, 1 otherwise.
    pub fn exit_code(&self) -> i32 {
        match self {
            AgentProcessError::Scenario(_) | AgentProcessError::Core(_) => 2,
            AgentProcessError::Orphaned => 4,
            AgentProcessError::Runtime(RuntimeError::Interrupted) => 130,
            AgentProcessError::Runtime(_) => 1,
        }
    }
}

/// Reads and validates a scenario file (the resolved JSON the coordinator writes, or TOML).
pub fn load_scenario(path: &std::path::Path) -> Result<Scenario, AgentProcessError> {
    Ok(Scenario::from_file(path, &[])?)
}

/// Runs agent `args.id` until the world's shutdown header, with the law its scenario selects.
pub fn run(args: &AgentArgs) -> Result<u64, AgentProcessError> {
    swarm_msgs::signals::install()?;
    let start = Instant::now();
    let scenario = load_scenario(&args.scenario)?;
    match scenario.law() {
        Law::Chapter3 => run_law::<swarm_core::chapter3::Chapter3Agent>(args, &scenario, start),
        Law::Chapter5 => run_law::<Chapter5Agent>(args, &scenario, start),
        Law::Chapter4 => run_law::<Chapter4Agent>(args, &scenario, start),
        Law::Chapter6 => run_law::<AgentCore>(args, &scenario, start),
    }
}

/// [`run`] with the law `C`, once the scenario is read (`start`: when the process began).
fn run_law<C>(args: &AgentArgs, scenario: &Scenario, start: Instant) -> Result<u64, AgentProcessError>
where
    C: ControlLaw,
    C::Payload: Wire,
{
    let parsed = start.elapsed();
    let law = C::build(scenario, args.id)?;
    let built = start.elapsed();
    tracing::debug!(agent = args.id, ?parsed, ?built, "scenario read, law built");
    let graph = Graph::from_spec(&scenario.graph);
    let edges = InEdges::new(&graph, args.id);
    let name = format!("agent-{}", args.id);
    match &args.zenoh {
        None => {
            let node = swarm_transport::Iox::<iceoryx2::prelude::ipc::Service>::open(&args.prefix, &args.root, &name)?;
            serve(AgentPorts::<_, C::Payload>::open(node, scenario, &graph, args)?, law, scenario, &graph, &edges, args, start)
        }
        Some(router) => serve_over_zenoh::<C>(router, &name, law, scenario, &graph, &edges, args, start),
    }
}

#[cfg(feature = "zenoh")]
#[allow(clippy::too_many_arguments)]
fn serve_over_zenoh<C>(
    router: &str,
    name: &str,
    law: C,
    scenario: &Scenario,
    graph: &Graph,
    edges: &InEdges,
    args: &AgentArgs,
    start: Instant,
) -> Result<u64, AgentProcessError>
where
    C: ControlLaw,
    C::Payload: Wire,
{
    let node = swarm_transport_zenoh::Zenoh::client(&args.prefix, name, router)?;
    serve(AgentPorts::<_, C::Payload>::open(node, scenario, graph, args)?, law, scenario, graph, edges, args, start)
}

#[cfg(not(feature = "zenoh"))]
#[allow(clippy::too_many_arguments)]
fn serve_over_zenoh<C>(
    _: &str,
    _: &str,
    _: C,
    _: &Scenario,
    _: &Graph,
    _: &InEdges,
    _: &AgentArgs,
    _: Instant,
) -> Result<u64, AgentProcessError>
where
    C: ControlLaw,
{
    Err(RuntimeError::ipc("--zenoh", swarm_transport::NO_ZENOH).into())
}

/// The lockstep of one agent over its ports, until the world's shutdown header.
fn serve<T, C>(
    mut transport: AgentPorts<T, C::Payload>,
    mut law: C,
    scenario: &Scenario,
    graph: &Graph,
    edges: &InEdges,
    args: &AgentArgs,
    start: Instant,
) -> Result<u64, AgentProcessError>
where
    T: swarm_transport::Transport,
    C: ControlLaw,
    C::Payload: Wire,
{
    tracing::debug!(agent = args.id, connected = ?start.elapsed(), "start-up");
    let mut step = AgentStep::<C>::new(scenario, graph, args.id, args.rejoin.is_some());
    if args.rejoin.is_none() {
        transport.publish_estimate(&law.payload(0, 0.0, false))?;
    }
    transport.serve(args.rejoin.unwrap_or(0), |input, payload| {
        let out = step.step(&mut law, edges, input, payload, &WallClock);
        (out, step.health(), step.isolated_ticks)
    })
}
