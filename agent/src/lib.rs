//! The agent process: one follower's observer + MPC (`swarm_core::agent::AgentCore`) behind its
//! receiving transport layer.
//!
//! Per world tick k: wait for the world's tick k and the coordinator's link weights of tick k;
//! read each in-neighbour's estimate valid at t_k; `control`; publish the plan (MPC instants);
//! `observe` with the faulty weights of the in-edges (applied here, never inside the observer);
//! publish the estimate valid at t_{k+1}; then publish the command of tick k and notify the world.
//! Publishing the estimate before the command guarantees it exists before world tick k+1.

mod guarded;
pub mod links;
mod transport;

use std::path::PathBuf;
use std::time::Instant;

use swarm_core::agent::{AgentCore, AgentError, ControlOutput};
use swarm_core::graph::Graph;
use swarm_core::{Scenario, ScenarioError};
use swarm_msgs::{pack, AssumedPlan, Command, Estimate, RuntimeError, TickHeader, MAX_H, MAX_U, MAX_X};
use thiserror::Error;

pub use guarded::GuardedStep;
pub use transport::Transport;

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

/// Where the weights of this agent's in-edges sit in a link-weight vector.
#[derive(Debug, Clone)]
pub struct InEdges {
    /// (in-neighbour j, index of edge j → i).
    pub neighbours: Vec<(usize, usize)>,
    /// Index of the pinning edge 0 → i.
    pub pin: Option<usize>,
}

impl InEdges {
    pub fn new(graph: &Graph, id: usize) -> Self {
        let edges = graph.edges();
        let index = |from: usize| edges.iter().position(|e| e.from == from && e.to == id);
        let neighbours = graph.in_neighbours(id).into_iter().filter_map(|j| index(j).map(|e| (j, e))).collect();
        InEdges { neighbours, pin: index(0) }
    }
}

/// One tick's inputs as the transport delivered them.
pub struct TickInput<'a> {
    pub header: &'a TickHeader,
    pub x: &'a [f64],
    pub weights: &'a [f64],
    /// In-neighbour estimates valid at t_k (same order as `InEdges::neighbours`; None = missing).
    pub neighbours: &'a [Option<Estimate>],
}

/// What one tick produces for the wire.
pub struct TickOutput {
    pub plan: Option<AssumedPlan>,
    pub estimate: Estimate,
    pub command: Command,
}

/// The current observer state as a sealed wire estimate valid at t_tick.
pub fn estimate_message(core: &AgentCore, tick: u64, t: f64) -> Estimate {
    estimate_unsealed(core, tick, t).sealed()
}

/// [`estimate_message`] before its checksum (for a caller that sets flags first).
pub(crate) fn estimate_unsealed(core: &AgentCore, tick: u64, t: f64) -> Estimate {
    let st = core.estimate();
    let nx = st.xi.len().min(MAX_X);
    let mut s = [0.0; MAX_X * MAX_X];
    for r in 0..nx {
        for c in 0..nx {
            s[r * nx + c] = st.s[(r, c)];
        }
    }
    Estimate {
        tick,
        seq: tick,
        t,
        c_s: st.c_s,
        c_delta: st.c_delta,
        agent: core.id as u32,
        nx: nx as u32,
        xi: pack(st.xi.as_slice()),
        s,
        delta: pack(st.delta.as_slice()),
        ..Estimate::default()
    }
}

pub(crate) fn command_message(core: &AgentCore, k: u64, out: &ControlOutput, solve_ns: u64) -> Command {
    let (mpc_ran, status, iterations, cost) = match out.mpc {
        Some(r) => (1, r.status as u8, r.iterations, r.cost),
        None => (0, 0, 0, 0.0),
    };
    Command {
        tick: k,
        cost,
        solve_ns,
        msgs_sent: 0,
        msgs_received: 0,
        u: pack::<MAX_U>(out.u.as_slice()),
        agent: core.id as u32,
        nu: out.u.len() as u32,
        mpc_ran,
        iterations,
        status,
        seq: k,
        ..Command::default()
    }
}

pub(crate) fn plan_message(id: usize, nx: usize, nu: usize, p: &swarm_core::agent::AssumedTrajectory) -> AssumedPlan {
    let mut plan = AssumedPlan {
        tick: p.t0_tick,
        agent: id as u32,
        horizon: p.u.len().min(MAX_H) as u32,
        nx: nx as u32,
        nu: nu as u32,
        ..AssumedPlan::default()
    };
    for (dst, src) in plan.x.iter_mut().zip(&p.x) {
        *dst = pack(src.as_slice());
    }
    for (dst, src) in plan.u.iter_mut().zip(&p.u) {
        *dst = pack(src.as_slice());
    }
    plan
}

/// Reads and validates a scenario file (the resolved JSON the coordinator writes, or TOML).
pub fn load_scenario(path: &std::path::Path) -> Result<Scenario, AgentProcessError> {
    Ok(Scenario::from_file(path, &[])?)
}

/// Runs agent `args.id` until the world's shutdown header.
pub fn run(args: &AgentArgs) -> Result<u64, AgentProcessError> {
    swarm_msgs::signals::install()?;
    let start = Instant::now();
    let scenario = load_scenario(&args.scenario)?;
    let parsed = start.elapsed();
    let mut core = AgentCore::new(&scenario, args.id)?;
    let built = start.elapsed();
    let graph = Graph::from_spec(&scenario.graph);
    let edges = InEdges::new(&graph, args.id);
    let mut transport = Transport::open(&scenario, &graph, args)?;
    tracing::debug!(agent = args.id, ?parsed, ?built, connected = ?start.elapsed(), "start-up");
    let mut guarded = GuardedStep::new(&scenario, &graph, args.id, args.rejoin.is_some());
    if args.rejoin.is_none() {
        transport.publish_estimate(&estimate_message(&core, 0, 0.0))?;
    }
    transport.serve(args.rejoin.unwrap_or(0), |input, payload| {
        let out = guarded.step(&mut core, &edges, input, payload);
        (out, guarded.health(), guarded.isolated_ticks)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ch6() -> Scenario {
        let path = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/ch6.toml"));
        Scenario::from_file(path, &[]).expect("valid ch6")
    }

    #[test]
    fn in_edges_index_the_wire_weight_vector() {
        let s = ch6();
        let g = Graph::from_spec(&s.graph);
        // edges(): (0,1) (1,2) (1,3) (2,4) (3,4) (3,5) (4,5)
        let e1 = InEdges::new(&g, 1);
        assert_eq!((e1.neighbours.clone(), e1.pin), (vec![], Some(0)));
        let e5 = InEdges::new(&g, 5);
        assert_eq!((e5.neighbours.clone(), e5.pin), (vec![(3, 5), (4, 6)], None));
    }

    #[test]
    fn estimates_go_on_the_wire_row_major() {
        let s = ch6();
        let mut core = AgentCore::new(&s, 2).expect("agent 2");
        let nx = core.model.nx();
        core.observer.state.s[(0, 1)] = 7.0;
        core.observer.state.s[(1, 0)] = -3.0;
        let est = estimate_message(&core, 4, 0.04);
        assert_eq!((est.tick, est.agent, est.nx as usize), (4, 2, nx));
        assert_eq!(est.s()[1], 7.0);
        assert_eq!(est.s()[nx], -3.0);
        assert_eq!(est.xi().len(), nx);
    }
}
