//! The receiving side of every in-edge: link faults injected from the scenario's
//! [`LinkFaultPlan`] (drop, burst drop, corruption, delay with jitter, stuck, partition), then
//! the integrity filter of `swarm_msgs::integrity`. Only samples that pass reach the control
//! law (`ControlLaw::receive`); the observer and the MPC never see the fault plan. A neighbour
//! sample is the law's payload `P` (Chapter 6: the wire `Estimate`).
//!
//! Corruption goes through the codec chokepoint: the sample is encoded, `flip_bits` hits the
//! frame, and the result is decoded and checked like any received sample, so every injected
//! corruption is rejected by the codec or the checksum (injected = rejected, per edge).

use swarm_core::faults::{flip_bits, LinkEvent, LinkFaultPlan};
use swarm_core::graph::Graph;
use swarm_core::Scenario;
use swarm_msgs::{codec, EdgeHealth, Estimate, Measurement, Reject, TickHeader};

use crate::law::NeighbourPayload;

/// A sample on its way over one edge.
#[derive(Debug, Clone)]
pub enum Frame<P = Estimate> {
    /// A neighbour's payload. Boxed: an estimate is 1.4 kB and frames are queued and moved per edge.
    Neighbour(Box<P>),
    /// The world tick as the leader's pinning edge carries it.
    Pin(TickHeader, Vec<Measurement>),
    /// Bytes the codec could not read back after corruption.
    Garbled,
}

/// What came through an edge this tick.
#[derive(Debug, Clone)]
pub enum Accepted<P = Estimate> {
    /// A neighbour's payload that passed the filter.
    Neighbour(Box<P>),
    /// Leader state ξ₀ valid at `tick`.
    Pin {
        /// The tick it is valid at.
        tick: u64,
        /// ξ₀(t_tick).
        xi0: Vec<f64>,
    },
}

#[derive(Debug)]
struct InEdge<P> {
    /// Edge index in `Graph::edges()` (and the fault plan).
    index: usize,
    from: usize,
    /// (delivery tick, arrival order, frame), delivered in that order.
    queue: Vec<(u64, u64, Frame<P>)>,
    last_delivered: Option<Frame<P>>,
    last_seq: Option<u64>,
    health: EdgeHealth,
}

/// Every in-edge of one agent (neighbours in `Graph::in_neighbours` order, then the pinning edge).
#[derive(Debug)]
pub struct InLinks<P = Estimate> {
    id: usize,
    /// The state dimension of a neighbour's payload (the leader's).
    nx: usize,
    /// The leader's state dimension (the pinning edge's ξ₀): nx, or (ζ, v) for a 6-DOF vehicle.
    leader_nx: usize,
    plan: LinkFaultPlan,
    edges: Vec<InEdge<P>>,
    arrivals: u64,
}

impl<P: NeighbourPayload> InLinks<P> {
    /// The in-edges of agent `id` with the scenario's link-fault plan.
    pub fn new(scenario: &Scenario, graph: &Graph, id: usize) -> Self {
        let plan = LinkFaultPlan::new(scenario);
        let edges = plan
            .edges()
            .iter()
            .enumerate()
            .filter(|(_, e)| e.to == id)
            .map(|(index, e)| InEdge {
                index,
                from: e.from,
                queue: Vec::new(),
                last_delivered: None,
                last_seq: None,
                health: EdgeHealth { from: e.from as u32, to: id as u32, ..EdgeHealth::default() },
            })
            .collect::<Vec<_>>();
        let mut edges = edges;
        // Neighbours in the graph's order, the pinning edge last.
        let order = graph.in_neighbours(id);
        edges.sort_by_key(|e| if e.from == 0 { usize::MAX } else { order.iter().position(|&j| j == e.from).unwrap_or(usize::MAX - 1) });
        // A neighbour's payload is about the leader's state (Chapter 6's estimate of ξ₀), whose
        // dimension is the vehicle's own only for a model of the form (6.1).
        let leader_nx = scenario.leader.xi0.len();
        InLinks { id, nx: leader_nx, leader_nx, plan, edges, arrivals: 0 }
    }

    /// The counters of every in-edge.
    pub fn health(&self) -> Vec<EdgeHealth> {
        self.edges.iter().map(|e| e.health).collect()
    }

    /// Counts a tick on which an edge was used with a stale sample / left out.
    pub fn note_use(&mut self, from: usize, stale: bool, left_out: bool) {
        if let Some(e) = self.edges.iter_mut().find(|e| e.from == from) {
            e.health.stale_used += u64::from(stale);
            e.health.left_out += u64::from(left_out);
        }
    }

    /// Tick k on every in-edge: `sent(from)` is the genuine sample the sender put on the link at
    /// tick k (None: the sender is absent). Returns the accepted samples, in delivery order.
    pub fn tick(&mut self, k: u64, mut sent: impl FnMut(usize) -> Option<Frame<P>>) -> Vec<(usize, Accepted<P>)> {
        let mut out = Vec::new();
        for n in 0..self.edges.len() {
            let ev = self.plan.event(self.edges[n].index, k);
            let frame = sent(self.edges[n].from);
            self.inject(n, k, ev, frame);
            out.extend(self.deliver(n, k).into_iter().map(|a| (self.edges[n].from, a)));
        }
        out
    }

    fn inject(&mut self, n: usize, k: u64, ev: LinkEvent, frame: Option<Frame<P>>) {
        let e = &mut self.edges[n];
        let Some(frame) = frame else { return };
        e.health.sent += 1;
        if ev.stuck {
            // The link keeps repeating its last delivered sample; the new one is lost.
            e.health.dropped += 1;
            if let Some(last) = e.last_delivered.clone() {
                e.queue.push((k, self.arrivals, last));
                self.arrivals += 1;
            }
            return;
        }
        if ev.dropped {
            e.health.dropped += 1;
            return;
        }
        let frame = if ev.corrupt_bits > 0 {
            e.health.corrupt_injected += 1;
            corrupt(&frame, ev.corrupt_bits, ev.corrupt_seed)
        } else {
            frame
        };
        if ev.delay > 0 {
            e.health.delayed += 1;
        }
        e.queue.push((k + u64::from(ev.delay), self.arrivals, frame));
        self.arrivals += 1;
    }

    fn deliver(&mut self, n: usize, k: u64) -> Vec<Accepted<P>> {
        let (id, nx) = (self.id, (self.nx, self.leader_nx));
        let e = &mut self.edges[n];
        e.queue.sort_by_key(|(at, order, _)| (*at, *order));
        let due = e.queue.iter().take_while(|(at, _, _)| *at <= k).count();
        let mut out = Vec::new();
        for (_, _, frame) in e.queue.drain(..due).collect::<Vec<_>>() {
            match check(&frame, e.from, id, nx, e.last_seq) {
                Ok((seq, accepted)) => {
                    e.last_seq = Some(seq);
                    e.health.delivered += 1;
                    e.last_delivered = Some(frame);
                    out.push(accepted);
                }
                Err(r) => count(&mut e.health, r),
            }
        }
        out
    }
}

fn count(h: &mut EdgeHealth, r: Reject) {
    match r {
        Reject::Checksum => h.corrupt_rejected += 1,
        Reject::Duplicate => h.duplicate += 1,
        Reject::Stale => h.stale_seq += 1,
        Reject::NonFinite => h.non_finite += 1,
        Reject::Version | Reject::Sender | Reject::Dimension => h.malformed += 1,
    }
}

/// The integrity filter: what an accepted frame carries, with its sequence number.
fn check<P: NeighbourPayload>(
    frame: &Frame<P>,
    from: usize,
    id: usize,
    (nx, leader_nx): (usize, usize),
    last: Option<u64>,
) -> Result<(u64, Accepted<P>), Reject> {
    match frame {
        Frame::Garbled => Err(Reject::Checksum),
        Frame::Neighbour(p) => {
            p.check(from, nx, last)?;
            Ok((p.seq(), Accepted::Neighbour(p.clone())))
        }
        Frame::Pin(h, payload) => {
            h.check(payload, last)?;
            if payload.len() < id || h.nx as usize != leader_nx {
                return Err(Reject::Dimension);
            }
            Ok((h.seq, Accepted::Pin { tick: h.tick, xi0: h.xi0[..leader_nx].to_vec() }))
        }
    }
}

/// Encodes, flips `bits` seeded bits of the frame, decodes: what a corrupted link delivers.
pub fn corrupt<P: NeighbourPayload>(frame: &Frame<P>, bits: u32, seed: u64) -> Frame<P> {
    let encoded = match frame {
        Frame::Neighbour(p) => p.encode(),
        Frame::Pin(h, p) => codec::encode(&(*h, p.clone())),
        Frame::Garbled => return Frame::Garbled,
    };
    let Ok(mut bytes) = encoded else { return Frame::Garbled };
    flip_bits(&mut bytes, bits, seed);
    match frame {
        Frame::Neighbour(_) => P::decode(&bytes).map_or(Frame::Garbled, |p| Frame::Neighbour(Box::new(p))),
        _ => codec::decode::<(TickHeader, Vec<Measurement>)>(&bytes).map_or(Frame::Garbled, |(h, p)| Frame::Pin(h, p)),
    }
}

#[cfg(test)]
mod tests;
