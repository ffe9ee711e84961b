//! Chapter 3's single vehicle, tick by tick: at an MPC instant t_k the LMPC (3.17) on the
//! prediction model with Θ̂(t_k), ϑ̂⁰(t_k) (or the selected baseline), the command held over
//! [t_k, t_{k+1}) (3.24); at every tick the adaptive laws (3.12) advanced over the tick with the
//! measured x(t_k), the reference at t_k and the held command. The reference yᵈ = C₀ξ₀ and its
//! derivatives come from the leader sample over the pinning edge; the agent never sees the
//! true fault.

use nalgebra::{DMatrix, DVector};

use super::{AdaptiveLaws, EstimatedModel, Estimates, TightenedSet};
use crate::agent::{AgentError, ControlOutput, MpcReport, ObserveReport, PinSample};
use crate::fallback::Reference;
use crate::leader::matrix_from_rows;
use crate::model::{Dynamics, FollowerModel, StrictFeedback};
use crate::mpc::{Lmpc, MpcStatus};
use crate::scenario::{Auxiliary, ControllerKind};
use crate::sliding::SlidingSurface;
use crate::Scenario;

/// One Chapter 3 vehicle.
pub struct Chapter3Agent {
    /// Agent number, 1.
    pub id: usize,
    /// The plant's model (3.3), fault-free.
    pub model: FollowerModel,
    /// s of (3.6).
    pub surface: SlidingSurface,
    /// The LMPC (3.17) with (3.18) as fallback, on the estimated model.
    pub lmpc: Lmpc<EstimatedModel<FollowerModel>>,
    /// The adaptive laws (3.12).
    pub laws: AdaptiveLaws,
    /// Θ̂, ϑ̂⁰ now.
    pub est: Estimates,
    /// Ω_uc (3.4).
    pub set: TightenedSet,
    kind: ControllerKind,
    auxiliary: Auxiliary,
    adapt: bool,
    s0: DMatrix<f64>,
    output: Option<DMatrix<f64>>,
    displacement: DVector<f64>,
    c: f64,
    held: DVector<f64>,
    ticks_per_mpc: u64,
    comm_dt: f64,
    pinned: bool,
    report: ObserveReport,
    /// MPC instants whose command was non-finite (the held one was reused).
    pub non_finite_inputs: u64,
    /// Ticks whose estimates went non-finite (they were reset to the last finite ones).
    pub non_finite_estimates: u64,
}

impl Chapter3Agent {
    /// Agent `id` (1) of a validated scenario with `[chapter3]`.
    pub fn new(scenario: &Scenario, id: usize) -> Result<Self, AgentError> {
        let m = scenario.n_agents();
        let spec = scenario.agents.get(id.wrapping_sub(1)).ok_or(AgentError::NoSuchAgent(id, m))?;
        let model = FollowerModel::new(spec.model).map_err(|source| AgentError::Model { id, source })?;
        let c3 = scenario.chapter3.as_ref().ok_or_else(|| AgentError::Law(id, "Chapter 3's law needs the [chapter3] table".into()))?;
        let n = model.n();
        let laws = AdaptiveLaws::from_spec(c3, n, scenario.adaptation.projection);
        let est = laws.initial.clone();
        let set = TightenedSet::new(&spec.u_min, &spec.u_max, &c3.theta_bar, &c3.offset_bar);
        let ctrl = &scenario.controller;
        let delta = scenario.timing.mpc_dt;
        let lmpc = Lmpc::new(EstimatedModel::new(model, est.clone()), ctrl, &set.lo, &set.hi, delta)
            .map_err(|source| AgentError::Solver { id, source })?;
        Ok(Chapter3Agent {
            id,
            surface: SlidingSurface::new(&model, &ctrl.lambda),
            model,
            lmpc,
            laws,
            est,
            set,
            kind: ctrl.kind,
            auxiliary: c3.auxiliary,
            adapt: scenario.adaptation.enabled,
            s0: matrix_from_rows(&scenario.leader.s0),
            output: scenario.leader.output.as_ref().map(|rows| matrix_from_rows(rows)),
            displacement: DVector::from_column_slice(&spec.displacement),
            c: ctrl.c,
            held: DVector::zeros(n),
            ticks_per_mpc: scenario.ticks_per_mpc().max(1),
            comm_dt: scenario.timing.comm_dt,
            pinned: scenario.graph.pinning.get(id - 1).is_some_and(|b| *b > 0.0),
            report: ObserveReport::default(),
            non_finite_inputs: 0,
            non_finite_estimates: 0,
        })
    }

    /// Whether the leader (the reference) reaches it.
    pub fn is_pinned(&self) -> bool {
        self.pinned
    }

    /// Whether tick k is an MPC instant.
    pub fn is_mpc_instant(&self, k: u64) -> bool {
        k.is_multiple_of(self.ticks_per_mpc)
    }

    /// What the last tick reports (no in-neighbours; isolated without the leader).
    pub fn last_report(&self) -> &ObserveReport {
        &self.report
    }

    /// The command held now.
    pub fn command(&self) -> &DVector<f64> {
        &self.held
    }

    /// The reference of an exosystem sample: (yᵈ and its derivatives stacked, their derivative).
    fn reference<'a>(&'a self, xi0: &'a DVector<f64>) -> Reference<'a> {
        Reference { xi: xi0, s_hat: &self.s0, delta: &self.displacement, output: self.output.as_ref() }
    }

    /// The certainty-equivalent auxiliary law (3.10) with Θ̂, ϑ̂⁰ (i.e. (3.18) with k_s = 0,
    /// unsaturated): u_c = Θ̂G⁻¹(−cs − Σλᵢe⁽ⁱ⁺¹⁾ − f − Gϑ̂⁰ + yᵈ⁽ʳ⁾).
    pub fn auxiliary_input(&self, x: &DVector<f64>, xi0: &DVector<f64>) -> DVector<f64> {
        let r = self.reference(xi0);
        let (y, y_dot) = (r.point(xi0), r.point_dot(xi0));
        let m = EstimatedModel::new(self.model, self.est.clone());
        let s = self.surface.s(x, &y, &self.displacement);
        let drift = self.surface.drift(&m, x, &y, &y_dot, &self.displacement);
        let g = m.g(x.as_slice());
        let va = -s * self.c - drift;
        g.clone().try_inverse().unwrap_or(g) * va
    }

    /// s(t_k) for the state x and the exosystem sample ξ₀.
    pub fn sliding(&self, x: &DVector<f64>, xi0: &DVector<f64>) -> DVector<f64> {
        let r = self.reference(xi0);
        self.surface.s(x, &r.point(xi0), &self.displacement)
    }

    /// The command over [t_k, t_{k+1}) for the measured x(t_k) and the leader sample at t_k.
    pub fn control(&mut self, k: u64, x: &[f64], pin: Option<PinSample<'_>>) -> ControlOutput {
        let x = DVector::from_column_slice(&x[..self.model.nx().min(x.len())]);
        self.report = ObserveReport { isolated: pin.is_none(), ..ObserveReport::default() };
        let Some(pin) = pin else {
            return ControlOutput { u: self.held.clone(), mpc: None, plan: None };
        };
        let xi0 = DVector::from_column_slice(pin.xi0);
        let mut mpc = None;
        if self.is_mpc_instant(k) {
            let em = EstimatedModel::new(self.model, self.est.clone());
            self.lmpc.model = em.clone();
            self.lmpc.law.model = em;
            let (s0, out_map, disp) = (self.s0.clone(), self.output.clone(), self.displacement.clone());
            let r = Reference { xi: &xi0, s_hat: &s0, delta: &disp, output: out_map.as_ref() };
            let (uc, report) = match (self.kind, self.auxiliary) {
                (ControllerKind::Lmpc, _) => {
                    let out = self.lmpc.solve(&x, &r);
                    let uc = DVector::from_vec(self.set.clip(out.v0.as_slice()));
                    (uc, MpcReport { status: out.status, iterations: out.iterations, cost: out.cost })
                }
                (ControllerKind::Fallback, aux) => {
                    let out = self.lmpc.fallback_outcome(&x, &r, MpcStatus::Baseline, 0);
                    let uc = match aux {
                        Auxiliary::Saturated => out.v0.clone(),
                        Auxiliary::Unsaturated => self.auxiliary_input(&x, &xi0),
                    };
                    (uc, MpcReport { status: MpcStatus::Baseline, iterations: 0, cost: out.cost })
                }
            };
            if uc.iter().all(|v| v.is_finite()) {
                self.held = uc;
            } else {
                self.non_finite_inputs += 1;
            }
            mpc = Some(report);
        }
        if self.adapt {
            let s = self.sliding(&x, &xi0);
            let g = self.model.g(x.as_slice());
            let before = self.est.clone();
            self.laws.step(&mut self.est, &s, &g, &self.held, self.comm_dt);
            if !self.est.theta.iter().chain(self.est.offset.iter()).all(|v| v.is_finite()) {
                self.est = before;
                self.non_finite_estimates += 1;
            }
        }
        ControlOutput { u: self.held.clone(), mpc, plan: None }
    }
}
