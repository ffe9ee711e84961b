//! Coordinator → agents and world: service `links/weights`, the faulty weight of every edge for
//! one tick and the roster of that tick.
//!
//! User header [`LinkHeader`] + slice payload `[f64]`: `n_edges` weights in `Graph::edges()`
//! order, then `n_agents` roster entries: agent i's incarnation (1 = the first process, 2 = after
//! one restart, ...) or 0 when the agent is absent at this tick (crashed, or not yet rejoined).
//! The world waits only for agents present in the roster; a rejoined agent serves from the first
//! tick its incarnation appears.

use iceoryx2::prelude::*;

/// Header of the weight vector of tick `tick`.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("swarm.LinkHeader.v3")]
pub struct LinkHeader {
    /// Tick k the weights hold for.
    pub tick: u64,
    /// Sequence number (one vector per tick, from 0).
    pub seq: u64,
    /// FNV-1a over the header and the payload (`integrity`).
    pub checksum: u64,
    /// t_tick, s.
    pub t: f64,
    /// `integrity::PROTOCOL_VERSION`.
    pub version: u32,
    /// Sender id: 0 = the coordinator.
    pub sender: u32,
    /// Number of edge weights at the start of the payload.
    pub n_edges: u32,
    /// Number of roster entries after the weights (M).
    pub n_agents: u32,
}

impl LinkHeader {
    /// The weights of a payload.
    pub fn weights<'a>(&self, payload: &'a [f64]) -> &'a [f64] {
        &payload[..(self.n_edges as usize).min(payload.len())]
    }

    /// The incarnation of agent `id` (from 1) in a payload; 0 = absent.
    pub fn incarnation(&self, payload: &[f64], id: usize) -> u32 {
        payload.get(self.n_edges as usize + id - 1).map_or(0, |v| *v as u32)
    }
}
