//! The Lyapunov-based MPC (6.14) of one follower, posed as a condensed convex program for clarabel.
//!
//! Decision variables are the virtual inputs v_0..v_{N−1} (held over each period δ, N = T/δ).
//! The prediction (6.14c) is linearised once per instant along the shifted previous solution
//! (real-time iteration, exact for the UAV whose virtual-input model is linear); the leader is
//! predicted exactly with exp(Ŝ_i τ) (6.14d); the cost integral (6.14a) uses the trapezoid rule on
//! `quadrature` points per period; (6.14g) becomes the virtual-input set of each model; (6.14h) is
//! one linear row in v_0, relaxed to "no slower than the feasible law (6.15)" when (6.15) itself
//! cannot reach −c‖s‖², so the program is always feasible. The solver is built once and updated in
//! place.

mod active_set;
mod condense;
mod qp;
pub mod shortcut;
#[cfg(test)]
mod shortcut_tests;

use nalgebra::DVector;

use crate::fallback::{FeasibleLaw, Reference};
use crate::integrate::rk4_step;
use crate::model::{FollowerModel, StrictFeedback};
use crate::scenario::ControllerSpec;
use crate::sliding::SlidingSurface;

pub use condense::Condensed;
pub use qp::QpError;

/// Why an instant ended as it did. The codes are stable: they go on the wire and into `mpc.csv`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum MpcStatus {
    /// clarabel solved the program with finite values.
    Solved = 0,
    /// clarabel reached reduced accuracy with finite values.
    AlmostSolved = 1,
    /// clarabel hit its iteration limit; the feasible law (6.15) is applied.
    MaxIterations = 2,
    /// clarabel hit its time limit; the feasible law (6.15) is applied.
    MaxTime = 3,
    /// clarabel reported (almost) primal or dual infeasibility; the feasible law (6.15) is applied.
    Infeasible = 4,
    /// Any other solver failure; the feasible law (6.15) is applied.
    NumericalError = 5,
    /// The solver returned non-finite numbers; the feasible law (6.15) is applied.
    NonFinite = 6,
    /// The feasible law is the selected controller (no solve).
    Baseline = 7,
}

impl MpcStatus {
    /// clarabel's status as the wire status (notes §1.5): a solution with a non-finite entry is
    /// `NonFinite`, every infeasibility certificate is `Infeasible`, anything else unexpected is a
    /// `NumericalError`. Every LMPC of the project maps its solves through this one policy.
    pub fn from_clarabel(status: clarabel::solver::SolverStatus, finite: bool) -> Self {
        use clarabel::solver::SolverStatus as S;
        match status {
            S::Solved if finite => MpcStatus::Solved,
            S::AlmostSolved if finite => MpcStatus::AlmostSolved,
            S::Solved | S::AlmostSolved => MpcStatus::NonFinite,
            S::MaxIterations => MpcStatus::MaxIterations,
            S::MaxTime => MpcStatus::MaxTime,
            S::PrimalInfeasible | S::DualInfeasible | S::AlmostPrimalInfeasible | S::AlmostDualInfeasible => MpcStatus::Infeasible,
            _ => MpcStatus::NumericalError,
        }
    }

    /// snake_case name, as in `mpc.csv`.
    pub fn name(self) -> &'static str {
        match self {
            MpcStatus::Solved => "solved",
            MpcStatus::AlmostSolved => "almost_solved",
            MpcStatus::MaxIterations => "max_iterations",
            MpcStatus::MaxTime => "max_time",
            MpcStatus::Infeasible => "infeasible",
            MpcStatus::NumericalError => "numerical_error",
            MpcStatus::NonFinite => "non_finite",
            MpcStatus::Baseline => "baseline",
        }
    }

    /// The status with wire code `c`, if any.
    pub fn from_code(c: u8) -> Option<Self> {
        use MpcStatus::*;
        [Solved, AlmostSolved, MaxIterations, MaxTime, Infeasible, NumericalError, NonFinite, Baseline].get(c as usize).copied()
    }

    /// Whether the applied input is the solver's (not the fallback law's).
    pub fn is_solution(self) -> bool {
        matches!(self, MpcStatus::Solved | MpcStatus::AlmostSolved)
    }
}

/// Result of one MPC instant.
#[derive(Debug, Clone)]
pub struct MpcOutcome {
    /// How the instant ended.
    pub status: MpcStatus,
    /// Virtual input applied over [t_k, t_{k+1}).
    pub v0: DVector<f64>,
    /// Planned virtual inputs v_0..v_{N−1}.
    pub plan_v: Vec<DVector<f64>>,
    /// Predicted states at t_k, t_k+δ, …, t_k+T.
    pub plan_x: Vec<DVector<f64>>,
    /// Predicted cost (6.14a) of the plan.
    pub cost: f64,
    /// Solver iterations (0 when no solve ran).
    pub iterations: u32,
}

/// One agent's LMPC with its persistent solver, for a follower of model `M`.
pub struct Lmpc<M = FollowerModel> {
    /// Dynamics of the follower.
    pub model: M,
    /// The feasible law (6.15): fallback and relaxation of (6.14h).
    pub law: FeasibleLaw<M>,
    /// Sliding surface (6.14b).
    pub surface: SlidingSurface,
    /// Horizon steps N = T/δ.
    pub horizon: usize,
    /// MPC period δ, s.
    pub delta: f64,
    condensed: Condensed,
    qp: qp::Qp,
    previous: Option<Vec<DVector<f64>>>,
}

/// RK4 substeps used to integrate one prediction sub-interval.
const PREDICTION_RK4: usize = 1;

/// x after holding virtual input v for `dt`, integrated with `substeps` RK4 steps.
pub fn propagate(model: &impl StrictFeedback, x: &DVector<f64>, v: &[f64], dt: f64, substeps: usize) -> DVector<f64> {
    let h = dt / substeps as f64;
    let mut x = x.clone();
    for _ in 0..substeps {
        x = rk4_step(&x, h, |z| model.rhs_virtual(z.as_slice(), v));
    }
    x
}

impl<M: StrictFeedback + Clone> Lmpc<M> {
    /// Builds the solver once. `delta` is the MPC period δ.
    pub fn new(model: M, spec: &ControllerSpec, u_min: &[f64], u_max: &[f64], delta: f64) -> Result<Self, QpError> {
        let surface = SlidingSurface::new(&model, &spec.lambda);
        let horizon = ((spec.horizon / delta).round() as usize).max(1);
        let law = FeasibleLaw {
            model: model.clone(),
            surface: surface.clone(),
            c: spec.c,
            k_s: spec.k_s,
            u_min: u_min.to_vec(),
            u_max: u_max.to_vec(),
        };
        let condensed = Condensed::new(&model, spec, horizon, delta);
        let set = model.virtual_set(u_min, u_max);
        let qp = qp::Qp::new(model.n(), horizon, &set, &spec.solver)?;
        Ok(Lmpc { model, law, surface, horizon, delta, condensed, qp, previous: None })
    }

    /// Solves (6.14) at state x with the observer's ξ̂_i, Ŝ_i, Δ̂_i.
    pub fn solve(&mut self, x: &DVector<f64>, r: &Reference<'_>) -> MpcOutcome {
        let v_fb = self.law.virtual_input_at(x, &r.point(r.xi), &r.point_dot(r.xi), r.delta);
        let nominal = self.nominal_inputs(&v_fb);
        let data = self.condensed.build(&self.model, x, r, &nominal);
        let lyap = self.lyapunov_row(x, r, &v_fb);
        let result = self.qp.solve(&data, &lyap);
        match result {
            Ok(sol) if sol.status.is_solution() => {
                let mut plan_v: Vec<DVector<f64>> = sol.v.chunks(self.model.n()).map(DVector::from_column_slice).collect();
                if sol.status == MpcStatus::AlmostSolved {
                    for v in plan_v.iter_mut() {
                        *v = self.model.saturate_virtual(v.as_slice(), &self.law.u_min, &self.law.u_max);
                    }
                }
                let plan_x = self.rollout(x, &plan_v);
                self.previous = Some(plan_v.clone());
                let cost = data.cost_of(&sol.v);
                MpcOutcome { status: sol.status, v0: plan_v[0].clone(), plan_v, plan_x, cost, iterations: sol.iterations }
            }
            other => {
                let (status, iterations) = match other {
                    Ok(sol) => (sol.status, sol.iterations),
                    Err(_) => (MpcStatus::NumericalError, 0),
                };
                self.fallback_outcome(x, r, status, iterations)
            }
        }
    }

    /// The feasible law (6.15) as the applied input, with its own predicted plan.
    pub fn fallback_outcome(&mut self, x: &DVector<f64>, r: &Reference<'_>, status: MpcStatus, iterations: u32) -> MpcOutcome {
        let (plan_v, plan_x) = self.law.rollout(x, r, self.delta, self.horizon, self.condensed.quadrature);
        self.previous = Some(plan_v.clone());
        let cost = self.condensed.plan_cost(&self.model, &self.surface, &plan_v, x, r);
        MpcOutcome { status, v0: plan_v[0].clone(), plan_v, plan_x, cost, iterations }
    }

    /// Linearisation point: the previous plan shifted by one period, last input held (5.21);
    /// the feasible law's input on the first instant.
    fn nominal_inputs(&self, v_fb: &DVector<f64>) -> Vec<DVector<f64>> {
        match &self.previous {
            Some(prev) => {
                let mut v: Vec<DVector<f64>> = prev[1..].to_vec();
                v.push(prev[prev.len() - 1].clone());
                v
            }
            None => vec![v_fb.clone(); self.horizon],
        }
    }

    /// (6.14h) as a·v_0 ≤ b: a = Gᵀs, b = −c‖s‖² − sᵀ·drift, relaxed to the feasible law's value.
    fn lyapunov_row(&self, x: &DVector<f64>, r: &Reference<'_>, v_fb: &DVector<f64>) -> qp::LyapunovRow {
        let (xi, xi_dot) = (r.point(r.xi), r.point_dot(r.xi));
        let s = self.surface.s(x, &xi, r.delta);
        let drift = self.surface.drift(&self.model, x, &xi, &xi_dot, r.delta);
        let a = self.model.g(x.as_slice()).transpose() * &s;
        let seed_rhs = -self.law.c * s.norm_squared() - s.dot(&drift);
        let law_value = a.dot(v_fb);
        // Normalise so the row is O(1) whatever ‖s‖ is (notes: unscaled rows mislead the IPM).
        let scale = a.norm().max(1e-9);
        let rhs = seed_rhs.max(law_value + 1e-9 * scale);
        qp::LyapunovRow { a: a / scale, b: rhs / scale }
    }

    fn rollout(&self, x: &DVector<f64>, plan_v: &[DVector<f64>]) -> Vec<DVector<f64>> {
        let mut xs = vec![x.clone()];
        for v in plan_v {
            let last = xs[xs.len() - 1].clone();
            xs.push(propagate(&self.model, &last, v.as_slice(), self.delta, self.condensed.quadrature * PREDICTION_RK4));
        }
        xs
    }

    /// Predicted time derivative of V = ½‖s‖² at t_k for virtual input v_0, and −c‖s‖² (for tests).
    pub fn lyapunov_terms(&self, x: &DVector<f64>, r: &Reference<'_>, v0: &DVector<f64>) -> (f64, f64, f64) {
        let (xi, xi_dot) = (r.point(r.xi), r.point_dot(r.xi));
        let s = self.surface.s(x, &xi, r.delta);
        let drift = self.surface.drift(&self.model, x, &xi, &xi_dot, r.delta);
        let g = self.model.g(x.as_slice());
        let v_fb = self.law.virtual_input_at(x, &xi, &xi_dot, r.delta);
        let vdot = |v: &DVector<f64>| s.dot(&(&drift + &g * v));
        (vdot(v0), -self.law.c * s.norm_squared(), vdot(&v_fb))
    }
}
