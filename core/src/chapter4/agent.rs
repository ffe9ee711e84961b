//! The one vehicle's dual-rate law tick by tick (spec §3.2–§3.4): every tick k_i (period δ =
//! `timing.comm_dt`) the inner rotation law (4.22)–(4.23); every N ticks (k_o, period Nδ =
//! `timing.mpc_dt`) first the outer LMPC (4.14) (or the saturated feasible law (4.17)–(4.18),
//! `controller.kind = "fallback"`), its inversion into (u_F, ηʳ) at ψʳ = 0, and the sampled
//! adaptive laws (4.13). The command is the wrench (u_F, u_τ) over [k_iδ, (k_i+1)δ).
//!
//! The outer layer is Chapter 5's with one pinned reference and no neighbour: (5.19) with wᵢ = 1
//! and ϑ̂ᵃ_ζ ≡ 0 *is* (4.14) with the corrections D4.7–D4.9 (the same s_ζ, prediction model,
//! cost and Lyapunov row), (5.14) is (4.17), (5.22a–b) is (4.13), and the inversion is (4.17)'s
//! corrected one (D4.10–D4.12). Only the sets differ: Ω_F is |u_F − m g| ≤ ū_F (4.5), posed as
//! u_z ≥ m g − ū_F and ‖u_ζ‖ ≤ m g + ū_F (the norm's lower bound is not convex: the inversion
//! clips it); Ω_η (‖η‖ ≤ η̄, ψʳ = 0) as the tilt cone of angle η̄ (cos tilt = cos φ cos θ).
//! The reference ζᵈ is the leader's exosystem sample (`PinSample`), ζ̈ᵈ = (S₀ξ₀)₃..₆.

use nalgebra::DVector;

use super::inner::{AttitudeReference, InnerEstimate, InnerGains, InnerLaw, ReferenceHistory};
use crate::agent::{AgentError, ControlOutput, MpcReport};
use crate::chapter5::agent::{first3, Pinning};
use crate::chapter5::lmpc::{self, LmpcInput, LmpcSettings, MpcStatus};
use crate::chapter5::outer::{OuterEstimate, OuterGains, OuterLayer, OuterProjection, SlidingErrors, ThrustCommand};
use crate::leader::matrix_from_rows;
use crate::scenario::{ControllerKind, InnerInit, ModelSpec, Scenario};

/// Counters of the law's saturations and guards (for the record and the tests).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Chapter4Counters {
    /// Inner samples at which the radial saturation of u_τ acted.
    pub torque_saturated: u64,
    /// Outer instants whose (u_F, ηʳ) was clipped to Ω_F or Ω_η.
    pub thrust_saturated: u64,
    /// Outer instants without a solver solution (the saturated feasible law applied).
    pub fallbacks: u64,
    /// Non-finite commands replaced by the held one.
    pub non_finite: u64,
}

/// Chapter 4's law for its one agent.
#[derive(Debug, Clone)]
pub struct Chapter4Agent {
    /// Agent number, from 1.
    pub id: usize,
    /// The outer layer (gains, sets, estimate box).
    pub outer: OuterLayer,
    /// (4.14)'s weights, horizon N_p and solver settings (period Nδ).
    pub settings: LmpcSettings,
    /// The inner law (gains, J, ū_τ, estimate boxes).
    pub inner: InnerLaw,
    /// m, kg.
    pub mass: f64,
    /// The counters so far.
    pub counters: Chapter4Counters,
    kind: ControllerKind,
    adapt: bool,
    anti_windup: bool,
    ticks_per_outer: u64,
    delta: f64,
    pinning: Option<Pinning>,
    u_min: [f64; 4],
    u_max: [f64; 4],
    outer_est: OuterEstimate,
    inner_est: InnerEstimate,
    history: ReferenceHistory,
    reference: AttitudeReference,
    thrust: f64,
    held: [f64; 4],
    last_status: Option<MpcStatus>,
}

impl Chapter4Agent {
    /// Agent `id` (from 1) of a validated Chapter 4 scenario (`[chapter4]`, a 6-DOF vehicle).
    pub fn new(scenario: &Scenario, id: usize) -> Result<Self, AgentError> {
        let n = scenario.n_agents();
        let spec = scenario.agents.get(id.wrapping_sub(1)).ok_or(AgentError::NoSuchAgent(id, n))?;
        let law = |why: &str| AgentError::Law(id, why.to_string());
        let c4 = scenario.chapter4.as_ref().ok_or_else(|| law("Chapter 4's law needs the [chapter4] table"))?;
        let ModelSpec::Quadrotor6Dof { mass: Some(mass), inertia: Some(j), gravity, .. } = spec.model else {
            return Err(law("Chapter 4's law flies a 6-DOF quadrotor with a resolved mass and inertia"));
        };
        let hover = mass * gravity;
        let u_f = c4.thrust_bound - c4.bias_bound;
        let outer = OuterLayer {
            gains: OuterGains {
                lambda: c4.lambda_zeta,
                c_zeta: c4.c_zeta,
                k_mult: c4.k_zeta,
                k_add: [c4.k_zeta_add; 3],
                k_mismatch: [0.0; 3],
            },
            projection: OuterProjection { mult: (c4.outer_mult_box[0] * mass, c4.outer_mult_box[1] * mass), add_bound: c4.outer_add_bound },
            thrust_set: (hover - u_f, hover + u_f),
            tilt_max: c4.attitude_bound,
            yaw_max: c4.attitude_bound,
            gravity,
            adapt: scenario.adaptation.enabled,
        };
        let c = &scenario.controller;
        let settings = LmpcSettings {
            horizon: scenario.horizon_steps().max(1),
            delta: scenario.timing.mpc_dt,
            q: first3(&c.q, 0),
            r_thrust: c.r.first().copied().unwrap_or(0.0),
            r_attitude: [c.r.get(1).copied().unwrap_or(0.0), c.r.get(2).copied().unwrap_or(0.0)],
            max_iter: c.solver.max_iter,
            tol: c.solver.tol,
        };
        let init = match c4.inner_init {
            InnerInit::Inertia => j,
            InnerInit::Identity => [1.0; 3],
        };
        let inner = InnerLaw {
            gains: InnerGains { lambda: c4.lambda_eta, c: c4.c_eta, epsilon: c4.epsilon, k_mult: c4.k_eta, k_add: c4.k_eta_add },
            inertia: j,
            torque_bound: c4.torque_bound - c4.torque_bias_bound,
            mult_box: (init.map(|v| v * c4.inner_mult_box[0]), init.map(|v| v * c4.inner_mult_box[1])),
            add_bound: c4.inner_add_bound,
        };
        let graph = crate::graph::Graph::from_spec(&scenario.graph);
        let offset = first3(&spec.displacement, 0);
        let pinning = (graph.pinning[id - 1] > 0.0)
            .then(|| Pinning::new(offset, matrix_from_rows(&scenario.leader.s0), settings.delta, settings.horizon));
        let four = |v: &[f64]| -> [f64; 4] { std::array::from_fn(|k| v.get(k).copied().unwrap_or(0.0)) };
        let (u_min, u_max) = (four(&spec.u_min), four(&spec.u_max));
        Ok(Chapter4Agent {
            id,
            outer,
            settings,
            inner,
            mass,
            counters: Chapter4Counters::default(),
            kind: c.kind,
            adapt: scenario.adaptation.enabled,
            anti_windup: c4.anti_windup,
            ticks_per_outer: scenario.ticks_per_mpc().max(1),
            delta: scenario.timing.comm_dt,
            pinning,
            u_min,
            u_max,
            outer_est: OuterEstimate::nominal(mass),
            inner_est: InnerEstimate { mult: init, add: [0.0; 3] },
            history: ReferenceHistory::default(),
            reference: AttitudeReference::default(),
            thrust: hover,
            held: std::array::from_fn(|k| [hover, 0.0, 0.0, 0.0][k].max(u_min[k]).min(u_max[k])),
            last_status: None,
        })
    }

    /// Whether the reference reaches this agent over a pinning edge.
    pub fn is_pinned(&self) -> bool {
        self.pinning.is_some()
    }

    /// Whether tick k is an outer instant k_o (a multiple of N).
    pub fn is_outer_instant(&self, k: u64) -> bool {
        k.is_multiple_of(self.ticks_per_outer)
    }

    /// ϑ̂_ζ, ϑ̂⁰_ζ now (ϑ̂ᵃ_ζ is unused and 0).
    pub fn outer_estimate(&self) -> &OuterEstimate {
        &self.outer_est
    }

    /// Θ̂_η, ϑ̂⁰_η now.
    pub fn inner_estimate(&self) -> &InnerEstimate {
        &self.inner_est
    }

    /// ηʳ with its derivatives, as the inner law uses them now.
    pub fn reference(&self) -> &AttitudeReference {
        &self.reference
    }

    /// How the last outer instant ended (`None` before the first).
    pub fn last_status(&self) -> Option<MpcStatus> {
        self.last_status
    }

    /// The wrench (u_F N, u_τ N·m) over [t_k, t_{k+1}) for the measured state `x` = (ζ, v, η, ω)
    /// and the reference sample (b, (ζᵈ, vᵈ)); advances the estimates to t_{k+1}.
    pub fn control(&mut self, k: u64, x: &[f64], pin: Option<(f64, &[f64])>) -> ControlOutput {
        let mpc = self.is_outer_instant(k).then(|| self.outer_step(x, pin));
        let (eta, omega) = (first3(x, 6), first3(x, 9));
        let cmd = self.inner.torque(&self.inner_est, &eta, &omega, &self.reference);
        self.counters.torque_saturated += u64::from(cmd.saturated);
        let u: [f64; 4] =
            std::array::from_fn(|c| [self.thrust, cmd.torque[0], cmd.torque[1], cmd.torque[2]][c].max(self.u_min[c]).min(self.u_max[c]));
        if u.iter().all(|v| v.is_finite()) {
            self.held = u;
            if self.adapt {
                let next = self.inner.advance(&self.inner_est, &self.inner.rates(&self.inner_est, &cmd), self.delta);
                if next.mult.iter().chain(&next.add).all(|v| v.is_finite()) {
                    self.inner_est = next;
                }
            }
        } else {
            self.counters.non_finite += 1;
        }
        ControlOutput { u: DVector::from_row_slice(&self.held), mpc, plan: None }
    }

    /// The outer instant k_o: (4.14) or (4.17), the inversion, the reference derivatives, (4.13).
    fn outer_step(&mut self, x: &[f64], pin: Option<(f64, &[f64])>) -> MpcReport {
        let (position, velocity) = (first3(x, 0), first3(x, 3));
        let leader = pin.and_then(|(w, xi0)| self.pinning.as_ref()?.plan(w, xi0));
        let Some(leader) = leader else {
            // No reference: hold the last outer command, estimates unmoved.
            self.last_status = Some(MpcStatus::Baseline);
            return MpcReport { status: MpcStatus::Baseline, iterations: 0, cost: 0.0 };
        };
        let input = LmpcInput { position, velocity, estimate: self.outer_est, mass: self.mass, neighbours: &[], leader: Some(&leader) };
        let out = match self.kind {
            ControllerKind::Lmpc => lmpc::solve(&self.outer, &self.settings, &input),
            ControllerKind::Fallback => lmpc::fallback(&self.outer, &self.settings, &input),
        };
        self.counters.fallbacks += u64::from(!out.status.is_solution() && out.status != MpcStatus::Baseline);
        let cmd = self.outer.command(&out.thrust_vector, 0.0);
        if cmd.thrust.is_finite() && cmd.attitude.iter().all(|a| a.is_finite()) {
            self.counters.thrust_saturated += u64::from(cmd.saturated);
            self.thrust = cmd.thrust;
            self.reference = self.history.push(cmd.attitude, self.settings.delta);
            let err = SlidingErrors::new(self.outer.gains.lambda, &position, &velocity, &[], Some(&leader.pin));
            let applied = ThrustCommand { thrust: self.thrust, ..cmd };
            let rates = self.outer.estimate_rates(&self.outer_est, &err, &applied);
            let next = self.outer.advance(&self.outer_est, &rates, self.settings.delta);
            // At a bound of Ω_F to the solver's accuracy counts as saturated (the LMPC's optimum
            // lies in the set, so the inversion does not clip it).
            let (lo, hi) = self.outer.thrust_set;
            let at_bound = cmd.thrust <= lo + 1e-6 * lo.abs() || cmd.thrust >= hi * (1.0 - 1e-6);
            let held = self.anti_windup && (cmd.saturated || at_bound);
            if !held && next.mult.is_finite() && next.add.iter().all(|v| v.is_finite()) {
                self.outer_est = next;
            }
        } else {
            self.counters.non_finite += 1;
        }
        self.last_status = Some(out.status);
        MpcReport { status: out.status, iterations: out.iterations, cost: out.cost }
    }
}

#[cfg(test)]
#[path = "agent_tests.rs"]
mod tests;
