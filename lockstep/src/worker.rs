//! One worker thread's share of the agents in the in-process scheduler: each agent's core (its
//! observer and control law), its receive side ([`AgentStep`]) and what its transport would know
//! (its in-edges, the roster it last served).

use std::time::Instant;

use swarm_core::agent::AgentError;
use swarm_core::graph::Graph;
use swarm_core::Scenario;
use swarm_msgs::EdgeHealth;

use crate::agent_step::AgentStep;
use crate::law::ControlLaw;
use crate::messages::{InEdges, TickInput, TickOutput};
use crate::protocol::{AgentSchedule, Expect};
use crate::threads::TickShared;
use crate::WallClock;

/// One agent's tick as the scheduler collects it.
pub(crate) struct AgentTick<P> {
    /// Agent, from 1.
    pub agent: usize,
    pub output: TickOutput<P>,
    /// Wall time of the agent step, µs.
    pub us: f64,
    /// Its in-edge counters after the tick.
    pub edges: Vec<EdgeHealth>,
    /// Its isolated ticks so far (this incarnation).
    pub isolated_ticks: u64,
}

/// One agent with what its process would hold.
struct Slot<C: ControlLaw> {
    id: usize,
    law: C,
    step: AgentStep<C>,
    edges: InEdges,
    nx: usize,
    /// Which in-neighbour estimates each tick reads, as its transport decides it.
    schedule: AgentSchedule,
}

impl<C: ControlLaw> Slot<C> {
    /// Agent `id`, serving from `first_tick` (> 0: a restarted agent).
    fn new(scenario: &Scenario, graph: &Graph, id: usize, first_tick: u64) -> Result<Self, AgentError> {
        Ok(Slot {
            id,
            law: C::build(scenario, id)?,
            step: AgentStep::new(scenario, graph, id, first_tick > 0),
            edges: InEdges::new(graph, id),
            nx: scenario.agents[id - 1].x0.len(),
            schedule: AgentSchedule::new(graph.in_neighbours(id), scenario.n_agents(), first_tick),
        })
    }

    /// The estimate valid at t_k of each in-neighbour, as the agent's transport hands it over
    /// (the same [`AgentSchedule`]), and the in-neighbours' roster entries. One it would wait for
    /// that never comes is a hung neighbour, which the world gives up at this tick: read as absent.
    fn neighbours(&self, shared: &TickShared<C::Payload>) -> (Vec<Option<C::Payload>>, Vec<u32>) {
        let ids = self.schedule.in_ids();
        let roster: Vec<u32> = ids.iter().map(|&j| shared.roster[j - 1]).collect();
        let got: Vec<Option<C::Payload>> = ids.iter().map(|&j| shared.current[j - 1].clone()).collect();
        let expected = self.schedule.expected(shared.k, &roster);
        let resolved: Vec<Expect> = expected.iter().map(|e| if *e == Expect::Wait { Expect::IfPresent } else { *e }).collect();
        (AgentSchedule::inputs(&resolved, &got).unwrap_or_default(), roster)
    }
}

/// Each agent's in-neighbours (index i − 1 for agent i).
pub(crate) fn in_neighbours(scenario: &Scenario) -> Vec<Vec<usize>> {
    let graph = Graph::from_spec(&scenario.graph);
    (1..=scenario.n_agents()).map(|i| graph.in_neighbours(i)).collect()
}

/// The agents of one thread, flying the law `C`.
pub(crate) struct Worker<C: ControlLaw> {
    slots: Vec<Slot<C>>,
    scenario: Scenario,
    graph: Graph,
}

impl<C: ControlLaw> Worker<C> {
    /// Deals agents 1..=m round-robin to `threads` workers.
    pub fn deal(scenario: &Scenario, threads: usize) -> Result<Vec<Worker<C>>, AgentError> {
        let graph = Graph::from_spec(&scenario.graph);
        let m = scenario.n_agents();
        let threads = threads.clamp(1, m.max(1));
        let mut out: Vec<Worker<C>> =
            (0..threads).map(|_| Worker { slots: Vec::new(), scenario: scenario.clone(), graph: graph.clone() }).collect();
        for i in 1..=m {
            out[(i - 1) % threads].slots.push(Slot::new(scenario, &graph, i, 0)?);
        }
        Ok(out)
    }

    /// Each agent's payload valid at t_0, as it publishes it before its first tick.
    pub fn initial_payloads(&self, into: &mut [Option<C::Payload>]) {
        for slot in &self.slots {
            into[slot.id - 1] = Some(slot.law.payload(0, 0.0, false));
        }
    }

    /// Tick k of every agent of this worker that serves it.
    pub fn tick(&mut self, shared: &TickShared<C::Payload>) -> Result<Vec<AgentTick<C::Payload>>, AgentError> {
        let mut out = Vec::with_capacity(self.slots.len());
        for slot in &mut self.slots {
            if shared.fresh.contains(&slot.id) {
                *slot = Slot::new(&self.scenario, &self.graph, slot.id, shared.k)?;
            }
            if !shared.serving[slot.id - 1] {
                continue;
            }
            let (neighbours, roster) = slot.neighbours(shared);
            let meas = &shared.measurements[slot.id - 1];
            let input = TickInput { header: &shared.header, x: &meas.x[..slot.nx], weights: &shared.weights, neighbours: &neighbours };
            let t0 = Instant::now();
            let output = slot.step.step(&mut slot.law, &slot.edges, &input, &shared.measurements, &WallClock);
            let us = t0.elapsed().as_secs_f64() * 1e6;
            slot.schedule.served(roster);
            out.push(AgentTick { agent: slot.id, output, us, edges: slot.step.health(), isolated_ticks: slot.step.isolated_ticks });
        }
        Ok(out)
    }
}
