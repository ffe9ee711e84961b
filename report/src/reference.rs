//! What the scenario says the run should have done: the leader ξ₀(t), the desired states
//! ξ₀(t) + Δ_i, and the closed-loop cost J recomputed from the recorded states and inputs.

use nalgebra::DVector;
use swarm_core::leader::LinearLeader;
use swarm_core::metrics::stage_cost;
use swarm_core::model::{Dynamics, FollowerModel, PlantModel};
use swarm_core::sliding::SlidingSurface;
use swarm_core::Scenario;

use crate::run::Run;

/// Start of the "settled" part of J, s (as in the coordinator's summary).
pub const SETTLED_FROM: f64 = 5.0;

/// ξ₀ sampled at the run's ticks.
#[derive(Debug, Clone)]
pub struct LeaderTrace {
    pub t: Vec<f64>,
    /// `xi0[c][k]`: component c at sample k.
    pub xi0: Vec<Vec<f64>>,
}

impl LeaderTrace {
    /// ξ₀ at the given times, by the leader's closed form on the tick grid.
    pub fn new(s: &Scenario, times: &[f64]) -> LeaderTrace {
        let leader = LinearLeader::new(&s.leader, s.timing.comm_dt);
        let nx = s.leader.xi0.len();
        let mut xi0 = vec![Vec::with_capacity(times.len()); nx];
        for &t in times {
            let state = leader.state_at(t);
            xi0.iter_mut().zip(state.iter()).for_each(|(dst, v)| dst.push(*v));
        }
        LeaderTrace { t: times.to_vec(), xi0 }
    }

    /// Desired trajectory of agent `i` (1-based) in component c: ξ₀,c + Δ_i,c.
    pub fn desired(&self, s: &Scenario, i: usize, c: usize) -> Vec<f64> {
        let d = s.agents[i - 1].displacement.get(c).copied().unwrap_or(0.0);
        self.xi0.get(c).map_or_else(Vec::new, |v| v.iter().map(|x| x + d).collect())
    }
}

/// Output dimension n of agent i (position components of x).
pub fn output_dim(s: &Scenario, i: usize) -> usize {
    PlantModel::new(s.agents[i - 1].model).n()
}

/// J = Σ_k (‖s‖²_Q + ‖u‖²_R)·δ at the MPC instants of one agent, whole run and from 5 s.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AgentCost {
    pub total: f64,
    pub settled: f64,
}

/// Recomputes each agent's cost from its recorded x and u against the true ξ₀ and Δ_i.
pub fn closed_loop_costs(run: &Run, leader: &LeaderTrace) -> Vec<AgentCost> {
    let s = &run.scenario;
    let per_mpc = s.ticks_per_mpc().max(1);
    run.agents
        .iter()
        .enumerate()
        .map(|(idx, tr)| {
            let spec = &s.agents[idx];
            // A validated run's agents all have the form (6.1) (Chapter 6's law refuses others).
            let Ok(model) = FollowerModel::new(spec.model) else { return AgentCost::default() };
            let surface = SlidingSurface::new(&model, &s.controller.lambda);
            let delta = DVector::from_column_slice(&spec.displacement);
            let mut cost = AgentCost::default();
            for (k, &t) in tr.t.iter().enumerate() {
                let tick = (t / s.timing.comm_dt).round() as u64;
                if !tick.is_multiple_of(per_mpc) || k >= leader.t.len() {
                    continue;
                }
                let x = DVector::from_iterator(tr.x.len(), tr.x.iter().map(|c| c[k]));
                let xi0 = DVector::from_iterator(leader.xi0.len(), leader.xi0.iter().map(|c| c[k]));
                let u: Vec<f64> = tr.u.iter().map(|c| c[k]).collect();
                if x.len() != xi0.len() {
                    continue;
                }
                let stage = stage_cost(&surface.s(&x, &xi0, &delta), &s.controller.q, &u, &s.controller.r) * s.timing.mpc_dt;
                cost.total += stage;
                if t >= SETTLED_FROM - 1e-9 {
                    cost.settled += stage;
                }
            }
            cost
        })
        .collect()
}
