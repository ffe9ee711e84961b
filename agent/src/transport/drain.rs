//! What the agent reads: world ticks, link weights, verdicts and the neighbours' estimates,
//! each checked (bounds, integrity, sequence) before it is kept, and drained only when the
//! oldest pending tick needs it.

use swarm_lockstep::law::NeighbourPayload;
use swarm_lockstep::protocol::{AgentSchedule, Expect};
use swarm_lockstep::TickInput;
use swarm_msgs::{checked, Measurement, Reject, RosterHeader, RuntimeError, TickHeader};
use swarm_transport::{Drain, Transport, Wire};
use tracing::warn;

use super::{AgentPorts, Next, Served};

/// A checked payload, or None after counting and logging why it was rejected.
fn accept<'a, T>(rejected: &mut u64, what: &str, tick: u64, checked: Result<&'a [T], Reject>) -> Option<&'a [T]> {
    match checked {
        Ok(payload) => Some(payload),
        Err(r) => {
            *rejected += 1;
            warn!(tick, reason = r.name(), "{what} rejected");
            None
        }
    }
}

impl<T: Transport, P: Wire + NeighbourPayload> AgentPorts<T, P> {
    /// Serves the oldest pending tick if it is ready, draining first only what that tick still
    /// lacks (the verdicts always): a burst serves many ticks per wake-up, and draining every
    /// subscriber before each of them cost an empty receive per port and tick. When the tick is
    /// not ready, everything is drained and the tick tried again, so the agent never waits with
    /// a sample queued whose notification it already consumed.
    pub(super) fn drain_and_serve(
        &mut self,
        tick_sub: &mut T::Subscriber<TickHeader, Measurement>,
        first_tick: u64,
        on_tick: &mut impl FnMut(&TickInput<'_, P>, &[Measurement]) -> Served<P>,
    ) -> Result<Next, RuntimeError> {
        let next = self.drain_then_serve(tick_sub, first_tick, on_tick, false)?;
        if matches!(next, Next::Served | Next::Shutdown) {
            return Ok(next);
        }
        self.drain_then_serve(tick_sub, first_tick, on_tick, true)
    }

    /// Drains the world ticks and the weights (all of them, or only where the oldest pending
    /// tick lacks them) and the verdicts, drops what precedes `first_tick`, and serves.
    fn drain_then_serve(
        &mut self,
        tick_sub: &mut T::Subscriber<TickHeader, Measurement>,
        first_tick: u64,
        on_tick: &mut impl FnMut(&TickInput<'_, P>, &[Measurement]) -> Served<P>,
        all: bool,
    ) -> Result<Next, RuntimeError> {
        if all || self.pending.is_empty() {
            self.drain_ticks(tick_sub)?;
        }
        let front = self.pending.front().map(|(h, _, _)| h.tick);
        if all || !front.is_some_and(|k| self.weights.contains_key(&k) && self.rosters.contains_key(&k)) {
            self.drain_weights()?;
        }
        self.drain_verdicts()?;
        while self.pending.front().is_some_and(|(h, _, _)| h.tick < first_tick && h.shutdown == 0) {
            self.pending.pop_front();
        }
        self.forget_before(first_tick);
        self.serve_pending(first_tick, on_tick)
    }

    pub(super) fn drain_ticks(&mut self, sub: &mut T::Subscriber<TickHeader, Measurement>) -> Result<(), RuntimeError> {
        let (id, nx, keep_slice, n_agents) = (self.id, self.nx, self.keep_slice, self.schedule.n_agents());
        sub.drain(|header, payload| {
            self.received += 1;
            let last = self.last_tick_seq;
            let checked = checked(payload, n_agents, |p| header.check_entry(p, id - 1, last));
            let Some(payload) = accept(&mut self.rejected, "world tick", header.tick, checked) else { return };
            self.last_tick_seq = Some(header.seq);
            let x = payload.get(id - 1).map(|m| m.x[..nx].to_vec());
            let payload = if keep_slice { payload.to_vec() } else { Vec::new() };
            match x {
                Some(x) => self.pending.push_back((*header, x, payload)),
                None if header.shutdown != 0 => self.pending.push_back((*header, Vec::new(), Vec::new())),
                None => warn!(tick = header.tick, "world tick without a measurement for this agent"),
            }
        })?;
        Ok(())
    }

    pub(super) fn drain_weights(&mut self) -> Result<(), RuntimeError> {
        let capacity = self.weights_scratch.len();
        self.links.drain(|h, payload| {
            self.received += 1;
            let last = self.last_links_seq;
            let Some(payload) = accept(&mut self.rejected, "link weights", h.tick, checked(payload, capacity, |p| h.check(p, last))) else {
                return;
            };
            if payload.len() != self.weights_scratch.len() || h.n_agents as usize != self.schedule.n_agents() {
                self.rejected += 1;
                return warn!(tick = h.tick, edges = payload.len(), agents = h.n_agents, "link weights of another graph rejected");
            }
            self.last_links_seq = Some(h.seq);
            self.weights.insert(h.tick, self.in_edge_index.iter().map(|&e| payload[e]).collect());
        })?;
        let n_agents = self.schedule.n_agents();
        self.roster.drain(|h, payload| {
            self.received += 1;
            let last = self.last_roster_seq;
            let Some(payload) = accept(&mut self.rejected, "roster", h.tick, checked(payload, n_agents, |p| h.check(p, last))) else {
                return;
            };
            if payload.len() != n_agents {
                self.rejected += 1;
                return warn!(tick = h.tick, agents = payload.len(), "roster of another graph rejected");
            }
            self.last_roster_seq = Some(h.seq);
            self.rosters.insert(h.tick, self.in_ids.iter().map(|&j| RosterHeader::incarnation(payload, j)).collect());
        })?;
        Ok(())
    }

    pub(super) fn drain_verdicts(&mut self) -> Result<(), RuntimeError> {
        let n_agents = self.schedule.n_agents();
        self.verdicts.drain(|h, payload| {
            self.received += 1;
            let last = self.last_verdict_seq;
            let Some(payload) = accept(&mut self.rejected, "verdict", h.tick, checked(payload, n_agents, |p| h.check(p, last))) else {
                return;
            };
            self.last_verdict_seq = Some(h.seq);
            self.schedule.merge_verdict(payload);
        })?;
        Ok(())
    }

    /// Each in-neighbour's estimate valid at t_k (None where not expected or not in), or None
    /// while an expected one is still on its way.
    ///
    /// Each in-neighbour's queue is drained only when it holds nothing of tick k or later (what
    /// is queued decides: an estimate of k is in, or k's will never come).
    pub(super) fn neighbour_estimates(&mut self, k: u64, expected: &[Expect]) -> Result<Option<Vec<Option<P>>>, RuntimeError> {
        for (sub, buf) in self.neighbours.iter_mut().zip(self.neighbour_buf.iter_mut()) {
            while buf.front().is_some_and(|e| e.tick() < k) {
                buf.pop_front();
            }
            if buf.is_empty() {
                self.received += sub.drain(|e, _| buf.push_back(*e))? as u64;
                while buf.front().is_some_and(|e| e.tick() < k) {
                    buf.pop_front();
                }
            }
        }
        // Integrity is checked downstream (links), after fault injection. One copy, of the
        // estimates read.
        let got: Vec<Option<&P>> = self.neighbour_buf.iter().map(|buf| buf.front().filter(|e| e.tick() == k)).collect();
        Ok(AgentSchedule::inputs(expected, &got).map(|inputs| inputs.into_iter().map(|e| e.copied()).collect()))
    }
}
