//! Agent → world (and coordinator): service `agent/{i}/command`, one sample per tick.

use iceoryx2::prelude::*;

use crate::MAX_U;

/// Input of agent `agent` applied over [t_tick, t_{tick+1}). It carries the input alone: the
/// statistics of the tick go to the coordinator in the agent's health report
/// ([`crate::TickStats`]), so this channel carries one thing.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend, bincode::Encode, bincode::Decode)]
#[repr(C)]
#[type_name("swarm.Command.v4")]
pub struct Command {
    /// Tick k the input belongs to.
    pub tick: u64,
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
    /// `integrity::PROTOCOL_VERSION`.
    pub version: u32,
    /// Explicit padding, so the layout has no hidden bytes.
    pub _pad: u32,
}
