//! `coordinator launcher --listen ENDPOINT --name NAME`: one host's share of runs placed with
//! `--hosts` (issue 14). It listens for the coordinator's router, starts the processes it is
//! asked for (this same executable, as the coordinator would), forwards signals to them,
//! reports every exit, and stops a run's processes when that run's coordinator is gone. It
//! writes only into a directory of its own, removed when it exits.

use std::collections::HashSet;
use std::os::unix::process::ExitStatusExt;
use std::path::PathBuf;
use std::process::Child;
use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

use crossbeam::channel::{self, Receiver, Sender};
use swarm_transport_zenoh::zenoh::sample::SampleKind;
use swarm_transport_zenoh::zenoh::Wait as _;
use swarm_transport_zenoh::{config, Place};

use crate::children::{send_signal, ChildEnv, Handle, Launcher, Role};
use crate::cli::LauncherArgs;
use crate::launch_protocol::{key, run_token, Exit, Signal, Start, Started};
use crate::CoordError;

/// How long a stopped run's processes get between SIGTERM and SIGKILL.
const STOP_GRACE: Duration = Duration::from_secs(2);

struct Running {
    run: String,
    pid: u32,
    child: Child,
    /// When it was asked to stop (its run's coordinator is gone).
    stopping: Option<Instant>,
}

type Request = (Start, Sender<Started>);

/// Runs the launcher until SIGINT or SIGTERM.
pub fn run(args: &LauncherArgs) -> Result<(), CoordError> {
    swarm_msgs::signals::install()?;
    let zerr = |what: &str, e: swarm_transport_zenoh::zenoh::Error| CoordError::Failed(format!("launcher {}: {what}: {e}", args.name));
    let session = swarm_transport_zenoh::zenoh::open(config(&Place::Peer(vec![args.listen.clone()]))?)
        .wait()
        .map_err(|e| zerr("cannot listen", e))?;
    let _alive = session.liveliness().declare_token(key(&args.name, "alive")).wait().map_err(|e| zerr("token", e))?;
    let live_runs: Arc<Mutex<HashSet<String>>> = Arc::default();
    let sink = live_runs.clone();
    let _runs = session
        .liveliness()
        .declare_subscriber("swarm/launcher-runs/*")
        .history(true)
        .callback(move |s| {
            let run = s.key_expr().as_str().rsplit('/').next().unwrap_or_default().to_owned();
            let mut live = sink.lock().unwrap_or_else(PoisonError::into_inner);
            match s.kind() {
                SampleKind::Put => live.insert(run),
                SampleKind::Delete => live.remove(&run),
            };
        })
        .wait()
        .map_err(|e| zerr("run tokens", e))?;
    let (tx, rx) = channel::unbounded::<Request>();
    let _start = session
        .declare_queryable(key(&args.name, "start"))
        .callback(move |q| {
            let body = q.payload().map(|p| p.to_bytes().into_owned()).unwrap_or_default();
            let answer = match serde_json::from_slice::<Start>(&body) {
                // Processes are started by the main thread: a child's parent-death signal
                // follows the thread that forked it, and Zenoh's threads may come and go.
                Ok(start) => {
                    let (back, answer) = channel::bounded(1);
                    let _ = tx.send((start, back));
                    answer.recv_timeout(Duration::from_secs(10)).unwrap_or_else(|_| Started::Failed("the launcher did not answer".into()))
                }
                Err(e) => Started::Failed(format!("bad start request: {e}")),
            };
            let _ = q.reply(q.key_expr().clone(), serde_json::to_vec(&answer).unwrap_or_default()).wait();
        })
        .wait()
        .map_err(|e| zerr("start queryable", e))?;
    let signals: Arc<Mutex<Vec<Signal>>> = Arc::default();
    let inbox = signals.clone();
    let _signal = session
        .declare_subscriber(key(&args.name, "signal"))
        .callback(move |s| {
            if let Ok(sig) = serde_json::from_slice::<Signal>(&s.payload().to_bytes()) {
                inbox.lock().unwrap_or_else(PoisonError::into_inner).push(sig);
            }
        })
        .wait()
        .map_err(|e| zerr("signal subscriber", e))?;
    let dir = std::env::temp_dir().join(format!("swarm-launcher-{}-{}", args.name, std::process::id()));
    eprintln!("launcher {}: listening on {} (files in {})", args.name, args.listen, dir.display());
    let mut host = HostState { name: args.name.clone(), dir, running: Vec::new(), seen: HashSet::new() };
    let result = host.serve(&session, &rx, &signals, &live_runs);
    host.stop_all();
    let _ = std::fs::remove_dir_all(&host.dir);
    result
}

struct HostState {
    name: String,
    dir: PathBuf,
    running: Vec<Running>,
    /// Runs this launcher started processes for (their token was live then).
    seen: HashSet<String>,
}

impl HostState {
    fn serve(
        &mut self,
        session: &swarm_transport_zenoh::zenoh::Session,
        rx: &Receiver<Request>,
        signals: &Mutex<Vec<Signal>>,
        live: &Mutex<HashSet<String>>,
    ) -> Result<(), CoordError> {
        loop {
            if swarm_msgs::signals::check().is_err() {
                return Ok(());
            }
            if let Ok((start, back)) = rx.recv_timeout(Duration::from_millis(5)) {
                let _ = back.send(self.start(start));
            }
            for s in std::mem::take(&mut *signals.lock().unwrap_or_else(PoisonError::into_inner)) {
                if self.running.iter().any(|r| r.run == s.run && r.pid == s.pid) {
                    send_signal(s.pid, s.sig);
                }
            }
            let live = live.lock().unwrap_or_else(PoisonError::into_inner).clone();
            self.stop_orphans(&live);
            self.report_exits(session);
        }
    }

    fn start(&mut self, s: Start) -> Started {
        let dir = self.dir.join(&s.run);
        let path = dir.join("scenario.resolved.json");
        // Written once per run and renamed into place: a process of the run may be reading it.
        let tmp = dir.join("scenario.resolved.json.tmp");
        let write =
            || std::fs::create_dir_all(&dir).and_then(|_| std::fs::write(&tmp, &s.scenario)).and_then(|_| std::fs::rename(&tmp, &path));
        if !path.exists() {
            if let Err(e) = write() {
                return Started::Failed(format!("{}: {e}", path.display()));
            }
        }
        let exe = match std::env::current_exe() {
            Ok(exe) => exe,
            Err(e) => return Started::Failed(format!("cannot locate the executable: {e}")),
        };
        let env = ChildEnv {
            launcher: Launcher::SelfExe(exe),
            scenario: path,
            prefix: s.run.clone(),
            root: dir,
            lock_fd: -1,
            zenoh: Some(s.router.clone()),
            remote: None,
        };
        let role = s.agent.map_or(Role::World, Role::Agent);
        match env.start(role, s.rejoin) {
            Ok(Handle::Local(child)) => {
                let pid = child.id();
                tracing::info!(host = %self.name, run = %s.run, %role, pid, "started");
                self.seen.insert(s.run.clone());
                self.running.push(Running { run: s.run, pid, child, stopping: None });
                Started::Pid(pid)
            }
            Ok(Handle::Remote(_)) => Started::Failed("a launcher starts local processes only".into()),
            Err(e) => Started::Failed(e.to_string()),
        }
    }

    /// SIGTERM, then SIGKILL, to the processes of runs whose coordinator is gone.
    fn stop_orphans(&mut self, live: &HashSet<String>) {
        for r in self.running.iter_mut().filter(|r| self.seen.contains(&r.run) && !live.contains(&r.run)) {
            match r.stopping {
                None => {
                    tracing::warn!(host = %self.name, run = %r.run, pid = r.pid, "the run's coordinator is gone: stopping its process");
                    send_signal(r.pid, libc::SIGCONT);
                    send_signal(r.pid, libc::SIGTERM);
                    r.stopping = Some(Instant::now());
                }
                Some(t) if t.elapsed() > STOP_GRACE => {
                    let _ = r.child.kill();
                }
                Some(_) => {}
            }
        }
    }

    fn report_exits(&mut self, session: &swarm_transport_zenoh::zenoh::Session) {
        let mut done = Vec::new();
        for (n, r) in self.running.iter_mut().enumerate() {
            if let Ok(Some(status)) = r.child.try_wait() {
                let exit = Exit { run: r.run.clone(), pid: r.pid, status: status.into_raw() };
                let _ = session.put(key(&self.name, "exit"), serde_json::to_vec(&exit).unwrap_or_default()).wait();
                done.push(n);
            }
        }
        for n in done.into_iter().rev() {
            let r = self.running.remove(n);
            if !self.running.iter().any(|o| o.run == r.run) {
                let _ = std::fs::remove_dir_all(self.dir.join(&r.run));
            }
        }
    }

    fn stop_all(&mut self) {
        let runs: HashSet<String> = self.running.iter().map(|r| r.run.clone()).collect();
        for r in &self.running {
            send_signal(r.pid, libc::SIGCONT);
            send_signal(r.pid, libc::SIGTERM);
        }
        let start = Instant::now();
        while self.running.iter_mut().any(|r| r.child.try_wait().ok().flatten().is_none()) && start.elapsed() < STOP_GRACE {
            std::thread::sleep(Duration::from_millis(10));
        }
        for r in &mut self.running {
            let _ = r.child.kill();
            let _ = r.child.wait();
        }
        tracing::info!(host = %self.name, runs = runs.len(), "launcher stopped");
    }
}

/// The run's token for its launchers; they stop its processes when it vanishes.
pub fn declare_run(
    session: &swarm_transport_zenoh::zenoh::Session,
    run: &str,
) -> Result<swarm_transport_zenoh::zenoh::liveliness::LivelinessToken, CoordError> {
    session.liveliness().declare_token(run_token(run)).wait().map_err(|e| CoordError::Failed(format!("run token: {e}")))
}
