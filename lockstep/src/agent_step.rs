//! The agent step: one tick of one follower behind its faulty, guarded in-edges, the same code
//! in the agent process and in the in-process scheduler. Samples go through
//! [`InLinks`] (fault injection + integrity filter), the survivors are offered to the core's
//! cache, and the observer runs on each in-neighbour's last good sample (`observe_cached`).
//!
//! The pinning edge is guarded the same way: the pinned agent keeps the last accepted leader
//! state ξ₀(t_j) and, while it is at most `degraded.staleness_ticks` old, brings it to t_k with
//! the exact leader model exp(S₀(t_k − t_j)) (the leader is autonomous and linear, and a pinned
//! agent knows S₀), so a dropped or late leader sample costs nothing within the staleness limit.

use nalgebra::{DMatrix, DVector};
use swarm_core::agent::{AgentCore, NeighbourSample, PinSample};
use swarm_core::graph::Graph;
use swarm_core::leader::matrix_from_rows;
use swarm_core::model::Dynamics;
use swarm_core::observer::expm_scaled;
use swarm_core::Scenario;
use swarm_msgs::{EdgeHealth, Measurement, FLAG_ISOLATED, MAX_X};

use crate::links::{Accepted, Frame, InLinks};
use crate::messages::{command_message, estimate_unsealed, plan_message, InEdges, TickInput, TickOutput};
use crate::Clock;

/// The agent's receive-side state across ticks.
pub struct AgentStep {
    links: InLinks,
    /// Last accepted leader state (tick, ξ₀).
    pin: Option<(u64, Vec<f64>)>,
    s0: DMatrix<f64>,
    staleness: u64,
    comm_dt: f64,
    /// A restarted agent seeds its estimates from its in-neighbours' first samples.
    seed_pending: bool,
    /// Ticks on which no fresh leader data reached this agent.
    pub isolated_ticks: u64,
}

impl AgentStep {
    /// Agent `id`'s receive side; `rejoin`: a restarted agent, which seeds its estimates from
    /// its in-neighbours' first samples.
    pub fn new(scenario: &Scenario, graph: &Graph, id: usize, rejoin: bool) -> Self {
        AgentStep {
            links: InLinks::new(scenario, graph, id),
            pin: None,
            s0: matrix_from_rows(&scenario.leader.s0),
            staleness: scenario.degraded.staleness_ticks,
            comm_dt: scenario.timing.comm_dt,
            seed_pending: rejoin,
            isolated_ticks: 0,
        }
    }

    /// The counters of every in-edge.
    pub fn health(&self) -> Vec<EdgeHealth> {
        self.links.health()
    }

    /// Tick k: `payload` is the world tick's full measurement slice (the pinning edge carries it);
    /// `clock` times the control law (the `solve_us` of `mpc.csv`).
    pub fn step(
        &mut self,
        core: &mut AgentCore,
        edges: &InEdges,
        input: &TickInput<'_>,
        payload: &[Measurement],
        clock: &impl Clock,
    ) -> TickOutput {
        let k = input.header.tick;
        self.receive(core, edges, input, payload);
        if self.seed_pending {
            // A restarted agent flying on its initial (zero) estimates would steer to the origin.
            let seeded = core.seed_from_neighbours();
            tracing::info!(agent = core.id, tick = k, seeded, "rejoined: estimates seeded from in-neighbours");
            self.seed_pending = false;
        }
        let mpc = core.is_mpc_instant(k);
        let start = clock.now_ns();
        let out = core.control(k, input.x);
        let solve_ns = if mpc { clock.now_ns().saturating_sub(start) } else { 0 };
        let plan = out.plan.as_ref().map(|p| plan_message(core.id, core.model.nx(), core.model.nu(), p));
        let weights: Vec<(usize, f64)> = edges.neighbours.iter().map(|&(j, e)| (j, input.weights[e])).collect();
        let pin_xi = self.pin_at(k, core.is_pinned() && edges.pin.is_some());
        let pin = pin_xi.as_ref().zip(edges.pin).map(|(xi0, e)| PinSample { weight: input.weights[e], xi0: xi0.as_slice() });
        let report = core.observe_cached(&weights, pin);
        for j in &report.stale_used {
            self.links.note_use(*j, true, false);
        }
        for j in &report.left_out {
            self.links.note_use(*j, false, true);
        }
        self.isolated_ticks += u64::from(report.isolated);
        let mut estimate = estimate_unsealed(core, k + 1, (k + 1) as f64 * self.comm_dt);
        if report.isolated {
            estimate.flags |= FLAG_ISOLATED;
        }
        TickOutput { plan, estimate: estimate.sealed(), command: command_message(core, k, &out, solve_ns) }
    }

    fn receive(&mut self, core: &mut AgentCore, edges: &InEdges, input: &TickInput<'_>, payload: &[Measurement]) {
        let k = input.header.tick;
        let accepted = self.links.tick(k, |from| {
            if from == 0 {
                return Some(Frame::Pin(*input.header, payload.to_vec()));
            }
            let pos = edges.neighbours.iter().position(|&(j, _)| j == from)?;
            input.neighbours.get(pos).copied().flatten().map(|e| Frame::Estimate(Box::new(e)))
        });
        for (from, a) in accepted {
            match a {
                Accepted::Estimate(e) => {
                    let sample = NeighbourSample { from, weight: 0.0, xi: e.xi(), s: e.s(), delta: e.delta() };
                    core.offer(from, e.tick, &sample, e.is_isolated());
                }
                Accepted::Pin { tick, xi0 } if self.pin.as_ref().is_none_or(|(t, _)| *t < tick) => self.pin = Some((tick, xi0)),
                Accepted::Pin { .. } => {}
            }
        }
    }

    /// The leader state at t_k from the last accepted pin sample, if young enough.
    fn pin_at(&mut self, k: u64, pinned: bool) -> Option<Vec<f64>> {
        if !pinned {
            return None;
        }
        let Some((t, xi0)) = self.pin.as_ref().filter(|(t, x)| k.saturating_sub(*t) <= self.staleness && x.len() <= MAX_X) else {
            self.links.note_use(0, false, true);
            return None;
        };
        let age = k.saturating_sub(*t);
        if age == 0 {
            return Some(xi0.clone());
        }
        self.links.note_use(0, true, false);
        let x = expm_scaled(&self.s0, age as f64 * self.comm_dt) * DVector::from_column_slice(xi0);
        Some(x.as_slice().to_vec())
    }
}
