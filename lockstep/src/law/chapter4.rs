//! Chapter 4's law: `swarm_core::chapter4::Chapter4Agent`, the outer LMPC (4.14) every Nδ and the
//! inner adaptive rotation law (4.22)–(4.23) every δ, both in the agent; its command is the
//! wrench (u_F, u_τ) that the world flies through the rotor mixer and the rotor faults. With one
//! vehicle there is no neighbour: the payload is the wire [`FlightEstimate`], the estimates as
//! the record's telemetry (no law reads it).

use swarm_core::agent::{AgentError, ControlOutput, ObserveReport, PinSample};
use swarm_core::chapter4::Chapter4Agent;
use swarm_core::Scenario;
use swarm_msgs::{FlightEstimate, Reject, FLAG_ISOLATED};

use super::{ControlLaw, NeighbourPayload};

impl NeighbourPayload for FlightEstimate {
    wire_payload_methods!(FlightEstimate);

    fn check(&self, from: usize, _nx: usize, last_seq: Option<u64>) -> Result<(), Reject> {
        FlightEstimate::check(self, from, last_seq)
    }
}

impl ControlLaw for Chapter4Agent {
    type Payload = FlightEstimate;

    fn build(scenario: &Scenario, id: usize) -> Result<Self, AgentError> {
        Chapter4Agent::new(scenario, id)
    }

    fn id(&self) -> usize {
        self.id
    }

    /// x = (ζ, v, η, ω); the command the wrench (u_F, τ_φ, τ_θ, τ_ψ).
    fn dims(&self) -> (usize, usize) {
        (12, 4)
    }

    fn is_pinned(&self) -> bool {
        Chapter4Agent::is_pinned(self)
    }

    /// The outer LMPC runs every N ticks.
    fn is_mpc_instant(&self, k: u64) -> bool {
        self.is_outer_instant(k)
    }

    /// Chapter 4 has no in-neighbour.
    fn receive(&mut self, _from: usize, _p: &FlightEstimate) -> bool {
        false
    }

    /// Nothing to seed: a restarted agent starts from the nominal estimates.
    fn rejoin(&mut self) -> bool {
        false
    }

    fn control(&mut self, k: u64, x: &[f64], pin: Option<PinSample<'_>>) -> ControlOutput {
        Chapter4Agent::control(self, k, x, pin.map(|p| (p.weight, p.xi0)))
    }

    /// The estimates were advanced in `control`; a vehicle without its reference is isolated.
    fn observe(&mut self, _weights: &[(usize, f64)], pin: Option<PinSample<'_>>) -> ObserveReport {
        ObserveReport { isolated: pin.is_none(), ..ObserveReport::default() }
    }

    fn payload(&self, tick: u64, t: f64, isolated: bool) -> FlightEstimate {
        let (o, i) = (self.outer_estimate(), self.inner_estimate());
        let p = FlightEstimate {
            tick,
            seq: tick,
            t,
            agent: self.id as u32,
            flags: if isolated { FLAG_ISOLATED } else { 0 },
            outer_mult: o.mult,
            outer_add: o.add,
            inner_mult: i.mult,
            inner_add: i.add,
            ..FlightEstimate::default()
        };
        p.sealed()
    }
}

impl crate::rows::PayloadRow for FlightEstimate {
    /// Chapter 4 has no observer.
    fn observer_errors(
        &self,
        _xi0: &nalgebra::DVector<f64>,
        _s0: &nalgebra::DMatrix<f64>,
        _displacement: &nalgebra::DVector<f64>,
    ) -> Option<[f64; 3]> {
        None
    }

    /// (ϑ̂_ζ, ϑ̂⁰_ζ) at t_k; Chapter 4 has no mismatch estimate (ϑ̂ᵃ_ζ ≡ 0).
    fn outer_estimates(&self) -> Option<[f64; 7]> {
        let a = self.outer_add;
        Some([self.outer_mult, a[0], a[1], a[2], 0.0, 0.0, 0.0])
    }

    /// (Θ̂_η, ϑ̂⁰_η) at t_k: the agent's inner estimates, in the columns of the onboard ones.
    fn inner_estimates(&self) -> Option<[f64; 6]> {
        let (m, a) = (self.inner_mult, self.inner_add);
        Some([m[0], m[1], m[2], a[0], a[1], a[2]])
    }
}

#[cfg(test)]
#[path = "chapter4_tests.rs"]
mod tests;
