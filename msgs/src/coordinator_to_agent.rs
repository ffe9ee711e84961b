//! Coordinator → agents and world, one sample of each per tick:
//!
//! * `links/weights`: user header [`LinkHeader`] + slice payload `[f64]`, the faulty weight of
//!   every edge in `Graph::edges()` order (agents);
//! * `links/roster`: user header [`RosterHeader`] + slice payload `[u32]`, agent i's incarnation
//!   (1 = the first process, 2 = after one restart, ...) or 0 when the agent is absent at this
//!   tick (crashed, or not yet rejoined) (agents and world). The world waits only for agents
//!   present in the roster; a rejoined agent serves from the first tick its incarnation appears.

use iceoryx2::prelude::*;

/// Header of the weight vector of tick `tick`.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend, bincode::Encode, bincode::Decode)]
#[repr(C)]
#[type_name("swarm.LinkHeader.v4")]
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
    /// Number of edge weights in the payload.
    pub n_edges: u32,
    /// Number of agents M of the graph (a vector of another graph is refused).
    pub n_agents: u32,
}

/// Header of the roster of tick `tick`: payload `[u32]`, one incarnation per agent (index =
/// id − 1), 0 = absent.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend, bincode::Encode, bincode::Decode)]
#[repr(C)]
#[type_name("swarm.RosterHeader.v1")]
pub struct RosterHeader {
    /// Tick k the roster holds for.
    pub tick: u64,
    /// Sequence number (one roster per tick, from 0).
    pub seq: u64,
    /// FNV-1a over the header fields and the payload (`integrity`).
    pub checksum: u64,
    /// `integrity::PROTOCOL_VERSION`.
    pub version: u32,
    /// Number of payload entries (M).
    pub n_agents: u32,
}

impl RosterHeader {
    /// The incarnation of agent `id` (from 1) in a payload; 0 = absent.
    pub fn incarnation(payload: &[u32], id: usize) -> u32 {
        id.checked_sub(1).and_then(|i| payload.get(i)).copied().unwrap_or(0)
    }
}
