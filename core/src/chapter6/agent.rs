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
use crate::model::{Dynamics, FollowerModel, NotStrictFeedback, StrictFeedback};
use crate::mpc::{Lmpc, MpcOutcome, MpcStatus, QpError};
use crate::observer::{Observer, ObserverState};
use crate::scenario::{ControllerKind, Scenario};

/// Why an [`AgentCore`] cannot be built.
#[derive(Debug, Error)]
pub enum AgentError {
    /// The agent number (first) is not in 1..=M (second).
    #[error("agent {0} does not exist (the scenario has {1} agents)")]
    NoSuchAgent(usize, usize),
    /// The agent's model has no strict-feedback form (6.1) (validation refuses it first).
    #[error("agent {id}: {source}")]
    Model {
        /// The agent, from 1.
        id: usize,
        /// Which model.
        source: NotStrictFeedback,
    },
    /// The scenario has no `[observer]` table (validation refuses it first).
    #[error("Chapter 6's law needs the [observer] table")]
    NoObserver,
    /// The scenario selects another law (`[chapter5]`), or its law's tables are inconsistent.
    #[error("agent {0}: {1}")]
    Law(usize, String),
    /// The agent's LMPC program could not be set up.
    #[error("agent {id}: cannot build its LMPC: {source}")]
    Solver {
        /// The agent, from 1.
        id: usize,
        /// Why the QP could not be set up.
        source: QpError,
    },
}

/// A neighbour's estimate as the transport layer delivers it: sender, faulty weight, payload.
#[derive(Debug, Clone, Copy)]
pub struct NeighbourSample<'a> {
    /// Sender j (from 1).
    pub from: usize,
    /// Faulty weight a_ij^f(t_k) of the edge j → i.
    pub weight: f64,
    /// ξ̂_j, length nx.
    pub xi: &'a [f64],
    /// Ŝ_j row-major, nx × nx.
    pub s: &'a [f64],
    /// Δ̂_j, length nx.
    pub delta: &'a [f64],
}

/// The leader's state over the pinning edge with its faulty weight b_i^f(t_k).
#[derive(Debug, Clone, Copy)]
pub struct PinSample<'a> {
    /// Faulty pinning weight b_i^f(t_k).
    pub weight: f64,
    /// ξ₀(t_k), length nx.
    pub xi0: &'a [f64],
}

/// Statistics of one MPC instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MpcReport {
    /// How the instant ended.
    pub status: MpcStatus,
    /// Solver iterations (0 when no solve ran).
    pub iterations: u32,
    /// Predicted cost (6.14a) of the plan.
    pub cost: f64,
}

/// Assumed trajectory published after an MPC instant: the optimal plan shifted by one period with
/// the last input held (5.21), valid from t_{k+1}: `x` has horizon+1 states, `u` horizon applied inputs.
#[derive(Debug, Clone, PartialEq)]
pub struct AssumedTrajectory {
    /// Tick at which `x[0]` holds: the next MPC instant.
    pub t0_tick: u64,
    /// Predicted states, horizon + 1 of them, one MPC period δ apart.
    pub x: Vec<DVector<f64>>,
    /// Applied inputs, horizon of them, each held over one period δ.
    pub u: Vec<DVector<f64>>,
}

/// Input to apply over [t_k, t_{k+1}).
#[derive(Debug, Clone)]
pub struct ControlOutput {
    /// Applied input u_i, length nu, inside [u_min, u_max].
    pub u: DVector<f64>,
    /// Statistics when t_k was an MPC instant.
    pub mpc: Option<MpcReport>,
    /// Assumed trajectory to publish when t_k was an MPC instant.
    pub plan: Option<AssumedTrajectory>,
}

/// One follower: what it is allowed to know, its observer and its controller.
pub struct AgentCore {
    /// Agent number i, from 1.
    pub id: usize,
    /// Its dynamics (6.1).
    pub model: FollowerModel,
    /// Its adaptive distributed observer (6.6)-(6.13).
    pub observer: Observer,
    /// Its LMPC (6.14) with the persistent solver.
    pub lmpc: Lmpc,
    kind: ControllerKind,
    in_neighbours: Vec<usize>,
    /// Δ_ij for each in-neighbour j (same order).
    delta_ij: Vec<DVector<f64>>,
    /// (S₀, Δ_i) when the agent is pinned.
    pinned: Option<(DMatrix<f64>, DVector<f64>)>,
    u_min: DVector<f64>,
    u_max: DVector<f64>,
    /// Input the model's u_F, held over the tick.
    held: DVector<f64>,
    /// What the command adds to u_F: m·g for a 6-DOF vehicle's onboard setpoint, else 0.
    thrust_offset: f64,
    comm_dt: f64,
    ticks_per_mpc: u64,
    /// Non-finite inputs replaced by the held input (checkpoint counter).
    pub non_finite_inputs: u64,
    /// Non-finite estimates rolled back (checkpoint counter).
    pub non_finite_estimates: u64,
    /// Last good sample of each in-neighbour (same order as `in_neighbours`).
    cache: Vec<Option<CachedSample>>,
    staleness_ticks: u64,
    tick: u64,
    isolated: bool,
}

/// A neighbour's last good estimate and the tick it is valid at.
#[derive(Debug, Clone)]
struct CachedSample {
    tick: u64,
    xi: DVector<f64>,
    s: Vec<f64>,
    delta: Vec<f64>,
    isolated: bool,
}

/// What one observer step used (for the link metrics of issue 3).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ObserveReport {
    /// In-neighbours whose sample was used although older than this tick.
    pub stale_used: Vec<usize>,
    /// In-neighbours left out: no sample, or older than the staleness limit.
    pub left_out: Vec<usize>,
    /// No fresh leader data reaches this agent through any used edge.
    pub isolated: bool,
}

impl AgentCore {
    /// Agent `id` (from 1) of a validated scenario.
    pub fn new(scenario: &Scenario, id: usize) -> Result<Self, AgentError> {
        let m = scenario.n_agents();
        let spec = scenario.agents.get(id.wrapping_sub(1)).ok_or(AgentError::NoSuchAgent(id, m))?;
        let model = scenario.chapter6_model(id - 1).map_err(|source| AgentError::Model { id, source })?;
        // A 6-DOF vehicle's command is its onboard thrust setpoint F = m·g + u_F.
        let offset = spec.model.outer_thrust_offset();
        let outer_bound = |b: &[f64]| -> Vec<f64> { b.iter().enumerate().map(|(c, v)| if c == 0 { v - offset } else { *v }).collect() };
        let (lo, hi) = (outer_bound(&spec.u_min), outer_bound(&spec.u_max));
        let graph = Graph::from_spec(&scenario.graph);
        let in_neighbours = graph.in_neighbours(id);
        let di = DVector::from_column_slice(&spec.displacement);
        let delta_ij = in_neighbours.iter().map(|&j| &di - DVector::from_column_slice(&scenario.agents[j - 1].displacement)).collect();
        let pinned = (graph.pinning[id - 1] > 0.0).then(|| (matrix_from_rows(&scenario.leader.s0), di.clone()));
        let nx = model.nx();
        let obs = scenario.observer.as_ref().ok_or(AgentError::NoObserver)?;
        let state = ObserverState {
            xi: obs.xi_hat0.as_ref().map_or(DVector::zeros(nx), |v| DVector::from_column_slice(v)),
            s: obs.s_hat0.as_ref().map_or(DMatrix::zeros(nx, nx), |r| matrix_from_rows(r)),
            delta: obs.delta_hat0.as_ref().map_or(DVector::zeros(nx), |v| DVector::from_column_slice(v)),
            c_s: obs.c_s0,
            c_delta: obs.c_delta0,
        };
        let observer = Observer { state, c_xi: obs.c_xi, substeps: obs.substeps, hold: obs.hold };
        let lmpc =
            Lmpc::new(model, &scenario.controller, &lo, &hi, scenario.timing.mpc_dt).map_err(|source| AgentError::Solver { id, source })?;
        let (u_min, u_max) = (DVector::from_column_slice(&lo), DVector::from_column_slice(&hi));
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
            thrust_offset: offset,
            comm_dt: scenario.timing.comm_dt,
            ticks_per_mpc: scenario.ticks_per_mpc().max(1),
            non_finite_inputs: 0,
            non_finite_estimates: 0,
            cache: vec![None; graph.in_neighbours(id).len()],
            staleness_ticks: scenario.degraded.staleness_ticks,
            tick: 0,
            isolated: false,
        })
    }

    /// In-neighbours j of this agent (from 1, leader excluded), in edge order.
    pub fn in_neighbours(&self) -> &[usize] {
        &self.in_neighbours
    }

    /// Whether the leader reaches this agent over a pinning edge (b_i > 0).
    pub fn is_pinned(&self) -> bool {
        self.pinned.is_some()
    }

    /// Whether tick `k` is an MPC instant (every δ / comm_dt ticks).
    pub fn is_mpc_instant(&self, k: u64) -> bool {
        k.is_multiple_of(self.ticks_per_mpc)
    }

    /// The observer's current estimates (ξ̂_i, Ŝ_i, Δ̂_i, adaptive gains).
    pub fn estimate(&self) -> &ObserverState {
        &self.observer.state
    }

    /// Applied input for [t_k, t_{k+1}) given the measured state x_i(t_k) (for a 6-DOF vehicle
    /// its first six entries (ζ, v), and the command its onboard setpoint).
    pub fn control(&mut self, k: u64, x: &[f64]) -> ControlOutput {
        self.tick = k;
        if !self.is_mpc_instant(k) {
            return ControlOutput { u: self.command(&self.held), mpc: None, plan: None };
        }
        let x = DVector::from_column_slice(&x[..self.model.nx().min(x.len())]);
        let st = &self.observer.state;
        let (xi, s_hat, delta) = (st.xi.clone(), st.s.clone(), st.delta.clone());
        let r = Reference { xi: &xi, s_hat: &s_hat, delta: &delta, output: None };
        let out: MpcOutcome = match self.kind {
            ControllerKind::Lmpc => self.lmpc.solve(&x, &r),
            ControllerKind::Fallback => self.lmpc.fallback_outcome(&x, &r, MpcStatus::Baseline, 0),
        };
        let u = self.applied(&out.v0);
        let u = self.command(&u);
        let plan = self.assumed(k, &out);
        ControlOutput { u, mpc: Some(MpcReport { status: out.status, iterations: out.iterations, cost: out.cost }), plan: Some(plan) }
    }

    /// Maps a virtual input to the applied one, enforces (6.3) exactly and never lets a
    /// non-finite value out (the held input is reused and counted).
    fn applied(&mut self, v0: &DVector<f64>) -> DVector<f64> {
        let u = self.model.to_applied(v0.as_slice()).zip_zip_map(&self.u_min, &self.u_max, |u, l, h| u.clamp(l, h));
        if u.iter().all(|x| x.is_finite()) {
            self.held = u;
        } else {
            self.non_finite_inputs += 1;
        }
        self.held.clone()
    }

    /// The command for the model's input `u` (u_F shifted by the thrust offset).
    fn command(&self, u: &DVector<f64>) -> DVector<f64> {
        let mut c = u.clone();
        c[0] += self.thrust_offset;
        c
    }

    fn assumed(&self, k: u64, out: &MpcOutcome) -> AssumedTrajectory {
        let applied = |v: &DVector<f64>| self.command(&self.model.to_applied(v.as_slice()));
        let mut u: Vec<DVector<f64>> = out.plan_v[1..].iter().map(applied).collect();
        let last_v = &out.plan_v[out.plan_v.len() - 1];
        u.push(applied(last_v));
        let mut x: Vec<DVector<f64>> = out.plan_x[1..].to_vec();
        let tail = crate::mpc::propagate(&self.model, &x[x.len() - 1], last_v.as_slice(), self.lmpc.delta, 4);
        x.push(tail);
        AssumedTrajectory { t0_tick: k + self.ticks_per_mpc, x, u }
    }

    /// Whether the last observer step had no path to fresh leader data.
    pub fn is_isolated(&self) -> bool {
        self.isolated
    }
}

mod neighbours;

#[cfg(test)]
mod tests;
