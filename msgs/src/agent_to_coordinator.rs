//! Agent → coordinator: service `agent/{i}/health`, the agent's report after each tick: the
//! statistics of its tick ([`TickStats`]) and the receiving side's per-in-edge counters (the
//! metrics of issue 3).
//!
//! User header [`HealthHeader`] + slice payload `[EdgeHealth]`, one entry per in-edge of the
//! agent (the pinning edge 0 → i included). Counters are cumulative over the agent process's life.

use iceoryx2::prelude::*;

use crate::integrity::{Fnv64, PROTOCOL_VERSION};

/// Header of one agent's health report after tick `tick`.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend, bincode::Encode, bincode::Decode)]
#[repr(C)]
#[type_name("swarm.HealthHeader.v5")]
pub struct HealthHeader {
    /// The tick after which the counters were taken.
    pub tick: u64,
    /// Sequence number: the tick.
    pub seq: u64,
    /// FNV-1a over the header and the payload.
    pub checksum: u64,
    /// Ticks this agent had no fresh path to the leader.
    pub isolated_ticks: u64,
    /// `integrity::PROTOCOL_VERSION`.
    pub version: u32,
    /// Sender, from 1.
    pub agent: u32,
    /// Number of [`EdgeHealth`] entries in the payload.
    pub n_edges: u32,
    /// 1 when the agent is isolated at this tick.
    pub isolated: u32,
    /// The statistics of the tick.
    pub stats: TickStats,
}

/// What one agent's tick cost: its MPC solve and its message counters (telemetry, never an
/// input of another process).
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend, bincode::Encode, bincode::Decode)]
#[repr(C)]
#[type_name("swarm.TickStats.v2")]
pub struct TickStats {
    /// Predicted cost of the MPC plan (0 when no MPC ran).
    pub cost: f64,
    /// Wall time of `control` at an MPC instant, ns.
    pub solve_ns: u64,
    /// Its thread CPU time, ns: the wall time less what the process spent preempted or waiting.
    pub solve_cpu_ns: u64,
    /// Samples this agent has published so far (cumulative, this report included).
    pub msgs_sent: u64,
    /// Samples this agent has received so far (cumulative).
    pub msgs_received: u64,
    /// 1 when the tick is an MPC instant.
    pub mpc_ran: u32,
    /// Solver iterations at an MPC instant.
    pub iterations: u32,
    /// `MpcStatus` code (meaningful when `mpc_ran == 1`).
    pub status: u8,
    /// Explicit padding, so the layout has no hidden bytes.
    pub _pad: [u8; 7],
}

/// Counters of one in-edge `from → to` at the receiver (cumulative).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, ZeroCopySend, bincode::Encode, bincode::Decode)]
#[repr(C)]
#[type_name("swarm.EdgeHealth.v3")]
pub struct EdgeHealth {
    /// Sender of the edge (0 = the leader's pinning edge).
    pub from: u32,
    /// Receiver of the edge, the reporting agent.
    pub to: u32,
    /// Ticks the sender was expected to deliver a sample on this edge.
    pub sent: u64,
    /// Samples accepted and handed to the observer.
    pub delivered: u64,
    /// Samples lost (drop, burst_drop, partition) or missing (sender absent).
    pub dropped: u64,
    /// Samples the fault plan corrupted.
    pub corrupt_injected: u64,
    /// Samples rejected by the checksum or the codec.
    pub corrupt_rejected: u64,
    /// Rejected: same sequence number as the last accepted one (stuck link).
    pub duplicate: u64,
    /// Rejected: older sequence number (reordered by delay jitter).
    pub stale_seq: u64,
    /// Rejected: non-finite entries.
    pub non_finite: u64,
    /// Rejected: wrong dimension, version or sender.
    pub malformed: u64,
    /// Samples the fault plan held back at least one tick.
    pub delayed: u64,
    /// Ticks the observer used this edge's last good sample although it was older than the tick.
    pub stale_used: u64,
    /// Ticks this edge was left out of the consensus terms (no sample young enough).
    pub left_out: u64,
}

impl EdgeHealth {
    /// Every rejected sample, whatever the reason.
    pub fn rejected(&self) -> u64 {
        self.corrupt_rejected + self.duplicate + self.stale_seq + self.non_finite + self.malformed
    }

    fn hash(&self, h: Fnv64) -> Fnv64 {
        let counters = [
            self.sent,
            self.delivered,
            self.dropped,
            self.corrupt_injected,
            self.corrupt_rejected,
            self.duplicate,
            self.stale_seq,
            self.non_finite,
            self.malformed,
            self.delayed,
            self.stale_used,
            self.left_out,
        ];
        counters.iter().fold(h.u32(self.from).u32(self.to), |h, c| h.u64(*c))
    }
}

impl HealthHeader {
    /// Checksum over the header fields (not `checksum`) and every payload entry.
    pub fn digest(&self, payload: &[EdgeHealth]) -> u64 {
        let h = Fnv64::default()
            .u32(self.version)
            .u32(self.agent)
            .u64(self.seq)
            .u64(self.tick)
            .u64(self.isolated_ticks)
            .u32(self.n_edges)
            .u32(self.isolated)
            .f64(self.stats.cost)
            .u64(self.stats.solve_ns)
            .u64(self.stats.solve_cpu_ns)
            .u64(self.stats.msgs_sent)
            .u64(self.stats.msgs_received)
            .u32(self.stats.mpc_ran)
            .u32(self.stats.iterations)
            .u32(u32::from(self.stats.status));
        payload.iter().fold(h, |h, e| e.hash(h)).finish()
    }

    /// Sets `version` and `checksum` for `payload`; call last, before publishing.
    pub fn seal(&mut self, payload: &[EdgeHealth]) {
        self.version = PROTOCOL_VERSION;
        self.checksum = self.digest(payload);
    }

    /// Whether version, checksum and entry count match `payload`.
    pub fn is_intact(&self, payload: &[EdgeHealth]) -> bool {
        self.version == PROTOCOL_VERSION && self.checksum == self.digest(payload) && self.n_edges as usize == payload.len()
    }
}
