//! Chapter 5's law: the outer translation layer of `swarm_core::chapter5::Chapter5Agent`, the
//! LMPC (5.19) over the in-neighbours' assumed trajectories (5.21) with the feasible law (5.14)
//! as fallback and the sampled adaptive laws (5.22). Its neighbour payload is the wire
//! [`SharedPlan`], Chapter 5's message Mⱼ\[k\] (spec §2.5); its command the setpoint
//! (u_F, φᵈ, θᵈ, ψᵈ) of the onboard inner layers.

use swarm_core::agent::{AgentError, ControlOutput, ObserveReport, PinSample};
use swarm_core::chapter5::{Chapter5Agent, ReceivedPlan};
use swarm_core::Scenario;
use swarm_msgs::{Measurement, Reject, SharedPlan, FLAG_ISOLATED};

use super::{ControlLaw, NeighbourPayload};

impl NeighbourPayload for SharedPlan {
    wire_payload_methods!(SharedPlan);

    /// The receiver fills in the sender's state at t_k (`assembled`).
    const ASSEMBLED: bool = true;

    /// `nx` is the receiver's vehicle's; the message's state part is (ζ, v) whatever it is.
    fn check(&self, from: usize, _nx: usize, last_seq: Option<u64>) -> Result<(), Reject> {
        SharedPlan::check(self, from, last_seq)
    }

    /// ζⱼ(t_k), vⱼ(t_k) from the sender's measurement (x = (ζ, v, η, ω)), re-sealed so the link
    /// layer's corruption of any part of the message is caught.
    fn assembled(mut self, sender: &Measurement) -> Self {
        self.position.copy_from_slice(&sender.x[0..3]);
        self.velocity.copy_from_slice(&sender.x[3..6]);
        self.sealed()
    }
}

impl ControlLaw for Chapter5Agent {
    type Payload = SharedPlan;

    fn build(scenario: &Scenario, id: usize) -> Result<Self, AgentError> {
        Chapter5Agent::new(scenario, id)
    }

    fn id(&self) -> usize {
        self.id
    }

    /// x = (ζ, v, η, ω); the command (u_F, φᵈ, θᵈ, ψᵈ).
    fn dims(&self) -> (usize, usize) {
        (12, 4)
    }

    fn is_pinned(&self) -> bool {
        Chapter5Agent::is_pinned(self)
    }

    /// One round per period: every tick is an instant (comm_dt = mpc_dt).
    fn is_mpc_instant(&self, _k: u64) -> bool {
        true
    }

    fn receive(&mut self, from: usize, p: &SharedPlan) -> bool {
        let plan = ReceivedPlan { position: p.position, velocity: p.velocity, accel: p.accels() };
        self.offer(from, p.tick, plan, p.is_isolated())
    }

    /// Nothing to seed: a restarted agent's estimates start nominal and its first message is
    /// Remark 5.2's hover, which is what it would assume at k = 0.
    fn rejoin(&mut self) -> bool {
        false
    }

    fn control(&mut self, k: u64, x: &[f64], pin: Option<PinSample<'_>>) -> ControlOutput {
        Chapter5Agent::control(self, k, x, pin.map(|p| (p.weight, p.xi0)))
    }

    /// The outer estimates were advanced in `control`; this reports what that instant used.
    fn observe(&mut self, _weights: &[(usize, f64)], _pin: Option<PinSample<'_>>) -> ObserveReport {
        self.last_report().clone()
    }

    fn payload(&self, tick: u64, t: f64, isolated: bool) -> SharedPlan {
        let est = self.estimate();
        let mut p = SharedPlan {
            tick,
            seq: tick,
            t,
            agent: self.id as u32,
            mult: est.mult,
            add: est.add,
            mismatch: est.mismatch,
            ..SharedPlan::default()
        };
        p.set_accels(&self.payload_accels());
        if isolated {
            p.flags |= FLAG_ISOLATED;
        }
        p.sealed()
    }
}

#[cfg(test)]
#[path = "chapter5_tests.rs"]
mod tests;

impl crate::rows::PayloadRow for SharedPlan {
    /// Chapter 5 has no observer.
    fn observer_errors(
        &self,
        _xi0: &nalgebra::DVector<f64>,
        _s0: &nalgebra::DMatrix<f64>,
        _displacement: &nalgebra::DVector<f64>,
    ) -> Option<[f64; 3]> {
        None
    }

    /// The sender's (ϑ̂_ζ, ϑ̂⁰_ζ, ϑ̂ᵃ_ζ) at t_k, the message's telemetry.
    fn outer_estimates(&self) -> Option<[f64; 7]> {
        let (a, m) = (self.add, self.mismatch);
        Some([self.mult, a[0], a[1], a[2], m[0], m[1], m[2]])
    }
}
