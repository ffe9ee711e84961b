//! The coordinator's side of `--hosts` (issue 14): one [`HostLink`] per launcher, reached over
//! the run's Zenoh router, and the [`Placement`] that starts each placed process through it.
//! A host whose launcher token vanishes (its link is silent for Zenoh's lease) is lost: its
//! processes are reported lost with it, never waited on.

use std::collections::HashMap;
use std::os::unix::process::ExitStatusExt;
use std::process::ExitStatus;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

use swarm_transport_zenoh::zenoh::liveliness::LivelinessToken;
use swarm_transport_zenoh::zenoh::pubsub::Subscriber;
use swarm_transport_zenoh::zenoh::sample::SampleKind;
use swarm_transport_zenoh::zenoh::{Session, Wait as _};

use crate::children::{RemoteProc, RemoteSpawner, Role};
use crate::hosts::{Host, Hosts};
use crate::launch_protocol::{key, Exit, Signal, Start, Started};
use crate::CoordError;

/// How long a launcher may take to be reached, and to answer a start.
const REACH: Duration = Duration::from_secs(10);

/// One launcher, as the coordinator sees it.
#[derive(Debug)]
pub struct HostLink {
    name: String,
    session: Session,
    run: String,
    exits: Arc<Mutex<HashMap<u32, i32>>>,
    alive: Arc<AtomicBool>,
    _subs: Vec<Subscriber<()>>,
}

impl HostLink {
    /// Waits (up to [`REACH`]) for launcher `h` to be reachable through `session`.
    pub fn connect(session: &Session, run: &str, h: &Host) -> Result<Arc<Self>, CoordError> {
        let alive = Arc::new(AtomicBool::new(false));
        let flag = alive.clone();
        let token = session
            .liveliness()
            .declare_subscriber(key(&h.name, "alive"))
            .history(true)
            .callback(move |s| flag.store(s.kind() == SampleKind::Put, Ordering::Release))
            .wait()
            .map_err(|e| CoordError::Failed(format!("host {}: {e}", h.name)))?;
        let exits: Arc<Mutex<HashMap<u32, i32>>> = Arc::default();
        let (sink, this_run) = (exits.clone(), run.to_owned());
        let exit = session
            .declare_subscriber(key(&h.name, "exit"))
            .callback(move |s| {
                if let Ok(e) = serde_json::from_slice::<Exit>(&s.payload().to_bytes()) {
                    if e.run == this_run {
                        sink.lock().unwrap_or_else(PoisonError::into_inner).insert(e.pid, e.status);
                    }
                }
            })
            .wait()
            .map_err(|e| CoordError::Failed(format!("host {}: {e}", h.name)))?;
        let start = Instant::now();
        while !alive.load(Ordering::Acquire) {
            if start.elapsed() > REACH {
                return Err(CoordError::Failed(format!(
                    "host {}: no launcher answers at {} within {} s (is `coordinator launcher --listen {} --name {}` running there?)",
                    h.name,
                    h.launcher,
                    REACH.as_secs(),
                    h.launcher,
                    h.name
                )));
            }
            swarm_msgs::signals::check()?;
            std::thread::sleep(Duration::from_millis(5));
        }
        Ok(Arc::new(HostLink { name: h.name.clone(), session: session.clone(), run: run.into(), exits, alive, _subs: vec![token, exit] }))
    }

    /// Asks the launcher to start a process; its pid.
    fn start(&self, req: &Start) -> std::io::Result<u32> {
        let fail = |why: String| std::io::Error::other(format!("host {}: {why}", self.name));
        let body = serde_json::to_vec(req).map_err(|e| fail(e.to_string()))?;
        let replies = self.session.get(key(&self.name, "start")).payload(body).timeout(REACH).wait().map_err(|e| fail(e.to_string()))?;
        let reply = replies.recv().map_err(|_| fail(format!("the launcher did not answer within {} s", REACH.as_secs())))?;
        let sample = reply.into_result().map_err(|e| fail(format!("{e:?}")))?;
        match serde_json::from_slice::<Started>(&sample.payload().to_bytes()) {
            Ok(Started::Pid(pid)) => Ok(pid),
            Ok(Started::Failed(why)) => Err(fail(why)),
            Err(e) => Err(fail(format!("bad answer: {e}"))),
        }
    }

    /// Whether the launcher is still reachable.
    pub fn alive(&self) -> bool {
        self.alive.load(Ordering::Acquire)
    }
}

/// A process a launcher runs.
#[derive(Debug)]
pub struct RemoteChild {
    host: Arc<HostLink>,
    pid: u32,
}

impl RemoteProc for RemoteChild {
    fn pid(&self) -> u32 {
        self.pid
    }

    fn host(&self) -> &str {
        &self.host.name
    }

    fn signal(&self, sig: i32) {
        let body = serde_json::to_vec(&Signal { run: self.host.run.clone(), pid: self.pid, sig }).unwrap_or_default();
        if let Err(e) = self.host.session.put(key(&self.host.name, "signal"), body).wait() {
            tracing::warn!(host = %self.host.name, pid = self.pid, sig, error = %e, "cannot send a signal");
        }
    }

    fn try_wait(&mut self) -> Option<(ExitStatus, bool)> {
        if let Some(raw) = self.host.exits.lock().unwrap_or_else(PoisonError::into_inner).get(&self.pid) {
            return Some((ExitStatus::from_raw(*raw), false));
        }
        (!self.host.alive()).then(|| (ExitStatus::from_raw(libc::SIGKILL), true))
    }
}

/// Which host runs what, and how to start it there.
#[derive(Debug)]
pub struct Placement {
    hosts: Hosts,
    links: HashMap<String, Arc<HostLink>>,
    run: String,
    scenario: String,
    _token: LivelinessToken,
}

impl Placement {
    /// Reaches every launcher of `hosts` through the router's `session`.
    pub fn connect(session: &Session, run: &str, hosts: Hosts, scenario_json: String) -> Result<Self, CoordError> {
        let _token = crate::launcher::declare_run(session, run)?;
        let links =
            hosts.hosts.iter().map(|h| HostLink::connect(session, run, h).map(|l| (h.name.clone(), l))).collect::<Result<_, _>>()?;
        Ok(Placement { hosts, links, run: run.into(), scenario: scenario_json, _token })
    }

    fn host(&self, role: Role) -> Option<&Host> {
        match role {
            Role::World => self.hosts.world_host(),
            Role::Agent(i) => self.hosts.agent_host(i),
        }
    }
}

impl RemoteSpawner for Placement {
    fn places(&self, role: Role) -> bool {
        self.host(role).is_some()
    }

    fn spawn(&self, role: Role, rejoin: Option<u64>) -> std::io::Result<Box<dyn RemoteProc>> {
        let h = self.host(role).ok_or_else(|| std::io::Error::other(format!("{role} is not placed on another host")))?;
        let link = self.links.get(&h.name).ok_or_else(|| std::io::Error::other(format!("host {} is not connected", h.name)))?;
        let agent = match role {
            Role::World => None,
            Role::Agent(i) => Some(i),
        };
        let req = Start { run: self.run.clone(), scenario: self.scenario.clone(), router: self.hosts.router.clone(), agent, rejoin };
        let pid = link.start(&req)?;
        Ok(Box::new(RemoteChild { host: link.clone(), pid }))
    }
}
