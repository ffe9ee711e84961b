//! How a run ended, and the exit code that follows from it.

use serde::{Deserialize, Serialize};

/// `summary.json` → `status`: the words a reader sees.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RunStatus {
    /// Every tick ran, nothing degraded it (summaries older than `status` read as this).
    #[default]
    Completed,
    /// Every tick ran, but `faults.outcome.reasons` say why the result is weaker.
    Degraded,
    /// The run ended early (bad input found late is a failure too; its exit code is 2).
    Failed,
    /// SIGINT or SIGTERM ended the run.
    Interrupted,
}

/// How a run ended: the one source of the coordinator's exit code.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Completed cleanly: exit 0.
    Completed,
    /// Completed, degraded (an agent removed, data rejected, a wall-clock limit): exit 3.
    Degraded,
    /// Ended early: exit 1.
    Failed,
    /// Interrupted by a signal: exit 130.
    Interrupted,
    /// The input was refused: exit 2.
    BadInput,
}

impl Outcome {
    /// The process exit code.
    pub const fn exit_code(self) -> u8 {
        match self {
            Outcome::Completed => 0,
            Outcome::Failed => 1,
            Outcome::BadInput => 2,
            Outcome::Degraded => 3,
            Outcome::Interrupted => 130,
        }
    }

    /// The word in `summary.json`: bad input has none of its own and reads `failed`, as it
    /// always has; `exit_code` 2 tells the two apart.
    pub const fn status(self) -> RunStatus {
        match self {
            Outcome::Completed => RunStatus::Completed,
            Outcome::Degraded => RunStatus::Degraded,
            Outcome::Failed | Outcome::BadInput => RunStatus::Failed,
            Outcome::Interrupted => RunStatus::Interrupted,
        }
    }

    /// Whether every tick ran.
    pub const fn complete(self) -> bool {
        matches!(self, Outcome::Completed | Outcome::Degraded)
    }

    /// The outcome a summary records as `status` and `exit_code`.
    pub const fn from_record(status: RunStatus, exit_code: u8) -> Outcome {
        match (status, exit_code) {
            (RunStatus::Completed, _) => Outcome::Completed,
            (RunStatus::Degraded, _) => Outcome::Degraded,
            (RunStatus::Failed, 2) => Outcome::BadInput,
            (RunStatus::Failed, _) => Outcome::Failed,
            (RunStatus::Interrupted, _) => Outcome::Interrupted,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_outcome_survives_its_record() {
        for o in [Outcome::Completed, Outcome::Degraded, Outcome::Failed, Outcome::Interrupted, Outcome::BadInput] {
            assert_eq!(Outcome::from_record(o.status(), o.exit_code()), o);
        }
    }

    #[test]
    fn statuses_keep_their_words() {
        let words: Vec<String> = [RunStatus::Completed, RunStatus::Degraded, RunStatus::Failed, RunStatus::Interrupted]
            .iter()
            .map(|s| serde_json::to_string(s).expect("json"))
            .collect();
        assert_eq!(words, ["\"completed\"", "\"degraded\"", "\"failed\"", "\"interrupted\""]);
    }

    #[test]
    fn fates_are_written_by_their_names() {
        use crate::summary::Fate;
        for f in [Fate::Ok, Fate::Crashed, Fate::Hung, Fate::Rejoined] {
            assert_eq!(serde_json::to_value(f).expect("json"), f.name());
        }
    }
}
