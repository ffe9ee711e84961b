//! World → agents (and coordinator): service `world/tick`, one sample per communication tick.
//!
//! User header [`TickHeader`] + slice payload `[Measurement]` with one entry per agent
//! (index = agent id − 1).

use iceoryx2::prelude::*;

use std::ops::Range;

use crate::{MAX_ONBOARD, MAX_U, MAX_X};

/// Header of world tick `tick`: simulated time, leader state and the world's own bookkeeping.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend, bincode::Encode, bincode::Decode)]
#[repr(C)]
#[type_name("swarm.TickHeader.v4")]
pub struct TickHeader {
    /// Communication tick k (K + 1 for the shutdown header).
    pub tick: u64,
    /// Simulated time t_k, s.
    pub t: f64,
    /// Wall time the world spent on tick k − 1 (publish → all commands → integration), ns.
    pub wall_ns_prev: u64,
    /// Samples the world has published so far (tick headers).
    pub world_sent: u64,
    /// Samples the world has received so far (commands).
    pub world_received: u64,
    /// Sequence number (one header per tick, from 0).
    pub seq: u64,
    /// Checksum over the header fields and every measurement's own checksum (`integrity`).
    pub checksum: u64,
    /// Ticks so far on which the world applied `[degraded].missing_input` to some agent
    /// (summed over agents).
    pub held_inputs: u64,
    /// `integrity::PROTOCOL_VERSION`.
    pub version: u32,
    /// Sender id: 0 = the world.
    pub sender: u32,
    /// 1 = the run is over, exit.
    pub shutdown: u32,
    /// Number of [`Measurement`] entries in the payload (M).
    pub n_agents: u32,
    /// Length of `xi0`.
    pub nx: u32,
    /// Leader state ξ₀(t_k), first `nx` entries.
    pub xi0: [f64; MAX_X],
}

/// Rotor thrusts F₁..F₄ the rotors delivered (after fault and clip), N: entries of
/// [`Measurement::onboard`].
pub const ONBOARD_ROTORS: Range<usize> = 0..4;
/// Total applied thrust F, N.
pub const ONBOARD_THRUST: usize = 4;
/// Applied torques (τ_φ, τ_θ, τ_ψ), N·m.
pub const ONBOARD_TORQUE: Range<usize> = 5..8;
/// The rate layer's multiplicative estimate ϑ̂_ω (5.29a), kg·m².
pub const ONBOARD_RATE_MULT: Range<usize> = 8..11;
/// The rate layer's additive estimate ϑ̂⁰_ω (5.29b), rad/s².
pub const ONBOARD_RATE_ADD: Range<usize> = 11..14;
/// Time any rotor has spent at its clip since t = 0, s (cumulative).
pub const ONBOARD_SAT_TIME: usize = 14;
/// The largest cut of any rotor since t = 0, |asked − delivered|, N.
pub const ONBOARD_SAT_PEAK: usize = 15;

// The entries follow one another and fit the array.
const _: () = assert!(
    ONBOARD_ROTORS.end == ONBOARD_THRUST
        && ONBOARD_THRUST + 1 == ONBOARD_TORQUE.start
        && ONBOARD_TORQUE.end == ONBOARD_RATE_MULT.start
        && ONBOARD_RATE_MULT.end == ONBOARD_RATE_ADD.start
        && ONBOARD_RATE_ADD.end == ONBOARD_SAT_TIME
        && ONBOARD_SAT_PEAK < MAX_ONBOARD
);

/// True state of one agent at t_k.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend, bincode::Encode, bincode::Decode)]
#[repr(C)]
#[type_name("swarm.Measurement.v5")]
pub struct Measurement {
    /// x_i(t_k), first nx entries.
    pub x: [f64; MAX_X],
    /// Input held over [t_{k−1}, t_k) (zero at k = 0).
    pub u_prev: [f64; MAX_U],
    /// The vehicle's onboard loop at its last inner sample before t_k (index constants
    /// `ONBOARD_*`): what the rotors delivered and the rate layer's estimates, for the record
    /// only (an agent never sees its true actuators). All zero for a vehicle without one.
    pub onboard: [f64; MAX_ONBOARD],
    /// Checksum of this entry (tick's seq, index, x, u_prev, onboard): an agent checks the
    /// header and its own entry only, O(1) instead of O(N) per tick (`integrity`).
    pub checksum: u64,
}

/// Header of a `world/verdict` sample: the world gave up on some agent (it missed the tick
/// deadline although nothing it waits for was missing). Payload `[u32]`, one entry per agent
/// (index = id − 1): the incarnation given up, 0 = none. Agents stop waiting for a given-up
/// neighbour's estimates; the coordinator treats its missing rows as absent.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend, bincode::Encode, bincode::Decode)]
#[repr(C)]
#[type_name("swarm.VerdictHeader.v1")]
pub struct VerdictHeader {
    /// The tick the world was waiting at.
    pub tick: u64,
    /// Sequence number (one per verdict, from 0).
    pub seq: u64,
    /// FNV-1a over the header fields and the payload (`integrity`).
    pub checksum: u64,
    /// `integrity::PROTOCOL_VERSION`.
    pub version: u32,
    /// Number of payload entries (M).
    pub n_agents: u32,
}

impl VerdictHeader {
    /// Adds a verdict's given-up incarnations to `given_up` (one entry per agent; 0 = none, and
    /// a verdict never takes one back).
    pub fn merge_into(payload: &[u32], given_up: &mut [u32]) {
        for (g, v) in given_up.iter_mut().zip(payload) {
            if *v != 0 {
                *g = *v;
            }
        }
    }
}
