//! Every channel of a run, with identical sizes in every process.
//!
//! An opener may ask for at most what the creator granted, so all processes get their channels
//! only from [`Topology`], built from the same scenario. Sizes follow what connects:
//!
//! | channel | kind | writers → readers |
//! |---|---|---|
//! | `world/tick` | `[Measurement]` + [`TickHeader`] | world → M agents + coordinator |
//! | `world/tick` | event | world → M agents |
//! | `world/progress` | event | world → coordinator, at every sync tick, before it waits for a roster, at shutdown |
//! | `world/verdict` | `[u32]` + [`VerdictHeader`] | world → M agents + coordinator (agents given up) |
//! | `agent/{i}/estimate` | the law's payload ([`swarm_msgs::Estimate`], [`swarm_msgs::SharedPlan`]) | agent i → out-neighbours + coordinator |
//! | `agent/{i}/estimate` | event | agent i → out-neighbours |
//! | `agent/{i}/plan` | [`AssumedPlan`] | agent i → out-neighbours + coordinator |
//! | `agent/{i}/command` | [`Command`] | agent i → world + coordinator |
//! | `agents/command` | event | M agents → world |
//! | `agent/{i}/health` | `[EdgeHealth]` + [`HealthHeader`] | agent i → coordinator |
//! | `links/weights` | `[f64]` + [`LinkHeader`] | coordinator → M agents |
//! | `links/weights` | event | coordinator → M agents (the roster of the tick is out before it) |
//! | `links/roster` | `[u32]` + [`RosterHeader`] | coordinator → M agents + world |
//! | `links/roster` | event | coordinator → world |
//!
//! Every channel keeps safe overflow on (a slow reader never blocks a writer) and a per-reader
//! buffer of up to `lookahead + 4` messages: the coordinator gates the run so that nobody is
//! more than `lookahead` ticks ahead of it, hence nothing is ever overwritten. The world runs up
//! to one MPC period ahead of the slowest agent (it waits for commands only at sync ticks), so
//! the lookahead is at least that period: [`lookahead_for`].

use std::marker::PhantomData;

use swarm_msgs::{AssumedPlan, Command, EdgeHealth, HealthHeader, LinkHeader, Measurement, RosterHeader, TickHeader, VerdictHeader};

use crate::NoItems;

/// Default lookahead L of the link-weight schedule, ticks.
pub const LOOKAHEAD: usize = 16;

/// MPC periods the agents and the world may run ahead of the coordinator's last final row.
/// Three, not one: with one, the world often waited for the coordinator's rosters, and every
/// such wait cost every process a wake-up (measured 2026-12-17, same bytes: `ch6.toml` 30 s
/// 0.40 → 0.31 s, `swarm.toml` N = 100 40 s 9.0 → 7.0 s; six periods were no better, ten worse).
pub const LOOKAHEAD_PERIODS: usize = 3;

/// The lookahead of a run whose MPC instants are `ticks_per_mpc` ticks apart: the world may be
/// one MPC period ahead of the slowest agent, and must never wait for link weights then; the
/// coordinator may trail by [`LOOKAHEAD_PERIODS`].
pub fn lookahead_for(ticks_per_mpc: u64) -> usize {
    LOOKAHEAD.max(LOOKAHEAD_PERIODS * ticks_per_mpc as usize + 4)
}

/// A channel of messages `(H, [T])`: its name and sizes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Channel<H, T = NoItems> {
    /// Name, unique in a run.
    pub name: String,
    /// Whether messages carry items (`false`: a header alone, `T` = [`NoItems`]).
    pub sliced: bool,
    /// Most items of one message.
    pub max_items: usize,
    /// Most readers at once.
    pub max_readers: usize,
    /// Messages a reader may have unread before the oldest is overwritten.
    pub buffer: usize,
    /// Most processes that may open the channel at once.
    pub max_peers: usize,
    _message: PhantomData<fn() -> (H, T)>,
}

impl<H> Channel<H, NoItems> {
    /// A channel of fixed-size messages `H`.
    pub fn fixed(name: impl Into<String>, max_readers: usize, buffer: usize, max_peers: usize) -> Self {
        Channel { name: name.into(), sliced: false, max_items: 0, max_readers, buffer, max_peers, _message: PhantomData }
    }
}

impl<H, T> Channel<H, T> {
    /// A channel of a header `H` and up to `max_items` items `T`.
    pub fn sliced(name: impl Into<String>, max_items: usize, max_readers: usize, buffer: usize, max_peers: usize) -> Self {
        Channel { name: name.into(), sliced: true, max_items, max_readers, buffer, max_peers, _message: PhantomData }
    }
}

/// An event channel (wake-ups only): its name and sizes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EventChannel {
    /// Name, unique among event channels of a run.
    pub name: String,
    /// Most notifiers at once.
    pub notifiers: usize,
    /// Most listeners at once.
    pub listeners: usize,
    /// Most processes that may open the channel at once.
    pub max_peers: usize,
}

/// Sizes of a run's channels.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Topology {
    /// Number of followers M.
    pub m: usize,
    /// Number of edges of the graph (length of a link-weight vector).
    pub n_edges: usize,
    /// Out-degree of each agent (index = id − 1).
    pub out_degree: Vec<usize>,
    /// In-degree of each agent, the pinning edge included (index = id − 1).
    pub in_degree: Vec<usize>,
    /// Lookahead L of the link-weight schedule, ticks.
    pub lookahead: usize,
}

impl Topology {
    /// Sizes from the edge list `(from, to)` of the graph (agents from 1, `from = 0` = leader).
    pub fn from_edges(m: usize, edges: impl IntoIterator<Item = (usize, usize)>, lookahead: usize) -> Self {
        let (mut out_degree, mut in_degree) = (vec![0; m], vec![0; m]);
        let mut n_edges = 0;
        for (from, to) in edges {
            n_edges += 1;
            if let Some(d) = from.checked_sub(1).and_then(|j| out_degree.get_mut(j)) {
                *d += 1;
            }
            if let Some(d) = to.checked_sub(1).and_then(|j| in_degree.get_mut(j)) {
                *d += 1;
            }
        }
        Topology { m, n_edges, out_degree, in_degree, lookahead }
    }

    /// Largest per-reader buffer of every channel.
    pub fn buffer(&self) -> usize {
        self.lookahead + 4
    }

    /// Every process is one peer: coordinator, world, M agents, plus slack for a dead one that
    /// has not been cleaned up yet.
    pub fn max_peers(&self) -> usize {
        self.m + 4
    }

    fn out_degree_of(&self, agent: usize) -> usize {
        self.out_degree.get(agent.wrapping_sub(1)).copied().unwrap_or(self.m)
    }

    fn fixed<H>(&self, name: String, readers: usize) -> Channel<H> {
        Channel::fixed(name, readers, self.buffer(), self.max_peers())
    }

    fn sliced<H, T>(&self, name: &str, items: usize, readers: usize) -> Channel<H, T> {
        Channel::sliced(name, items, readers, self.buffer(), self.max_peers())
    }

    fn event(&self, name: String, notifiers: usize, listeners: usize) -> EventChannel {
        EventChannel { name, notifiers, listeners, max_peers: self.max_peers() }
    }

    /// `world/tick`: header and every agent's measurement.
    pub fn world_tick(&self) -> Channel<TickHeader, Measurement> {
        self.sliced("world/tick", self.m, self.m + 1)
    }

    /// `world/tick` event (wakes the agents).
    pub fn world_tick_event(&self) -> EventChannel {
        self.event("world/tick".into(), 1, self.m)
    }

    /// `world/progress` event (wakes the coordinator after every sync tick, before the world
    /// waits for a roster, at shutdown).
    pub fn world_progress_event(&self) -> EventChannel {
        self.event("world/progress".into(), 1, 1)
    }

    /// `world/verdict`: which agents the world gave up on.
    pub fn world_verdict(&self) -> Channel<VerdictHeader, u32> {
        self.sliced("world/verdict", self.m, self.m + 1)
    }

    /// `agent/{i}/estimate`: the law's neighbour payload `P` (Chapter 6: [`swarm_msgs::Estimate`]; a run
    /// has one law, so the channel has one type).
    pub fn estimate<P>(&self, agent: usize) -> Channel<P> {
        self.fixed(format!("agent/{agent}/estimate"), self.out_degree_of(agent) + 1)
    }

    /// `agent/{i}/estimate` event (wakes the out-neighbours waiting for agent i's estimate; a
    /// restarted agent's notifier may meet its dead predecessor's, hence two).
    pub fn estimate_event(&self, agent: usize) -> EventChannel {
        self.event(format!("agent/{agent}/estimate"), 2, self.out_degree_of(agent).max(1))
    }

    /// `agent/{i}/plan`.
    pub fn plan(&self, agent: usize) -> Channel<AssumedPlan> {
        self.fixed(format!("agent/{agent}/plan"), self.out_degree_of(agent) + 1)
    }

    /// `agent/{i}/command`.
    pub fn command(&self, agent: usize) -> Channel<Command> {
        self.fixed(format!("agent/{agent}/command"), 2)
    }

    /// `agents/command` event.
    pub fn command_event(&self) -> EventChannel {
        self.event("agents/command".into(), self.m, 1)
    }

    /// `links/weights`: every edge's weight.
    pub fn links(&self) -> Channel<LinkHeader, f64> {
        self.sliced("links/weights", self.n_edges, self.m)
    }

    /// `links/weights` event (wakes the agents).
    pub fn links_event(&self) -> EventChannel {
        self.event("links/weights".into(), 1, self.m)
    }

    /// `links/roster`: every agent's incarnation at the tick (0 = absent).
    pub fn roster(&self) -> Channel<RosterHeader, u32> {
        self.sliced("links/roster", self.m, self.m + 1)
    }

    /// `links/roster` event (wakes the world).
    pub fn roster_event(&self) -> EventChannel {
        self.event("links/roster".into(), 1, 1)
    }

    /// `agent/{i}/health` (the receiving side's per-edge counters).
    pub fn health(&self, agent: usize) -> Channel<HealthHeader, EdgeHealth> {
        let n_in = self.in_degree.get(agent.wrapping_sub(1)).copied().unwrap_or(0);
        self.sliced(&format!("agent/{agent}/health"), n_in.max(1), 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_follow_what_connects() {
        let e = [(0, 1), (1, 2), (1, 3), (2, 4), (3, 4), (3, 5), (4, 5)];
        let t = Topology::from_edges(5, e, LOOKAHEAD);
        assert_eq!((t.m, t.n_edges), (5, 7));
        assert_eq!(t.out_degree, vec![2, 1, 2, 1, 0]);
        assert_eq!(t.in_degree, vec![1, 1, 1, 2, 2]);
        assert_eq!(t.buffer(), LOOKAHEAD + 4);
        assert_eq!(t.estimate::<swarm_msgs::Estimate>(5).max_readers, 1);
        assert_eq!(t.estimate::<swarm_msgs::Estimate>(1).max_readers, 3);
        assert_eq!(t.world_tick().max_readers, 6);
        assert_eq!(t.links().max_items, 7);
        assert_eq!(t.roster().max_items, 5);
        assert_eq!(t.health(4).max_items, 2);
        assert!(!t.command(1).sliced && t.world_tick().sliced);
        assert_eq!(lookahead_for(4), LOOKAHEAD);
        assert_eq!(lookahead_for(20), 64);
    }
}
