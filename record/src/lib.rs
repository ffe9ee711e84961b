#![warn(missing_docs)]
//! The run record: what a run directory holds, as types every writer and reader shares.
//!
//! * [`columns`]: the headers of `timeseries.csv`, `mpc.csv` and `links.csv`; the writers in
//!   `swarm-lockstep` emit them and the report finds its columns by them, so a renamed or added
//!   column is changed in one place.
//! * [`summary`]: `summary.json` as serde structs, with [`SCHEMA_VERSION`]; the large free-form
//!   parts (resolved scenario, graph report, pre-flight) stay [`serde_json::Value`].
//! * [`outcome`]: how a run ended ([`Outcome`]), the one source of the coordinator's exit code.
//!
//! No dependency on the simulation crates: the report and the tests read a run without them.

pub mod columns;
mod faults;
pub mod outcome;
pub mod summary;

pub use outcome::{Outcome, RunStatus};
pub use summary::Summary;

/// Version of the run record (`summary.json` → `schema_version`, and the CSV columns). Raise it
/// with any change of a key, a column or a meaning, and update `tests/golden/summary.json` with it.
pub const SCHEMA_VERSION: u32 = 3;
