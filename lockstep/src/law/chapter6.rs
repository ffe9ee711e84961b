//! Chapter 6's law: the adaptive distributed observer (6.6)–(6.13) and the LMPC (6.14) of
//! `swarm_core::agent::AgentCore`. Its neighbour payload is the observer state (ξ̂, Ŝ, Δ̂) as the
//! wire [`Estimate`].

use swarm_core::agent::{AgentCore, AgentError, ControlOutput, NeighbourSample, ObserveReport, PinSample};
use swarm_core::model::Dynamics;
use swarm_core::Scenario;
use swarm_msgs::{pack, Estimate, Reject, FLAG_ISOLATED, MAX_X};

use super::{ControlLaw, NeighbourPayload};

impl NeighbourPayload for Estimate {
    wire_payload_methods!(Estimate);

    fn check(&self, from: usize, nx: usize, last_seq: Option<u64>) -> Result<(), Reject> {
        Estimate::check(self, from, nx, last_seq)
    }
}

impl ControlLaw for AgentCore {
    type Payload = Estimate;

    fn build(scenario: &Scenario, id: usize) -> Result<Self, AgentError> {
        AgentCore::new(scenario, id)
    }

    fn id(&self) -> usize {
        self.id
    }

    fn dims(&self) -> (usize, usize) {
        (self.model.nx(), self.model.nu())
    }

    fn is_pinned(&self) -> bool {
        AgentCore::is_pinned(self)
    }

    fn is_mpc_instant(&self, k: u64) -> bool {
        AgentCore::is_mpc_instant(self, k)
    }

    fn receive(&mut self, from: usize, e: &Estimate) -> bool {
        let sample = NeighbourSample { from, weight: 0.0, xi: e.xi(), s: e.s(), delta: e.delta() };
        self.offer(from, e.tick, &sample, e.is_isolated())
    }

    fn rejoin(&mut self) -> bool {
        self.seed_from_neighbours()
    }

    fn control(&mut self, k: u64, x: &[f64], _pin: Option<PinSample<'_>>) -> ControlOutput {
        AgentCore::control(self, k, x)
    }

    fn observe(&mut self, weights: &[(usize, f64)], pin: Option<PinSample<'_>>) -> ObserveReport {
        self.observe_cached(weights, pin)
    }

    fn payload(&self, tick: u64, t: f64, isolated: bool) -> Estimate {
        let mut estimate = estimate_unsealed(self, tick, t);
        if isolated {
            estimate.flags |= FLAG_ISOLATED;
        }
        estimate.sealed()
    }
}

/// The current observer state as a wire estimate valid at t_tick, before its checksum.
fn estimate_unsealed(core: &AgentCore, tick: u64, t: f64) -> Estimate {
    let st = core.estimate();
    let nx = st.xi.len().min(MAX_X);
    let mut s = [0.0; MAX_X * MAX_X];
    for r in 0..nx {
        for c in 0..nx {
            s[r * nx + c] = st.s[(r, c)];
        }
    }
    Estimate {
        tick,
        seq: tick,
        t,
        c_s: st.c_s,
        c_delta: st.c_delta,
        agent: core.id as u32,
        nx: nx as u32,
        xi: pack(st.xi.as_slice()),
        s,
        delta: pack(st.delta.as_slice()),
        ..Estimate::default()
    }
}
