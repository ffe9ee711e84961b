//! Everything one follower computes, as a step over explicit state: the process crate `agent`
//! wraps it with iceoryx2, an in-process baseline can wrap it with threads.
//!
//! Per communication tick k: [`AgentCore::control`] with the measurement x_i(t_k) (runs the LMPC
//! when k is an MPC instant, otherwise holds the input (6.16)), then [`AgentCore::observe`] with the
//! in-neighbours' estimates at t_k and their faulty weights, which advances the estimates to t_{k+1}.

use nalgebra::{DMatrix, DVector};
use thiserror::Error;

use crate::fallback::Reference;
use crate::graph::Graph;
use crate::leader::matrix_from_rows;
use crate::model::FollowerModel;
use crate::mpc::{Lmpc, MpcOutcome, MpcStatus, QpError};
use crate::observer::{LeaderLink, NeighbourEstimate, Observer, ObserverState};
use crate::scenario::{ControllerKind, Scenario};

#[derive(Debug, Error)]
pub enum AgentError {
    #[error("agent {0} does not exist (the scenario has {1} agents)")]
    NoSuchAgent(usize, usize),
    #[error("agent {id}: cannot build its LMPC: {source}")]
    Solver { id: usize, source: QpError },
}

/// A neighbour's estimate as the transport layer delivers it: sender, faulty weight, payload.
#[derive(Debug, Clone, Copy)]
pub struct NeighbourSample<'a> {
    pub from: usize,
    pub weight: f64,
    pub xi: &'a [f64],
    pub s: &'a [f64],
    pub delta: &'a [f64],
}

/// The leader's state over the pinning edge with its faulty weight b_i^f(t_k).
#[derive(Debug, Clone, Copy)]
pub struct PinSample<'a> {
    pub weight: f64,
    pub xi0: &'a [f64],
}

/// Statistics of one MPC instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MpcReport {
    pub status: MpcStatus,
    pub iterations: u32,
    pub cost: f64,
}

/// Assumed trajectory published after an MPC instant: the optimal plan shifted by one period with
/// the last input held (5.21), valid from t_{k+1}: `x` has horizon+1 states, `u` horizon applied inputs.
#[derive(Debug, Clone, PartialEq)]
pub struct AssumedTrajectory {
    pub t0_tick: u64,
    pub x: Vec<DVector<f64>>,
    pub u: Vec<DVector<f64>>,
}

/// Input to apply over [t_k, t_{k+1}).
#[derive(Debug, Clone)]
pub struct ControlOutput {
    pub u: DVector<f64>,
    pub mpc: Option<MpcReport>,
    pub plan: Option<AssumedTrajectory>,
}

/// One follower: what it is allowed to know, its observer and its controller.
pub struct AgentCore {
    pub id: usize,
    pub model: FollowerModel,
    pub observer: Observer,
    pub lmpc: Lmpc,
    kind: ControllerKind,
    in_neighbours: Vec<usize>,
    /// Δ_ij for each in-neighbour j (same order).
    delta_ij: Vec<DVector<f64>>,
    /// (S₀, Δ_i) when the agent is pinned.
    pinned: Option<(DMatrix<f64>, DVector<f64>)>,
    u_min: DVector<f64>,
    u_max: DVector<f64>,
    held: DVector<f64>,
    comm_dt: f64,
    ticks_per_mpc: u64,
    /// Non-finite inputs replaced by the held input (checkpoint counter).
    pub non_finite_inputs: u64,
}

impl AgentCore {
    /// Agent `id` (from 1) of a validated scenario.
    pub fn new(scenario: &Scenario, id: usize) -> Result<Self, AgentError> {
        let m = scenario.n_agents();
        let spec = scenario.agents.get(id.wrapping_sub(1)).ok_or(AgentError::NoSuchAgent(id, m))?;
        let model = FollowerModel::new(spec.model);
        let graph = Graph::from_spec(&scenario.graph);
        let in_neighbours = graph.in_neighbours(id);
        let di = DVector::from_column_slice(&spec.displacement);
        let delta_ij = in_neighbours.iter().map(|&j| &di - DVector::from_column_slice(&scenario.agents[j - 1].displacement)).collect();
        let pinned = (graph.pinning[id - 1] > 0.0).then(|| (matrix_from_rows(&scenario.leader.s0), di.clone()));
        let nx = model.nx();
        let obs = &scenario.observer;
        let state = ObserverState {
            xi: obs.xi_hat0.as_ref().map_or(DVector::zeros(nx), |v| DVector::from_column_slice(v)),
            s: obs.s_hat0.as_ref().map_or(DMatrix::zeros(nx, nx), |r| matrix_from_rows(r)),
            delta: obs.delta_hat0.as_ref().map_or(DVector::zeros(nx), |v| DVector::from_column_slice(v)),
            c_s: obs.c_s0,
            c_delta: obs.c_delta0,
        };
        let observer = Observer { state, c_xi: obs.c_xi, substeps: obs.substeps, hold: obs.hold };
        let lmpc = Lmpc::new(model, &scenario.controller, &spec.u_min, &spec.u_max, scenario.timing.mpc_dt)
            .map_err(|source| AgentError::Solver { id, source })?;
        let (u_min, u_max) = (DVector::from_column_slice(&spec.u_min), DVector::from_column_slice(&spec.u_max));
        let held = DVector::<f64>::zeros(model.nu()).zip_zip_map(&u_min, &u_max, |z: f64, l: f64, h: f64| z.clamp(l, h));
        Ok(AgentCore {
            id,
            model,
            observer,
            lmpc,
            kind: scenario.controller.kind,
            in_neighbours,
            delta_ij,
            pinned,
            u_min,
            u_max,
            held,
            comm_dt: scenario.timing.comm_dt,
            ticks_per_mpc: scenario.ticks_per_mpc().max(1),
            non_finite_inputs: 0,
        })
    }

    pub fn in_neighbours(&self) -> &[usize] {
        &self.in_neighbours
    }

    pub fn is_pinned(&self) -> bool {
        self.pinned.is_some()
    }

    pub fn is_mpc_instant(&self, k: u64) -> bool {
        k % self.ticks_per_mpc == 0
    }

    pub fn estimate(&self) -> &ObserverState {
        &self.observer.state
    }

    /// Applied input for [t_k, t_{k+1}) given the measured state x_i(t_k).
    pub fn control(&mut self, k: u64, x: &[f64]) -> ControlOutput {
        if !self.is_mpc_instant(k) {
            return ControlOutput { u: self.held.clone(), mpc: None, plan: None };
        }
        let x = DVector::from_column_slice(x);
        let st = &self.observer.state;
        let (xi, s_hat, delta) = (st.xi.clone(), st.s.clone(), st.delta.clone());
        let r = Reference { xi: &xi, s_hat: &s_hat, delta: &delta };
        let out: MpcOutcome = match self.kind {
            ControllerKind::Lmpc => self.lmpc.solve(&x, &r),
            ControllerKind::Fallback => self.lmpc.fallback_outcome(&x, &r, MpcStatus::Baseline, 0),
        };
        let u = self.applied(&out.v0);
        let plan = self.assumed(k, &out);
        ControlOutput { u, mpc: Some(MpcReport { status: out.status, iterations: out.iterations, cost: out.cost }), plan: Some(plan) }
    }

    /// Maps a virtual input to the applied one, enforces (6.3) exactly and never lets a
    /// non-finite value out (the held input is reused and counted).
    fn applied(&mut self, v0: &DVector<f64>) -> DVector<f64> {
        let u = self.model.from_virtual(v0.as_slice()).zip_zip_map(&self.u_min, &self.u_max, |u, l, h| u.clamp(l, h));
        if u.iter().all(|x| x.is_finite()) {
            self.held = u;
        } else {
            self.non_finite_inputs += 1;
        }
        self.held.clone()
    }

    fn assumed(&self, k: u64, out: &MpcOutcome) -> AssumedTrajectory {
        let mut u: Vec<DVector<f64>> = out.plan_v[1..].iter().map(|v| self.model.from_virtual(v.as_slice())).collect();
        let last_v = &out.plan_v[out.plan_v.len() - 1];
        u.push(self.model.from_virtual(last_v.as_slice()));
        let mut x: Vec<DVector<f64>> = out.plan_x[1..].to_vec();
        let tail = crate::mpc::propagate(&self.model, &x[x.len() - 1], last_v.as_slice(), self.lmpc.delta, 4);
        x.push(tail);
        AssumedTrajectory { t0_tick: k + self.ticks_per_mpc, x, u }
    }

    /// Advances the estimates from t_k to t_{k+1}. Samples from agents that are not in-neighbours
    /// are ignored; missing neighbours simply drop out of the consensus terms for this tick.
    pub fn observe(&mut self, neighbours: &[NeighbourSample<'_>], pin: Option<PinSample<'_>>) {
        let nx = self.model.nx();
        let mut est = Vec::with_capacity(neighbours.len());
        for nb in neighbours {
            let Some(pos) = self.in_neighbours.iter().position(|&j| j == nb.from) else { continue };
            if nb.xi.len() != nx || nb.s.len() != nx * nx || nb.delta.len() != nx {
                continue;
            }
            est.push(NeighbourEstimate { weight: nb.weight, xi: nb.xi, s: nb.s, delta: nb.delta, delta_ij: self.delta_ij[pos].as_slice() });
        }
        let link = match (&self.pinned, pin) {
            (Some((s0, di)), Some(p)) if p.xi0.len() == nx => {
                Some(LeaderLink { weight: p.weight, xi0: p.xi0, s0, delta_i: di.as_slice() })
            }
            _ => None,
        };
        let before = self.observer.state.clone();
        self.observer.advance(self.comm_dt, &est, link);
        let st = &self.observer.state;
        let finite = st.xi.iter().chain(st.s.iter()).chain(st.delta.iter()).all(|v| v.is_finite()) && st.c_s.is_finite() && st.c_delta.is_finite();
        if !finite {
            self.observer.state = before;
        }
    }
}

#[cfg(test)]
mod tests;
