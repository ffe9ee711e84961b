//! The agent step: one tick of one follower behind its faulty, guarded in-edges, the same code
//! in the agent process and in the in-process scheduler, for any control law `C`
//! ([`ControlLaw`]; Chapter 6's `AgentCore` by default). Samples go through [`InLinks`] (fault
//! injection + integrity filter), the survivors are handed to the law (`receive`), and the law
//! advances on each in-neighbour's last good sample (`observe`).
//!
//! The pinning edge is guarded the same way: the pinned agent keeps the last accepted leader
//! state ξ₀(t_j) and, while it is at most `degraded.staleness_ticks` old, brings it to t_k with
//! the leader model `L` ([`LeaderModel::extrapolate`]; for the linear exosystem the exact
//! exp(S₀(t_k − t_j)), since a pinned agent knows S₀), so a dropped or late leader sample costs
//! nothing within the staleness limit.

use swarm_core::agent::{AgentCore, PinSample};
use swarm_core::graph::Graph;
use swarm_core::leader::{LeaderModel, LinearLeader};
use swarm_core::Scenario;
use swarm_msgs::{EdgeHealth, Measurement, MAX_X};

use crate::law::{ControlLaw, NeighbourPayload};
use crate::links::{Accepted, Frame, InLinks};
use crate::messages::{command_message, plan_message, tick_stats, InEdges, TickInput, TickOutput};
use crate::Clock;

/// The agent's receive-side state across ticks, for the law `C` and the leader model `L`.
pub struct AgentStep<C: ControlLaw = AgentCore, L: LeaderModel = LinearLeader> {
    links: InLinks<C::Payload>,
    /// Last accepted leader state (tick, ξ₀).
    pin: Option<(u64, Vec<f64>)>,
    leader: L,
    staleness: u64,
    comm_dt: f64,
    /// A restarted agent seeds its law's state from its in-neighbours' first samples.
    seed_pending: bool,
    /// Ticks on which no fresh leader data reached this agent.
    pub isolated_ticks: u64,
}

impl<C: ControlLaw> AgentStep<C> {
    /// Agent `id`'s receive side, with the scenario's leader; `rejoin`: a restarted agent, which
    /// seeds its law's state from its in-neighbours' first samples.
    pub fn new(scenario: &Scenario, graph: &Graph, id: usize, rejoin: bool) -> Self {
        AgentStep::with_leader(scenario, graph, id, rejoin, LinearLeader::new(&scenario.leader, scenario.timing.comm_dt))
    }
}

impl<C: ControlLaw, L: LeaderModel> AgentStep<C, L> {
    /// [`AgentStep::new`] with the leader model `leader` (ticks of `timing.comm_dt`).
    pub fn with_leader(scenario: &Scenario, graph: &Graph, id: usize, rejoin: bool, leader: L) -> Self {
        AgentStep {
            links: InLinks::new(scenario, graph, id),
            pin: None,
            leader,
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
        law: &mut C,
        edges: &InEdges,
        input: &TickInput<'_, C::Payload>,
        payload: &[Measurement],
        clock: &impl Clock,
    ) -> TickOutput<C::Payload> {
        let k = input.header.tick;
        self.receive(law, edges, input, payload);
        if self.seed_pending {
            // A restarted agent flying on its initial (zero) estimates would steer to the origin.
            let seeded = law.rejoin();
            tracing::info!(agent = law.id(), tick = k, seeded, "rejoined: estimates seeded from in-neighbours");
            self.seed_pending = false;
        }
        // The leader state at t_k (brought forward from the last accepted sample): a law may use
        // it to control (Chapter 5's pinned agent) and to observe (Chapter 6's).
        let pin_xi = self.pin_at(k, law.is_pinned() && edges.pin.is_some());
        let pin = pin_xi.as_ref().zip(edges.pin).map(|(xi0, e)| PinSample { weight: input.weights[e], xi0: xi0.as_slice() });
        let mpc = law.is_mpc_instant(k);
        let (start, cpu_start) = (clock.now_ns(), if mpc { clock.cpu_ns() } else { 0 });
        let out = law.control(k, input.x, pin);
        let (solve_ns, solve_cpu_ns) =
            if mpc { (clock.now_ns().saturating_sub(start), clock.cpu_ns().saturating_sub(cpu_start)) } else { (0, 0) };
        let plan = out.plan.as_ref().map(|p| {
            let (nx, nu) = law.dims();
            plan_message(law.id(), nx, nu, p)
        });
        let weights: Vec<(usize, f64)> = edges.neighbours.iter().map(|&(j, e)| (j, input.weights[e])).collect();
        let report = law.observe(&weights, pin);
        for j in &report.stale_used {
            self.links.note_use(*j, true, false);
        }
        for j in &report.left_out {
            self.links.note_use(*j, false, true);
        }
        self.isolated_ticks += u64::from(report.isolated);
        let estimate = law.payload(k + 1, (k + 1) as f64 * self.comm_dt, report.isolated);
        TickOutput { plan, estimate, command: command_message(law.id(), k, &out), stats: tick_stats(&out, solve_ns, solve_cpu_ns) }
    }

    fn receive(&mut self, law: &mut C, edges: &InEdges, input: &TickInput<'_, C::Payload>, payload: &[Measurement]) {
        let k = input.header.tick;
        let accepted = self.links.tick(k, |from| {
            if from == 0 {
                return Some(Frame::Pin(*input.header, payload.to_vec()));
            }
            let pos = edges.neighbours.iter().position(|&(j, _)| j == from)?;
            let p = input.neighbours.get(pos).and_then(Option::as_ref)?.clone();
            // The sender's measurement, where the transport kept it (a law that assembles its
            // message asks for every in-neighbour's entry).
            let p = match payload.get(from - 1) {
                Some(sender) => p.assembled(sender),
                None => p,
            };
            Some(Frame::Neighbour(Box::new(p)))
        });
        for (from, a) in accepted {
            match a {
                Accepted::Neighbour(p) => {
                    law.receive(from, &p);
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
        let x = self.leader.extrapolate(xi0, age);
        Some(x.as_slice().to_vec())
    }
}
