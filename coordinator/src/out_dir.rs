//! The output directory of a run: new or empty (or reused with `--force`), and locked for the
//! run's lifetime so that a second run cannot write into it at the same time.

use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use swarm_record::columns::{links, mpc, timeseries};
use swarm_record::summary;

use crate::CoordError;

/// Files (and the figure folder) a run writes; `--force` removes exactly these from a reused
/// directory, so no output of an earlier run can sit beside the new one.
pub const OUTPUTS: [&str; 11] = [
    timeseries::FILE,
    mpc::FILE,
    links::FILE,
    summary::FILE,
    "summary.json.tmp",
    "pids.json",
    // Zenoh runs (issue 14).
    "network.json",
    "network.json.tmp",
    "scenario.resolved.toml",
    "scenario.resolved.json",
    "report",
];

/// A claimed output directory; the lock is released when the last clone is dropped.
#[derive(Debug, Clone)]
pub struct OutDir {
    pub path: PathBuf,
    _lock: Arc<File>,
}

fn bad(path: &Path, what: impl std::fmt::Display) -> CoordError {
    CoordError::BadInput(format!("--out {}: {what}", path.display()))
}

impl OutDir {
    /// Creates `path` (with its parents) or takes an existing empty directory; a non-empty one
    /// only with `force`, after removing the outputs of the earlier run. Refuses a directory
    /// another run holds. Every refusal is bad input (exit 2) and changes nothing.
    pub fn claim(path: &Path, force: bool) -> Result<OutDir, CoordError> {
        if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent).map_err(|e| bad(path, format!("cannot create its parent: {e}")))?;
        }
        let created = match std::fs::create_dir(path) {
            Ok(()) => true,
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists && path.is_dir() => false,
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => return Err(bad(path, "exists and is not a directory")),
            Err(e) => return Err(bad(path, format!("cannot create it: {e}"))),
        };
        let claimed = Self::lock_and_check(path, force);
        if claimed.is_err() && created {
            let _ = std::fs::remove_dir(path);
        }
        claimed
    }

    fn lock_and_check(path: &Path, force: bool) -> Result<OutDir, CoordError> {
        let lock = File::open(path).map_err(|e| bad(path, format!("cannot open it: {e}")))?;
        match lock.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => return Err(bad(path, "another run is writing into it")),
            Err(std::fs::TryLockError::Error(e)) => return Err(bad(path, format!("cannot lock it: {e}"))),
        }
        let entries: Vec<String> = std::fs::read_dir(path)
            .map_err(|e| bad(path, format!("cannot list it: {e}")))?
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        if !entries.is_empty() {
            if !force {
                let mut shown = entries.clone();
                shown.sort();
                shown.truncate(4);
                return Err(bad(path, format!("is not empty (holds {}); choose a new directory or pass --force", shown.join(", "))));
            }
            remove_outputs(path)?;
        }
        check_writable(path)?;
        Ok(OutDir { path: path.to_path_buf(), _lock: Arc::new(lock) })
    }
}

/// Removes an earlier run's outputs (only the names in [`OUTPUTS`]).
fn remove_outputs(path: &Path) -> Result<(), CoordError> {
    for name in OUTPUTS {
        let p = path.join(name);
        let res = match std::fs::symlink_metadata(&p) {
            Ok(m) if m.is_dir() => std::fs::remove_dir_all(&p),
            Ok(_) => std::fs::remove_file(&p),
            Err(_) => continue,
        };
        res.map_err(|e| bad(path, format!("--force cannot remove the earlier {name}: {e}")))?;
    }
    Ok(())
}

fn check_writable(path: &Path) -> Result<(), CoordError> {
    let probe = path.join(".write-check");
    std::fs::write(&probe, b"").map_err(|e| bad(path, format!("cannot write into it: {e}")))?;
    std::fs::remove_file(&probe).map_err(|e| bad(path, format!("cannot write into it: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(tag: &str) -> PathBuf {
        let p = std::env::temp_dir().join(format!("out-dir-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        p
    }

    #[test]
    fn new_or_empty_or_forced() {
        let p = scratch("a");
        let first = OutDir::claim(&p, false).expect("new");
        assert!(matches!(OutDir::claim(&p, true), Err(CoordError::BadInput(m)) if m.contains("another run")));
        drop(first);
        std::fs::write(p.join("summary.json"), "{}").expect("write");
        std::fs::write(p.join("notes.txt"), "mine").expect("write");
        assert!(matches!(OutDir::claim(&p, false), Err(CoordError::BadInput(m)) if m.contains("not empty")));
        let forced = OutDir::claim(&p, true).expect("forced");
        assert!(!p.join("summary.json").exists(), "the earlier run's outputs go");
        assert!(p.join("notes.txt").exists(), "what no run wrote stays");
        drop(forced);
        std::fs::remove_dir_all(&p).expect("clean");
    }

    #[test]
    fn a_file_or_an_unwritable_place_is_bad_input() {
        let p = scratch("b");
        std::fs::write(&p, "a file").expect("write");
        assert!(matches!(OutDir::claim(&p, false), Err(CoordError::BadInput(_))));
        assert!(matches!(OutDir::claim(&p.join("below"), false), Err(CoordError::BadInput(_))));
        std::fs::remove_file(&p).expect("clean");
    }
}
