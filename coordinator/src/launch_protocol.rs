//! What the coordinator and a host's launcher say to each other over Zenoh (JSON bodies; the
//! swarm's own frames never pass here).
//!
//! | key | who → whom | body |
//! |---|---|---|
//! | `swarm/launcher/{host}/alive` | launcher (liveliness token) | — |
//! | `swarm/launcher/{host}/start` | coordinator → launcher (query) | [`Start`] → [`Started`] |
//! | `swarm/launcher/{host}/signal` | coordinator → launcher | [`Signal`] |
//! | `swarm/launcher/{host}/exit` | launcher → coordinator | [`Exit`] |
//! | `swarm/launcher-runs/{run}` | coordinator (liveliness token) | — |
//!
//! A launcher stops a run's processes when that run's token vanishes (its coordinator died or
//! its host became unreachable); the coordinator counts a host lost when the host's token
//! vanishes (Zenoh's lease, `swarm_transport_zenoh::LEASE_MS`).

use serde::{Deserialize, Serialize};

/// The key of `what` for the launcher `host`.
pub fn key(host: &str, what: &str) -> String {
    format!("swarm/launcher/{host}/{what}")
}

/// The liveliness token of a run that has processes on launchers.
pub fn run_token(run: &str) -> String {
    format!("swarm/launcher-runs/{run}")
}

/// Start one process of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Start {
    /// The run's prefix (its key root).
    pub run: String,
    /// The resolved scenario, as the coordinator wrote it (JSON text).
    pub scenario: String,
    /// The run's router endpoint.
    pub router: String,
    /// `None`: the world; `Some(i)`: agent i.
    pub agent: Option<usize>,
    /// A restarted agent's first tick.
    pub rejoin: Option<u64>,
}

/// A launcher's answer to [`Start`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Started {
    /// The process runs with this pid.
    Pid(u32),
    /// Why it could not be started.
    Failed(String),
}

/// Send a signal to a process of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Signal {
    pub run: String,
    pub pid: u32,
    pub sig: i32,
}

/// A process of a run ended (raw wait status).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Exit {
    pub run: String,
    pub pid: u32,
    pub status: i32,
}
