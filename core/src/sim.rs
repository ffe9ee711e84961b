//! The whole closed loop in one thread, with the same sampled-data semantics as the multi-process
//! run: at tick k every agent sees x_i(t_k), its in-neighbours' estimates valid at t_k and the
//! faulty weights of t_k. Used by tests, tuning and as the in-process reference.

use nalgebra::DVector;

use crate::agent::{AgentCore, AgentError, NeighbourSample, PinSample};
use crate::graph::Graph;
use crate::leader::Leader;
use crate::links::LinkSchedule;
use crate::metrics::{self, ClosedLoopCost};
use crate::model::FollowerModel;
use crate::mpc::MpcStatus;
use crate::plant::Plant;
use crate::scenario::Scenario;
use crate::sliding::SlidingSurface;

/// One agent at one tick, as in `timeseries.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Tick k.
    pub tick: u64,
    /// Simulated time t_k, s.
    pub t: f64,
    /// Agent i, from 1.
    pub agent: usize,
    /// ‖x_i − ξ₀ − Δ_i‖.
    pub form_err: f64,
    /// ‖ξ̂_i − ξ₀‖.
    pub xi_err: f64,
    /// ‖Ŝ_i − S₀‖_F.
    pub s_err: f64,
    /// ‖Δ̂_i − Δ_i‖.
    pub delta_err: f64,
    /// Euclidean distance of u_i from its box [u_min, u_max] (0 inside).
    pub u_violation: f64,
    /// True state x_i(t_k).
    pub x: Vec<f64>,
    /// Applied input u_i over [t_k, t_{k+1}).
    pub u: Vec<f64>,
}

/// One agent at one MPC instant (without wall-clock time: the core has no clock).
#[derive(Debug, Clone, PartialEq)]
pub struct MpcRow {
    /// Simulated time of the instant, s.
    pub t: f64,
    /// Agent i, from 1.
    pub agent: usize,
    /// How the instant ended.
    pub status: MpcStatus,
    /// Solver iterations.
    pub iterations: u32,
    /// Predicted cost (6.14a) of the plan.
    pub cost: f64,
}

/// Everything a run produces.
#[derive(Debug, Clone, Default)]
pub struct RunData {
    /// Every agent at every tick, in tick then agent order.
    pub rows: Vec<Row>,
    /// Every agent at every MPC instant.
    pub mpc: Vec<MpcRow>,
    /// Closed-loop cost J.
    pub cost: ClosedLoopCost,
}

/// The truth the metrics compare against, per tick.
pub struct Truth {
    leader: Leader,
    displacement: Vec<DVector<f64>>,
    surfaces: Vec<SlidingSurface>,
}

impl Truth {
    /// The leader, displacements and sliding surfaces of a validated scenario.
    pub fn new(s: &Scenario) -> Self {
        Truth {
            leader: Leader::new(&s.leader, s.timing.comm_dt),
            displacement: s.agents.iter().map(|a| DVector::from_column_slice(&a.displacement)).collect(),
            surfaces: s.agents.iter().map(|a| SlidingSurface::new(&FollowerModel::new(a.model), &s.controller.lambda)).collect(),
        }
    }

    /// ξ₀(t_k).
    pub fn leader_at(&self, k: u64) -> DVector<f64> {
        self.leader.state_at_tick(k)
    }

    /// Metrics row of agent i (1-based) at tick k, and its stage cost ‖s‖²_Q + ‖u‖²_R.
    #[allow(clippy::too_many_arguments)]
    pub fn row(
        &self,
        s: &Scenario,
        k: u64,
        i: usize,
        xi0: &DVector<f64>,
        x: &DVector<f64>,
        est: &crate::observer::ObserverState,
        u: &[f64],
    ) -> (Row, f64) {
        let spec = &s.agents[i - 1];
        let d = &self.displacement[i - 1];
        let row = Row {
            tick: k,
            t: s.tick_time(k),
            agent: i,
            form_err: metrics::form_err(x, xi0, d),
            xi_err: metrics::dist(&est.xi, xi0),
            s_err: metrics::frobenius_dist(&est.s, &self.leader.s0),
            delta_err: metrics::dist(&est.delta, d),
            u_violation: metrics::u_violation(u, &spec.u_min, &spec.u_max),
            x: x.iter().copied().collect(),
            u: u.to_vec(),
        };
        let sv = self.surfaces[i - 1].s(x, xi0, d);
        (row, metrics::stage_cost(&sv, &s.controller.q, u, &s.controller.r))
    }
}

/// Runs the scenario to its end in this thread.
pub fn run_in_process(s: &Scenario) -> Result<RunData, AgentError> {
    let m = s.n_agents();
    let mut agents = (1..=m).map(|i| AgentCore::new(s, i)).collect::<Result<Vec<_>, _>>()?;
    let mut plant = Plant::new(s);
    let mut links = LinkSchedule::new(s);
    let edges = Graph::from_spec(&s.graph).edges();
    let truth = Truth::new(s);
    let mut out = RunData { cost: ClosedLoopCost::new(5.0), ..RunData::default() };
    for k in 0..=s.ticks() {
        let t = s.tick_time(k);
        let xi0 = truth.leader_at(k);
        let weights = links.weights_at(t);
        // Estimates valid at t_k, as published at the end of tick k−1 (row-major Ŝ as on the wire).
        let snap: Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> = agents
            .iter()
            .map(|a| {
                let e = a.estimate();
                (e.xi.as_slice().to_vec(), e.s.transpose().as_slice().to_vec(), e.delta.as_slice().to_vec())
            })
            .collect();
        for (idx, a) in agents.iter_mut().enumerate() {
            let i = idx + 1;
            let x = plant.states[idx].clone();
            let ctl = a.control(k, x.as_slice());
            let (row, stage) = truth.row(s, k, i, &xi0, &x, a.estimate(), ctl.u.as_slice());
            if let Some(rep) = ctl.mpc {
                out.cost.add(t, stage, s.timing.mpc_dt);
                out.mpc.push(MpcRow { t, agent: i, status: rep.status, iterations: rep.iterations, cost: rep.cost });
            }
            out.rows.push(row);
            let mut nbs = Vec::new();
            let mut pin = None;
            for (e, w) in edges.iter().zip(&weights) {
                if e.to != i {
                    continue;
                }
                if e.is_pinning() {
                    pin = Some(PinSample { weight: *w, xi0: xi0.as_slice() });
                } else {
                    let (xi, sm, d) = &snap[e.from - 1];
                    nbs.push(NeighbourSample { from: e.from, weight: *w, xi, s: sm, delta: d });
                }
            }
            a.observe(&nbs, pin);
            if k < s.ticks() {
                plant.advance_agent(idx, ctl.u.as_slice());
            }
        }
    }
    Ok(out)
}
