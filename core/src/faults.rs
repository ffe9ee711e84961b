//! Deterministic realisation of `[[faults]]` (issue 3): which message on which edge is dropped,
//! corrupted, delayed or repeated at each tick, and when processes crash, hang or restart.
//! Every draw comes from the scenario's seed, keyed by (edge, tick, fault), so a rerun is identical
//! and the answer never depends on the order of queries — except Gilbert–Elliott loss, whose
//! Markov state is advanced tick by tick (callers ask about ticks in order).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::graph::{Edge, Graph};
use crate::scenario::{FaultKind, FaultSpec, FaultTarget, Scenario};

/// What happens to the message of one edge at one tick.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LinkEvent {
    /// The message is lost.
    pub dropped: bool,
    /// Bits to flip (0 = intact) and the seed that chooses them.
    pub corrupt_bits: u32,
    /// Seed that chooses which bits flip.
    pub corrupt_seed: u64,
    /// Ticks of extra delay.
    pub delay: u32,
    /// The link repeats its last delivered message instead.
    pub stuck: bool,
}

/// Kinds of process faults, for the coordinator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProcessFault {
    /// The agent process is killed (SIGKILL).
    Crash,
    /// The agent process stops answering (SIGSTOP).
    Hang,
    /// A crashed agent process is respawned.
    Restart,
}

/// A process fault at a tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ProcessEvent {
    /// Tick at which the fault happens (the window's start).
    pub tick: u64,
    /// Agent number, from 1.
    pub agent: usize,
    /// What happens to it.
    pub fault: ProcessFault,
}

#[derive(Debug, Clone)]
struct ActiveFault {
    index: usize,
    kind: FaultKind,
    first: u64,
    last: u64,
    bad: bool,
}

/// The link faults of every edge.
#[derive(Debug, Clone)]
pub struct LinkFaultPlan {
    edges: Vec<Edge>,
    per_edge: Vec<Vec<ActiveFault>>,
    seed: u64,
    next_tick: Vec<u64>,
}

/// Tick range [first, last] of a window.
/// The (first, last) tick of a fault window; no window is the whole run.
pub(crate) fn ticks_of(s: &Scenario, window: Option<[f64; 2]>) -> (u64, u64) {
    let dt = s.timing.comm_dt;
    match window {
        Some([a, b]) => ((a / dt).round().max(0.0) as u64, (b / dt).round().max(0.0) as u64),
        None => (0, u64::MAX),
    }
}

/// Whether a fault's target covers an edge.
pub fn covers(target: &FaultTarget, e: Edge) -> bool {
    match *target {
        FaultTarget::Edge([f, t]) => e.from == f && e.to == t,
        FaultTarget::Agent(a) => e.from == a || e.to == a,
        FaultTarget::AllEdges(all) => all,
    }
}

fn mix(seed: u64, parts: &[u64]) -> u64 {
    parts.iter().fold(seed ^ 0x6c69_6e6b_6661_756c, |h, p| (h ^ p).wrapping_mul(0x9E37_79B9_7F4A_7C15).rotate_left(29))
}

impl LinkFaultPlan {
    /// The link faults of a validated scenario, seeded from its `seed`.
    pub fn new(s: &Scenario) -> Self {
        let edges = Graph::from_spec(&s.graph).edges();
        let per_edge = edges
            .iter()
            .map(|e| {
                s.faults
                    .iter()
                    .enumerate()
                    .filter(|(_, f)| f.fault.is_link_fault() && !matches!(f.fault, FaultKind::Weight { .. }) && covers(&f.target, *e))
                    .map(|(index, f)| {
                        let (first, last) = ticks_of(s, f.window);
                        ActiveFault { index, kind: f.fault.clone(), first, last, bad: false }
                    })
                    .collect()
            })
            .collect();
        let n = edges.len();
        LinkFaultPlan { edges, per_edge, seed: s.seed, next_tick: vec![0; n] }
    }

    /// Every edge of the graph, in wire order ([`Graph::edges`]).
    pub fn edges(&self) -> &[Edge] {
        &self.edges
    }

    /// Whether any link fault exists at all (the transport can skip work otherwise).
    pub fn is_empty(&self) -> bool {
        self.per_edge.iter().all(Vec::is_empty)
    }

    /// The event of edge `e` (index into `edges()`) at `tick`. Ask about ticks in increasing order.
    pub fn event(&mut self, e: usize, tick: u64) -> LinkEvent {
        let mut ev = LinkEvent::default();
        let edge = self.edges[e];
        let seed = self.seed;
        let from = self.next_tick[e];
        self.next_tick[e] = tick + 1;
        for f in self.per_edge[e].iter_mut() {
            let key = |t: u64| mix(seed, &[edge.from as u64, edge.to as u64, t, f.index as u64]);
            if let FaultKind::BurstDrop { p_good_to_bad, p_bad_to_good, .. } = f.kind {
                // Advance the Markov chain over every tick since the last query.
                for t in from.max(f.first)..=tick.min(f.last) {
                    let u: f64 = ChaCha8Rng::seed_from_u64(key(t) ^ 1).random();
                    f.bad = if f.bad { u >= p_bad_to_good } else { u < p_good_to_bad };
                }
            }
            if tick < f.first || tick > f.last {
                continue;
            }
            let mut rng = ChaCha8Rng::seed_from_u64(key(tick));
            match f.kind {
                FaultKind::Drop { p } => ev.dropped |= rng.random::<f64>() < p,
                FaultKind::BurstDrop { loss_good, loss_bad, .. } => {
                    ev.dropped |= rng.random::<f64>() < if f.bad { loss_bad } else { loss_good };
                }
                FaultKind::Corrupt { p, bits } if rng.random::<f64>() < p => {
                    ev.corrupt_bits = bits.max(1);
                    ev.corrupt_seed = rng.random();
                }
                FaultKind::Delay { ticks, jitter } => {
                    ev.delay = ev.delay.max(ticks + if jitter > 0 { rng.random_range(0..=jitter) } else { 0 })
                }
                FaultKind::Stuck => ev.stuck = true,
                FaultKind::Partition => ev.dropped = true,
                _ => {}
            }
        }
        ev
    }
}

/// Flips `bits` distinct seeded bits of `bytes` (the corruption of [`LinkEvent`]).
pub fn flip_bits(bytes: &mut [u8], bits: u32, seed: u64) {
    if bytes.is_empty() {
        return;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let total = bytes.len() * 8;
    let mut done: Vec<usize> = Vec::with_capacity(bits as usize);
    while done.len() < (bits as usize).min(total) {
        let b = rng.random_range(0..total);
        if !done.contains(&b) {
            done.push(b);
            bytes[b / 8] ^= 1 << (b % 8);
        }
    }
}

/// Process faults in tick order.
pub fn process_events(s: &Scenario) -> Vec<ProcessEvent> {
    let mut out: Vec<ProcessEvent> = s
        .faults
        .iter()
        .filter_map(|f: &FaultSpec| {
            let fault = match f.fault {
                FaultKind::Crash => ProcessFault::Crash,
                FaultKind::Hang => ProcessFault::Hang,
                FaultKind::Restart => ProcessFault::Restart,
                _ => return None,
            };
            let FaultTarget::Agent(agent) = f.target else { return None };
            Some(ProcessEvent { tick: ticks_of(s, f.window).0, agent, fault })
        })
        .collect();
    out.sort_by_key(|e| (e.tick, e.agent));
    out
}

#[cfg(test)]
mod tests;
