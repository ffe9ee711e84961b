//! A child process of the run, on this host (a `std::process::Child`) or on another one (a
//! process a host's launcher started, seen through [`RemoteProc`]): the same four operations
//! either way, so supervision, process faults and the stop path are written once.

use std::os::unix::process::ExitStatusExt;
use std::process::{Child, ExitStatus};
use std::time::{Duration, Instant};

use crate::children::{send_signal, Role};

/// A process that a launcher on another host runs for this run.
pub trait RemoteProc: std::fmt::Debug + Send {
    /// Its pid on its host.
    fn pid(&self) -> u32;
    /// Its host's name.
    fn host(&self) -> &str;
    /// Sends it `sig` (through its launcher).
    fn signal(&self, sig: i32);
    /// Its exit status once its launcher reported it, or — when the host is gone — a SIGKILL
    /// status and `true` (lost with its host).
    fn try_wait(&mut self) -> Option<(ExitStatus, bool)>;
}

/// Starts the processes that `--hosts` places on other hosts.
pub trait RemoteSpawner: std::fmt::Debug + Send + Sync {
    /// Whether `role` runs on another host.
    fn places(&self, role: Role) -> bool;
    /// Starts `role` there (`rejoin`: a restarted agent's first tick).
    fn spawn(&self, role: Role, rejoin: Option<u64>) -> std::io::Result<Box<dyn RemoteProc>>;
}

/// How long a stopped remote process may take to be reported reaped.
const REMOTE_REAP: Duration = Duration::from_secs(5);

/// One child.
#[derive(Debug)]
pub enum Handle {
    /// On this host.
    Local(Child),
    /// On another host.
    Remote(Box<dyn RemoteProc>),
}

impl Handle {
    /// Its pid (on its own host).
    pub fn id(&self) -> u32 {
        match self {
            Handle::Local(c) => c.id(),
            Handle::Remote(r) => r.pid(),
        }
    }

    /// The host it runs on, if not this one.
    pub fn host(&self) -> Option<&str> {
        match self {
            Handle::Local(_) => None,
            Handle::Remote(r) => Some(r.host()),
        }
    }

    /// "pid 1234" or "pid 1234 on b".
    pub fn place(&self) -> String {
        match self {
            Handle::Local(c) => format!("pid {}", c.id()),
            Handle::Remote(r) => format!("pid {} on {}", r.pid(), r.host()),
        }
    }

    /// Sends `sig`.
    pub fn signal(&self, sig: i32) {
        match self {
            Handle::Local(c) => send_signal(c.id(), sig),
            Handle::Remote(r) => r.signal(sig),
        }
    }

    /// Its status if it has exited (reaped), and whether it was lost with its host.
    pub fn try_wait(&mut self) -> Option<(ExitStatus, bool)> {
        match self {
            Handle::Local(c) => c.try_wait().ok().flatten().map(|s| (s, false)),
            Handle::Remote(r) => r.try_wait(),
        }
    }

    /// SIGKILL, then its status.
    pub fn kill_and_reap(&mut self) -> Option<ExitStatus> {
        match self {
            Handle::Local(c) => {
                let _ = c.kill();
                c.wait().ok()
            }
            Handle::Remote(r) => {
                r.signal(libc::SIGKILL);
                let start = Instant::now();
                loop {
                    if let Some((s, _)) = r.try_wait() {
                        return Some(s);
                    }
                    if start.elapsed() > REMOTE_REAP {
                        // Its launcher never answered: count it as killed, never wait for ever.
                        return Some(ExitStatus::from_raw(libc::SIGKILL));
                    }
                    std::thread::sleep(Duration::from_millis(5));
                }
            }
        }
    }
}
