//! Typed, strict scenario files (`configs/*.toml`).
//!
//! Every table denies unknown keys; [`Scenario::validate`] names the field path and the bad value.
//! Command-line overrides (`--set path=value`) are applied to the TOML tree before typing, so they
//! are checked exactly like the file.

mod faults;
mod finite;
mod generate;
mod limits;
mod overrides;
mod types;
mod validate;

pub use faults::*;
pub use generate::{formation_offsets, topology_edges};
pub use limits::*;
pub use overrides::apply_override;
pub use types::*;

use thiserror::Error;

/// What can be wrong with a scenario.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ScenarioError {
    /// The text is not a scenario (TOML or JSON syntax, unknown field, wrong type).
    #[error("cannot parse scenario: {0}")]
    Parse(String),
    /// A field has a value the run cannot use.
    #[error("invalid scenario field `{field}` = {value}: {reason}")]
    Invalid {
        /// Path of the field, e.g. `faults[0].fault.rand_interval`.
        field: String,
        /// The offending value, `Debug`-formatted.
        value: String,
        /// What the value must be instead.
        reason: String,
    },
    /// A `--set path=value` override (first) cannot be applied, and why (second).
    #[error("bad override `{0}`: {1}")]
    Override(String, String),
}

impl ScenarioError {
    pub(crate) fn invalid(field: impl Into<String>, value: impl std::fmt::Debug, reason: impl Into<String>) -> Self {
        ScenarioError::Invalid { field: field.into(), value: format!("{value:?}"), reason: reason.into() }
    }
}

impl Scenario {
    /// Parses TOML text, applies `path=value` overrides in order, types and validates the result.
    pub fn from_toml_str(text: &str, overrides: &[(String, String)]) -> Result<Scenario, ScenarioError> {
        Scenario::parse_toml(text, overrides)?.resolve()
    }

    /// The first half of [`Scenario::from_toml_str`]: parses, applies the overrides, rejects any
    /// non-finite number anywhere in the tree (naming its path) and types the result, without
    /// expanding `[generate]` or validating. A caller can bound what expansion will cost (the
    /// generated graph is O(M²)) from [`Scenario::declared_agents`] before calling
    /// [`Scenario::resolve`].
    pub fn parse_toml(text: &str, overrides: &[(String, String)]) -> Result<Scenario, ScenarioError> {
        let mut tree: toml::Value = toml::from_str(text).map_err(|e| ScenarioError::Parse(e.to_string()))?;
        for (path, value) in overrides {
            apply_override(&mut tree, path, value)?;
        }
        finite::reject_non_finite(&tree)?;
        tree.try_into().map_err(|e: toml::de::Error| ScenarioError::Parse(e.to_string()))
    }

    /// The second half of [`Scenario::from_toml_str`]: bounds the agent count, expands
    /// `[generate]` and validates.
    pub fn resolve(mut self) -> Result<Scenario, ScenarioError> {
        limits::check_agent_count(self.declared_agents())?;
        self.expand_generated()?;
        self.validate()?;
        Ok(self)
    }

    /// The number of followers the scenario will have: `generate.agents` when generated, else
    /// the explicit `[[agents]]`.
    pub fn declared_agents(&self) -> usize {
        self.generate.as_ref().map_or(self.agents.len(), |g| g.agents)
    }

    /// Reads the JSON form of a resolved scenario ([`Scenario::to_json`]), then expands and
    /// validates it like a file. The child processes read this form: parsing the TOML of a
    /// 100-agent scenario took each of 100 agents ~10 ms of CPU (15 % of a 10 s run's agent CPU).
    pub fn from_json_str(text: &str) -> Result<Scenario, ScenarioError> {
        let scenario: Scenario = serde_json::from_str(text).map_err(|e| ScenarioError::Parse(e.to_string()))?;
        scenario.resolve()
    }

    /// The fully resolved scenario as JSON (exact floats: shortest round-trip text).
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).unwrap_or_else(|e| format!("cannot serialise scenario: {e}"))
    }

    /// Reads a resolved scenario file: JSON when the name ends in `.json`, TOML otherwise.
    pub fn from_file_text(path: &std::path::Path, text: &str) -> Result<Scenario, ScenarioError> {
        if path.extension().is_some_and(|e| e == "json") {
            Scenario::from_json_str(text)
        } else {
            Scenario::from_toml_str(text, &[])
        }
    }

    /// The fully resolved scenario as TOML (what `summary.json` and the child processes receive).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_else(|e| format!("# cannot serialise scenario: {e}\n"))
    }

    /// Number of followers M.
    pub fn n_agents(&self) -> usize {
        self.agents.len()
    }

    /// Number of communication ticks in the run; ticks are numbered `0..=ticks()`.
    pub fn ticks(&self) -> u64 {
        (self.duration / self.timing.comm_dt).round() as u64
    }

    /// Communication ticks per MPC period δ.
    pub fn ticks_per_mpc(&self) -> u64 {
        (self.timing.mpc_dt / self.timing.comm_dt).round() as u64
    }

    /// Whether the world waits for every agent's command at tick k: at MPC instants (between
    /// them each agent holds its input, (6.16), so the world knows it) and at the last tick.
    pub fn is_sync_tick(&self, k: u64) -> bool {
        k.checked_rem(self.ticks_per_mpc().max(1)) == Some(0) || k >= self.ticks()
    }

    /// MPC horizon steps N = T/δ.
    pub fn horizon_steps(&self) -> usize {
        (self.controller.horizon / self.timing.mpc_dt).round() as usize
    }

    /// World RK4 steps per communication tick.
    pub fn world_steps_per_tick(&self) -> u64 {
        (self.timing.comm_dt / self.timing.world_dt).round() as u64
    }

    /// Simulated time of tick `k`.
    pub fn tick_time(&self, k: u64) -> f64 {
        k as f64 * self.timing.comm_dt
    }
}

#[cfg(test)]
mod tests;
