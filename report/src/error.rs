//! What can go wrong while reading a run directory or writing its report.

use std::path::PathBuf;

use thiserror::Error;

/// Errors of [`crate::render`] and [`crate::compare`]. Each names the file involved.
#[derive(Debug, Error)]
pub enum ReportError {
    #[error("cannot read {path}: {source}")]
    Read { path: PathBuf, source: std::io::Error },
    #[error("cannot write {path}: {source}")]
    Write { path: PathBuf, source: std::io::Error },
    #[error("{path}: {reason}")]
    Csv { path: PathBuf, reason: String },
    #[error("{path}: missing column `{column}`")]
    MissingColumn { path: PathBuf, column: String },
    #[error("{path}: line {line}: column `{column}` = {value:?} is not a number")]
    BadNumber { path: PathBuf, line: usize, column: String, value: String },
    #[error("{path}: {source}")]
    Scenario { path: PathBuf, source: swarm_core::ScenarioError },
    #[error("{path}: {source}")]
    Json { path: PathBuf, source: serde_json::Error },
    #[error("run {path} does not match its scenario: {reason}")]
    Inconsistent { path: PathBuf, reason: String },
    #[error("no font for the figures: {0}")]
    Font(String),
    #[error("cannot draw figure `{figure}`: {reason}")]
    Draw { figure: String, reason: String },
    #[error("compare needs at least one run directory")]
    NoRuns,
}

impl ReportError {
    pub(crate) fn read(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        ReportError::Read { path: path.into(), source }
    }

    pub(crate) fn write(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        ReportError::Write { path: path.into(), source }
    }
}
