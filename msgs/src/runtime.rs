//! Per-run iceoryx2 configuration, blocking waits for start-up, and cleanup by prefix.

use std::fmt::Debug;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use iceoryx2::prelude::*;
use thiserror::Error;

/// Where iceoryx2 keeps its shared-memory segments.
pub const SHM_DIR: &str = "/dev/shm";
/// iceoryx2's root directory of every run (node and service files, event sockets): on tmpfs, as
/// the segments are. The default `/tmp/iceoryx2/` is on disk here, and its file creation and
/// fsyncs cost a ch6 run 7 % of its wall time (median of 6 side by side).
pub const ROOT_DIR: &str = "/dev/shm/swarm/";

/// Expired publisher connections a subscriber keeps (see `run_config`).
pub const EXPIRED_CONNECTIONS: usize = 8;

/// What can go wrong in the transport layer of a process.
#[derive(Debug, Error)]
pub enum RuntimeError {
    #[error("iceoryx2: {what}: {detail}")]
    Ipc { what: String, detail: String },
    #[error("interrupted (termination requested)")]
    Interrupted,
    #[error("timed out after {secs:.1} s waiting for {what}")]
    Timeout { what: String, secs: f64 },
}

impl RuntimeError {
    pub fn ipc(what: impl Into<String>, e: impl Debug) -> Self {
        RuntimeError::Ipc { what: what.into(), detail: format!("{e:?}") }
    }
}

/// The iceoryx2 config of a run: defaults with the run's own prefix, so concurrent runs and
/// tests never share a service. Keep the prefix short (event sockets live under
/// [`ROOT_DIR`]`<prefix>…` and Unix socket paths are limited to ~107 bytes).
pub fn run_config(prefix: &str) -> Result<Config, RuntimeError> {
    let mut cfg = Config::default();
    cfg.global.prefix = FileName::new(prefix.as_bytes()).map_err(|e| RuntimeError::ipc(format!("prefix `{prefix}`"), e))?;
    // The coordinator cleans up dead nodes itself (after a kill, before a restart), so no node
    // needs to look for dead siblings:
    // - on destruction: a node that cleans up siblings mid-teardown falls back to the global
    //   config (and warns "No config file was loaded");
    // - on creation and on every service open: the check reads and parses the details of every
    //   node of the service, O(N) per open and O(N²) per run. It was 1.5 s of start-up at
    //   N = 100 and about 40 % of an agent's port opening at N = 5.
    cfg.global.node.cleanup_dead_nodes_on_destruction = false;
    cfg.global.node.cleanup_dead_nodes_on_creation = false;
    cfg.global.service.cleanup_dead_nodes_on_open = false;
    // Slots for the connections of publishers that went away with samples unread. Every service
    // of a run has one publisher, replaced only when its agent restarts; the default of 128
    // made each subscriber's creation zero ~100 kB of fresh pages (16 % of an agent's start-up
    // CPU at N = 100).
    cfg.defaults.publish_subscribe.subscriber_expired_connection_buffer = EXPIRED_CONNECTIONS;
    let root = iceoryx2::prelude::Path::new(ROOT_DIR.as_bytes()).map_err(|e| RuntimeError::ipc(format!("root path `{ROOT_DIR}`"), e))?;
    cfg.global.set_root_path(&root);
    Ok(cfg)
}

/// Creates this process's node with the run's config. iceoryx2 does not look at signals
/// (`SignalHandlingMode::Disabled`): termination requests are [`crate::signals`]' flag.
pub fn create_node<S: Service>(cfg: &Config, name: &str) -> Result<Node<S>, RuntimeError> {
    let node_name = NodeName::new(name).map_err(|e| RuntimeError::ipc(format!("node name `{name}`"), e))?;
    crate::topology::retry("node", || {
        NodeBuilder::new().name(&node_name).config(cfg).signal_handling_mode(SignalHandlingMode::Disabled).create::<S>()
    })
}

/// A WaitSet that leaves signals to [`crate::signals`]: its `Interrupt` (EINTR: a stop and
/// continue, any handled signal) means "wait again" unless [`crate::signals::check`] says
/// a termination was requested.
pub fn create_waitset<S: Service>() -> Result<WaitSet<S>, RuntimeError> {
    WaitSetBuilder::new().signal_handling_mode(SignalHandlingMode::Disabled).create::<S>().map_err(|e| RuntimeError::ipc("waitset", e))
}

/// Blocks (1 ms node waits, no spinning) until `ready()` holds or `timeout` passes. An
/// interrupted wait is retried; a termination request ends it with `Interrupted`.
pub fn wait_until<S: Service>(node: &Node<S>, what: &str, timeout: Duration, mut ready: impl FnMut() -> bool) -> Result<(), RuntimeError> {
    let start = Instant::now();
    while !ready() {
        crate::signals::check()?;
        if start.elapsed() >= timeout {
            return Err(RuntimeError::Timeout { what: what.into(), secs: timeout.as_secs_f64() });
        }
        // The only errors are `Interrupt` (EINTR) and, in another signal mode, `TerminationRequest`.
        let _ = node.wait(Duration::from_millis(1));
    }
    Ok(())
}

/// iceoryx2's root directory of a run ([`ROOT_DIR`]).
pub fn root_dir() -> PathBuf {
    PathBuf::from(ROOT_DIR)
}

/// Every file or directory of this prefix in /dev/shm and under the iceoryx2 root.
pub fn leftovers(prefix: &str) -> Vec<PathBuf> {
    let mut out = Vec::new();
    collect(Path::new(SHM_DIR), prefix, false, &mut out);
    collect(&root_dir(), prefix, true, &mut out);
    out
}

fn collect(dir: &Path, prefix: &str, recursive: bool, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for entry in entries.flatten() {
        let path = entry.path();
        let name = entry.file_name();
        if name.to_string_lossy().contains(prefix) {
            out.push(path);
        } else if recursive && entry.file_type().map(|t| t.is_dir()).unwrap_or(false) {
            collect(&path, prefix, true, out);
        }
    }
}

/// Removes every leftover of a run (after all its processes ended and dead-node cleanup ran).
/// Returns how many entries were removed.
pub fn cleanup_prefix(prefix: &str) -> usize {
    let mut removed = 0;
    for path in leftovers(prefix) {
        let res = if path.is_dir() { std::fs::remove_dir_all(&path) } else { std::fs::remove_file(&path) };
        match res {
            Ok(()) => removed += 1,
            Err(e) => tracing::warn!(path = %path.display(), error = %e, "cannot remove leftover"),
        }
    }
    removed
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn config_carries_the_prefix() {
        let cfg = run_config("sw42_").expect("config");
        assert_eq!(cfg.global.prefix.as_bytes(), b"sw42_");
        assert!(run_config("bad/prefix").is_err());
    }

    #[test]
    fn cleanup_removes_a_run_and_nothing_else() {
        let prefix = format!("tc{}_", std::process::id());
        let cfg = run_config(&prefix).expect("config");
        {
            let node = create_node::<ipc::Service>(&cfg, "t").expect("node");
            let t = crate::Topology::new(1, vec![0], 4);
            let _svc = t.command(&node, 1).expect("svc");
        }
        cleanup_prefix(&prefix);
        assert!(leftovers(&prefix).is_empty(), "{:?}", leftovers(&prefix));
    }
}
