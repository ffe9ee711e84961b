//! Typed, strict scenario files (`configs/*.toml`).
//!
//! Every table denies unknown keys; [`Scenario::validate`] names the field path and the bad value.
//! A file may start from another (`extends`, [`ScenarioSource`]): the chain is merged first.
//! Command-line overrides (`--set path=value`) are applied to the merged TOML tree before typing,
//! so they are checked exactly like the file.

mod chapter3_spec;
mod chapter4_spec;
mod chapter5_spec;
mod disturbances;
mod extends;
mod faults;
mod finite;
mod generate;
mod generate_spec;
mod law;
mod limits;
mod merge;
mod model_spec;
mod overrides;
mod solver_spec;
mod types;
mod validate;
mod validate_chapter3;
mod validate_chapter4;
mod validate_chapter5;
mod validate_faults;
mod validate_graph;
pub use chapter3_spec::{Auxiliary, Chapter3Spec, FaultReading, InputFault};
pub use chapter4_spec::{Chapter4Spec, InnerInit};
pub use chapter5_spec::{AdaptationSpec, AssumedInputs, Chapter5Spec, OuterLaw};
pub use disturbances::DisturbanceSpec;
pub use extends::{ScenarioSource, MAX_EXTENDS_DEPTH};
pub use faults::*;
pub use generate::{formation_offsets, topology_edges};
pub use generate_spec::*;
pub use law::Law;
pub use limits::*;
pub use model_spec::ModelSpec;
pub use overrides::apply_override;
pub use solver_spec::SolverSpec;
pub use types::*;

use std::path::{Path, PathBuf};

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
    /// A scenario file (or a base it extends) cannot be read.
    #[error("cannot read scenario file {}: {reason}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error, as text.
        reason: String,
    },
    /// An error about a file, or about the scenario merged from it and its bases.
    #[error("{}: {source}", extends::show_file(file, bases))]
    InFile {
        /// The file given on the command line.
        file: PathBuf,
        /// The files it extends, nearest first.
        bases: Vec<PathBuf>,
        /// What is wrong.
        source: Box<ScenarioError>,
    },
    /// A file extends itself through its bases.
    #[error("`extends` cycle: {}", extends::show_chain(chain))]
    ExtendsCycle {
        /// The files of the cycle, in the order they extend each other.
        chain: Vec<PathBuf>,
    },
    /// More files extend each other than `limit`.
    #[error("`extends` chain longer than {limit} files: {}", extends::show_chain(chain))]
    ExtendsDepth {
        /// The files of the chain so far.
        chain: Vec<PathBuf>,
        /// The most files a chain may have.
        limit: usize,
    },
}

impl ScenarioError {
    pub(crate) fn invalid(field: impl Into<String>, value: impl std::fmt::Debug, reason: impl Into<String>) -> Self {
        ScenarioError::Invalid { field: field.into(), value: format!("{value:?}"), reason: reason.into() }
    }

    // The I/O error as text: this enum is `Clone + PartialEq`, which `std::io::Error` is not.
    pub(crate) fn read(path: &Path, e: &std::io::Error) -> Self {
        ScenarioError::Read { path: path.to_path_buf(), reason: e.to_string() }
    }

    /// The error itself, without the files [`ScenarioError::InFile`] names.
    pub fn innermost(&self) -> &ScenarioError {
        match self {
            ScenarioError::InFile { source, .. } => source.innermost(),
            other => other,
        }
    }
}

impl Scenario {
    /// Reads a scenario file: JSON (a resolved scenario, [`Scenario::to_json`]) when the name
    /// ends in `.json`, else TOML with its `extends` chain merged, then applies `path=value`
    /// overrides in order, types and validates the result. Errors name the file.
    pub fn from_file(path: &Path, overrides: &[(String, String)]) -> Result<Scenario, ScenarioError> {
        if path.extension().is_some_and(|e| e == "json") {
            if let Some((p, v)) = overrides.first() {
                return Err(ScenarioError::Override(format!("{p}={v}"), "overrides apply to TOML scenario files only".into()));
            }
            let text = std::fs::read_to_string(path).map_err(|e| ScenarioError::read(path, &e))?;
            let in_file = |e| ScenarioError::InFile { file: path.to_path_buf(), bases: Vec::new(), source: Box::new(e) };
            return Scenario::from_json_str(&text).map_err(in_file);
        }
        let source = ScenarioSource::read(path)?;
        source.parse(overrides)?.resolve().map_err(|e| source.in_file(e))
    }

    /// The first half of [`Scenario::from_file`] for a TOML file: reads and merges its
    /// `extends` chain, applies the overrides, rejects non-finite numbers and types the result
    /// (see [`Scenario::parse_toml`]).
    pub fn parse_toml_file(path: &Path, overrides: &[(String, String)]) -> Result<Scenario, ScenarioError> {
        ScenarioSource::read(path)?.parse(overrides)
    }

    /// Parses TOML text, applies `path=value` overrides in order, types and validates the result.
    /// Text has no directory to resolve `extends` in: use [`Scenario::from_file`] for files.
    pub fn from_toml_str(text: &str, overrides: &[(String, String)]) -> Result<Scenario, ScenarioError> {
        Scenario::parse_toml(text, overrides)?.resolve()
    }

    /// The first half of [`Scenario::from_toml_str`]: parses, applies the overrides, rejects any
    /// non-finite number anywhere in the tree (naming its path) and types the result, without
    /// expanding `[generate]` or validating. A caller can bound what expansion will cost (the
    /// generated graph is O(M²)) from [`Scenario::declared_agents`] before calling
    /// [`Scenario::resolve`].
    pub fn parse_toml(text: &str, overrides: &[(String, String)]) -> Result<Scenario, ScenarioError> {
        let tree: toml::Value = toml::from_str(text).map_err(|e| ScenarioError::Parse(e.to_string()))?;
        for key in ["extends", "replace"] {
            if let Some(v) = tree.get(key) {
                return Err(ScenarioError::invalid(key, v, "needs the file's path: read the scenario with Scenario::from_file"));
            }
        }
        Scenario::parse_tree(tree, overrides)
    }

    /// [`Scenario::parse_toml`] of a tree already parsed (and merged, [`ScenarioSource`]).
    pub fn parse_tree(mut tree: toml::Value, overrides: &[(String, String)]) -> Result<Scenario, ScenarioError> {
        for (path, value) in overrides {
            apply_override(&mut tree, path, value)?;
        }
        finite::reject_non_finite(&tree)?;
        tree.try_into().map_err(|e: toml::de::Error| ScenarioError::Parse(e.to_string()))
    }

    /// The second half of [`Scenario::from_toml_str`]: [`Scenario::resolve_world`], then the
    /// checks of the law it selects ([`Scenario::validate_law`]).
    pub fn resolve(self) -> Result<Scenario, ScenarioError> {
        let s = self.resolve_world()?;
        s.validate_law()?;
        Ok(s)
    }

    /// Bounds the agent count, expands `[generate]`, fills in the per-agent model defaults (a
    /// 6-DOF quadrotor's Table 5.1 mass and inertia) and validates what the world needs
    /// ([`Scenario::validate_world`]), whatever law would fly it.
    pub fn resolve_world(mut self) -> Result<Scenario, ScenarioError> {
        limits::check_agent_count(self.declared_agents())?;
        self.expand_generated()?;
        for (i, a) in self.agents.iter_mut().enumerate() {
            a.model = a.model.with_agent_defaults(i + 1);
        }
        self.validate_world()?;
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
        // Chapter 4's inner law commands a new torque every tick.
        self.law() == Law::Chapter4 || k.checked_rem(self.ticks_per_mpc().max(1)) == Some(0) || k >= self.ticks()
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
mod actuator_tests;
#[cfg(test)]
mod extends_tests;
#[cfg(test)]
mod tests;

#[cfg(test)]
mod chapter4_tests;
#[cfg(test)]
mod chapter5_tests;

#[cfg(test)]
mod chapter3_tests;
