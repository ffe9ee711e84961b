//! Finding this user's runs in /dev/shm: `coordinator clean` and the leftover checks of tests.

use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};

use super::{
    euid, lock_path, open_lock, read_record, remove_entries, segments, still_linked, try_take, RunRecord, LOCK_SUFFIX, ROOT_STEM, SHM_DIR,
};

/// One run found by [`clean_dead_runs`].
#[derive(Debug, Clone)]
pub struct FoundRun {
    /// What its lock file records, if readable.
    pub record: Option<RunRecord>,
    /// Its lock file.
    pub lock: PathBuf,
    /// A live coordinator still holds the lock (nothing was removed).
    pub alive: bool,
    /// Entries removed (dead runs only).
    pub removed: usize,
}

/// Every run of this user in /dev/shm: dead ones are cleaned up (their segments, root and lock
/// file), live ones are only listed.
pub fn clean_dead_runs() -> Vec<FoundRun> {
    let me = euid();
    let Ok(entries) = std::fs::read_dir(SHM_DIR) else { return Vec::new() };
    let mut found = Vec::new();
    for e in entries.flatten() {
        let Some(prefix) = e.file_name().to_str().and_then(|n| n.strip_suffix(LOCK_SUFFIX)).map(str::to_string) else { continue };
        let path = e.path();
        let Ok(meta) = std::fs::symlink_metadata(&path) else { continue };
        if !meta.is_file() || meta.uid() != me {
            continue;
        }
        match try_take(&path, me, &prefix) {
            Ok(Some(mut file)) => {
                let record = read_record(&mut file).filter(|r| r.prefix == prefix);
                let removed = record.as_ref().map_or(0, |r| remove_entries(r, me));
                if still_linked(&file, &path) {
                    let _ = std::fs::remove_file(&path);
                }
                found.push(FoundRun { record, lock: path, alive: false, removed });
            }
            Ok(None) => {
                let record = open_lock(&path, me, &prefix).ok().and_then(|mut f| read_record(&mut f));
                found.push(FoundRun { record, lock: path, alive: true, removed: 0 });
            }
            Err(e) => tracing::warn!(error = %e, "skipping a lock file"),
        }
    }
    found.sort_by(|a, b| a.lock.cmp(&b.lock));
    found
}

/// Every entry of `prefix` in shared memory (for checks, not for removal): its segments and
/// lock file in /dev/shm and the files named after it in this user's private roots.
pub fn leftovers(prefix: &str) -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = segments(prefix).into_iter().map(|(n, _)| Path::new(SHM_DIR).join(n)).collect();
    let lock = lock_path(prefix);
    if std::fs::symlink_metadata(&lock).is_ok() {
        out.push(lock);
    }
    let stem = format!("{ROOT_STEM}{}-", euid());
    let Ok(entries) = std::fs::read_dir(SHM_DIR) else { return out };
    for e in entries.flatten() {
        if e.file_name().to_str().is_some_and(|n| n.starts_with(&stem)) {
            collect_named(&e.path(), prefix, &mut out);
        }
    }
    out
}

fn collect_named(dir: &Path, prefix: &str, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for e in entries.flatten() {
        let is_dir = e.file_type().map(|t| t.is_dir()).unwrap_or(false);
        if e.file_name().to_string_lossy().starts_with(prefix) {
            out.push(e.path());
        } else if is_dir {
            collect_named(&e.path(), prefix, out);
        }
    }
}
