#![warn(missing_docs)]
//! The transport seam ([`swarm_transport::Transport`]) over Zenoh, for runs whose processes do
//! not share one machine's memory.
//!
//! * The same typed channels and event channels as the iceoryx2 transport, from the same
//!   [`swarm_transport::Topology`], as key expressions under the run's root ([`keys`]).
//! * A message is one sealed codec frame (`swarm_msgs::codec::encode_sealed`: magic, version,
//!   bincode body, checksum): a frame damaged on the way is dropped and counted, never decoded.
//! * Puts never block (congestion control `Drop`, the largest queues): the lockstep bounds what
//!   is in flight far below a link's queue, as it bounds the iceoryx2 buffers, so a healthy run
//!   loses nothing and its bytes do not depend on the transport; only a link to a peer that is
//!   gone fills up, and it must not stall everyone else's traffic.
//! * One router, in the coordinator; every other process is a client of it. All traffic of a
//!   run then crosses one hop in the order it was sent, so a message that caused another is
//!   always delivered first (as with shared memory).
//! * Who is connected (`readers`, `writers`, `listeners`) is counted from liveliness tokens,
//!   which vanish with a dead process or an unreachable host ([`presence`]).

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Duration;

use swarm_msgs::RuntimeError;
use swarm_transport::{Channel, EventChannel, Transport, Wire};
use zenoh::liveliness::LivelinessToken;
use zenoh::pubsub::Subscriber;
use zenoh::{Session, Wait as _};

pub mod keys;
pub mod netstats;
pub mod ports;
pub mod presence;
pub mod wait;

pub use keys::Keys;
pub use ports::{ZenohListener, ZenohNotifier, ZenohPublisher, ZenohSubscriber};
pub use wait::{Doorbell, ZenohWaiter};
/// The Zenoh crate this transport is built on (for its users' control traffic, e.g. the launchers).
pub use zenoh;

use keys::Role;
use presence::Presence;

/// How long a link may stay silent before its peer counts as gone (Zenoh's lease), ms: a host
/// that disappears loses its tokens within this time.
pub const LEASE_MS: u64 = 1000;

/// Where a process's session sits in the run.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Place {
    /// The run's router, listening on `listen` and connecting to `connect` (the hosts'
    /// launchers, so that it can reach them).
    Router {
        /// Endpoints it listens on.
        listen: Vec<String>,
        /// Endpoints it connects to.
        connect: Vec<String>,
    },
    /// A client of the router at these endpoints.
    Client(Vec<String>),
    /// A peer listening on these endpoints for the router to connect to (a host's launcher).
    Peer(Vec<String>),
}

/// One process's Zenoh session in a run.
#[derive(Clone)]
pub struct Zenoh {
    session: Session,
    keys: Keys,
    presence: Arc<Presence>,
    bell: Arc<Doorbell>,
    ports: Arc<AtomicU64>,
    /// The process's port ids start with this (its name and session id).
    owner: String,
    /// The process's name (`world`, `agent-3`, `coordinator`).
    name: String,
    parent: u32,
    _live: Arc<Subscriber<()>>,
}

fn json_list(v: &[String]) -> String {
    let quoted: Vec<String> = v.iter().map(|s| format!("{s:?}")).collect();
    format!("[{}]", quoted.join(","))
}

/// The session configuration of `place`: no scouting (the endpoints are given), a short lease.
pub fn config(place: &Place) -> Result<zenoh::Config, RuntimeError> {
    let mut c = zenoh::Config::default();
    let set = |c: &mut zenoh::Config, k: &str, v: &str| c.insert_json5(k, v).map_err(|e| RuntimeError::ipc(format!("zenoh config {k}"), e));
    set(&mut c, "scouting/multicast/enabled", "false")?;
    set(&mut c, "transport/link/tx/lease", &LEASE_MS.to_string())?;
    // The largest queues Zenoh allows: the lockstep bounds what is in flight far below them, so
    // only a link whose peer is gone ever fills up (see `ports`).
    set(
        &mut c,
        "transport/link/tx/queue/size",
        "{control: 2, real_time: 2, interactive_high: 2, interactive_low: 2, data_high: 16, data: 16, data_low: 16, background: 4}",
    )?;
    match place {
        Place::Router { listen, connect } => {
            set(&mut c, "mode", r#""router""#)?;
            set(&mut c, "listen/endpoints", &json_list(listen))?;
            set(&mut c, "connect/endpoints", &json_list(connect))?;
        }
        Place::Client(connect) => {
            set(&mut c, "mode", r#""client""#)?;
            set(&mut c, "scouting/gossip/enabled", "false")?;
            set(&mut c, "listen/endpoints", "[]")?;
            set(&mut c, "connect/endpoints", &json_list(connect))?;
            set(&mut c, "connect/timeout_ms", "10000")?;
        }
        Place::Peer(listen) => {
            set(&mut c, "mode", r#""peer""#)?;
            set(&mut c, "listen/endpoints", &json_list(listen))?;
        }
    }
    Ok(c)
}

impl Zenoh {
    /// The session of process `name` in the run `run` (its prefix), at `place`.
    pub fn open(run: &str, name: &str, place: &Place) -> Result<Self, RuntimeError> {
        let session = zenoh::open(config(place)?).wait().map_err(|e| RuntimeError::ipc(format!("zenoh session of {name}"), e))?;
        let keys = Keys::new(run);
        let presence = Presence::shared();
        let sink = presence.clone();
        let live = session
            .liveliness()
            .declare_subscriber(keys.all_live())
            .history(true)
            .callback(move |s| sink.on_sample(&s))
            .wait()
            .map_err(|e| RuntimeError::ipc("zenoh liveliness subscriber", e))?;
        let owner = format!("{}-{}", name.replace(['/', '*', '$', '?', '#', ' '], "_"), session.zid());
        Ok(Zenoh {
            session,
            keys,
            presence,
            bell: Arc::default(),
            ports: Arc::default(),
            owner,
            name: name.to_owned(),
            parent: std::os::unix::process::parent_id(),
            _live: Arc::new(live),
        })
    }

    /// The session of a child process `name`: a client of the run's router at `router`.
    pub fn client(run: &str, name: &str, router: &str) -> Result<Self, RuntimeError> {
        Zenoh::open(run, name, &Place::Client(vec![router.to_owned()]))
    }

    /// The router of a run on one host: a session listening on a free loopback TCP port, and
    /// that endpoint (for the children's `--zenoh`). The port is found by the OS and handed to
    /// Zenoh; if another program takes it in between, the next free one is tried.
    pub fn loopback_router(run: &str, name: &str) -> Result<(Self, String), RuntimeError> {
        let mut last = None;
        for _ in 0..5 {
            let port = std::net::TcpListener::bind("127.0.0.1:0")
                .and_then(|l| l.local_addr())
                .map_err(|e| RuntimeError::ipc("a free loopback port", e))?
                .port();
            let endpoint = format!("tcp/127.0.0.1:{port}");
            match Zenoh::open(run, name, &Place::Router { listen: vec![endpoint.clone()], connect: Vec::new() }) {
                Ok(z) => return Ok((z, endpoint)),
                Err(e) => last = Some(e),
            }
        }
        Err(last.unwrap_or_else(|| RuntimeError::ipc("zenoh router", "no free port")))
    }

    /// The Zenoh session (for the coordinator's control traffic with the hosts' launchers).
    pub fn session(&self) -> &Session {
        &self.session
    }

    fn token(&self, role: Role, name: &str) -> Result<LivelinessToken, RuntimeError> {
        let id = format!("{}-{}", self.owner, self.ports.fetch_add(1, Ordering::Relaxed));
        self.session
            .liveliness()
            .declare_token(self.keys.live(role, name, &id))
            .wait()
            .map_err(|e| RuntimeError::ipc(format!("zenoh {name} token"), e))
    }
}

impl Transport for Zenoh {
    type Publisher<H: Wire, T: Wire> = ZenohPublisher<H, T>;
    type Subscriber<H: Wire, T: Wire> = ZenohSubscriber<H, T>;
    type Notifier = ZenohNotifier;
    type Listener = ZenohListener;
    type WaitSet = Arc<Doorbell>;
    type Waiter<'a> = ZenohWaiter<'a>;

    fn publisher<H: Wire, T: Wire>(&self, ch: &Channel<H, T>) -> Result<ZenohPublisher<H, T>, RuntimeError> {
        ZenohPublisher::open(self, &ch.name)
    }

    fn subscriber<H: Wire, T: Wire>(&self, ch: &Channel<H, T>) -> Result<ZenohSubscriber<H, T>, RuntimeError> {
        ZenohSubscriber::open(self, &ch.name)
    }

    fn notifier(&self, ev: &EventChannel) -> Result<ZenohNotifier, RuntimeError> {
        ZenohNotifier::open(self, &ev.name)
    }

    fn listener(&self, ev: &EventChannel) -> Result<ZenohListener, RuntimeError> {
        ZenohListener::open(self, &ev.name)
    }

    fn wait_set(&self) -> Result<Arc<Doorbell>, RuntimeError> {
        Ok(self.bell.clone())
    }

    fn waiter<'a>(
        ws: &'a Arc<Doorbell>,
        listeners: &'a [ZenohListener],
        watched: &[bool],
        interval: Option<Duration>,
    ) -> Result<ZenohWaiter<'a>, RuntimeError>
    where
        Self: 'a,
    {
        Ok(ZenohWaiter::new(ws, listeners, watched, interval))
    }

    fn pause(&self, d: Duration) {
        std::thread::sleep(d);
    }

    fn supervisor_alive(&self) -> bool {
        std::os::unix::process::parent_id() == self.parent
    }

    /// Nothing to do: a dead peer's tokens and subscriptions vanish with its session.
    fn reap_dead_peers(&self) {}
}
