//! A loaded run together with what is derived from it once: the leader trace and the cost J.

use swarm_core::scenario::ModelSpec;

use crate::reference::{closed_loop_costs, AgentCost, LeaderTrace};
use crate::run::Run;

/// A run and its derived quantities, shared by figures, tables and the animation.
#[derive(Debug, Clone)]
pub struct Analysed {
    pub run: Run,
    pub leader: LeaderTrace,
    pub costs: Vec<AgentCost>,
}

impl Analysed {
    pub fn new(run: Run) -> Analysed {
        let leader = LeaderTrace::new(&run.scenario, &run.agents[0].t);
        let costs = closed_loop_costs(&run, &leader);
        Analysed { run, leader, costs }
    }

    /// True when the followers are UAVs (positions in m, inputs u_F, φ, θ, ψ).
    pub fn is_uav(&self) -> bool {
        self.run.scenario.agents.iter().all(|a| matches!(a.model, ModelSpec::Uav { .. }))
    }

    /// Axis names of the tracked components, with units: positions for the UAV, the whole state
    /// for a scalar-output system.
    pub fn output_labels(&self) -> Vec<String> {
        if self.is_uav() {
            vec!["ζx [m]".into(), "ζy [m]".into(), "ζz [m]".into()]
        } else {
            // Scalar output: show the whole chain x₁ = y, x₂ = ẏ, x₃ = ÿ (all tracked by ξ₀ + Δᵢ).
            let names = ["x₁ = y", "x₂ = ẏ", "x₃ = ÿ"];
            let nx = self.run.agents[0].x.len();
            (0..nx).map(|c| names.get(c).map_or_else(|| format!("x{}", c + 1), |n| n.to_string())).collect()
        }
    }

    /// Names of the applied inputs, with units.
    pub fn input_labels(&self) -> Vec<String> {
        if self.is_uav() {
            vec!["u_F [N]".into(), "φ [rad]".into(), "θ [rad]".into(), "ψ [rad]".into()]
        } else {
            let nu = self.run.agents[0].u.len();
            (0..nu).map(|c| if nu == 1 { "u".to_string() } else { format!("u{}", c + 1) }).collect()
        }
    }

    /// Σ over agents of J, whole run and from 5 s.
    pub fn total_cost(&self) -> AgentCost {
        self.costs.iter().fold(AgentCost::default(), |acc, c| AgentCost { total: acc.total + c.total, settled: acc.settled + c.settled })
    }

    /// Largest form_err over all agents and ticks (from `from` seconds on).
    pub fn worst_form_err(&self, from: f64) -> f64 {
        self.run
            .agents
            .iter()
            .flat_map(|a| a.t.iter().zip(&a.form_err).filter(move |(t, _)| **t >= from - 1e-9).map(|(_, e)| *e))
            .fold(f64::NAN, f64::max)
    }

    /// Largest final form_err over the agents.
    pub fn final_form_err(&self) -> f64 {
        self.run.agents.iter().filter_map(|a| a.form_err.last().copied()).fold(f64::NAN, f64::max)
    }
}
