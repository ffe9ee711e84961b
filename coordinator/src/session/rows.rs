//! Rows: the side effects of the row finaliser (`swarm_lockstep::protocol::RowFinaliser`, which
//! decides when row k is final, whom to give up at it and who is absent from it): killing a
//! detected hang, writing the rows and the link-health rows.

use super::*;
use swarm_lockstep::protocol::{Close, Open, OpenRow, Payloads, Row, RowFinaliser};
use swarm_msgs::TickStats;
use swarm_record::columns::{links, timeseries};

/// The samples as the coordinator receives them.
pub(super) struct Samples<P>(std::marker::PhantomData<P>);

impl<P> Payloads for Samples<P> {
    type Tick = (TickHeader, Vec<Measurement>);
    /// By value: the finaliser's deques move an estimate only when they grow.
    type Estimate = P;
    type Command = Command;
    /// (the tick's statistics, isolated ticks, per-edge counters)
    type Health = (TickStats, u64, Vec<EdgeHealth>);
    type Weights = Vec<f64>;
}

/// The coordinator's row state: the samples until their row is final, and its decisions.
pub(super) type Rows<P> = RowFinaliser<Samples<P>>;

impl<T: Transport, P: Wire + PayloadRow + NeighbourPayload> Session<T, P> {
    /// Writes every row that is final; publishes the weights it unlocks.
    pub(super) fn finalize(
        &mut self,
        children: &mut Children,
        collector: &mut Collector,
        bar: Option<&ProgressBar>,
    ) -> Result<(), CoordError> {
        while let Some((successor, _)) = self.rows.final_row() {
            collector.tick_wall_us.push(successor.wall_ns_prev as f64 / 1000.0);
            let open = match self.rows.open() {
                Some(Open::Row(open)) => open,
                Some(Open::Lost(_)) => {
                    collector.lost += self.m as u64;
                    continue;
                }
                None => break, // final_row said it is final: not reached
            };
            let row = self.close(children, open)?;
            self.write_row(collector, row)?;
            if let Some(bar) = bar {
                bar.set_position(self.rows.next_row());
            }
        }
        // One batch (and one notification) per call, however many rows were final.
        self.publish_weights(self.rows.next_row() + self.lookahead)?;
        Ok(())
    }

    /// Closes an open row, giving up every agent the finaliser names.
    fn close(&mut self, children: &mut Children, mut open: OpenRow<Samples<P>>) -> Result<Row<Samples<P>>, CoordError> {
        loop {
            match self.rows.close(open) {
                Close::Done(row) => return Ok(row),
                Close::GiveUp(row, i, incarnation) => {
                    self.given_up(children, i + 1, row.k(), incarnation)?;
                    open = row;
                }
            }
        }
    }

    fn write_row(&mut self, collector: &mut Collector, row: Row<Samples<P>>) -> Result<(), CoordError> {
        let (header, measurements) = &row.tick;
        let estimates: Vec<Option<&P>> = row.estimates.iter().map(Option::as_ref).collect();
        collector.absent = row.absent;
        let stats: Vec<Option<TickStats>> = row.health.iter().map(|h| h.as_ref().map(|(s, _, _)| *s)).collect();
        let tick_row = TickRow { header, measurements, estimates: &estimates, commands: &row.commands, stats: &stats };
        collector.add(&tick_row).map_err(|e| CoordError::Io { path: timeseries::FILE.into(), source: e })?;
        let Some(log) = self.health.as_mut() else { return Ok(()) };
        let weights = row.weights.as_deref().unwrap_or_default();
        for (i, report) in row.health.iter().enumerate() {
            if let Some((_, iso, edges)) = report {
                log.add(header.t, i + 1, *iso, edges, weights).map_err(|e| CoordError::Io { path: links::FILE.into(), source: e })?;
            }
        }
        Ok(())
    }

    /// The world gave up on agent `i` at tick k: a planned hang is detected (SIGKILL, treated as
    /// crashed); anything else fails the run.
    pub(super) fn given_up(&mut self, children: &mut Children, i: usize, k: u64, incarnation: u32) -> Result<(), CoordError> {
        let stopped = match self.faults.stopped[i - 1].take() {
            Some(s) => Some(s),
            None => self.lost_host_of(children, i)?,
        };
        let Some(stopped) = stopped else {
            let label = children.agent(i).map_or(format!("agent {i}"), |n| children.procs[n].label());
            return Err(CoordError::Failed(format!(
                "{label} hangs: no command for tick {k} within the tick deadline of {:.1} s (not a fault of the scenario)",
                self.scenario.timing.tick_deadline
            )));
        };
        let detected_after = stopped.elapsed().as_secs_f64();
        children.kill_agent(i);
        self.cleanup_dead_nodes();
        self.rows.gave_up(i - 1, incarnation);
        self.faults.incarnation[i - 1] = 0;
        let extra = serde_json::json!({ "detected_tick": k, "detected_after_s": detected_after, "deadline_s": self.scenario.timing.tick_deadline, "treated_as": "crashed" });
        if let Some(ev) = self.faults.fates[i - 1].events.last_mut().and_then(|e| e.as_object_mut()) {
            if let serde_json::Value::Object(extra) = extra {
                ev.extend(extra);
            }
        }
        tracing::warn!(agent = i, tick = k, detected_after, "hung agent detected and killed");
        Ok(())
    }

    /// Per agent: ticks the world applied the missing-input policy (absent or given up).
    pub fn held(&self) -> &[u64] {
        self.rows.held()
    }

    /// The link health log, handed over with the ticks each agent was absent: the finaliser's
    /// count of held inputs (one count, as in the in-process run).
    pub fn take_health(&mut self) -> Option<HealthLog> {
        let mut log = self.health.take()?;
        log.absent_ticks = self.rows.held().to_vec();
        Some(log)
    }
}
