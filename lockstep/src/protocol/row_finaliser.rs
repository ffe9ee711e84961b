//! The coordinator's side of the lockstep: when row k of the outputs is final, whom it must give
//! up at row k, who is absent from it, and how many inputs the world held for each agent.
//!
//! Row k is final when world tick k+1 (or the shutdown header after the last tick) is in and
//! every agent listed in the roster of tick k has sent its estimate valid at t_k (none on the
//! first tick of an incarnation) and its link health of tick k, or was given up: by a world
//! verdict, or already by the coordinator. Waiting for both keeps the estimate queues short (an
//! agent can run ahead while the coordinator is busy) and loses no `links.csv` row; a later
//! health report means that one was rejected.
//!
//! An agent publishes its command only at the ticks the world waits for it (sync ticks, its
//! first tick) and before it waits; between them its input is held ((6.16)). A row's command is
//! the agent's latest at or before tick k, which is the input the world flies. The health report
//! of a tick comes after its command, so the caller drains the commands after the health reports:
//! a tick's report in means its command (if it sent one) is in too.
//!
//! Closing the row settles the agents in order. One listed in the roster whose health report is
//! missing although the world moved on missed the tick deadline: the coordinator must give it up
//! (kill a planned hang, fail the run otherwise) before the row closes. An agent absent from the
//! roster, or given up, had its input held by the world at tick k and gets no row; neither does a
//! rejoined agent without an estimate (its first tick).
//!
//! The finaliser stores the samples until their row is final, typed by [`Payloads`], and decides;
//! the caller receives, gives up and writes.

use super::tick_queue::TickQueue;

/// The samples a finaliser keeps until their row is final (whatever the transport delivers).
pub trait Payloads {
    /// A world tick: its header and measurements.
    type Tick;
    /// An agent's estimate valid at t_k.
    type Estimate;
    /// An agent's command of tick k (cloned into the rows it is held over).
    type Command: Clone;
    /// An agent's link-health report of tick k.
    type Health;
    /// The link weights published for tick k.
    type Weights;
}

/// Row k with its inputs taken out of the store, being settled agent by agent.
pub struct OpenRow<P: Payloads> {
    k: u64,
    tick: P::Tick,
    estimates: Vec<Option<P::Estimate>>,
    commands: Vec<Option<P::Command>>,
    /// Per agent: its health report of tick k (or a later one) is in.
    reported: Vec<bool>,
    published: Option<(P::Weights, Vec<u32>)>,
    /// Agents (indices) settled so far, in order.
    settled: usize,
    absent: Vec<bool>,
}

impl<P: Payloads> OpenRow<P> {
    /// The row's tick.
    pub fn k(&self) -> u64 {
        self.k
    }
}

/// What opening the next final row found.
pub enum Open<P: Payloads> {
    /// World tick k never came (its successor did): the row is lost, nothing else changes.
    Lost(u64),
    /// Row k, to be closed with [`RowFinaliser::close`].
    Row(OpenRow<P>),
}

/// What closing an open row decided.
pub enum Close<P: Payloads> {
    /// The agent (index) must be given up at incarnation `incarnation` before the row can close:
    /// report it with [`RowFinaliser::gave_up`] and close the row again.
    GiveUp(OpenRow<P>, usize, u32),
    /// The row, closed.
    Done(Row<P>),
}

/// A final row and its inputs, per agent by index.
pub struct Row<P: Payloads> {
    /// The tick.
    pub k: u64,
    /// World tick k.
    pub tick: P::Tick,
    /// Estimates valid at t_k.
    pub estimates: Vec<Option<P::Estimate>>,
    /// Commands in force at tick k (the latest at or before k, this incarnation's).
    pub commands: Vec<Option<P::Command>>,
    /// Link-health reports of tick k.
    pub health: Vec<Option<P::Health>>,
    /// The weights of tick k (None if they were never published).
    pub weights: Option<P::Weights>,
    /// The roster of tick k (empty if it was never published).
    pub roster: Vec<u32>,
    /// Agents without a row at tick k.
    pub absent: Vec<bool>,
}

/// The row state of a run of `n_agents` with ticks 0..=last.
pub struct RowFinaliser<P: Payloads> {
    m: usize,
    last: u64,
    next_row: u64,
    /// A row was opened and not yet closed (its inputs are out of the store).
    is_open: bool,
    ticks: TickQueue<P::Tick>,
    latest_tick: Option<u64>,
    estimates: Vec<TickQueue<P::Estimate>>,
    commands: Vec<TickQueue<P::Command>>,
    /// Per agent: the command in force at the last row opened (None after a give-up or restart).
    held_command: Vec<Option<P::Command>>,
    health: Vec<TickQueue<P::Health>>,
    last_health: Vec<Option<u64>>,
    /// Published (weights, roster) by tick, until the row is final.
    published: TickQueue<(P::Weights, Vec<u32>)>,
    /// Per agent: the incarnation the world gave up on (0 = none).
    verdict: Vec<u32>,
    /// Per agent: the incarnation the coordinator gave up on.
    given_up: Vec<Option<u32>>,
    /// Per agent: restarted at least once.
    rejoined: Vec<bool>,
    /// The roster of the last row closed.
    row_roster: Vec<u32>,
    held: Vec<u64>,
}

/// Agent index `i`'s roster entry; a roster never published lists everyone, first incarnation.
fn entry(roster: &[u32], i: usize) -> u32 {
    roster.get(i).copied().unwrap_or(1)
}

impl<P: Payloads> RowFinaliser<P> {
    /// The finaliser of a run of `n_agents` whose last row is `last`.
    pub fn new(n_agents: usize, last: u64) -> Self {
        RowFinaliser {
            m: n_agents,
            last,
            next_row: 0,
            is_open: false,
            ticks: TickQueue::default(),
            latest_tick: None,
            estimates: (0..n_agents).map(|_| TickQueue::default()).collect(),
            commands: (0..n_agents).map(|_| TickQueue::default()).collect(),
            held_command: vec![None; n_agents],
            health: (0..n_agents).map(|_| TickQueue::default()).collect(),
            last_health: vec![None; n_agents],
            published: TickQueue::default(),
            verdict: vec![0; n_agents],
            given_up: vec![None; n_agents],
            rejoined: vec![false; n_agents],
            row_roster: Vec::new(),
            held: vec![0; n_agents],
        }
    }

    // ---- facts ----------------------------------------------------------------------------

    /// World tick k arrived.
    pub fn tick_in(&mut self, k: u64, tick: P::Tick) {
        self.latest_tick = Some(k);
        self.ticks.insert(k, tick);
    }

    /// Agent index `i`'s estimate valid at t_k arrived.
    pub fn estimate_in(&mut self, i: usize, k: u64, estimate: P::Estimate) {
        self.estimates[i].insert(k, estimate);
    }

    /// Agent index `i`'s command of tick k arrived (a command of a closed row is stale: the
    /// row took the one in force then).
    pub fn command_in(&mut self, i: usize, k: u64, command: P::Command) {
        if k >= self.next_row {
            self.commands[i].insert(k, command);
        }
    }

    /// Agent index `i`'s link health of tick k arrived.
    pub fn health_in(&mut self, i: usize, k: u64, health: P::Health) {
        self.last_health[i] = self.last_health[i].max(Some(k));
        self.health[i].insert(k, health);
    }

    /// The weights and roster of tick k went out.
    pub fn published(&mut self, k: u64, weights: P::Weights, roster: Vec<u32>) {
        self.published.insert(k, (weights, roster));
    }

    /// A world verdict: per agent the incarnation given up (0 = none; never taken back).
    pub fn merge_verdict(&mut self, verdict: &[u32]) {
        swarm_msgs::VerdictHeader::merge_into(verdict, &mut self.verdict);
    }

    /// The coordinator gave agent index `i` up at incarnation `incarnation`.
    pub fn gave_up(&mut self, i: usize, incarnation: u32) {
        self.given_up[i] = Some(incarnation);
        self.held_command[i] = None;
    }

    /// Agent index `i` was restarted at tick k (and said hello with a health report of tick k
    /// or later): its reports up to k belong to no row.
    pub fn restarted(&mut self, i: usize, k: u64) {
        self.health[i].pop_through(k);
        self.commands[i].pop_through(k);
        self.held_command[i] = None;
        self.given_up[i] = None;
        self.rejoined[i] = true;
    }

    // ---- what is known --------------------------------------------------------------------

    /// The tick of the last world tick received.
    pub fn latest_tick(&self) -> Option<u64> {
        self.latest_tick
    }

    /// The tick of agent index `i`'s last health report received.
    pub fn last_health(&self, i: usize) -> Option<u64> {
        self.last_health[i]
    }

    /// Whether agent index `i` sent a health report of tick k or later.
    pub fn has_health_from(&self, i: usize, k: u64) -> bool {
        self.health[i].has_from(k)
    }

    /// Whether agent index `i` has sent everything of tick k: its health report, which an agent
    /// publishes last (or row k is closed). A planned crash or hang waits for this before it
    /// stops the agent: one stopped between its command and its report left row k without the
    /// report, and the run hung at k + lookahead.
    pub fn served_through(&self, i: usize, k: u64) -> bool {
        self.next_row > k || self.has_health_from(i, k)
    }

    /// The next row to close (past the last row once every row is).
    pub fn next_row(&self) -> u64 {
        self.next_row
    }

    /// Whether every row is closed.
    pub fn done(&self) -> bool {
        self.next_row > self.last
    }

    /// Per agent: the ticks the world held its input (absent from the roster or given up).
    pub fn held(&self) -> &[u64] {
        &self.held
    }

    // ---- decisions ------------------------------------------------------------------------

    /// The successor tick of the next row if that row is final now (and not open already).
    pub fn final_row(&self) -> Option<&P::Tick> {
        let k = self.next_row;
        let successor = self.ticks.get(k + 1).filter(|_| k <= self.last && !self.is_open)?;
        self.complete(k).then_some(successor)
    }

    /// What the next row still waits for, for a report: whether its successor tick is in, and
    /// up to `most` agent indices of its roster that lack an estimate or a health report of it.
    pub fn waiting_for(&self, most: usize) -> (u64, bool, Vec<(usize, &'static str)>) {
        let k = self.next_row;
        let roster = self.published.get(k).map(|(_, r)| r.clone()).unwrap_or_default();
        let mut out = Vec::new();
        for i in (0..self.m).filter(|&i| entry(&roster, i) != 0) {
            for (what, has) in [("estimate", self.estimates[i].contains(k)), ("health", self.has_health_from(i, k))] {
                if !has && out.len() < most {
                    out.push((i, what));
                }
            }
        }
        (k, self.ticks.contains(k + 1), out)
    }

    /// Whether every agent of tick k's roster sent what row k needs, or was given up.
    fn complete(&self, k: u64) -> bool {
        let Some((_, roster)) = self.published.get(k) else { return true };
        (0..self.m).all(|i| {
            let r = entry(roster, i);
            let first = self.row_roster.get(i).is_none_or(|&p| p != r);
            let health = self.has_health_from(i, k);
            let sent = (first || self.estimates[i].contains(k)) && health;
            r == 0 || sent || self.verdict[i] == r || self.given_up[i] == Some(r)
        })
    }

    /// Opens the next row if it is final: its inputs leave the store.
    pub fn open(&mut self) -> Option<Open<P>> {
        self.final_row()?;
        let k = self.next_row;
        let Some(tick) = self.ticks.remove(k) else {
            self.next_row += 1;
            return Some(Open::Lost(k));
        };
        self.is_open = true;
        Some(Open::Row(OpenRow {
            k,
            tick,
            estimates: self.estimates.iter_mut().map(|e| e.remove(k)).collect(),
            commands: (0..self.m).map(|i| self.command_in_force(i, k)).collect(),
            reported: (0..self.m).map(|i| self.has_health_from(i, k)).collect(),
            published: self.published.remove(k),
            settled: 0,
            absent: vec![false; self.m],
        }))
    }

    /// Settles the row's agents in order, counting each one's held input, up to the next one
    /// to give up; closes the row once all are settled.
    pub fn close(&mut self, mut row: OpenRow<P>) -> Close<P> {
        let roster = row.published.as_ref().map_or(&[][..], |(_, r)| r.as_slice());
        while row.settled < row.absent.len() {
            let i = row.settled;
            let r = entry(roster, i);
            if r != 0 && !row.reported[i] && self.given_up[i] != Some(r) {
                return Close::GiveUp(row, i, r);
            }
            let gone = r == 0 || self.given_up[i] == Some(r);
            if gone {
                row.commands[i] = None;
            }
            self.held[i] += u64::from(gone);
            row.absent[i] = gone || (row.estimates[i].is_none() && self.rejoined[i]);
            row.settled += 1;
        }
        Close::Done(self.finish(row))
    }

    /// Agent index `i`'s command in force at tick k: its latest of a tick ≤ k, which becomes
    /// the held one.
    fn command_in_force(&mut self, i: usize, k: u64) -> Option<P::Command> {
        if let Some(command) = self.commands[i].pop_through(k) {
            self.held_command[i] = Some(command);
        }
        self.held_command[i].clone()
    }

    fn finish(&mut self, row: OpenRow<P>) -> Row<P> {
        let k = row.k;
        let (weights, roster) = row.published.map_or((None, Vec::new()), |(w, r)| (Some(w), r));
        self.row_roster.clone_from(&roster);
        let health = self.health.iter_mut().map(|h| h.remove(k)).collect();
        for i in 0..self.m {
            self.estimates[i].pop_through(k);
            self.health[i].pop_through(k);
        }
        self.next_row += 1;
        self.is_open = false;
        Row { k, tick: row.tick, estimates: row.estimates, commands: row.commands, health, weights, roster, absent: row.absent }
    }
}
