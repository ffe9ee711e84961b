//! What an agent's tick reads and writes on the wire: its in-edges in the link-weight vector, the
//! tick's inputs as a transport delivers them, and its outputs as wire messages (the law's
//! neighbour payload, command, assumed plan).

use swarm_core::agent::{AgentCore, AssumedTrajectory, ControlOutput};
use swarm_core::graph::Graph;
use swarm_msgs::{pack, AssumedPlan, Command, Estimate, TickHeader, TickStats, MAX_H, MAX_U};

use crate::law::ControlLaw;

/// Where the weights of this agent's in-edges sit in a link-weight vector.
#[derive(Debug, Clone)]
pub struct InEdges {
    /// (in-neighbour j, index of edge j → i).
    pub neighbours: Vec<(usize, usize)>,
    /// Index of the pinning edge 0 → i.
    pub pin: Option<usize>,
}

impl InEdges {
    /// The in-edges of agent `id` (from 1) in `graph`.
    pub fn new(graph: &Graph, id: usize) -> Self {
        let edges = graph.edges();
        let index = |from: usize| edges.iter().position(|e| e.from == from && e.to == id);
        let neighbours = graph.in_neighbours(id).into_iter().filter_map(|j| index(j).map(|e| (j, e))).collect();
        InEdges { neighbours, pin: index(0) }
    }
}

/// One tick's inputs as the transport delivered them; `P` is the law's neighbour payload.
pub struct TickInput<'a, P = Estimate> {
    /// The world tick k (time, ξ₀(t_k) for the pinning edge).
    pub header: &'a TickHeader,
    /// This agent's measured state x_i(t_k).
    pub x: &'a [f64],
    /// The whole link-weight vector of tick k (edge order of `Graph::edges`).
    pub weights: &'a [f64],
    /// In-neighbour payloads valid at t_k (same order as `InEdges::neighbours`; None = missing).
    pub neighbours: &'a [Option<P>],
}

/// What one tick produces for the wire; `P` is the law's neighbour payload.
pub struct TickOutput<P = Estimate> {
    /// The assumed trajectory, at MPC instants.
    pub plan: Option<AssumedPlan>,
    /// The payload for the out-neighbours valid at t_{k+1}, sealed (Chapter 6: the estimate).
    pub estimate: P,
    /// The input over [t_k, t_{k+1}) (unsealed: the transport seals it).
    pub command: Command,
    /// The statistics of the tick (the transport adds its message counters).
    pub stats: TickStats,
}

/// Chapter 6's observer state as a sealed wire estimate valid at t_tick (what an agent publishes
/// before its first tick).
pub fn estimate_message(core: &AgentCore, tick: u64, t: f64) -> Estimate {
    core.payload(tick, t, false)
}

pub(crate) fn command_message(id: usize, k: u64, out: &ControlOutput) -> Command {
    Command { tick: k, u: pack::<MAX_U>(out.u.as_slice()), agent: id as u32, nu: out.u.len() as u32, seq: k, ..Command::default() }
}

/// The statistics of a tick whose control took `solve_ns` of wall and `solve_cpu_ns` of thread
/// CPU time (message counters zero).
pub(crate) fn tick_stats(out: &ControlOutput, solve_ns: u64, solve_cpu_ns: u64) -> TickStats {
    let (mpc_ran, status, iterations, cost) = match out.mpc {
        Some(r) => (1, r.status as u8, r.iterations, r.cost),
        None => (0, 0, 0, 0.0),
    };
    TickStats { cost, solve_ns, solve_cpu_ns, mpc_ran, iterations, status, ..TickStats::default() }
}

pub(crate) fn plan_message(id: usize, nx: usize, nu: usize, p: &AssumedTrajectory) -> AssumedPlan {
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

#[cfg(test)]
mod tests {
    use super::*;
    use swarm_core::model::Dynamics;
    use swarm_core::Scenario;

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
