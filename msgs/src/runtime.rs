//! Per-run iceoryx2 configuration, node and WaitSet creation (what a run owns, and its clean-up:
//! [`crate::ownership`]; waiting is `swarm_transport`'s).

use std::fmt::Debug;
use std::time::Duration;

use iceoryx2::prelude::*;

/// Where iceoryx2 keeps its shared-memory segments (see [`crate::ownership`]).
pub use crate::ownership::SHM_DIR;
use thiserror::Error;

/// Expired publisher connections a subscriber keeps (see `run_config`).
pub const EXPIRED_CONNECTIONS: usize = 8;

/// What can go wrong in the transport layer of a process.
#[derive(Debug, Error)]
pub enum RuntimeError {
    /// An iceoryx2 call failed.
    #[error("iceoryx2: {what}: {detail}")]
    Ipc {
        /// The port, service or node being created or used.
        what: String,
        /// iceoryx2's error, `Debug`-formatted.
        detail: String,
    },
    /// A termination was requested (SIGINT or SIGTERM).
    #[error("interrupted (termination requested)")]
    Interrupted,
    /// A start-up wait ran out of time.
    #[error("timed out after {secs:.1} s waiting for {what}")]
    Timeout {
        /// What was awaited.
        what: String,
        /// The time limit, s.
        secs: f64,
    },
}

impl RuntimeError {
    /// The [`RuntimeError::Ipc`] for a failed `what`, with iceoryx2's error `e`.
    pub fn ipc(what: impl Into<String>, e: impl Debug) -> Self {
        RuntimeError::Ipc { what: what.into(), detail: format!("{e:?}") }
    }
}

/// The iceoryx2 config of a run: defaults with the run's own prefix and its private root
/// directory (node and service files, event sockets; on tmpfs, as the segments are: under
/// `/tmp` file creation and fsyncs cost a ch6 run 7 % of its wall time), so concurrent runs and
/// tests never share a service. Keep prefix and root short (event sockets live in
/// `<root>/<prefix>…` and Unix socket paths are limited to ~107 bytes).
pub fn run_config(prefix: &str, root: &std::path::Path) -> Result<Config, RuntimeError> {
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
    let shown = root.display();
    let mut text = root.to_string_lossy().into_owned();
    if !text.ends_with('/') {
        text.push('/');
    }
    let root = iceoryx2::prelude::Path::new(text.as_bytes()).map_err(|e| RuntimeError::ipc(format!("root path `{shown}`"), e))?;
    cfg.global.set_root_path(&root);
    Ok(cfg)
}

/// Creates this process's node with the run's config. iceoryx2 does not look at signals
/// (`SignalHandlingMode::Disabled`): termination requests are [`crate::signals`]' flag.
pub fn create_node<S: Service>(cfg: &Config, name: &str) -> Result<Node<S>, RuntimeError> {
    let node_name = NodeName::new(name).map_err(|e| RuntimeError::ipc(format!("node name `{name}`"), e))?;
    retry("node", || NodeBuilder::new().name(&node_name).config(cfg).signal_handling_mode(SignalHandlingMode::Disabled).create::<S>())
}

/// CPU time of the calling thread so far (`CLOCK_THREAD_CPUTIME_ID`: a system call, not a vDSO
/// read, so callers take it only when they log it).
#[allow(unsafe_code)]
pub fn thread_cpu() -> Duration {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime only writes into the timespec we own and pass by valid pointer.
    if unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) } != 0 {
        return Duration::ZERO;
    }
    Duration::new(ts.tv_sec as u64, ts.tv_nsec as u32)
}

/// A WaitSet that leaves signals to [`crate::signals`]: its `Interrupt` (EINTR: a stop and
/// continue, any handled signal) means "wait again" unless [`crate::signals::check`] says
/// a termination was requested.
pub fn create_waitset<S: Service>() -> Result<WaitSet<S>, RuntimeError> {
    WaitSetBuilder::new().signal_handling_mode(SignalHandlingMode::Disabled).create::<S>().map_err(|e| RuntimeError::ipc("waitset", e))
}

/// Attempts of an `open_or_create` on transient errors (concurrent start-up), 20 ms apart.
const OPEN_ATTEMPTS: u32 = 50;

/// Retries an `open_or_create` briefly: concurrent start-up of many processes can report
/// transient states (`SystemInFlux`, a service still being created or cleaned up).
pub fn retry<T, E: Debug>(what: &str, mut f: impl FnMut() -> Result<T, E>) -> Result<T, RuntimeError> {
    let mut attempt = 0;
    loop {
        match f() {
            Ok(v) => return Ok(v),
            Err(e) if attempt + 1 >= OPEN_ATTEMPTS => return Err(RuntimeError::ipc(what, e)),
            Err(e) => {
                tracing::debug!(service = what, attempt, error = ?e, "open_or_create failed, retrying");
                attempt += 1;
                std::thread::sleep(Duration::from_millis(20));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn config_carries_the_prefix_and_root() {
        let cfg = run_config("sw42_", std::path::Path::new("/dev/shm/swarm-0-abc")).expect("config");
        assert_eq!(cfg.global.prefix.as_bytes(), b"sw42_");
        assert_eq!(cfg.global.root_path().as_bytes(), b"/dev/shm/swarm-0-abc/");
        assert!(run_config("bad/prefix", std::path::Path::new("/dev/shm/x")).is_err());
    }
}
