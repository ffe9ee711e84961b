//! What the transport reads: world ticks, link weights, verdicts and the neighbours' estimates,
//! each checked (bounds, integrity, sequence) before it is kept.

use iceoryx2::port::subscriber::Subscriber;
use swarm_msgs::{checked, Estimate, Measurement, Reject, RuntimeError, TickHeader};
use tracing::warn;

use swarm_lockstep::protocol::{AgentSchedule, Expect};

use super::{ipc_err, Ipc, Transport};

impl Transport {
    /// A checked payload, or None after counting and logging why it was rejected.
    fn accept<'a, T>(&mut self, what: &str, tick: u64, checked: Result<&'a [T], Reject>) -> Option<&'a [T]> {
        match checked {
            Ok(payload) => Some(payload),
            Err(r) => {
                self.rejected += 1;
                warn!(tick, reason = r.name(), "{what} rejected");
                None
            }
        }
    }

    pub(super) fn drain_ticks(&mut self, sub: &Subscriber<Ipc, [Measurement], TickHeader>) -> Result<(), RuntimeError> {
        while let Some(s) = ipc!("world/tick receive", sub.receive())? {
            self.received += 1;
            let header = *s.user_header();
            let (id, last) = (self.id, self.last_tick_seq);
            let Some(payload) = self.accept(
                "world tick",
                header.tick,
                checked(s.payload(), self.schedule.n_agents(), |p| header.check_entry(p, id - 1, last)),
            ) else {
                continue;
            };
            self.last_tick_seq = Some(header.seq);
            let x = payload.get(self.id - 1).map(|m| m.x[..self.nx].to_vec());
            let payload = if self.pinned { payload.to_vec() } else { Vec::new() };
            match x {
                Some(x) => self.pending.push_back((header, x, payload)),
                None if header.shutdown != 0 => self.pending.push_back((header, Vec::new(), Vec::new())),
                None => warn!(tick = header.tick, "world tick without a measurement for this agent"),
            }
        }
        Ok(())
    }

    pub(super) fn drain_weights(&mut self) -> Result<(), RuntimeError> {
        while let Some(s) = ipc!("links receive", self.links.receive())? {
            self.received += 1;
            let h = *s.user_header();
            let capacity = self.weights_scratch.len() + self.schedule.n_agents();
            let last = self.last_links_seq;
            let Some(payload) = self.accept("link weights", h.tick, checked(s.payload(), capacity, |p| h.check(p, last))) else { continue };
            let all = h.weights(payload);
            if all.len() != self.weights_scratch.len() || h.n_agents as usize != self.schedule.n_agents() {
                self.rejected += 1;
                warn!(tick = h.tick, edges = all.len(), agents = h.n_agents, "link weights of another graph rejected");
                continue;
            }
            self.last_links_seq = Some(h.seq);
            let weights = self.in_edge_index.iter().map(|&e| all[e]).collect();
            let roster = self.in_ids.iter().map(|&j| h.incarnation(payload, j)).collect();
            self.weights.insert(h.tick, (weights, roster));
        }
        Ok(())
    }

    pub(super) fn drain_verdicts(&mut self) -> Result<(), RuntimeError> {
        while let Some(s) = ipc!("world/verdict receive", self.verdicts.receive())? {
            self.received += 1;
            let h = *s.user_header();
            let last = self.last_verdict_seq;
            let Some(payload) = self.accept("verdict", h.tick, checked(s.payload(), self.schedule.n_agents(), |p| h.check(p, last))) else {
                continue;
            };
            self.last_verdict_seq = Some(h.seq);
            self.schedule.merge_verdict(payload);
        }
        Ok(())
    }

    /// Each in-neighbour's estimate valid at t_k (None where not expected or not in), or None
    /// while an expected one is still on its way.
    pub(super) fn neighbour_estimates(&mut self, k: u64, expected: &[Expect]) -> Result<Option<Vec<Option<Estimate>>>, RuntimeError> {
        let mut got = Vec::with_capacity(self.neighbours.len());
        for (sub, buf) in self.neighbours.iter().zip(self.neighbour_buf.iter_mut()) {
            while let Some(s) = ipc!("estimate receive", sub.receive())? {
                self.received += 1;
                buf.push_back(*s);
            }
            while buf.front().is_some_and(|e| e.tick < k) {
                buf.pop_front();
            }
            // Integrity is checked downstream (links), after fault injection.
            got.push(buf.front().filter(|e| e.tick == k).copied());
        }
        Ok(AgentSchedule::inputs(expected, &got))
    }
}
