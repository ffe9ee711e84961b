//! `summary.json` as serde structs. The document is written through a [`serde_json::Value`], so
//! its keys come out sorted, as they always have.
//!
//! A float that is not finite is written as `null` (JSON has no NaN) and read back as NaN.

use serde::{Deserialize, Deserializer, Serialize};
use serde_json::Value;

pub use crate::faults::{AgentFate, Fate, FaultOutcome, Faults, LinkTotals};
use crate::outcome::{Outcome, RunStatus};

/// The file's name in a run directory.
pub const FILE: &str = "summary.json";

/// Reads a float that a non-finite value left as `null`.
pub(crate) fn real<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Option::<f64>::deserialize(d).map(|v| v.unwrap_or(f64::NAN))
}

/// The whole document. A run that ended before it collected anything has no [`Results`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// [`crate::SCHEMA_VERSION`] of the writer (0: written before the record had a version).
    #[serde(default)]
    pub schema_version: u32,
    /// How the run ended.
    #[serde(flatten)]
    pub end: RunEnd,
    /// Scenario name.
    pub scenario: String,
    /// Scenario seed.
    pub seed: u64,
    /// Number of agents.
    pub agents: usize,
    /// Shared-memory prefix of the run (`in-process` for the baseline).
    pub prefix: String,
    /// Simulated time covered, s.
    #[serde(deserialize_with = "real")]
    pub simulated_time: f64,
    /// `in-process` for the baseline; absent for the processes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mode: Option<String>,
    /// What the rows and counters gave.
    #[serde(flatten)]
    pub results: Option<Box<Results>>,
}

/// `complete`, `status`, `exit_code`, `incomplete_reason`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunEnd {
    /// Every tick ran (summaries older than this key read as complete).
    #[serde(default = "yes")]
    pub complete: bool,
    /// The word for the outcome.
    #[serde(default)]
    pub status: RunStatus,
    /// The coordinator's exit code.
    #[serde(default)]
    pub exit_code: u8,
    /// Why the run did not complete (`null` when it did).
    #[serde(default)]
    pub incomplete_reason: Option<String>,
}

fn yes() -> bool {
    true
}

impl RunEnd {
    /// The record of `outcome`; `reason` is the error of a run that did not complete.
    pub fn new(outcome: Outcome, reason: Option<String>) -> Self {
        RunEnd { complete: outcome.complete(), status: outcome.status(), exit_code: outcome.exit_code(), incomplete_reason: reason }
    }

    /// The outcome this records.
    pub fn outcome(&self) -> Outcome {
        Outcome::from_record(self.status, self.exit_code)
    }
}

/// Everything of a run that collected rows.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Results {
    /// Ticks K + 1.
    pub ticks: u64,
    /// Wall time from spawn to exit, s.
    #[serde(deserialize_with = "real")]
    pub wall_time: f64,
    /// Simulated over wall time.
    #[serde(deserialize_with = "real")]
    pub real_time_factor: f64,
    /// Lockstep tick latency.
    pub lockstep: Lockstep,
    /// One entry per agent, agent 1 first.
    pub per_agent: Vec<AgentSummary>,
    /// Largest input-box violation of any agent.
    #[serde(deserialize_with = "real")]
    pub max_u_violation: f64,
    /// MPC totals over every agent.
    pub mpc: MpcTotals,
    /// Message counters.
    pub messages: Messages,
    /// Closed-loop cost.
    pub cost: Cost,
    /// The scenario after defaults and overrides (free-form: the scenario's own serde form).
    pub scenario_resolved: Value,
    /// Spectrum and connectivity of the graph (free-form).
    pub graph: Value,
    /// The multi-process pre-flight of the limits (free-form; absent in process).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preflight: Option<Value>,
    /// The run's measured peak memory: its local processes' private memory, their shared
    /// executable once and its /dev/shm files (free-form; absent in process).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub memory: Option<Value>,
    /// Fates, link totals and the degraded verdict.
    pub faults: Faults,
    /// The seed's sufficient conditions evaluated for the scenario (`coordinator conditions`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub conditions: Vec<Condition>,
}

/// One of the seed's sufficient conditions: a value against its bound, positive margin when it
/// holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Condition {
    /// Short name, e.g. `rule_5_49_c_eta[1]`.
    pub name: String,
    /// The seed's equation or lemma.
    pub source: String,
    /// What is compared.
    pub statement: String,
    /// The scenario's (or derived) value.
    #[serde(deserialize_with = "real")]
    pub value: f64,
    /// The bound.
    #[serde(deserialize_with = "real")]
    pub bound: f64,
    /// Positive when the condition holds.
    #[serde(deserialize_with = "real")]
    pub margin: f64,
    /// Whether it holds.
    pub holds: bool,
}

/// p50, p99 and max of a sample set (NaN for none).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Spread {
    /// Median.
    #[serde(deserialize_with = "real")]
    pub p50: f64,
    /// 99th percentile.
    #[serde(deserialize_with = "real")]
    pub p99: f64,
    /// Largest.
    #[serde(deserialize_with = "real")]
    pub max: f64,
}

/// `lockstep`: wall time per tick, tick 0 (start-up) left out.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Lockstep {
    /// Median, µs.
    #[serde(deserialize_with = "real")]
    pub tick_wall_us_p50: f64,
    /// 99th percentile, µs.
    #[serde(deserialize_with = "real")]
    pub tick_wall_us_p99: f64,
    /// Largest, µs.
    #[serde(deserialize_with = "real")]
    pub tick_wall_us_max: f64,
    /// Ticks in the sample.
    pub ticks_measured: usize,
}

/// The four tracking errors (the columns of `timeseries.csv` of the same names).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Errors {
    /// ‖x_i − ξ₀ − Δ_i‖.
    #[serde(deserialize_with = "real")]
    pub form_err: f64,
    /// ‖ξ̂_i − ξ₀‖.
    #[serde(deserialize_with = "real")]
    pub xi_err: f64,
    /// ‖Ŝ_i − S₀‖_F.
    #[serde(rename = "S_err", deserialize_with = "real")]
    pub s_err: f64,
    /// ‖Δ̂_i − Δ_i‖.
    #[serde(deserialize_with = "real")]
    pub delta_err: f64,
}

/// `per_agent[i]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AgentSummary {
    /// Agent id, from 1.
    pub agent: usize,
    /// Errors at its last row.
    #[serde(rename = "final")]
    pub last: Errors,
    /// At its first row.
    pub initial: Errors,
    /// The largest of each over the run.
    pub worst: Errors,
    /// Largest input-box violation.
    #[serde(deserialize_with = "real")]
    pub max_u_violation: f64,
    /// MPC instants.
    pub mpc_solves: u64,
    /// Instants without a solution.
    pub fallbacks: u64,
    /// Solve wall time, µs.
    pub solve_us: Spread,
    /// Solve thread CPU time, µs (absent in runs recorded before it was).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub solve_cpu_us: Option<Spread>,
    /// Messages sent.
    pub msgs_sent: u64,
    /// Messages received.
    pub msgs_received: u64,
    /// A 6-DOF quadrotor's rotors, thrust and fault responses (Chapter 5).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub six_dof: Option<SixDofSummary>,
    /// Chapter 3's tracking error, input sets and estimates.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub chapter3: Option<Chapter3Summary>,
}

/// `per_agent[i].chapter3`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Chapter3Summary {
    /// ‖e‖ at the first row.
    #[serde(deserialize_with = "real")]
    pub track_err_initial: f64,
    /// ‖e‖ at the last row.
    #[serde(deserialize_with = "real")]
    pub track_err_final: f64,
    /// Mean ‖e‖ over the last 10 s of the run.
    #[serde(deserialize_with = "real")]
    pub track_err_mean_last_10s: f64,
    /// Largest ‖e‖ from the first input fault's start on (0 without a fault).
    #[serde(deserialize_with = "real")]
    pub track_err_peak_after_fault: f64,
    /// Largest distance of u_c from Ω_uc (3.4).
    #[serde(deserialize_with = "real")]
    pub max_uc_violation: f64,
    /// Largest distance of the applied u from Ω_u (3.2).
    #[serde(deserialize_with = "real")]
    pub max_ua_violation: f64,
    /// ϑ̂ᵢ at the last row.
    pub theta_hat_final: Vec<f64>,
    /// ϑ̂⁰ᵢ at the last row.
    pub offset_hat_final: Vec<f64>,
}

/// `per_agent[i].six_dof`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SixDofSummary {
    /// Time any rotor spent at its clip [0, F̄/4], s.
    #[serde(deserialize_with = "real")]
    pub rotor_saturation_s: f64,
    /// The same from t = 2 s on.
    #[serde(deserialize_with = "real")]
    pub rotor_saturation_after_2s: f64,
    /// Smallest total thrust delivered after t = 0, N.
    #[serde(deserialize_with = "real")]
    pub thrust_min: f64,
    /// Largest total thrust delivered, N.
    #[serde(deserialize_with = "real")]
    pub thrust_max: f64,
    /// One per actuator fault on this agent.
    pub actuator_faults: Vec<FaultResponse>,
}

/// `per_agent[i].six_dof.actuator_faults[f]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FaultResponse {
    /// Start of the fault, s.
    #[serde(deserialize_with = "real")]
    pub t_fault: f64,
    /// Largest pos_err from then on, m.
    #[serde(deserialize_with = "real")]
    pub peak_pos_err: f64,
    /// When pos_err entered 0.1 m for good after the fault, s (null: it did not).
    pub returned_within_0_1m_at: Option<f64>,
}

/// `mpc`: totals over every agent.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MpcTotals {
    /// MPC instants.
    pub solves: u64,
    /// Instants without a solution.
    pub fallbacks: u64,
    /// Solve wall time, µs.
    pub solve_us: Spread,
    /// Solve thread CPU time, µs (absent in runs recorded before it was).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub solve_cpu_us: Option<Spread>,
}

/// `messages`: counters of each kind of process (zero for the ones an in-process run lacks).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Messages {
    /// Sent by all agents.
    pub agents_sent: u64,
    /// Received by all agents.
    pub agents_received: u64,
    /// Sent by the world.
    pub world_sent: u64,
    /// Received by the world.
    pub world_received: u64,
    /// Sent by the coordinator.
    pub coordinator_sent: u64,
    /// Received by the coordinator.
    pub coordinator_received: u64,
    /// Rows not written because a sample was missing.
    pub lost_rows: u64,
}

/// `cost`: the closed-loop cost J over the run and from `settled_from` on.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Cost {
    /// J over the whole run.
    #[serde(rename = "J", deserialize_with = "real")]
    pub j: f64,
    /// J from `settled_from` on.
    #[serde(rename = "J_settled", deserialize_with = "real")]
    pub j_settled: f64,
    /// Start of the settled part, s.
    #[serde(deserialize_with = "real")]
    pub settled_from: f64,
}

/// The summary `coordinator clean` writes for a run whose coordinator died: the prefix and why,
/// nothing the dead coordinator knew.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DeadRun {
    /// [`crate::SCHEMA_VERSION`] of the writer.
    pub schema_version: u32,
    /// Shared-memory prefix of the run.
    pub prefix: String,
    /// Always failed, with the reason.
    #[serde(flatten)]
    pub end: RunEnd,
}

impl DeadRun {
    /// The record of a dead run.
    pub fn new(prefix: String, end: RunEnd) -> Self {
        DeadRun { schema_version: crate::SCHEMA_VERSION, prefix, end }
    }

    /// The document as written (see [`Summary::to_json_pretty`]).
    pub fn to_json_pretty(&self) -> serde_json::Result<String> {
        serde_json::to_value(self).and_then(|v| serde_json::to_string_pretty(&v)).map(|text| text + "\n")
    }
}

impl Summary {
    /// The outcome the summary records.
    pub fn outcome(&self) -> Outcome {
        self.end.outcome()
    }

    /// The document as written: pretty, keys sorted, a trailing newline.
    pub fn to_json_pretty(&self) -> serde_json::Result<String> {
        serde_json::to_value(self).and_then(|v| serde_json::to_string_pretty(&v)).map(|text| text + "\n")
    }

    /// Reads a document.
    pub fn from_json(text: &str) -> serde_json::Result<Summary> {
        serde_json::from_str(text)
    }
}
