//! The agent's control law as the agent step drives it, and the payload it exchanges with its
//! neighbours. One file per law: Chapter 6's adaptive observer + LMPC ([`chapter6`],
//! `swarm_core::agent::AgentCore`, whose payload is the wire `Estimate`), Chapter 5's outer
//! translation layer ([`chapter5`], `swarm_core::chapter5::Chapter5Agent`, whose payload is the
//! wire `SharedPlan`, assembled with its sender's measurement at t_k), and the single-vehicle
//! laws of Chapter 3 ([`chapter3`], `AdaptiveEstimate`) and Chapter 4 ([`chapter4`],
//! `FlightEstimate`).
//!
//! The agent step owns what every law shares: the in-edges' link faults and integrity filter,
//! the leader sample over the pinning edge (brought forward with the leader model), the timing
//! of the solve, and the wire messages of the command and the assumed plan. The law owns what
//! it knows and computes.

/// The `NeighbourPayload` methods every `swarm_msgs` wire payload writes the same way: `tick` and
/// `seq` are its fields, `encode`/`decode` the codec chokepoint. Each law's file adds its
/// integrity filter (`check`) and anything else it overrides.
macro_rules! wire_payload_methods {
    ($payload:ty) => {
        fn tick(&self) -> u64 {
            self.tick
        }

        fn seq(&self) -> u64 {
            self.seq
        }

        fn encode(&self) -> Result<Vec<u8>, swarm_msgs::codec::CodecError> {
            swarm_msgs::codec::encode(self)
        }

        fn decode(bytes: &[u8]) -> Result<Self, swarm_msgs::codec::CodecError> {
            swarm_msgs::codec::decode::<$payload>(bytes)
        }
    };
}

pub mod chapter3;
pub mod chapter4;
pub mod chapter5;
pub mod chapter6;

use swarm_core::agent::{AgentError, ControlOutput, ObserveReport, PinSample};
use swarm_core::Scenario;
use swarm_msgs::codec::CodecError;
use swarm_msgs::{Measurement, Reject};

/// What a law sends its out-neighbours every tick, as the link layer handles it: queued,
/// corrupted through the codec chokepoint, and checked by the integrity filter.
pub trait NeighbourPayload: Clone + std::fmt::Debug {
    /// The tick t_tick at which the payload is valid.
    fn tick(&self) -> u64;

    /// Sequence number: the filter rejects a repeated or older one.
    fn seq(&self) -> u64;

    /// The integrity filter for a payload on the edge `from` → this agent, whose vehicle has
    /// `nx` states; `last_seq` is the last accepted sequence number on that edge.
    fn check(&self, from: usize, nx: usize, last_seq: Option<u64>) -> Result<(), Reject>;

    /// The payload as a codec frame (`swarm_msgs::codec`).
    fn encode(&self) -> Result<Vec<u8>, CodecError>;

    /// A payload read back from a codec frame.
    fn decode(bytes: &[u8]) -> Result<Self, CodecError>;

    /// Whether [`assembled`](NeighbourPayload::assembled) reads the sender's measurement (a
    /// transport then keeps every entry of the world tick, not just the agent's own).
    const ASSEMBLED: bool = false;

    /// The message as the receiver holds it at t_k, before the link layer: the sender's payload
    /// with what the sender measured at t_k (`sender`, its entry of world tick k) where the law's
    /// message carries it. Chapter 5's message Mⱼ\[k\] carries ζⱼ(t_k), vⱼ(t_k) (spec §2.5): the
    /// sender publishes its plan part at the end of tick k − 1 and its state part is the world's
    /// measurement of it at t_k, the same values it would send, so the exchange needs one round
    /// per period and the link faults act on the whole message. Default: the payload as sent.
    fn assembled(self, _sender: &Measurement) -> Self {
        self
    }
}

/// One follower's control law, tick by tick: [`receive`](ControlLaw::receive) what passed the
/// in-edges, [`control`](ControlLaw::control) at x_i(t_k), [`observe`](ControlLaw::observe) to
/// t_{k+1}, then [`payload`](ControlLaw::payload) for the out-neighbours.
pub trait ControlLaw: Sized {
    /// What the law sends its out-neighbours and reads from its in-neighbours.
    type Payload: NeighbourPayload;

    /// Agent `id` (from 1) of a validated scenario that selects this law.
    fn build(scenario: &Scenario, id: usize) -> Result<Self, AgentError>;

    /// The agent, from 1.
    fn id(&self) -> usize;

    /// (nx, nu): its vehicle's state and applied-input dimensions.
    fn dims(&self) -> (usize, usize);

    /// Whether the leader reaches this agent over a pinning edge (b_i > 0).
    fn is_pinned(&self) -> bool;

    /// Whether tick k is an MPC instant (the agent step times the control of those).
    fn is_mpc_instant(&self, k: u64) -> bool;

    /// A payload from in-neighbour `from` that passed the link layer; false when the law cannot
    /// use it (not an in-neighbour, wrong dimensions).
    fn receive(&mut self, from: usize, payload: &Self::Payload) -> bool;

    /// A restarted agent seeds its state from what its in-neighbours sent; whether it did.
    fn rejoin(&mut self) -> bool;

    /// The applied input over [t_k, t_{k+1}) for the measured state x_i(t_k), with the leader
    /// sample at t_k when one reaches this agent.
    fn control(&mut self, k: u64, x: &[f64], pin: Option<PinSample<'_>>) -> ControlOutput;

    /// Advances the law's own state to t_{k+1} with this tick's faulty in-edge weights (by
    /// sender) and the leader sample, if any; says which in-neighbours it used.
    fn observe(&mut self, weights: &[(usize, f64)], pin: Option<PinSample<'_>>) -> ObserveReport;

    /// The payload for the out-neighbours, valid at t_tick = `t`, sealed; `isolated`: no fresh
    /// leader data reached this agent at its last step.
    fn payload(&self, tick: u64, t: f64, isolated: bool) -> Self::Payload;
}

#[cfg(test)]
mod tests;
