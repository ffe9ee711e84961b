//! `summary.json` → `faults`: each agent's fate, each edge's totals and the degraded verdict.

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::outcome::Outcome;
use crate::summary::real;

/// `faults`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Faults {
    /// One entry per agent.
    pub agents: Vec<AgentFate>,
    /// One entry per edge (`null` when the run kept no link health).
    pub links: Option<Vec<LinkTotals>>,
    /// Samples rejected over every edge.
    pub rejected_total: u64,
    /// Inputs the world held with `[degraded].missing_input`.
    pub inputs_held_by_world: u64,
    /// Rows skipped because the agent was absent.
    pub absent_rows: u64,
    /// `[degraded].staleness_ticks` of the scenario.
    pub staleness_ticks: u64,
    /// Whether the completed run is degraded, and why.
    pub outcome: FaultOutcome,
}

/// What became of an agent.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Fate {
    /// Served to the end.
    Ok,
    /// Crashed and stayed out.
    Crashed,
    /// Hung, and was treated as crashed.
    Hung,
    /// Restarted and served to the end.
    Rejoined,
}

impl Fate {
    /// The word in `summary.json`.
    pub const fn name(self) -> &'static str {
        match self {
            Fate::Ok => "ok",
            Fate::Crashed => "crashed",
            Fate::Hung => "hung",
            Fate::Rejoined => "rejoined",
        }
    }
}

/// `faults.agents[i]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AgentFate {
    /// Agent id, from 1.
    pub agent: usize,
    /// Its fate at the end.
    pub fate: Fate,
    /// The executed process faults, in order (free-form: the processes add wall-clock figures).
    pub events: Vec<Value>,
    /// Times it was removed (crash or hang).
    pub removed: u32,
    /// Times it restarted.
    pub restarts: u32,
    /// Time it was cut off from the leader, s.
    #[serde(deserialize_with = "real")]
    pub isolated_time: f64,
    /// Time it had no row, s.
    #[serde(deserialize_with = "real")]
    pub absent_time: f64,
    /// Ticks the world held its input.
    pub inputs_held_by_world: u64,
}

/// `faults.links[e]`: one edge's counters summed over the run.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[allow(missing_docs)] // the receiver's counters, one per name
pub struct LinkTotals {
    /// Sender j (0 = the leader).
    pub from: usize,
    /// Receiver i.
    pub to: usize,
    pub sent: u64,
    pub delivered: u64,
    pub dropped: u64,
    pub corrupt_injected: u64,
    pub corrupt_rejected: u64,
    pub duplicate_rejected: u64,
    pub stale_seq_rejected: u64,
    pub non_finite_rejected: u64,
    pub malformed_rejected: u64,
    pub delayed: u64,
    pub stale_used: u64,
    pub left_out_ticks: u64,
    /// `left_out_ticks` in seconds.
    #[serde(deserialize_with = "real")]
    pub left_out_time: f64,
}

/// `faults.outcome`: a completed run is degraded when there is any reason.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct FaultOutcome {
    /// 0 clean, 3 degraded.
    pub exit_code: u8,
    /// Whether there is a reason.
    pub degraded: bool,
    /// Why the run is degraded.
    pub reasons: Vec<String>,
}

impl FaultOutcome {
    /// The verdict of these reasons.
    pub fn new(reasons: Vec<String>) -> Self {
        let outcome = if reasons.is_empty() { Outcome::Completed } else { Outcome::Degraded };
        FaultOutcome { exit_code: outcome.exit_code(), degraded: outcome == Outcome::Degraded, reasons }
    }

    /// The outcome of the completed run.
    pub fn outcome(&self) -> Outcome {
        if self.degraded {
            Outcome::Degraded
        } else {
            Outcome::Completed
        }
    }
}
