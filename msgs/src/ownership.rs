//! Which shared memory belongs to which run, so that a run removes exactly what it created.
//!
//! * A run holds its prefix with a lock file, `/dev/shm/<prefix>run.lock` (mode 0600, opened
//!   without following symlinks, owner checked). The coordinator takes an exclusive `flock` and
//!   its children inherit the descriptor, so the lock is held while any process of the run lives;
//!   a second run with the same prefix is refused before anything is touched, and a lock that
//!   can be taken belongs to a dead run whose entries may then be removed.
//! * The lock file holds the run's [`RunRecord`]: the prefix, the run's private iceoryx2 root
//!   and the entries of the prefix that existed before the run (never removed).
//! * The iceoryx2 root of a run is a new directory `/dev/shm/swarm-<uid>-<random>/` made with
//!   mode 0700 (a name that exists already, whoever made it, is never used), so its node and
//!   service files and event sockets are private to the user.
//! * iceoryx2 names every segment it puts in /dev/shm `<prefix><40 hex digits>_…`; a run's
//!   entries are exactly those names of its prefix, owned by this user, that were not there
//!   before it started. A name that merely contains the prefix, a longer prefix (`a` vs `ab`),
//!   another user's file and a pre-existing file are never touched.

use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, Write};
use std::os::fd::{AsRawFd, RawFd};
use std::os::unix::fs::{DirBuilderExt, MetadataExt, OpenOptionsExt, PermissionsExt};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Where iceoryx2 keeps its shared-memory segments.
pub const SHM_DIR: &str = "/dev/shm";
/// The lock file of a prefix is `<SHM_DIR>/<prefix><LOCK_SUFFIX>`.
pub const LOCK_SUFFIX: &str = "run.lock";
/// Private iceoryx2 roots are `<SHM_DIR>/<ROOT_STEM><uid>-<random>`.
pub const ROOT_STEM: &str = "swarm-";

/// What the lock file of a run records.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct RunRecord {
    /// The iceoryx2 prefix the run holds.
    pub prefix: String,
    /// The run's private iceoryx2 root directory.
    pub root: PathBuf,
    /// The coordinator's pid.
    pub coordinator: u32,
    /// The run's output directory, if it has one.
    pub out_dir: Option<PathBuf>,
    /// iceoryx2-style entries of the prefix that existed before the run (not ours to remove).
    pub pre_existing: Vec<String>,
}

/// Why a run cannot take its prefix.
#[derive(Debug, Error)]
pub enum OwnershipError {
    #[error(
        "prefix `{prefix}` is in use by a live run (coordinator pid {pid}, outputs {out}); choose another --prefix or wait for it to end"
    )]
    /// A live run holds the prefix.
    InUse {
        /// The prefix asked for.
        prefix: String,
        /// Pid of the coordinator holding it (0 when its record is unreadable).
        pid: u32,
        /// Its output directory, or `unknown`.
        out: String,
    },
    /// An entry of the prefix in /dev/shm belongs to another user.
    #[error("{}: owned by uid {uid}, not by this user (uid {me}); prefix `{prefix}` is taken by another user; choose another --prefix", path.display())]
    Foreign {
        /// The entry owned by someone else.
        path: PathBuf,
        /// Its owner's uid.
        uid: u32,
        /// This process's effective uid.
        me: u32,
        /// The prefix asked for.
        prefix: String,
    },
    /// A path is not what this run may safely use (a symlink, another owner, no free name).
    #[error("{}: {what}; refusing to use it", path.display())]
    Unsafe {
        /// The path refused.
        path: PathBuf,
        /// What is wrong with it.
        what: String,
    },
    /// A file-system operation failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The path being read, written or removed.
        path: PathBuf,
        /// The error of the operation.
        source: std::io::Error,
    },
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> OwnershipError + '_ {
    move |source| OwnershipError::Io { path: path.to_path_buf(), source }
}

/// This process's effective uid.
#[allow(unsafe_code)]
pub fn euid() -> u32 {
    // SAFETY: geteuid has no preconditions and cannot fail.
    unsafe { libc::geteuid() }
}

/// Whether `name` is an iceoryx2 segment of `prefix`: `<prefix><40 hex>_…`.
pub fn is_segment_of(name: &str, prefix: &str) -> bool {
    let Some(rest) = name.strip_prefix(prefix) else { return false };
    let b = rest.as_bytes();
    b.len() > 41 && b[..40].iter().all(u8::is_ascii_hexdigit) && b[40] == b'_'
}

/// The names in /dev/shm that are iceoryx2 segments of `prefix`, with their metadata.
fn segments(prefix: &str) -> Vec<(String, std::fs::Metadata)> {
    let Ok(entries) = std::fs::read_dir(SHM_DIR) else { return Vec::new() };
    entries
        .flatten()
        .filter_map(|e| {
            let name = e.file_name().into_string().ok()?;
            if !is_segment_of(&name, prefix) {
                return None;
            }
            let meta = std::fs::symlink_metadata(e.path()).ok()?;
            Some((name, meta))
        })
        .collect()
}

fn random_hex() -> String {
    let mut bytes = [0u8; 6];
    let filled = File::open("/dev/urandom").and_then(|mut f| f.read_exact(&mut bytes)).is_ok();
    if !filled {
        // No /dev/urandom: time and pid still make a name nobody can claim in advance reliably.
        let t = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos());
        let v = (t as u64) ^ (u64::from(std::process::id()) << 32);
        bytes.copy_from_slice(&v.to_le_bytes()[..6]);
    }
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// A short random tag for default prefixes (`sw<pid>x<tag>_`), so nobody can claim the next
/// run's names in advance.
pub fn random_tag() -> String {
    random_hex()[..6].to_string()
}

/// Creates a new private directory (mode 0700, owner checked) under /dev/shm.
fn create_private_root(me: u32) -> Result<PathBuf, OwnershipError> {
    for _ in 0..16 {
        let path = Path::new(SHM_DIR).join(format!("{ROOT_STEM}{me}-{}", random_hex()));
        match std::fs::DirBuilder::new().mode(0o700).create(&path) {
            Ok(()) => {
                check_private_dir(&path, me)?;
                return Ok(path);
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(io_err(&path)(e)),
        }
    }
    Err(OwnershipError::Unsafe { path: PathBuf::from(SHM_DIR), what: "16 random directory names were all taken".into() })
}

/// A directory we may keep a run's files in: a real directory (not a symlink), ours, mode 0700.
pub fn check_private_dir(path: &Path, me: u32) -> Result<(), OwnershipError> {
    let meta = std::fs::symlink_metadata(path).map_err(io_err(path))?;
    if meta.file_type().is_symlink() || !meta.is_dir() {
        return Err(OwnershipError::Unsafe { path: path.to_path_buf(), what: "not a directory (a symlink or a file)".into() });
    }
    if meta.uid() != me {
        return Err(OwnershipError::Unsafe { path: path.to_path_buf(), what: format!("owned by uid {}, not by uid {me}", meta.uid()) });
    }
    if meta.mode() & 0o077 != 0 {
        return Err(OwnershipError::Unsafe {
            path: path.to_path_buf(),
            what: format!("mode {:o}, not private (0700)", meta.mode() & 0o777),
        });
    }
    Ok(())
}

/// The prefix of a run, held for as long as any of its processes lives.
#[derive(Debug)]
pub struct RunLock {
    file: File,
    lock_path: PathBuf,
    record: RunRecord,
    me: u32,
}

/// The lock file of `prefix`.
pub fn lock_path(prefix: &str) -> PathBuf {
    Path::new(SHM_DIR).join(format!("{prefix}{LOCK_SUFFIX}"))
}

/// Opens the lock file without following a symlink and checks that it is a file of ours.
fn open_lock(path: &Path, me: u32, prefix: &str) -> Result<File, OwnershipError> {
    let file = OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .mode(0o600)
        .custom_flags(libc::O_NOFOLLOW)
        .open(path)
        .map_err(|e| match e.raw_os_error() {
            Some(libc::ELOOP) => OwnershipError::Unsafe { path: path.to_path_buf(), what: "a symlink".into() },
            _ => io_err(path)(e),
        })?;
    let meta = file.metadata().map_err(io_err(path))?;
    if !meta.is_file() {
        return Err(OwnershipError::Unsafe { path: path.to_path_buf(), what: "not a regular file".into() });
    }
    if meta.uid() != me {
        return Err(OwnershipError::Foreign { path: path.to_path_buf(), uid: meta.uid(), me, prefix: prefix.into() });
    }
    if meta.mode() & 0o077 != 0 {
        file.set_permissions(std::fs::Permissions::from_mode(0o600)).map_err(io_err(path))?;
    }
    Ok(file)
}

/// Whether `file` is still the file at `path` (not unlinked and replaced meanwhile).
fn still_linked(file: &File, path: &Path) -> bool {
    match (file.metadata(), std::fs::symlink_metadata(path)) {
        (Ok(a), Ok(b)) => a.ino() == b.ino() && a.dev() == b.dev(),
        _ => false,
    }
}

fn read_record(file: &mut File) -> Option<RunRecord> {
    let mut text = String::new();
    file.rewind().ok()?;
    file.read_to_string(&mut text).ok()?;
    serde_json::from_str(&text).ok()
}

/// Takes the lock of `path`; `Ok(None)` if a live run holds it.
fn try_take(path: &Path, me: u32, prefix: &str) -> Result<Option<File>, OwnershipError> {
    for _ in 0..8 {
        let file = open_lock(path, me, prefix)?;
        match file.try_lock() {
            Ok(()) if still_linked(&file, path) => return Ok(Some(file)),
            Ok(()) => continue, // unlinked by its previous owner after we opened it: retry
            Err(std::fs::TryLockError::WouldBlock) => return Ok(None),
            Err(std::fs::TryLockError::Error(e)) => return Err(io_err(path)(e)),
        }
    }
    Err(OwnershipError::Unsafe { path: path.to_path_buf(), what: "replaced again and again while locking".into() })
}

impl RunLock {
    /// Takes `prefix` for a new run: refuses a prefix held by a live run or claimed by another
    /// user, removes what a dead run of the same prefix left, and creates the private root.
    pub fn acquire(prefix: &str, out_dir: Option<&Path>) -> Result<RunLock, OwnershipError> {
        let me = euid();
        if let Some((name, meta)) = segments(prefix).into_iter().find(|(_, m)| m.uid() != me) {
            return Err(OwnershipError::Foreign { path: Path::new(SHM_DIR).join(name), uid: meta.uid(), me, prefix: prefix.into() });
        }
        let path = lock_path(prefix);
        let Some(mut file) = try_take(&path, me, prefix)? else {
            let mut probe = open_lock(&path, me, prefix)?;
            let rec = read_record(&mut probe);
            return Err(OwnershipError::InUse {
                prefix: prefix.into(),
                pid: rec.as_ref().map_or(0, |r| r.coordinator),
                out: rec.and_then(|r| r.out_dir).map_or("unknown".into(), |d| d.display().to_string()),
            });
        };
        if let Some(dead) = read_record(&mut file).filter(|r| r.prefix == prefix) {
            let removed = remove_entries(&dead, me);
            tracing::info!(prefix, removed, "removed what a dead run of this prefix left");
        }
        let pre_existing = segments(prefix).into_iter().map(|(name, _)| name).collect();
        let mut lock = RunLock {
            file,
            lock_path: path,
            record: RunRecord { prefix: prefix.into(), root: PathBuf::new(), coordinator: std::process::id(), out_dir: None, pre_existing },
            me,
        };
        lock.record.out_dir = out_dir.map(Path::to_path_buf);
        // Record first, then create: a crash in between leaves a record of a root to remove.
        lock.record.root = Path::new(SHM_DIR).join(format!("{ROOT_STEM}{me}-pending"));
        lock.write_record()?;
        lock.record.root = create_private_root(me)?;
        lock.write_record()?;
        Ok(lock)
    }

    fn write_record(&mut self) -> Result<(), OwnershipError> {
        let text = serde_json::to_string(&self.record).map_err(|e| io_err(&self.lock_path)(std::io::Error::other(e)))?;
        let path = self.lock_path.clone();
        self.file.set_len(0).map_err(io_err(&path))?;
        self.file.rewind().map_err(io_err(&path))?;
        self.file.write_all(text.as_bytes()).map_err(io_err(&path))
    }

    /// Records the output directory (once it is known) so `clean` can mark a dead run's outputs.
    pub fn set_out_dir(&mut self, out_dir: &Path) -> Result<(), OwnershipError> {
        self.record.out_dir = Some(out_dir.to_path_buf());
        self.write_record()
    }

    /// What the lock file records.
    pub fn record(&self) -> &RunRecord {
        &self.record
    }

    /// The run's private iceoryx2 root.
    pub fn root(&self) -> &Path {
        &self.record.root
    }

    /// The lock's descriptor: children inherit it (clear its close-on-exec flag in the child), so
    /// the lock is held until the last process of the run is gone.
    pub fn raw_fd(&self) -> RawFd {
        self.file.as_raw_fd()
    }

    /// Takes group and other permissions off every segment of the run (iceoryx2 creates its
    /// global management segment with mode 0666). Returns how many entries it changed.
    pub fn restrict_modes(&self) -> usize {
        let mut changed = 0;
        for (name, meta) in segments(&self.record.prefix) {
            if meta.uid() == self.me && meta.is_file() && meta.mode() & 0o077 != 0 && !self.record.pre_existing.contains(&name) {
                let path = Path::new(SHM_DIR).join(&name);
                if std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o600)).is_ok() {
                    changed += 1;
                }
            }
        }
        changed
    }

    /// Removes everything of the run and the lock file itself. Call only once every process of
    /// the run is gone. Returns how many entries were removed.
    pub fn release(self) -> usize {
        let removed = remove_entries(&self.record, self.me);
        if still_linked(&self.file, &self.lock_path) {
            let _ = std::fs::remove_file(&self.lock_path);
        }
        removed
    }
}

/// Removes the segments a run created and its private root; never anything else.
fn remove_entries(record: &RunRecord, me: u32) -> usize {
    let mut removed = 0;
    for (name, meta) in segments(&record.prefix) {
        if meta.uid() != me || !meta.is_file() || record.pre_existing.contains(&name) {
            continue;
        }
        match std::fs::remove_file(Path::new(SHM_DIR).join(&name)) {
            Ok(()) => removed += 1,
            Err(e) => tracing::warn!(name, error = %e, "cannot remove a segment of the run"),
        }
    }
    let root = &record.root;
    let is_our_root = root.parent() == Some(Path::new(SHM_DIR))
        && root.file_name().and_then(|n| n.to_str()).is_some_and(|n| n.starts_with(&format!("{ROOT_STEM}{me}-")));
    if is_our_root && check_private_dir(root, me).is_ok() {
        // remove_dir_all does not follow symlinks inside the tree.
        match std::fs::remove_dir_all(root) {
            Ok(()) => removed += 1,
            Err(e) => tracing::warn!(root = %root.display(), error = %e, "cannot remove the run's iceoryx2 root"),
        }
    }
    removed
}

mod listing;
pub use listing::{clean_dead_runs, leftovers, FoundRun};

#[cfg(test)]
mod tests;
