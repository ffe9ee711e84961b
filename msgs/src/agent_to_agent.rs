//! Agent → out-neighbours (and coordinator): services `agent/{i}/estimate` and `agent/{i}/plan`.

use iceoryx2::prelude::*;

use crate::{MAX_H, MAX_U, MAX_X};

/// Observer state of agent `agent` valid at t_tick.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend, bincode::Encode, bincode::Decode)]
#[repr(C)]
#[type_name("swarm.Estimate.v3")]
pub struct Estimate {
    /// The estimate is valid at t_tick.
    pub tick: u64,
    /// t_tick, s.
    pub t: f64,
    /// Adaptive gain c_S of the sender's observer.
    pub c_s: f64,
    /// Adaptive gain c_Δ of the sender's observer.
    pub c_delta: f64,
    /// Sequence number: the tick (one estimate per tick per sender, so a restarted sender
    /// continues the sequence instead of restarting it).
    pub seq: u64,
    /// FNV-1a over every other field (`integrity`).
    pub checksum: u64,
    /// `integrity::PROTOCOL_VERSION`.
    pub version: u32,
    /// Sender, from 1.
    pub agent: u32,
    /// State dimension nx (at most [`MAX_X`]).
    pub nx: u32,
    /// Bit 0 ([`FLAG_ISOLATED`]): the sender had no fresh path to the leader at its last step.
    pub flags: u32,
    /// ξ̂_i, first nx entries.
    pub xi: [f64; MAX_X],
    /// Ŝ_i row-major nx × nx, first nx·nx entries.
    pub s: [f64; MAX_X * MAX_X],
    /// Δ̂_i, first nx entries.
    pub delta: [f64; MAX_X],
}

impl Default for Estimate {
    fn default() -> Self {
        Estimate {
            tick: 0,
            t: 0.0,
            c_s: 0.0,
            c_delta: 0.0,
            seq: 0,
            checksum: 0,
            version: 0,
            agent: 0,
            nx: 0,
            flags: 0,
            xi: [0.0; MAX_X],
            s: [0.0; MAX_X * MAX_X],
            delta: [0.0; MAX_X],
        }
    }
}

/// [`Estimate::flags`] bit: the sender is isolated from the leader.
pub const FLAG_ISOLATED: u32 = 1;

impl Estimate {
    /// Whether [`FLAG_ISOLATED`] is set.
    pub fn is_isolated(&self) -> bool {
        self.flags & FLAG_ISOLATED != 0
    }

    /// ξ̂_i, the first nx entries.
    pub fn xi(&self) -> &[f64] {
        &self.xi[..self.nx as usize]
    }

    /// Ŝ_i row-major, the first nx·nx entries.
    pub fn s(&self) -> &[f64] {
        let nx = self.nx as usize;
        &self.s[..nx * nx]
    }

    /// Δ̂_i, the first nx entries.
    pub fn delta(&self) -> &[f64] {
        &self.delta[..self.nx as usize]
    }
}

/// Assumed trajectory of agent `agent` after an MPC instant, valid from t_tick.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend, bincode::Encode, bincode::Decode)]
#[repr(C)]
#[type_name("swarm.AssumedPlan.v1")]
pub struct AssumedPlan {
    /// First tick of the plan (t0_tick).
    pub tick: u64,
    /// Sender, from 1.
    pub agent: u32,
    /// Number of inputs N; `x` holds N + 1 states.
    pub horizon: u32,
    /// State dimension nx.
    pub nx: u32,
    /// Input dimension nu.
    pub nu: u32,
    /// Predicted states, first horizon + 1 rows, first nx entries of each.
    pub x: [[f64; MAX_X]; MAX_H],
    /// Applied inputs, first horizon rows, first nu entries of each.
    pub u: [[f64; MAX_U]; MAX_H],
}

/// Chapter 5's message Mⱼ\[k\] (spec §2.5), in its smaller equivalent form: the sender's state
/// ζⱼ(t_k), vⱼ(t_k) and the N_p constant accelerations aⱼᵃ\[n\] = −g e₃ + u_ζjᵃ\[n\]/ϑ̂_ζj + ϑ̂⁰_ζj of
/// its assumed inputs (5.21), from which the receiver rebuilds ζⱼᵃ, vⱼᵃ exactly (5.19c). The
/// sender publishes it with `position`/`velocity` zero; the receiver fills them from the
/// sender's measurement at t_k before the link layer. The estimates ride along as telemetry for
/// the record only: the receiver's law does not read them.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend, bincode::Encode, bincode::Decode)]
#[repr(C)]
#[type_name("swarm.SharedPlan.v1")]
pub struct SharedPlan {
    /// The message is valid at t_tick.
    pub tick: u64,
    /// t_tick, s.
    pub t: f64,
    /// Sequence number: the tick (one message per period per sender).
    pub seq: u64,
    /// FNV-1a over every other field (`integrity`).
    pub checksum: u64,
    /// ϑ̂_ζj(t_k), kg (telemetry).
    pub mult: f64,
    /// `integrity::PROTOCOL_VERSION`.
    pub version: u32,
    /// Sender, from 1.
    pub agent: u32,
    /// N_p, the number of accelerations (1..=[`MAX_H`]).
    pub horizon: u32,
    /// Bit 0 ([`FLAG_ISOLATED`]): the sender had no fresh path to the leader at its last step.
    pub flags: u32,
    /// ζⱼ(t_k), m.
    pub position: [f64; 3],
    /// vⱼ(t_k), m/s.
    pub velocity: [f64; 3],
    /// aⱼᵃ\[n\] row-major (n, axis), first 3·horizon entries, m/s².
    pub accel: [f64; 3 * MAX_H],
    /// ϑ̂⁰_ζj(t_k), m/s² (telemetry).
    pub add: [f64; 3],
    /// ϑ̂ᵃ_ζj(t_k), m/s² (telemetry).
    pub mismatch: [f64; 3],
}

impl Default for SharedPlan {
    fn default() -> Self {
        SharedPlan {
            tick: 0,
            t: 0.0,
            seq: 0,
            checksum: 0,
            mult: 0.0,
            version: 0,
            agent: 0,
            horizon: 0,
            flags: 0,
            position: [0.0; 3],
            velocity: [0.0; 3],
            accel: [0.0; 3 * MAX_H],
            add: [0.0; 3],
            mismatch: [0.0; 3],
        }
    }
}

impl SharedPlan {
    /// Whether [`FLAG_ISOLATED`] is set.
    pub fn is_isolated(&self) -> bool {
        self.flags & FLAG_ISOLATED != 0
    }

    /// aⱼᵃ\[n\], n = 0..horizon (at most [`MAX_H`]).
    pub fn accels(&self) -> Vec<[f64; 3]> {
        let h = (self.horizon as usize).min(MAX_H);
        (0..h).map(|n| [self.accel[3 * n], self.accel[3 * n + 1], self.accel[3 * n + 2]]).collect()
    }

    /// Stores `accels` row-major (at most [`MAX_H`] of them) and sets `horizon`.
    pub fn set_accels(&mut self, accels: &[[f64; 3]]) {
        let h = accels.len().min(MAX_H);
        self.accel = [0.0; 3 * MAX_H];
        for (n, a) in accels.iter().take(h).enumerate() {
            self.accel[3 * n..3 * n + 3].copy_from_slice(a);
        }
        self.horizon = h as u32;
    }
}

/// Chapter 3's payload (spec §4): one vehicle pinned to its reference has no out-neighbours, so
/// no law reads this; it is what the agent publishes every tick for the record — its estimates
/// Θ̂ = diag(ϑ̂ᵢ) and ϑ̂⁰ valid at t_tick (the rows put them next to the true fault) — and it
/// goes through the same link layer and integrity filter as every payload.
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend, bincode::Encode, bincode::Decode)]
#[repr(C)]
#[type_name("swarm.AdaptiveEstimate.v1")]
pub struct AdaptiveEstimate {
    /// The estimates are valid at t_tick.
    pub tick: u64,
    /// t_tick, s.
    pub t: f64,
    /// Sequence number: the tick.
    pub seq: u64,
    /// FNV-1a over every other field (`integrity`).
    pub checksum: u64,
    /// `integrity::PROTOCOL_VERSION`.
    pub version: u32,
    /// Sender, from 1.
    pub agent: u32,
    /// Input channels n (1..=3).
    pub n: u32,
    /// Bit 0 ([`FLAG_ISOLATED`]): no leader sample (no reference) reached the sender.
    pub flags: u32,
    /// ϑ̂ᵢ, first n entries.
    pub theta: [f64; 3],
    /// ϑ̂⁰ᵢ, first n entries.
    pub offset: [f64; 3],
}

/// Chapter 4's message (spec §3): the one vehicle's adaptive estimates at t_tick, the outer
/// ϑ̂_ζ, ϑ̂⁰_ζ (4.13) and the inner Θ̂_η, ϑ̂⁰_η (4.23). Chapter 4 flies one agent with no
/// neighbour, so no law reads it: it is the record's telemetry of the estimates, which live in
/// the agent (the inner law runs there, not on board as in Chapter 5). A type of its own because
/// neither existing message has room for the inner estimates, and a plan or observer state
/// would be meaningless fields on the wire.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend, bincode::Encode, bincode::Decode)]
#[repr(C)]
#[type_name("swarm.FlightEstimate.v1")]
pub struct FlightEstimate {
    /// The estimates are valid at t_tick.
    pub tick: u64,
    /// t_tick, s.
    pub t: f64,
    /// Sequence number: the tick.
    pub seq: u64,
    /// FNV-1a over every other field (`integrity`).
    pub checksum: u64,
    /// `integrity::PROTOCOL_VERSION`.
    pub version: u32,
    /// Sender, from 1.
    pub agent: u32,
    /// Bit 0 ([`FLAG_ISOLATED`]): no fresh leader data at the sender's last step.
    pub flags: u32,
    /// Explicit padding, so the layout has no hidden bytes.
    pub _pad: u32,
    /// ϑ̂_ζ, kg.
    pub outer_mult: f64,
    /// ϑ̂⁰_ζ, m/s².
    pub outer_add: [f64; 3],
    /// Θ̂_η's diagonal, kg·m².
    pub inner_mult: [f64; 3],
    /// ϑ̂⁰_η, rad/s².
    pub inner_add: [f64; 3],
}
