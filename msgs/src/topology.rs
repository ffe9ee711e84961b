//! Every service of a run, built with identical QoS in every process.
//!
//! An opener may ask for at most what the creator granted, so all processes build services only
//! through [`Topology`], constructed from the same scenario. Sizes follow what connects:
//!
//! | service | pattern | writers → readers |
//! |---|---|---|
//! | `world/tick` | pub/sub `[Measurement]` + [`TickHeader`] | world → M agents + coordinator |
//! | `world/tick` | event | world → M agents |
//! | `world/progress` | event | world → coordinator, at every sync tick, before it waits for a roster, at shutdown |
//! | `world/verdict` | pub/sub `[u32]` + [`VerdictHeader`] | world → M agents + coordinator (agents given up) |
//! | `agent/{i}/estimate` | pub/sub [`Estimate`] | agent i → out-neighbours + coordinator |
//! | `agent/{i}/estimate` | event | agent i → out-neighbours |
//! | `agent/{i}/plan` | pub/sub [`AssumedPlan`] | agent i → out-neighbours + coordinator |
//! | `agent/{i}/command` | pub/sub [`Command`] | agent i → world + coordinator |
//! | `agents/command` | event | M agents → world |
//! | `agent/{i}/health` | pub/sub `[EdgeHealth]` + [`HealthHeader`] | agent i → coordinator |
//! | `links/weights` | pub/sub `[f64]` + [`LinkHeader`] | coordinator → M agents + world |
//! | `links/weights` | event | coordinator → M agents + world |
//!
//! Every pub/sub service keeps safe overflow on (a slow reader never blocks a writer) and a
//! per-subscriber buffer of up to `lookahead + 4` samples: the coordinator gates the run so that
//! nobody is more than `lookahead` ticks ahead of it, hence nothing is ever overwritten. The
//! world runs up to one MPC period ahead of the slowest agent (it waits for commands only at
//! sync ticks), so the lookahead is at least that period: [`lookahead_for`].

use std::fmt::Debug;
use std::time::Duration;

use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::{event, publish_subscribe};

use crate::runtime::RuntimeError;
use crate::{AssumedPlan, Command, EdgeHealth, Estimate, HealthHeader, LinkHeader, Measurement, TickHeader, VerdictHeader};

/// A publish/subscribe service handle.
pub type PubSub<S, P, H = ()> = publish_subscribe::PortFactory<S, P, H>;
/// An event service handle.
pub type Event<S> = event::PortFactory<S>;

/// Default lookahead L of the link-weight schedule, ticks.
pub const LOOKAHEAD: usize = 16;

/// The lookahead of a run whose MPC instants are `ticks_per_mpc` ticks apart: the world may be
/// one MPC period ahead of the slowest agent, and must never wait for link weights then.
pub fn lookahead_for(ticks_per_mpc: u64) -> usize {
    LOOKAHEAD.max(ticks_per_mpc as usize + 4)
}
/// Samples a subscriber may hold at once (a "keep the newest" drain holds two for an instant).
const BORROWED: usize = 2;
/// Largest event id of every event service.
const EVENT_ID_MAX: usize = 1;
/// Attempts of `open_or_create` on transient errors (concurrent start-up), 20 ms apart.
const OPEN_ATTEMPTS: u32 = 50;

/// Sizes of a run's services.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Topology {
    /// Number of followers M.
    pub m: usize,
    /// Number of edges of the graph (length of a link-weight vector).
    pub n_edges: usize,
    /// Out-degree of each agent (index = id − 1).
    pub out_degree: Vec<usize>,
    /// Lookahead L of the link-weight schedule, ticks.
    pub lookahead: usize,
}

impl Topology {
    /// Sizes from the edge count and each agent's out-degree (index = id − 1).
    pub fn new(n_edges: usize, out_degree: Vec<usize>, lookahead: usize) -> Self {
        Topology { m: out_degree.len(), n_edges, out_degree, lookahead }
    }

    /// Sizes from the edge list `(from, to)` of the graph (agents from 1, `from = 0` = leader).
    pub fn from_edges(m: usize, edges: impl IntoIterator<Item = (usize, usize)>, lookahead: usize) -> Self {
        let mut out_degree = vec![0; m];
        let mut n_edges = 0;
        for (from, _to) in edges {
            n_edges += 1;
            if let Some(d) = from.checked_sub(1).and_then(|j| out_degree.get_mut(j)) {
                *d += 1;
            }
        }
        Topology::new(n_edges, out_degree, lookahead)
    }

    /// Largest per-subscriber buffer of every pub/sub service.
    pub fn buffer(&self) -> usize {
        self.lookahead + 4
    }

    /// Every process is one node: coordinator, world, M agents, plus slack for a dead node that
    /// has not been cleaned up yet.
    pub fn max_nodes(&self) -> usize {
        self.m + 4
    }

    fn out_degree_of(&self, agent: usize) -> usize {
        self.out_degree.get(agent.wrapping_sub(1)).copied().unwrap_or(self.m)
    }

    /// `world/tick` pub/sub.
    pub fn world_tick<S: Service>(&self, node: &Node<S>) -> Result<PubSub<S, [Measurement], TickHeader>, RuntimeError> {
        self.sliced::<S, Measurement, TickHeader>(node, "world/tick", self.m + 1)
    }

    /// `world/tick` event (wakes the agents).
    pub fn world_tick_event<S: Service>(&self, node: &Node<S>) -> Result<Event<S>, RuntimeError> {
        self.event(node, "world/tick", 1, self.m)
    }

    /// `world/progress` event (wakes the coordinator after every sync tick, before the world waits for a roster, at shutdown).
    pub fn world_progress_event<S: Service>(&self, node: &Node<S>) -> Result<Event<S>, RuntimeError> {
        self.event(node, "world/progress", 1, 1)
    }

    /// `agent/{i}/estimate` pub/sub.
    pub fn estimate<S: Service>(&self, node: &Node<S>, agent: usize) -> Result<PubSub<S, Estimate>, RuntimeError> {
        self.fixed::<S, Estimate>(node, &format!("agent/{agent}/estimate"), self.out_degree_of(agent) + 1)
    }

    /// `agent/{i}/estimate` event (wakes the out-neighbours waiting for agent i's estimate; a
    /// restarted agent's notifier may meet its dead predecessor's, hence two).
    pub fn estimate_event<S: Service>(&self, node: &Node<S>, agent: usize) -> Result<Event<S>, RuntimeError> {
        self.event(node, &format!("agent/{agent}/estimate"), 2, self.out_degree_of(agent).max(1))
    }

    /// `world/verdict` pub/sub: which agents the world gave up on.
    pub fn world_verdict<S: Service>(&self, node: &Node<S>) -> Result<PubSub<S, [u32], VerdictHeader>, RuntimeError> {
        self.sliced::<S, u32, VerdictHeader>(node, "world/verdict", self.m + 1)
    }

    /// `agent/{i}/plan` pub/sub.
    pub fn plan<S: Service>(&self, node: &Node<S>, agent: usize) -> Result<PubSub<S, AssumedPlan>, RuntimeError> {
        self.fixed::<S, AssumedPlan>(node, &format!("agent/{agent}/plan"), self.out_degree_of(agent) + 1)
    }

    /// `agent/{i}/command` pub/sub.
    pub fn command<S: Service>(&self, node: &Node<S>, agent: usize) -> Result<PubSub<S, Command>, RuntimeError> {
        self.fixed::<S, Command>(node, &format!("agent/{agent}/command"), 2)
    }

    /// `agents/command` event.
    pub fn command_event<S: Service>(&self, node: &Node<S>) -> Result<Event<S>, RuntimeError> {
        self.event(node, "agents/command", self.m, 1)
    }

    /// `links/weights` pub/sub.
    pub fn links<S: Service>(&self, node: &Node<S>) -> Result<PubSub<S, [f64], LinkHeader>, RuntimeError> {
        self.sliced::<S, f64, LinkHeader>(node, "links/weights", self.m + 1)
    }

    /// `links/weights` event.
    pub fn links_event<S: Service>(&self, node: &Node<S>) -> Result<Event<S>, RuntimeError> {
        self.event(node, "links/weights", 1, self.m + 1)
    }

    /// `agent/{i}/health` pub/sub (the receiving transport's per-edge counters).
    pub fn health<S: Service>(&self, node: &Node<S>, agent: usize) -> Result<PubSub<S, [EdgeHealth], HealthHeader>, RuntimeError> {
        self.sliced::<S, EdgeHealth, HealthHeader>(node, &format!("agent/{agent}/health"), 1)
    }

    /// A slice service with a user header, one publisher, the run's QoS.
    fn sliced<S: Service, T: Debug + ZeroCopySend + 'static, H: Debug + ZeroCopySend + 'static>(
        &self,
        node: &Node<S>,
        name: &str,
        subscribers: usize,
    ) -> Result<PubSub<S, [T], H>, RuntimeError> {
        let service = service_name(name)?;
        retry(name, || {
            node.service_builder(&service)
                .publish_subscribe::<[T]>()
                .user_header::<H>()
                .max_publishers(1)
                .max_subscribers(subscribers)
                .max_nodes(self.max_nodes())
                .subscriber_max_buffer_size(self.buffer())
                .subscriber_max_borrowed_samples(BORROWED)
                .history_size(0)
                .enable_safe_overflow(true)
                .open_or_create()
        })
    }

    fn fixed<S: Service, T: Debug + ZeroCopySend + 'static>(
        &self,
        node: &Node<S>,
        name: &str,
        subscribers: usize,
    ) -> Result<PubSub<S, T>, RuntimeError> {
        let service = service_name(name)?;
        retry(name, || {
            node.service_builder(&service)
                .publish_subscribe::<T>()
                .max_publishers(1)
                .max_subscribers(subscribers)
                .max_nodes(self.max_nodes())
                .subscriber_max_buffer_size(self.buffer())
                .subscriber_max_borrowed_samples(BORROWED)
                .history_size(0)
                .enable_safe_overflow(true)
                .open_or_create()
        })
    }

    fn event<S: Service>(&self, node: &Node<S>, name: &str, notifiers: usize, listeners: usize) -> Result<Event<S>, RuntimeError> {
        let service = service_name(name)?;
        retry(name, || {
            node.service_builder(&service)
                .event()
                .max_notifiers(notifiers)
                .max_listeners(listeners)
                .max_nodes(self.max_nodes())
                // Only event id 0 is used; a small id range keeps every try_wait cheap (the
                // listener scans a bitset of event_id_max_value + 1 entries).
                .event_id_max_value(EVENT_ID_MAX)
                .open_or_create()
        })
    }
}

fn service_name(name: &str) -> Result<ServiceName, RuntimeError> {
    ServiceName::new(name).map_err(|e| RuntimeError::ipc(name, e))
}

/// Retries an `open_or_create` briefly: concurrent start-up of many processes can report
/// transient states (`SystemInFlux`, a service still being created or cleaned up).
pub(crate) fn retry<T, E: Debug>(what: &str, mut f: impl FnMut() -> Result<T, E>) -> Result<T, RuntimeError> {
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
    use crate::runtime::run_config;

    fn topo() -> Topology {
        Topology::new(7, vec![2, 1, 2, 1, 0], LOOKAHEAD)
    }

    #[test]
    fn sizes_follow_what_connects() {
        let t = topo();
        assert_eq!(t.m, 5);
        assert_eq!(t.buffer(), LOOKAHEAD + 4);
        assert!(t.max_nodes() >= t.m + 2);
        assert_eq!(t.out_degree_of(1), 2);
        assert_eq!(t.out_degree_of(5), 0);
        let e = [(0, 1), (1, 2), (1, 3), (2, 4), (3, 4), (3, 5), (4, 5)];
        assert_eq!(Topology::from_edges(5, e, LOOKAHEAD), t);
    }

    #[test]
    fn two_nodes_open_every_service_with_identical_qos() {
        let lock = crate::RunLock::acquire(&format!("tq{}_", std::process::id()), None).expect("lock");
        let cfg = run_config(&lock.record().prefix, lock.root()).expect("config");
        let a = NodeBuilder::new().config(&cfg).create::<local::Service>().expect("node a");
        let b = NodeBuilder::new().config(&cfg).create::<local::Service>().expect("node b");
        let t = topo();
        for node in [&a, &b] {
            t.world_tick(node).expect("world/tick");
            t.world_tick_event(node).expect("world/tick event");
            t.world_progress_event(node).expect("world/progress event");
            t.command_event(node).expect("agents/command");
            t.links(node).expect("links");
            t.links_event(node).expect("links event");
            t.world_verdict(node).expect("world/verdict");
            for i in 1..=t.m {
                t.estimate(node, i).expect("estimate");
                t.estimate_event(node, i).expect("estimate event");
                t.plan(node, i).expect("plan");
                t.command(node, i).expect("command");
                t.health(node, i).expect("health");
            }
        }
        let est = t.estimate(&a, 5).expect("estimate 5");
        assert_eq!(est.static_config().max_subscribers(), 1);
        let tick = t.world_tick(&b).expect("tick");
        assert_eq!(tick.static_config().max_subscribers(), 6);
        assert_eq!(tick.static_config().subscriber_max_buffer_size(), LOOKAHEAD + 4);
        drop((est, tick, a, b));
        lock.release();
    }

    #[test]
    fn a_subscriber_sees_a_published_tick() {
        let lock = crate::RunLock::acquire(&format!("tp{}_", std::process::id()), None).expect("lock");
        let cfg = run_config(&lock.record().prefix, lock.root()).expect("config");
        let node = NodeBuilder::new().config(&cfg).create::<local::Service>().expect("node");
        let t = topo();
        let svc = t.world_tick(&node).expect("svc");
        let publisher = svc.publisher_builder().initial_max_slice_len(t.m).create().expect("pub");
        let sub = svc.subscriber_builder().buffer_size(4).create().expect("sub");
        let mut s = publisher.loan_slice_uninit(t.m).expect("loan");
        *s.user_header_mut() = TickHeader { tick: 7, nx: 3, ..TickHeader::default() };
        s.write_from_fn(|i| Measurement { x: crate::pack(&[i as f64]), ..Measurement::default() }).send().expect("send");
        let got = sub.receive().expect("receive").expect("a sample");
        assert_eq!(got.user_header().tick, 7);
        assert_eq!(got.payload()[3].x[0], 3.0);
        drop((got, sub, publisher, svc, node));
        lock.release();
    }
}
