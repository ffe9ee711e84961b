//! The world's side of the lockstep: whom it waits for at tick k, and whom it blames when a
//! deadline passes.
//!
//! An agent is present at tick k when the roster lists it and the world has not given that
//! incarnation up. The world waits for a present agent's command at sync ticks (MPC instants and
//! the last tick) and at its first tick after a roster change (a start or a rejoin); between them
//! an input cannot change ((6.16): held over δ), so it flies the last one. When the deadline
//! passes, a missing agent that is merely waiting for an in-neighbour's estimate is not blamed
//! (the in-neighbour is); after three extensions everyone missing is.

/// Deadline extensions after which every missing agent is given up, blocked or not.
pub const MAX_EXTENSIONS: u32 = 3;

/// The world's roster state across ticks.
#[derive(Debug, Clone)]
pub struct WorldSchedule {
    /// Per agent: the incarnation the world gave up on (0 = none).
    gave_up: Vec<u32>,
    /// The roster of the previous tick.
    prev_roster: Vec<u32>,
    /// Per agent: the last tick it sent a command for, this incarnation.
    served: Vec<Option<u64>>,
    /// In-neighbours of each agent (ids from 1).
    in_neighbours: Vec<Vec<usize>>,
}

impl WorldSchedule {
    /// The schedule of a swarm whose agent i (index i − 1) has in-neighbours `in_neighbours[i − 1]`.
    pub fn new(in_neighbours: Vec<Vec<usize>>) -> Self {
        let m = in_neighbours.len();
        WorldSchedule { gave_up: vec![0; m], prev_roster: Vec::new(), served: vec![None; m], in_neighbours }
    }

    /// Whether agent index `i` is present in `roster` (listed, and not given up).
    pub fn present(&self, i: usize, roster: &[u32]) -> bool {
        roster.get(i).is_some_and(|&r| r != 0 && self.gave_up[i] != r)
    }

    /// Tick k begins with `roster`: per agent, whether the world waits for its command. An
    /// agent whose incarnation changed starts its progress afresh.
    pub fn begin(&mut self, roster: &[u32], sync: bool) -> Vec<bool> {
        (0..self.served.len())
            .map(|i| {
                let changed = roster.get(i) != self.prev_roster.get(i);
                if changed {
                    self.served[i] = None;
                }
                self.present(i, roster) && (sync || changed)
            })
            .collect()
    }

    /// Agent index `i` sent its command of `tick`.
    pub fn note_command(&mut self, i: usize, tick: u64) {
        self.served[i] = Some(tick);
    }

    /// The deadline passed with the agents `missing` (indices) still out, after `extensions`
    /// extensions: the ones to blame, now given up. The others wait for a blamed one.
    pub fn give_up(&mut self, missing: &[usize], roster: &[u32], extensions: u32) -> Vec<usize> {
        let hung: Vec<usize> = missing.iter().copied().filter(|&i| extensions >= MAX_EXTENSIONS || !self.blocked(i, roster)).collect();
        for &i in &hung {
            self.gave_up[i] = roster[i];
        }
        hung
    }

    /// Whether agent index `i` waits for a present in-neighbour that has not yet served the tick
    /// before i's next one (so i's lateness is not its own).
    fn blocked(&self, i: usize, roster: &[u32]) -> bool {
        let next = self.served[i].map_or(0, |c| c + 1);
        self.in_neighbours[i].iter().any(|&j| self.present(j - 1, roster) && self.served[j - 1].is_none_or(|c| c + 1 < next))
    }

    /// Tick k ends: its roster is the previous one of the next tick.
    pub fn end(&mut self, roster: &[u32]) {
        self.prev_roster = roster.to_vec();
    }

    /// Per agent, the incarnation given up (0 = none): the payload of a verdict.
    pub fn gave_up(&self) -> &[u32] {
        &self.gave_up
    }
}
