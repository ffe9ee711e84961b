//! The world process's command line, errors and report.

use std::path::PathBuf;

use swarm_core::{Scenario, ScenarioError};
use swarm_msgs::RuntimeError;
use thiserror::Error;

/// Command line of the world process.
#[derive(Debug, Clone)]
pub struct WorldArgs {
    /// The resolved scenario written by the coordinator.
    pub scenario: PathBuf,
    /// iceoryx2 prefix of the run.
    pub prefix: String,
    /// The run's private iceoryx2 root.
    pub root: PathBuf,
    /// The run's Zenoh router (`--transport zenoh`); `None`: shared memory.
    pub zenoh: Option<String>,
}

#[derive(Debug, Error)]
pub enum WorldError {
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    #[error(transparent)]
    Runtime(#[from] RuntimeError),
    #[error("tick {tick}: no command within {secs} s from agent(s) {missing:?}")]
    Deadline { tick: u64, secs: f64, missing: Vec<usize> },
    #[error("world actuators: {0}")]
    Actuators(#[from] swarm_lockstep::actuator::RotorStageError),
}

impl WorldError {
    /// Process exit code: 2 bad input, 3 tick deadline missed, 130 interrupted, 1 otherwise.
    pub fn exit_code(&self) -> i32 {
        match self {
            WorldError::Scenario(_) | WorldError::Actuators(_) => 2,
            WorldError::Deadline { .. } => 3,
            WorldError::Runtime(RuntimeError::Interrupted) => 130,
            WorldError::Runtime(_) => 1,
        }
    }
}

/// What a finished run reports.
#[derive(Debug, Clone, Default)]
pub struct WorldReport {
    pub ticks: u64,
    pub non_finite_states: u64,
    pub held_inputs: u64,
}

/// Reads and validates a scenario file (the resolved JSON the coordinator writes, or TOML).
pub fn load_scenario(path: &std::path::Path) -> Result<Scenario, WorldError> {
    Ok(Scenario::from_file(path, &[])?)
}
