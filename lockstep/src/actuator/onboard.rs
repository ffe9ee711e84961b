//! Chapter 5's onboard inner loop: the angle layer (5.25)–(5.26) and the adaptive rate layer
//! (5.27)–(5.29) of each 6-DOF vehicle, sampled every `chapter5.inner_period` h_in inside the
//! world step (docs/architecture.md, "An onboard inner loop faster than comm_dt"). The agent's
//! command (u_F, φᵈ, θᵈ, ψᵈ) is the setpoint, held over the tick (η̇ᵈ = 0, D5.14); at each inner
//! sample the loop reads the vehicle's true state, gives the wrench command (u_F, u_τ) that the
//! actuator stage (the rotors) delivers, and moves its estimates. It runs only in the world: it
//! is the only place with the true state at that rate.

use swarm_core::chapter5::{AngleLayer, RateEstimate, RateGains, RateLayer, RateProjection};
use swarm_core::model::PlantModel;
use swarm_core::rotor::{allocate, Mixer};
use swarm_core::scenario::ModelSpec;
use swarm_core::Scenario;
use swarm_msgs::{MAX_ONBOARD, ONBOARD_RATE_ADD, ONBOARD_RATE_MULT, ONBOARD_ROTORS, ONBOARD_THRUST, ONBOARD_TORQUE};

use super::RotorStageError;

/// One vehicle's inner layers, their estimates and their schedule within a tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OnboardLoop {
    /// The angle layer (5.26).
    pub angle: AngleLayer,
    /// The rate layer (5.28)–(5.29): gains, projection box, whether it adapts.
    pub rate: RateLayer,
    /// ϑ̂_ω, ϑ̂⁰_ω now.
    pub est: RateEstimate,
    /// h_in, s.
    pub period: f64,
    /// World steps per inner sample (h_in / world_dt).
    pub steps_per_sample: u64,
    /// Inner samples per tick (comm_dt / h_in).
    pub samples_per_tick: u64,
    /// The wrench the rotors delivered at the last sample (F, τ_φ, τ_θ, τ_ψ).
    pub applied: [f64; 4],
    /// The rotor thrusts delivered at the last sample, N.
    pub rotor_thrusts: [f64; 4],
    /// The nominal mixer and rotor bound of the torque allocation (None: (5.28) unsaturated).
    pub allocation: Option<(Mixer, f64)>,
}

impl OnboardLoop {
    /// One inner sample for the held setpoint (u_F, φᵈ, θᵈ, ψᵈ) at the true state `x`
    /// (ζ, v, η, ω): the wrench command (u_F, u_τ) of (5.26)–(5.28), and the estimates moved by
    /// (5.29) over h_in (projected; frozen without adaptation).
    pub fn sample(&mut self, setpoint: &[f64; 4], x: &[f64]) -> [f64; 4] {
        let part = |from: usize| [x[from], x[from + 1], x[from + 2]];
        let (eta, omega) = (part(6), part(9));
        let eta_d = [setpoint[1], setpoint[2], setpoint[3]];
        let omega_d = self.angle.desired_rates(&eta, &eta_d, &[0.0; 3]);
        let omega_d_dot = self.angle.desired_rates_derivative(&eta, &eta_d, &omega);
        let u_tau = self.rate.torque(&self.est, &omega, &omega_d, &omega_d_dot);
        let command = [setpoint[0], u_tau[0], u_tau[1], u_tau[2]];
        let allocated = self.allocation.map_or(command, |(mixer, top)| allocate(&mixer, top, &command));
        let e_omega: [f64; 3] = std::array::from_fn(|k| omega[k] - omega_d[k]);
        // Anti-windup [D]: (5.29) is derived for the unsaturated torque; over a sample whose
        // torque the allocation scaled, the rate error is the rotors' limit, not a fault.
        if allocated == command {
            self.est = self.rate.update(&self.est, &e_omega, &u_tau, self.period);
        }
        allocated
    }

    /// What the actuator stage delivered for the last sample's command.
    pub fn record(&mut self, applied: &[f64; 4], rotor_thrusts: Option<[f64; 4]>) {
        self.applied = *applied;
        self.rotor_thrusts = rotor_thrusts.unwrap_or([0.0; 4]);
    }

    /// The wire telemetry (`swarm_msgs::ONBOARD_*`).
    pub fn telemetry(&self) -> [f64; MAX_ONBOARD] {
        let mut out = [0.0; MAX_ONBOARD];
        out[ONBOARD_ROTORS].copy_from_slice(&self.rotor_thrusts);
        out[ONBOARD_THRUST] = self.applied[0];
        out[ONBOARD_TORQUE].copy_from_slice(&self.applied[1..]);
        out[ONBOARD_RATE_MULT].copy_from_slice(&self.est.mult);
        out[ONBOARD_RATE_ADD].copy_from_slice(&self.est.add);
        out
    }
}

/// The onboard loop of every vehicle that has one (`None`: the command is the applied input,
/// actuated once and held over the tick, as in Chapter 6).
#[derive(Debug, Clone, Default)]
pub struct OnboardLoops {
    vehicles: Vec<Option<OnboardLoop>>,
}

impl OnboardLoops {
    /// No vehicle has an onboard loop.
    pub fn none() -> OnboardLoops {
        OnboardLoops::default()
    }

    /// A validated scenario's loops: with `[chapter5]`, one per 6-DOF quadrotor, gains c_η, c_ω
    /// of its column, k_ω, k⁰_ω, the box of [`RateProjection::for_period`] (or, without
    /// `inner_projection`, only the lower bound that keeps (5.29a)'s divisor positive), and
    /// estimates that adapt iff `adaptation.enabled`, from ϑ̂_ω = diag J, ϑ̂⁰_ω = 0 (D5.27).
    pub fn from_scenario(s: &Scenario) -> Result<OnboardLoops, RotorStageError> {
        let Some(c5) = &s.chapter5 else { return Ok(OnboardLoops::none()) };
        let world_dt = s.timing.world_dt;
        let steps_per_sample = ((c5.inner_period / world_dt).round() as u64).max(1);
        let samples_per_tick = ((s.world_steps_per_tick() as f64 / steps_per_sample as f64).round() as u64).max(1);
        let period = steps_per_sample as f64 * world_dt;
        let one = |(vehicle, a): (usize, &swarm_core::scenario::AgentSpec)| -> Result<Option<OnboardLoop>, RotorStageError> {
            // The inertia the plant flies with (Table 5.1's by default): the nominal J of f_ω.
            let PlantModel::SixDof(model) = PlantModel::new(a.model) else { return Ok(None) };
            let bad = |field, value| RotorStageError::OnboardGain { vehicle, field, value };
            let inertia = model.inertia;
            let c_eta = *c5.c_eta.get(vehicle).ok_or(bad("chapter5.c_eta", f64::NAN))?;
            let c_omega = *c5.c_omega.get(vehicle).ok_or(bad("chapter5.c_omega", f64::NAN))?;
            let angle = AngleLayer::new(c_eta).map_err(|e| bad("chapter5.c_eta", e.0))?;
            let mut projection = RateProjection::for_period(inertia, c_omega, c_eta, period);
            if !c5.inner_projection {
                projection.mult_upper = [f64::INFINITY; 3];
                projection.add_bound = [f64::INFINITY; 3];
            }
            let gains = RateGains { c_omega, k_mult: c5.k_omega, k_add: c5.k_omega_add };
            let rate = RateLayer { inertia, gains, projection, adapt: s.adaptation.enabled };
            let est = RateEstimate::nominal(inertia);
            let (applied, rotor_thrusts) = ([0.0; 4], [0.0; 4]);
            let allocation = match a.model {
                ModelSpec::Quadrotor6Dof { arm, kappa, thrust_bound, .. } if c5.torque_allocation => {
                    Mixer::new(arm, kappa).ok().map(|m| (m, thrust_bound / 4.0))
                }
                _ => None,
            };
            Ok(Some(OnboardLoop { angle, rate, est, period, steps_per_sample, samples_per_tick, applied, rotor_thrusts, allocation }))
        };
        Ok(OnboardLoops { vehicles: s.agents.iter().enumerate().map(one).collect::<Result<_, _>>()? })
    }

    /// Vehicle `i`'s loop (0-based), if it has one.
    pub fn vehicle(&self, i: usize) -> Option<&OnboardLoop> {
        self.vehicles.get(i).and_then(Option::as_ref)
    }

    /// Vehicle `i`'s loop, mutable.
    pub fn vehicle_mut(&mut self, i: usize) -> Option<&mut OnboardLoop> {
        self.vehicles.get_mut(i).and_then(Option::as_mut)
    }

    /// Vehicle `i`'s wire telemetry: zeros without a loop.
    pub fn telemetry(&self, i: usize) -> [f64; MAX_ONBOARD] {
        self.vehicle(i).map_or([0.0; MAX_ONBOARD], OnboardLoop::telemetry)
    }
}

#[cfg(test)]
#[path = "onboard_tests.rs"]
mod tests;
