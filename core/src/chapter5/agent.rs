//! One follower's outer translation layer (spec §2.4–§2.5) as a step over explicit state: what
//! UAV i does at every t_k = kδ with its in-neighbours' messages Mⱼ\[k\] and, when pinned, the
//! leader sample ξ₀(t_k).
//!
//! Per tick k ([`Chapter5Agent::control`]): bring each in-neighbour's last message to t_k (a
//! message up to `degraded.staleness_ticks` old is propagated exactly along its piecewise-constant
//! accelerations, which are shifted with the last held, as (5.21) does); evaluate the leader's
//! exosystem over the horizon; solve (5.19) (or apply the saturated (5.14), `kind = fallback`);
//! invert u_ζ at ψᵈ = 0 into the setpoint (u_F, φᵈ, θᵈ, ψᵈ); advance the estimates over the period
//! by (5.22); keep the shifted plan (5.21) as the assumed inputs of the next message. The message
//! valid at t_{k+1} then carries their accelerations under the estimates at t_{k+1}
//! ([`Chapter5Agent::payload_accels`]); its state part ζᵢ(t_{k+1}), vᵢ(t_{k+1}) is the world's.
//!
//! Readings \[D\]: the in-edge weights a_ij are the nominal ones (control runs before the tick's
//! link weights are handed over, and Chapter 5 has no link-weight faults); the pinning weight is
//! the sample's. With no reference at all (wᵢ = 0: no pin, every in-neighbour left out) the agent
//! flies its own assumed input (5.21), status `Baseline`, and its estimates do not move.

use nalgebra::DVector;

#[path = "agent_inputs.rs"]
mod inputs;

use inputs::InEdge;
pub use inputs::ReceivedPlan;
pub(crate) use inputs::{first3, Pinning};

use super::lmpc::{self, LeaderPlan, LmpcInput, LmpcOutcome, LmpcSettings, MpcStatus, NeighbourPlan};
use super::outer::{NeighbourState, OuterEstimate, OuterGains, OuterLayer, OuterProjection, SlidingErrors, ThrustCommand};
use crate::agent::{AgentError, ControlOutput, MpcReport, ObserveReport};
use crate::graph::Graph;
use crate::leader::matrix_from_rows;
use crate::model::sixdof::thrust_axis;
use crate::scenario::{AdaptationSpec, AssumedInputs, ControllerKind, ModelSpec, Scenario};

/// One follower's outer layer under Chapter 5's law.
#[derive(Debug, Clone)]
pub struct Chapter5Agent {
    /// Agent number i, from 1.
    pub id: usize,
    /// Its gains, sets and estimate box.
    pub layer: OuterLayer,
    /// (5.19)'s weights, horizon and solver settings.
    pub settings: LmpcSettings,
    /// mᵢ, kg.
    pub mass: f64,
    /// Non-finite setpoints replaced by the held one (checkpoint counter).
    pub non_finite_inputs: u64,
    kind: ControllerKind,
    adaptation: AdaptationSpec,
    /// `chapter5.anti_windup`: hold the fault estimates over a saturated period.
    anti_windup: bool,
    /// `chapter5.assumed_inputs`: what its message says it will do.
    assumed_inputs: AssumedInputs,
    edges: Vec<InEdge>,
    pinning: Option<Pinning>,
    /// Last accepted message of each in-neighbour (same order as `edges`): tick, plan, isolated.
    cache: Vec<Option<(u64, ReceivedPlan, bool)>>,
    staleness_ticks: u64,
    u_min: [f64; 4],
    u_max: [f64; 4],
    estimate: OuterEstimate,
    /// The assumed inputs u_ζᵃ of the next message (5.21), N.
    assumed: Vec<[f64; 3]>,
    held: [f64; 4],
    last_status: Option<MpcStatus>,
    last_sliding: [f64; 3],
    last_report: ObserveReport,
}

fn four(v: &[f64]) -> [f64; 4] {
    std::array::from_fn(|c| v.get(c).copied().unwrap_or(0.0))
}

/// Agent `id`'s outer gains of `[chapter5]` and its ϑ̄_F0 (validation requires them first).
fn outer_gains(c5: &crate::scenario::Chapter5Spec, id: usize) -> Result<(OuterGains, f64), AgentError> {
    let law = |why: &str| AgentError::Law(id, why.to_string());
    let per_agent = |v: &[f64]| v.get(id - 1).copied().ok_or_else(|| law("a [chapter5] per-agent list is too short"));
    let missing = |field: &str| law(&format!("chapter5.{field} is missing (Chapter 5's outer layer needs it)"));
    let gains = OuterGains {
        lambda: per_agent(&c5.lambda)?,
        c_zeta: per_agent(&c5.c_zeta)?,
        k_mult: c5.k_zeta.ok_or_else(|| missing("k_zeta"))?,
        k_add: c5.k_zeta_add.ok_or_else(|| missing("k_zeta_add"))?,
        k_mismatch: c5.k_zeta_mismatch.ok_or_else(|| missing("k_zeta_mismatch"))?,
    };
    Ok((gains, per_agent(&c5.bias_bound)?))
}

impl Chapter5Agent {
    /// Agent `id` (from 1) of a validated Chapter 5 scenario (`[chapter5]`, 6-DOF vehicles).
    pub fn new(scenario: &Scenario, id: usize) -> Result<Self, AgentError> {
        let m = scenario.n_agents();
        let spec = scenario.agents.get(id.wrapping_sub(1)).ok_or(AgentError::NoSuchAgent(id, m))?;
        let law = |why: &str| AgentError::Law(id, why.to_string());
        let c5 = scenario.chapter5.as_ref().ok_or_else(|| law("Chapter 5's law needs the [chapter5] table"))?;
        let ModelSpec::Quadrotor6Dof { mass: Some(mass), gravity, thrust_bound, .. } = spec.model else {
            return Err(law("Chapter 5's law flies a 6-DOF quadrotor with a resolved mass"));
        };
        let (gains, bias) = outer_gains(c5, id)?;
        let a = scenario.adaptation;
        let layer = OuterLayer {
            gains,
            projection: OuterProjection {
                mult: (c5.outer_mult_box[0] * mass, c5.outer_mult_box[1] * mass),
                ..OuterProjection::for_mass(mass)
            },
            thrust_set: (bias, thrust_bound - bias),
            tilt_max: c5.tilt_max,
            yaw_max: c5.yaw_max,
            gravity,
            // Partial freezing (mismatch only) is done in `advance_estimates`.
            adapt: a.enabled || !a.freeze_mismatch,
        };
        let c = &scenario.controller;
        let q = first3(&c.q, 0);
        let settings = LmpcSettings {
            horizon: scenario.horizon_steps().max(1),
            delta: scenario.timing.mpc_dt,
            q,
            r_thrust: c.r.first().copied().unwrap_or(0.0),
            r_attitude: [c.r.get(1).copied().unwrap_or(0.0), c.r.get(2).copied().unwrap_or(0.0)],
            max_iter: c.solver.max_iter,
            tol: c.solver.tol,
        };
        let graph = Graph::from_spec(&scenario.graph);
        let di = first3(&spec.displacement, 0);
        let edges = graph
            .in_neighbours(id)
            .into_iter()
            .map(|j| {
                let dj = first3(&scenario.agents[j - 1].displacement, 0);
                InEdge {
                    from: j,
                    weight: graph.weight(crate::graph::Edge { from: j, to: id }),
                    offset: std::array::from_fn(|c| di[c] - dj[c]),
                }
            })
            .collect::<Vec<_>>();
        let pinning = (graph.pinning[id - 1] > 0.0)
            .then(|| Pinning::new(di, matrix_from_rows(&scenario.leader.s0), settings.delta, settings.horizon));
        let (u_min, u_max) = (four(&spec.u_min), four(&spec.u_max));
        Ok(Chapter5Agent {
            id,
            layer,
            settings,
            mass,
            non_finite_inputs: 0,
            kind: c.kind,
            adaptation: a,
            anti_windup: c5.anti_windup,
            assumed_inputs: c5.assumed_inputs,
            cache: vec![None; edges.len()],
            edges,
            pinning,
            staleness_ticks: scenario.degraded.staleness_ticks,
            u_min,
            u_max,
            estimate: OuterEstimate::nominal(mass),
            assumed: lmpc::initial_assumed(mass, gravity, settings.horizon),
            held: std::array::from_fn(|c| [mass * gravity, 0.0, 0.0, 0.0][c].max(u_min[c]).min(u_max[c])),
            last_status: None,
            last_sliding: [0.0; 3],
            last_report: ObserveReport::default(),
        })
    }

    /// In-neighbours j (from 1), ascending.
    pub fn in_neighbours(&self) -> Vec<usize> {
        self.edges.iter().map(|e| e.from).collect()
    }

    /// Whether the leader reaches this agent over a pinning edge (bᵢ > 0).
    pub fn is_pinned(&self) -> bool {
        self.pinning.is_some()
    }

    /// ϑ̂_ζ, ϑ̂⁰_ζ, ϑ̂ᵃ_ζ now: at t_{k+1} after [`control`](Self::control) at t_k.
    pub fn estimate(&self) -> &OuterEstimate {
        &self.estimate
    }

    /// How the last instant ended (`None` before the first).
    pub fn last_status(&self) -> Option<MpcStatus> {
        self.last_status
    }

    /// s_ζi(t_k) (5.9) of the last instant, m/s.
    pub fn last_sliding(&self) -> [f64; 3] {
        self.last_sliding
    }

    /// Which in-neighbours the last instant used stale or left out, and whether it was isolated.
    pub fn last_report(&self) -> &ObserveReport {
        &self.last_report
    }

    /// The assumed inputs u_ζᵃ of the next message (5.21) (Remark 5.2's hover before the first instant), N.
    pub fn assumed_inputs(&self) -> &[[f64; 3]] {
        &self.assumed
    }

    /// The N_p accelerations of the next message, aᵃ\[n\] = −g e₃ + u_ζᵃ\[n\]/ϑ̂_ζ + ϑ̂⁰_ζ (§2.5).
    pub fn payload_accels(&self) -> Vec<[f64; 3]> {
        lmpc::assumed_accelerations(&self.assumed, &self.estimate, self.layer.gravity)
    }

    /// Offers in-neighbour `from`'s message valid at `tick` (`isolated`: its sender had no fresh
    /// path to the leader); an older one than the kept one is ignored. False when `from` is not
    /// an in-neighbour or the plan is empty or not finite.
    pub fn offer(&mut self, from: usize, tick: u64, plan: ReceivedPlan, isolated: bool) -> bool {
        let Some(pos) = self.edges.iter().position(|e| e.from == from) else { return false };
        if plan.accel.is_empty() || !plan.is_finite() {
            return false;
        }
        if self.cache[pos].as_ref().is_none_or(|(t, _, _)| *t < tick) {
            self.cache[pos] = Some((tick, plan, isolated));
        }
        true
    }

    /// The setpoint (u_F N, φᵈ, θᵈ, ψᵈ rad) over [t_k, t_{k+1}) for the measured state `x` (ζ, v, η,
    /// ω) and, if pinned, the leader sample (bᵢ, ξ₀(t_k) = (ζ₀, v₀)); advances the estimates to t_{k+1}.
    pub fn control(&mut self, k: u64, x: &[f64], pin: Option<(f64, &[f64])>) -> ControlOutput {
        let (position, velocity) = (first3(x, 0), first3(x, 3));
        let mut report = ObserveReport::default();
        let (neighbours, connected) = self.neighbour_plans(k, &mut report);
        let leader = pin.and_then(|(w, xi0)| self.leader_plan(w, xi0));
        report.isolated = leader.is_none() && !connected;
        let input =
            LmpcInput { position, velocity, estimate: self.estimate, mass: self.mass, neighbours: &neighbours, leader: leader.as_ref() };
        let states: Vec<NeighbourState> = neighbours.iter().map(|n| n.state).collect();
        let err = SlidingErrors::new(self.layer.gains.lambda, &position, &velocity, &states, leader.as_ref().map(|l| &l.pin));
        let out = if err.w <= 0.0 {
            self.own_plan()
        } else {
            match self.kind {
                ControllerKind::Lmpc => lmpc::solve(&self.layer, &self.settings, &input),
                ControllerKind::Fallback => lmpc::fallback(&self.layer, &self.settings, &input),
            }
        };
        let cmd = self.layer.command(&out.thrust_vector, 0.0);
        let u: [f64; 4] = std::array::from_fn(|c| {
            let v = [cmd.thrust, cmd.attitude[0], cmd.attitude[1], cmd.attitude[2]][c];
            v.max(self.u_min[c]).min(self.u_max[c])
        });
        if u.iter().all(|v| v.is_finite()) {
            self.held = u;
            // At the thrust bound to the solver's accuracy.
            let saturated = cmd.saturated || u[0] >= self.layer.thrust_set.1 * (1.0 - 1e-6);
            let applied = ThrustCommand { thrust: u[0], attitude: [u[1], u[2], u[3]], saturated };
            self.advance_estimates(&err, &applied);
            self.assumed = match self.assumed_inputs {
                AssumedInputs::Shifted => out.assumed.clone(),
                AssumedInputs::Held => vec![thrust_axis(&applied.attitude).map(|r| r * applied.thrust); self.settings.horizon],
            };
        } else {
            // Nothing non-finite leaves the agent: the held setpoint, and its thrust vector as the plan.
            self.non_finite_inputs += 1;
            let r = thrust_axis(&[self.held[1], self.held[2], self.held[3]]);
            self.assumed = vec![r.map(|r| r * self.held[0]); self.settings.horizon];
        }
        self.last_status = Some(out.status);
        self.last_sliding = err.s;
        self.last_report = report;
        let mpc = Some(MpcReport { status: out.status, iterations: out.iterations, cost: out.cost });
        ControlOutput { u: DVector::from_row_slice(&self.held), mpc, plan: None }
    }

    /// Each in-neighbour's plan at t_k, and whether a used one came from a non-isolated sender.
    fn neighbour_plans(&self, k: u64, report: &mut ObserveReport) -> (Vec<NeighbourPlan>, bool) {
        let (mut plans, mut connected) = (Vec::with_capacity(self.edges.len()), false);
        for (e, cached) in self.edges.iter().zip(&self.cache) {
            let Some((tick, plan, isolated)) = cached.as_ref().filter(|(t, _, _)| k.saturating_sub(*t) <= self.staleness_ticks) else {
                report.left_out.push(e.from);
                continue;
            };
            let age = k.saturating_sub(*tick);
            let p = if age == 0 { plan.clone() } else { plan.propagated(age, self.settings.delta) };
            if age > 0 {
                report.stale_used.push(e.from);
            }
            connected |= !isolated;
            let state = NeighbourState { weight: e.weight, position: p.position, velocity: p.velocity, offset: e.offset };
            plans.push(NeighbourPlan { state, accel: p.accel });
        }
        (plans, connected)
    }

    /// The leader over the horizon from the sample (bᵢ, ξ₀(t_k)), if pinned.
    fn leader_plan(&self, weight: f64, xi0: &[f64]) -> Option<LeaderPlan> {
        self.pinning.as_ref()?.plan(weight, xi0)
    }

    /// No reference at all: the agent's own assumed input (5.21), no solve.
    fn own_plan(&self) -> LmpcOutcome {
        let plan = self.assumed.clone();
        let thrust_vector = plan.first().copied().unwrap_or([0.0, 0.0, self.mass * self.layer.gravity]);
        LmpcOutcome { status: MpcStatus::Baseline, thrust_vector, cost: 0.0, iterations: 0, assumed: lmpc::shift_plan(&plan), plan }
    }

    /// (5.22) over one period; `[adaptation]` freezes ϑ̂_ζ, ϑ̂⁰_ζ (and ϑ̂ᵃ_ζ with `freeze_mismatch`).
    fn advance_estimates(&mut self, err: &SlidingErrors, applied: &ThrustCommand) {
        let rates = self.layer.estimate_rates(&self.estimate, err, applied);
        let mut next = self.layer.advance(&self.estimate, &rates, self.settings.delta);
        if !self.adaptation.enabled || (self.anti_windup && applied.saturated) {
            next.mult = self.estimate.mult;
            next.add = self.estimate.add;
        }
        let finite = next.mult.is_finite() && next.add.iter().chain(&next.mismatch).all(|v| v.is_finite());
        if finite {
            self.estimate = next;
        }
    }
}

#[cfg(test)]
#[path = "agent_tests.rs"]
mod tests;
