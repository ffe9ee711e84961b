//! Chapter 3's law: `swarm_core::chapter3::Chapter3Agent`, one vehicle pinned to its reference,
//! the LMPC (3.17) with the feasible law (3.18) as fallback and the adaptive laws (3.12). With one
//! agent there are no neighbours; the payload is the small wire [`AdaptiveEstimate`] (its
//! estimates Θ̂, ϑ̂⁰ at t_k), which nothing but the record reads: the rows, which see an agent
//! only through its payload and its command, put the estimates next to the true fault.

use swarm_core::agent::{AgentError, ControlOutput, ObserveReport, PinSample};
use swarm_core::chapter3::Chapter3Agent;
use swarm_core::model::Dynamics;
use swarm_core::Scenario;
use swarm_msgs::{AdaptiveEstimate, Reject, FLAG_ISOLATED};

use super::{ControlLaw, NeighbourPayload};

impl NeighbourPayload for AdaptiveEstimate {
    wire_payload_methods!(AdaptiveEstimate);

    fn check(&self, from: usize, _nx: usize, last_seq: Option<u64>) -> Result<(), Reject> {
        AdaptiveEstimate::check(self, from, last_seq)
    }
}

impl ControlLaw for Chapter3Agent {
    type Payload = AdaptiveEstimate;

    fn build(scenario: &Scenario, id: usize) -> Result<Self, AgentError> {
        Chapter3Agent::new(scenario, id)
    }

    fn id(&self) -> usize {
        self.id
    }

    /// x of (3.3); the command u_c, one per channel.
    fn dims(&self) -> (usize, usize) {
        (self.model.nx(), self.model.n())
    }

    fn is_pinned(&self) -> bool {
        Chapter3Agent::is_pinned(self)
    }

    fn is_mpc_instant(&self, k: u64) -> bool {
        Chapter3Agent::is_mpc_instant(self, k)
    }

    /// One vehicle: nobody sends it anything.
    fn receive(&mut self, _from: usize, _payload: &AdaptiveEstimate) -> bool {
        false
    }

    /// Nothing to seed from: a restarted vehicle starts from its initial estimates.
    fn rejoin(&mut self) -> bool {
        false
    }

    fn control(&mut self, k: u64, x: &[f64], pin: Option<PinSample<'_>>) -> ControlOutput {
        Chapter3Agent::control(self, k, x, pin)
    }

    /// The estimates were advanced over the tick in `control`.
    fn observe(&mut self, _weights: &[(usize, f64)], _pin: Option<PinSample<'_>>) -> ObserveReport {
        self.last_report().clone()
    }

    fn payload(&self, tick: u64, t: f64, isolated: bool) -> AdaptiveEstimate {
        let n = self.est.theta.len().min(3);
        let mut p = AdaptiveEstimate { tick, seq: tick, t, agent: self.id as u32, n: n as u32, ..AdaptiveEstimate::default() };
        p.theta[..n].copy_from_slice(&self.est.theta.as_slice()[..n]);
        p.offset[..n].copy_from_slice(&self.est.offset.as_slice()[..n]);
        if isolated {
            p.flags |= FLAG_ISOLATED;
        }
        p.sealed()
    }
}

impl crate::rows::PayloadRow for AdaptiveEstimate {
    /// Chapter 3 has no observer.
    fn observer_errors(
        &self,
        _xi0: &nalgebra::DVector<f64>,
        _s0: &nalgebra::DMatrix<f64>,
        _displacement: &nalgebra::DVector<f64>,
    ) -> Option<[f64; 3]> {
        None
    }

    /// (ϑ̂ᵢ, ϑ̂⁰ᵢ) for the first n channels.
    fn adaptive_estimates(&self) -> Option<(Vec<f64>, Vec<f64>)> {
        let n = (self.n as usize).min(3);
        Some((self.theta[..n].to_vec(), self.offset[..n].to_vec()))
    }
}
