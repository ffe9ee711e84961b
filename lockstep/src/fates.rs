//! Process faults (crash, hang, restart) as fates in the lockstep schedule: which agents serve
//! tick k, the roster the coordinator would publish for it, and what the world does for an agent
//! without a command. The in-process scheduler runs every fault kind with it; the rules are the
//! ones the processes follow (`coordinator::process_faults`), written in ticks:
//!
//! - **crash at k**: the agent served ticks 0..k−1 and is out of the roster from tick k (its
//!   estimate valid at t_k is ignored by its out-neighbours, as an absent agent's is); the
//!   world gives it `[degraded].missing_input` from tick k.
//! - **hang at k**: the agent served ticks 0..k−1 and then stops, but stays in the roster, so
//!   its out-neighbours still use its estimate valid at t_k. Between sync ticks the world does
//!   not wait for it and flies its last input; at the first tick ≥ k where the world waits for
//!   it (a sync tick, `protocol::WorldSchedule`) it misses the deadline, is given up and treated
//!   as crashed ([`Fates::given_up`]).
//! - **restart at k** (of an agent that is gone): a new incarnation serves from tick k+1 with
//!   fresh state, seeding its estimates from its in-neighbours' first samples; its first tick
//!   has a command but no estimate yet, and its out-neighbours take it back from tick k+2.
//!
//! Wall-clock detection delays (how long a hang takes to be noticed) are the only thing the
//! processes add; they change no tick of the schedule.

use std::collections::VecDeque;

use swarm_core::faults::{process_events, ProcessEvent, ProcessFault};
use swarm_core::Scenario;

/// Where one agent's life stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Life {
    /// Serving ticks, as incarnation n (1 = the first process).
    Serving(u32),
    /// Stopped while listed in the roster as incarnation n; not yet given up.
    Hung(u32),
    /// Crashed, or given up after a hang: out of the roster.
    Gone,
}

/// One executed fault, for `summary.json`.
#[derive(Debug, Clone, PartialEq)]
pub struct FateEvent {
    /// Agent, from 1.
    pub agent: usize,
    /// Tick of the fault.
    pub tick: u64,
    /// What happened.
    pub fault: ProcessFault,
    /// A hang: the tick at which the world gave the agent up.
    pub detected_tick: Option<u64>,
    /// A restart: the first tick the new incarnation serves.
    pub first_tick: Option<u64>,
}

/// The fates of every agent over the run.
#[derive(Debug, Clone)]
pub struct Fates {
    pending: VecDeque<ProcessEvent>,
    life: Vec<Life>,
    /// A restarted agent's (first tick, incarnation).
    rejoin: Vec<Option<(u64, u32)>>,
    restarts: Vec<u32>,
    /// Every executed fault, in order.
    pub events: Vec<FateEvent>,
}

impl Fates {
    /// The process faults of a validated scenario, every agent serving as incarnation 1.
    pub fn new(s: &Scenario) -> Self {
        let m = s.n_agents();
        Fates {
            pending: process_events(s).into(),
            life: vec![Life::Serving(1); m],
            rejoin: vec![None; m],
            restarts: vec![0; m],
            events: Vec::new(),
        }
    }

    /// Executes the faults of tick k and returns the agents (from 1) whose new incarnation
    /// serves from k: each needs fresh state.
    pub fn begin_tick(&mut self, k: u64) -> Vec<usize> {
        while let Some(ev) = self.pending.front().copied().filter(|e| e.tick <= k) {
            self.pending.pop_front();
            self.execute(ev);
        }
        let mut fresh = Vec::new();
        for (n, r) in self.rejoin.iter_mut().enumerate() {
            if let Some((first, inc)) = *r {
                if first <= k {
                    self.life[n] = Life::Serving(inc);
                    *r = None;
                    fresh.push(n + 1);
                }
            }
        }
        fresh
    }

    fn execute(&mut self, ev: ProcessEvent) {
        let i = ev.agent - 1;
        let mut record = FateEvent { agent: ev.agent, tick: ev.tick, fault: ev.fault, detected_tick: None, first_tick: None };
        match (ev.fault, self.life[i]) {
            (ProcessFault::Crash, Life::Serving(_)) => self.life[i] = Life::Gone,
            (ProcessFault::Hang, Life::Serving(n)) => self.life[i] = Life::Hung(n),
            (ProcessFault::Restart, Life::Gone) if self.rejoin[i].is_none() => {
                self.restarts[i] += 1;
                self.rejoin[i] = Some((ev.tick + 1, self.restarts[i] + 1));
                record.first_tick = Some(ev.tick + 1);
            }
            (fault, life) => {
                tracing::warn!(
                    agent = ev.agent,
                    tick = ev.tick,
                    ?fault,
                    ?life,
                    "process fault skipped (the agent is not in a state it applies to)"
                );
                return;
            }
        }
        self.events.push(record);
    }

    /// Whether agent `i` (from 1) serves the current tick.
    pub fn serves(&self, i: usize) -> bool {
        matches!(self.life[i - 1], Life::Serving(_))
    }

    /// The roster of the current tick: each agent's incarnation, 0 = absent.
    pub fn roster(&self) -> Vec<u32> {
        self.life
            .iter()
            .map(|l| match *l {
                Life::Serving(n) | Life::Hung(n) => n,
                Life::Gone => 0,
            })
            .collect()
    }

    /// The world gave agent `i` (from 1) up at tick k (a hang detected by the world schedule):
    /// treated as crashed, out of the roster from the next tick.
    pub fn given_up(&mut self, i: usize, k: u64) {
        self.life[i - 1] = Life::Gone;
        if let Some(ev) = self.events.iter_mut().rev().find(|e| e.agent == i && e.fault == ProcessFault::Hang) {
            ev.detected_tick.get_or_insert(k);
        }
    }

    /// Every agent's life now.
    pub fn lives(&self) -> &[Life] {
        &self.life
    }
}

#[cfg(test)]
mod tests;
