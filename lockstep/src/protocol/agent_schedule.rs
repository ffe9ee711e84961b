//! The agent's side of the lockstep: which in-neighbour estimates tick k needs.
//!
//! Tick k is served once its world tick, its weights and the estimate valid at t_k of every
//! expected in-neighbour are in. Expected: listed in the roster of tick k with the same
//! incarnation as at the last tick this agent served (a rejoined neighbour publishes its first
//! estimate one tick after it rejoins), and not given up by the world (a verdict). On a rejoined
//! agent's own first tick nothing is waited for: what is there is used (its subscriptions are new).

/// What tick k does with one in-neighbour's estimate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Expect {
    /// Wait until it is in.
    Wait,
    /// Use it if it is in, without waiting.
    IfPresent,
    /// Do not read it: the neighbour is absent, given up, or just rejoined.
    Ignore,
}

/// One agent's schedule across ticks.
#[derive(Debug, Clone)]
pub struct AgentSchedule {
    /// The in-neighbours (ids from 1), in the order of every per-neighbour slice.
    in_ids: Vec<usize>,
    /// The in-neighbours' roster entries at the last tick served (None before the first).
    prev_roster: Option<Vec<u32>>,
    /// Per agent: the incarnation the world gave up on (0 = none).
    given_up: Vec<u32>,
    /// The first tick this incarnation serves (0, or the tick after a restart).
    first_tick: u64,
}

impl AgentSchedule {
    /// The schedule of an agent with in-neighbours `in_ids` in a swarm of `n_agents`, serving
    /// from `first_tick`.
    pub fn new(in_ids: Vec<usize>, n_agents: usize, first_tick: u64) -> Self {
        AgentSchedule { in_ids, prev_roster: None, given_up: vec![0; n_agents], first_tick }
    }

    /// The in-neighbours, in slice order.
    pub fn in_ids(&self) -> &[usize] {
        &self.in_ids
    }

    /// What tick k does with each in-neighbour's estimate; `roster` has the in-neighbours'
    /// entries of tick k (slice order; 0 = absent).
    pub fn expected(&self, k: u64, roster: &[u32]) -> Vec<Expect> {
        let rejoin_tick = k == self.first_tick && self.first_tick > 0;
        self.in_ids
            .iter()
            .enumerate()
            .map(|(n, &j)| {
                let r = roster.get(n).copied().unwrap_or(0);
                let continuing = self.prev_roster.as_ref().is_none_or(|p| p.get(n) == Some(&r));
                let given_up = self.given_up.get(j - 1) == Some(&r);
                match (r == 0 || !continuing || given_up, rejoin_tick) {
                    (true, _) => Expect::Ignore,
                    (false, true) => Expect::IfPresent,
                    (false, false) => Expect::Wait,
                }
            })
            .collect()
    }

    /// The inputs of tick k: each in-neighbour's estimate where it is read (None elsewhere), or
    /// None while one it waits for is missing.
    pub fn inputs<T: Clone>(expected: &[Expect], got: &[Option<T>]) -> Option<Vec<Option<T>>> {
        expected
            .iter()
            .zip(got)
            .map(|(e, g)| match (e, g) {
                (Expect::Wait, None) => None,
                (Expect::Ignore, _) => Some(None),
                (_, g) => Some(g.clone()),
            })
            .collect()
    }

    /// Whether agent `id`, waiting for its next world tick, may leave that wake-up to an
    /// in-neighbour: one with a smaller id that was present (listed, not given up) at the last
    /// tick served. Progress is kept by induction on the ids: an agent with no such
    /// in-neighbour (agent 1 always) is woken by the world; each other one by a smaller-id
    /// in-neighbour, which publishes its next estimate only after the world tick this agent
    /// waits for is out. (A dead one that the roster still lists is covered by the caller's
    /// timeout.) In a tree that halves an agent's wake-ups per burst: the world's wake-up found
    /// all but the roots unable to serve more than one tick.
    pub fn upstream_wakes(&self, id: usize) -> bool {
        let Some(prev) = &self.prev_roster else { return false };
        self.in_ids.iter().zip(prev).any(|(&j, &r)| j < id && r != 0 && self.given_up.get(j - 1) != Some(&r))
    }

    /// Tick k was served with the in-neighbours' roster entries `roster`.
    pub fn served(&mut self, roster: Vec<u32>) {
        self.prev_roster = Some(roster);
    }

    /// A verdict: per agent the incarnation the world gave up on (0 = none); a verdict never
    /// takes one back.
    pub fn merge_verdict(&mut self, verdict: &[u32]) {
        for (g, v) in self.given_up.iter_mut().zip(verdict) {
            if *v != 0 {
                *g = *v;
            }
        }
    }

    /// Number of agents a verdict covers.
    pub fn n_agents(&self) -> usize {
        self.given_up.len()
    }
}
