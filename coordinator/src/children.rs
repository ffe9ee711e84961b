//! The run's child processes: spawn, supervise, stop.

use std::os::unix::process::ExitStatusExt;
use std::path::PathBuf;
use std::process::{ExitStatus, Stdio};

pub use crate::child_handle::{Handle, RemoteProc, RemoteSpawner};
use std::time::{Duration, Instant};

/// Which process a child is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    World,
    Agent(usize),
}

impl std::fmt::Display for Role {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Role::World => write!(f, "world"),
            Role::Agent(i) => write!(f, "agent {i}"),
        }
    }
}

/// One child process.
#[derive(Debug)]
pub struct Proc {
    pub role: Role,
    pub child: Handle,
    pub status: Option<ExitStatus>,
    /// Ended on purpose by a process fault of the scenario (its exit status is no failure).
    pub retired: bool,
    /// Lost with its host (`--hosts`): the host stopped answering.
    pub lost: bool,
}

impl Proc {
    fn new(role: Role, child: Handle) -> Self {
        Proc { role, child, status: None, retired: false, lost: false }
    }

    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// "agent 3 (pid 1234)", "agent 3 (pid 1234 on b)".
    pub fn label(&self) -> String {
        format!("{} ({})", self.role, self.child.place())
    }
}

/// All children of a run.
#[derive(Debug, Default)]
pub struct Children {
    pub procs: Vec<Proc>,
    /// How to start an agent again (restart faults).
    respawn: Option<ChildEnv>,
}

/// How children are started: this executable, with the hidden subcommands `world` and `agent`,
/// so the children are always the same build as the coordinator.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Launcher {
    SelfExe(PathBuf),
}

impl Launcher {
    /// The command line of the world (`"world"`) or an agent (`"agent"`).
    pub fn command(&self, role: &str) -> (std::process::Command, String) {
        let Launcher::SelfExe(exe) = self;
        let mut cmd = std::process::Command::new(exe);
        cmd.arg(role);
        (cmd, format!("{} {role}", exe.display()))
    }
}

impl ChildEnv {
    /// Starts `role` (`rejoin`: a restarted agent's first tick) where `--hosts` places it.
    pub fn start(&self, role: Role, rejoin: Option<u64>) -> std::io::Result<Handle> {
        if let Some(remote) = self.remote.as_ref().filter(|r| r.places(role)) {
            return remote.spawn(role, rejoin).map(Handle::Remote);
        }
        let (mut cmd, shown) = self.command(if role == Role::World { "world" } else { "agent" });
        if let Role::Agent(i) = role {
            cmd.arg("--id").arg(i.to_string());
        }
        if let Some(k) = rejoin {
            cmd.arg("--rejoin").arg(k.to_string());
        }
        let verb = if rejoin.is_some() { "restart" } else { "start" };
        cmd.spawn().map(Handle::Local).map_err(|e| std::io::Error::new(e.kind(), format!("cannot {verb} {shown}: {e}")))
    }
}

/// What every child of a run is started with.
#[derive(Debug, Clone)]
pub struct ChildEnv {
    pub launcher: Launcher,
    /// The resolved scenario (JSON).
    pub scenario: PathBuf,
    pub prefix: String,
    /// The run's private iceoryx2 root.
    pub root: PathBuf,
    /// The run's lock (`swarm_msgs::RunLock::raw_fd`): every child keeps it open, so the prefix
    /// stays taken until the last process of the run is gone.
    pub lock_fd: i32,
    /// The run's Zenoh router, for `--transport zenoh` (`None`: shared memory).
    pub zenoh: Option<String>,
    /// Who starts the processes `--hosts` places on other hosts.
    pub remote: Option<std::sync::Arc<dyn RemoteSpawner>>,
}

impl ChildEnv {
    /// The command of a child (`"world"` or `"agent"`) with the run's arguments. The lock
    /// descriptor is kept open across exec; the child asks the kernel for SIGTERM when the
    /// coordinator dies, and exits at once if it already has (`swarm_msgs::supervisor`).
    pub(crate) fn command(&self, role: &str) -> (std::process::Command, String) {
        let (mut cmd, shown) = self.launcher.command(role);
        cmd.arg("--scenario").arg(&self.scenario).arg("--prefix").arg(&self.prefix).arg("--root").arg(&self.root);
        if let Some(router) = &self.zenoh {
            cmd.arg("--zenoh").arg(router);
        }
        cmd.stdin(Stdio::null()).stdout(Stdio::null()).stderr(Stdio::inherit());
        // The child binds itself to us (`swarm_msgs::supervisor`): no pre_exec hook, so the
        // spawn is a posix_spawn, not a fork of this process's page tables.
        cmd.env(swarm_msgs::supervisor::SUPERVISOR_ENV, std::process::id().to_string());
        keep_across_exec(self.lock_fd);
        (cmd, shown)
    }
}

/// Clears close-on-exec on the run's lock, so every child inherits it (the lock is held until the
/// last process of the run is gone). Idempotent; `fd < 0`: no lock (a launcher's children).
#[allow(unsafe_code)]
fn keep_across_exec(fd: i32) {
    if fd >= 0 {
        // SAFETY: fcntl on an integer descriptor; F_SETFD with 0 only clears FD_CLOEXEC.
        let _ = unsafe { libc::fcntl(fd, libc::F_SETFD, 0) };
    }
}

/// Human-readable exit status: "exited with status 3", "was killed by signal 9 (SIGKILL)".
pub fn describe(status: ExitStatus) -> String {
    if let Some(code) = status.code() {
        return format!("exited with status {code}");
    }
    match status.signal() {
        Some(sig) => format!("was killed by signal {sig} ({})", signal_name(sig)),
        None => format!("ended with {status}"),
    }
}

fn signal_name(sig: i32) -> &'static str {
    match sig {
        libc::SIGKILL => "SIGKILL",
        libc::SIGTERM => "SIGTERM",
        libc::SIGINT => "SIGINT",
        libc::SIGQUIT => "SIGQUIT",
        libc::SIGHUP => "SIGHUP",
        libc::SIGSEGV => "SIGSEGV",
        libc::SIGABRT => "SIGABRT",
        libc::SIGBUS => "SIGBUS",
        libc::SIGFPE => "SIGFPE",
        libc::SIGILL => "SIGILL",
        libc::SIGTRAP => "SIGTRAP",
        libc::SIGSYS => "SIGSYS",
        libc::SIGPIPE => "SIGPIPE",
        libc::SIGALRM => "SIGALRM",
        libc::SIGUSR1 => "SIGUSR1",
        libc::SIGUSR2 => "SIGUSR2",
        libc::SIGXCPU => "SIGXCPU",
        libc::SIGXFSZ => "SIGXFSZ",
        libc::SIGPROF => "SIGPROF",
        libc::SIGVTALRM => "SIGVTALRM",
        _ => "signal",
    }
}

/// Sends `sig` to `pid`. `Children` signals its own unreaped children (a pid that cannot have
/// been recycled); `clean` signals the orphans it has just found by their `--prefix`.
#[allow(unsafe_code)]
pub(crate) fn send_signal(pid: u32, sig: i32) {
    // SAFETY: kill(2) has no memory-safety preconditions.
    let _ = unsafe { libc::kill(pid as libc::pid_t, sig) };
}

impl Children {
    /// Spawns the world and M agents of the run.
    pub fn spawn(env: &ChildEnv, m: usize) -> std::io::Result<Self> {
        let mut children = Children { procs: Vec::new(), respawn: Some(env.clone()) };
        for role in std::iter::once(Role::World).chain((1..=m).map(Role::Agent)) {
            match env.start(role, None) {
                Ok(child) => children.procs.push(Proc::new(role, child)),
                Err(e) => {
                    children.stop(Duration::from_millis(200));
                    return Err(e);
                }
            }
        }
        Ok(children)
    }

    /// The live process of agent `i`, if any.
    pub fn agent(&self, i: usize) -> Option<usize> {
        self.procs.iter().position(|p| p.role == Role::Agent(i) && p.status.is_none())
    }

    /// Process fault: SIGKILL agent `i`, reap it and mark it retired. Returns whether it was alive.
    pub fn kill_agent(&mut self, i: usize) -> bool {
        let Some(n) = self.agent(i) else { return false };
        let p = &mut self.procs[n];
        p.status = p.child.kill_and_reap();
        p.retired = true;
        true
    }

    /// Process fault: SIGSTOP agent `i` (it hangs until someone kills it).
    pub fn stop_agent(&mut self, i: usize) -> bool {
        let Some(n) = self.agent(i) else { return false };
        self.procs[n].child.signal(libc::SIGSTOP);
        true
    }

    /// Process fault: starts agent `i` again, serving from tick `first_tick` (`--rejoin`).
    pub fn respawn_agent(&mut self, i: usize, first_tick: u64) -> std::io::Result<()> {
        let Some(env) = &self.respawn else { return Err(std::io::Error::other("nothing to respawn from")) };
        let child = env.start(Role::Agent(i), Some(first_tick))?;
        self.procs.push(Proc::new(Role::Agent(i), child));
        Ok(())
    }

    /// The first child found to have exited since the last call (reaps it).
    pub fn poll(&mut self) -> Option<usize> {
        (0..self.procs.len()).find(|&n| self.reap(n))
    }

    /// Whether child `n` has just been seen to exit (reaped: its status, and whether it was lost
    /// with its host, are recorded).
    pub fn reap(&mut self, n: usize) -> bool {
        let Some(p) = self.procs.get_mut(n).filter(|p| p.status.is_none()) else { return false };
        let Some((status, lost)) = p.child.try_wait() else { return false };
        (p.status, p.lost) = (Some(status), lost);
        true
    }

    /// Every child seen to exit within `grace` (reaped; polled every 5 ms).
    pub fn reap_within(&mut self, grace: Duration) -> Vec<usize> {
        let start = Instant::now();
        let mut out = Vec::new();
        loop {
            while let Some(i) = self.poll() {
                out.push(i);
            }
            if self.all_exited() || start.elapsed() >= grace {
                return out;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
    }

    pub fn all_exited(&self) -> bool {
        self.procs.iter().all(|p| p.status.is_some())
    }

    /// Waits up to `timeout` for every child to exit on its own; true if all did.
    pub fn wait_all(&mut self, timeout: Duration) -> bool {
        let start = Instant::now();
        loop {
            while self.poll().is_some() {}
            if self.all_exited() {
                return true;
            }
            if start.elapsed() >= timeout {
                return false;
            }
            std::thread::sleep(Duration::from_millis(2));
        }
    }

    /// SIGTERM to every live child, SIGKILL after `grace`, then reap all.
    pub fn stop(&mut self, grace: Duration) {
        for p in self.procs.iter().filter(|p| p.status.is_none()) {
            // A stopped (hung) child cannot act on SIGTERM until it is continued.
            p.child.signal(libc::SIGCONT);
            p.child.signal(libc::SIGTERM);
        }
        if self.wait_all(grace) {
            return;
        }
        for p in self.procs.iter_mut().filter(|p| p.status.is_none()) {
            p.status = p.child.kill_and_reap();
        }
    }

    /// `pids.json`: which pid is which process (tests and operators use it).
    pub fn pids_json(&self, prefix: &str) -> serde_json::Value {
        let agents: serde_json::Map<String, serde_json::Value> = self
            .procs
            .iter()
            .filter(|p| !p.retired)
            .filter_map(|p| match p.role {
                Role::Agent(i) => Some((i.to_string(), serde_json::json!(p.pid()))),
                Role::World => None,
            })
            .collect();
        let world = self.procs.iter().find(|p| p.role == Role::World).map(Proc::pid);
        serde_json::json!({ "prefix": prefix, "coordinator": std::process::id(), "world": world, "agents": agents })
    }
}

impl Drop for Children {
    /// Never leave a child behind, whatever path the coordinator takes out.
    fn drop(&mut self) {
        if !self.all_exited() {
            self.stop(Duration::from_millis(500));
        }
    }
}
