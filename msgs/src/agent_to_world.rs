//! Agent → world (and coordinator): service `agent/{i}/command`, one sample per tick.

use iceoryx2::prelude::*;

use crate::MAX_U;

/// Input of agent `agent` applied over [t_tick, t_{tick+1}) and the statistics of its tick.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend, bincode::Encode, bincode::Decode)]
#[repr(C)]
#[type_name("swarm.Command.v3")]
pub struct Command {
    /// Tick k the input belongs to.
    pub tick: u64,
    /// Predicted cost of the MPC plan (0 when no MPC ran).
    pub cost: f64,
    /// Wall time of `control` at an MPC instant, ns.
    pub solve_ns: u64,
    /// Samples this agent has published so far (cumulative, this command included).
    pub msgs_sent: u64,
    /// Samples this agent has received so far (cumulative).
    pub msgs_received: u64,
    /// Sequence number: the tick (one command per tick per sender).
    pub seq: u64,
    /// FNV-1a over every other field (`integrity`).
    pub checksum: u64,
    /// Applied input, first nu entries.
    pub u: [f64; MAX_U],
    /// Sender, from 1.
    pub agent: u32,
    /// Input dimension nu (at most [`MAX_U`]).
    pub nu: u32,
    /// 1 when tick is an MPC instant.
    pub mpc_ran: u32,
    /// Solver iterations at an MPC instant.
    pub iterations: u32,
    /// `integrity::PROTOCOL_VERSION`.
    pub version: u32,
    /// `MpcStatus` code (meaningful when `mpc_ran == 1`).
    pub status: u8,
    /// Explicit padding, so the layout has no hidden bytes.
    pub _pad: [u8; 3],
}
