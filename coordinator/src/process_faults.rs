//! Process faults of the scenario (crash, hang, restart) as the coordinator executes them, and
//! each agent's fate.
//!
//! Determinism: the coordinator withholds the link weights of a fault's tick k until the fault
//! is executed, so the victim has finished exactly ticks 0..k−1 (its command of tick k−1 is in)
//! and is blocked waiting for tick k when it is killed or stopped. A crashed agent leaves the
//! roster from tick k on, so nobody waits for it. A hung (stopped) agent stays in the roster: the
//! world gives up on it after one tick deadline, the coordinator sees the world move on without
//! its command, SIGKILLs it and treats it as crashed. A restart at tick k waits until world tick
//! k is out, starts the agent with `--rejoin k+1`, waits for its hello (a health report of tick
//! k), and lists the new incarnation in the roster from tick k+1.

use std::collections::VecDeque;
use std::time::Instant;

use serde_json::{json, Value};
use swarm_core::faults::{process_events, ProcessEvent, ProcessFault};
use swarm_core::Scenario;
use swarm_lockstep::fates::{Fates, Life};
use swarm_record::summary::{self as record, AgentFate};

/// What happened to one agent.
#[derive(Debug, Clone, Default)]
pub struct Fate {
    pub events: Vec<Value>,
    /// Times the agent was removed (crash or hang).
    pub removed: u32,
    pub restarts: u32,
}

impl Fate {
    /// `ok`, `crashed`, `hung` (treated as crashed), or `rejoined`.
    pub fn state(&self, present: bool) -> record::Fate {
        match (present, self.events.last().and_then(|e| e["fault"].as_str())) {
            (true, Some("restart")) => record::Fate::Rejoined,
            (true, _) | (false, None) => record::Fate::Ok,
            (false, Some("hang")) => record::Fate::Hung,
            (false, _) => record::Fate::Crashed,
        }
    }
}

/// The pending process faults and the roster state.
#[derive(Debug)]
pub struct ProcessFaults {
    pending: VecDeque<ProcessEvent>,
    /// Incarnation of each agent listed in newly published rosters (0 = absent).
    pub incarnation: Vec<u32>,
    /// A restarted agent's (first tick, incarnation).
    pub rejoin_at: Vec<Option<(u64, u32)>>,
    /// When a planned hang stopped the agent.
    pub stopped: Vec<Option<Instant>>,
    pub fates: Vec<Fate>,
    comm_dt: f64,
}

impl ProcessFaults {
    pub fn new(s: &Scenario) -> Self {
        let m = s.n_agents();
        ProcessFaults {
            pending: process_events(s).into(),
            incarnation: vec![1; m],
            rejoin_at: vec![None; m],
            stopped: vec![None; m],
            fates: vec![Fate::default(); m],
            comm_dt: s.timing.comm_dt,
        }
    }

    /// Weights may be published up to this tick (the next fault's tick is held back).
    pub fn gate(&self) -> u64 {
        self.pending.front().map_or(u64::MAX, |e| e.tick.saturating_sub(1))
    }

    /// The next fault whose tick the weights have reached.
    pub fn due(&self, next_weights: u64) -> Option<ProcessEvent> {
        self.pending.front().copied().filter(|e| e.tick <= next_weights)
    }

    pub fn done(&mut self) {
        self.pending.pop_front();
    }

    /// The fates of an in-process run, recorded as the processes record them (without their
    /// wall-clock figures: detection delays, connect times).
    pub fn from_lockstep(s: &Scenario, fates: &Fates) -> Self {
        let mut out = ProcessFaults::new(s);
        for ev in &fates.events {
            let extra = match (ev.detected_tick, ev.first_tick) {
                (Some(d), _) => json!({ "detected_tick": d, "deadline_s": s.timing.tick_deadline, "treated_as": "crashed" }),
                (None, Some(first)) => json!({ "first_tick": first }),
                (None, None) => json!({}),
            };
            out.record(ev.agent, ev.tick, ev.fault, extra);
        }
        out.pending.clear();
        for (n, life) in fates.lives().iter().enumerate() {
            out.incarnation[n] = match *life {
                Life::Serving(k) | Life::Hung(k) => k,
                Life::Gone => 0,
            };
        }
        out
    }

    /// The roster entry of agent `i` (from 1) for tick k.
    pub fn roster_entry(&mut self, i: usize, k: u64) -> u32 {
        if let Some((t, n)) = self.rejoin_at[i - 1] {
            if k >= t {
                self.incarnation[i - 1] = n;
                self.rejoin_at[i - 1] = None;
            }
        }
        self.incarnation[i - 1]
    }

    pub fn record(&mut self, i: usize, tick: u64, fault: ProcessFault, extra: Value) {
        let name = match fault {
            ProcessFault::Crash => "crash",
            ProcessFault::Hang => "hang",
            ProcessFault::Restart => "restart",
        };
        let f = &mut self.fates[i - 1];
        match fault {
            ProcessFault::Restart => f.restarts += 1,
            _ => f.removed += 1,
        }
        let mut ev = json!({ "fault": name, "tick": tick, "t": tick as f64 * self.comm_dt });
        if let (Some(ev), Value::Object(extra)) = (ev.as_object_mut(), extra) {
            ev.extend(extra);
        }
        f.events.push(ev);
    }

    /// Whether any agent was removed during the run (a degraded completion).
    pub fn any_removed(&self) -> bool {
        self.fates.iter().any(|f| f.removed > 0)
    }

    /// `summary.json` → `faults.agents`.
    pub fn records(&self, isolated: &[u64], absent: &[u64], held: &[u64]) -> Vec<AgentFate> {
        let time = |v: &[u64], n: usize| v.get(n).copied().unwrap_or(0) as f64 * self.comm_dt;
        let record = |(n, f): (usize, &Fate)| {
            // A given-up incarnation is set to 0 (as a crash is) until a restart.
            let present = self.incarnation[n] != 0;
            AgentFate {
                agent: n + 1,
                fate: f.state(present),
                events: f.events.clone(),
                removed: f.removed,
                restarts: f.restarts,
                isolated_time: time(isolated, n),
                absent_time: time(absent, n),
                inputs_held_by_world: held.get(n).copied().unwrap_or(0),
            }
        };
        self.fates.iter().enumerate().map(record).collect()
    }
}
