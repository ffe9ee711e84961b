//! Rows: when tick k's row is final, who is absent from it, and the link-health rows.

use super::*;
use swarm_record::columns::{links, timeseries};

impl<T: Transport> Session<T> {
    /// Writes every row whose successor tick is in; publishes the weights it unlocks.
    pub(super) fn finalize(
        &mut self,
        children: &mut Children,
        collector: &mut Collector,
        bar: Option<&ProgressBar>,
    ) -> Result<(), CoordError> {
        while self.next_row <= self.last {
            let k = self.next_row;
            let Some(wall_ns) = self.store.ticks.get(&(k + 1)).map(|(h, _)| h.wall_ns_prev) else { break };
            if !self.row_complete(k) {
                break;
            }
            collector.tick_wall_us.push(wall_ns as f64 / 1000.0);
            let Some((header, measurements)) = self.store.ticks.remove(&k) else {
                collector.lost += self.m as u64;
                self.next_row += 1;
                continue;
            };
            let estimates: Vec<Option<Box<Estimate>>> = self.store.estimates.iter_mut().map(|e| e.remove(&k)).collect();
            let estimates: Vec<Option<&Estimate>> = estimates.iter().map(|e| e.as_deref()).collect();
            let commands: Vec<Option<Command>> = self.store.commands.iter_mut().map(|c| c.remove(&k)).collect();
            let (weights, roster) = self.store.published.remove(&k).unwrap_or_default();
            collector.absent = self.absent_at(children, k, &roster, &estimates, &commands)?;
            self.row_roster = roster.clone();
            let row = TickRow { header: &header, measurements: &measurements, estimates: &estimates, commands: &commands };
            collector.add(&row).map_err(|e| CoordError::Io { path: timeseries::FILE.into(), source: e })?;
            self.health_rows(k, header.t, &weights)?;
            self.store.estimates.iter_mut().for_each(|e| drop_through(e, k));
            self.store.commands.iter_mut().for_each(|c| drop_through(c, k));
            self.next_row += 1;
            if let Some(bar) = bar {
                bar.set_position(self.next_row);
            }
        }
        // One batch (and one notification) per call, however many rows were final.
        self.publish_weights(self.next_row + self.lookahead)?;
        Ok(())
    }

    /// Whether every agent of tick k's roster sent its estimate valid at t_k (none on its first
    /// tick), its command and its link health of tick k, or was given up. Waiting for all three
    /// keeps the estimate queues as short as the command queues (an agent can run ahead while a
    /// drain is under way) and no links.csv row is lost.
    pub(super) fn row_complete(&self, k: u64) -> bool {
        let Some((_, roster)) = self.store.published.get(&k) else { return true };
        (0..self.m).all(|i| {
            let r = roster[i];
            let first = self.row_roster.get(i).is_none_or(|&p| p != r);
            // Health comes after the command: without it the tick's links.csv rows would be
            // lost (a later report means it was rejected).
            let health = self.store.health[i].range(k..).next().is_some();
            let sent = self.store.commands[i].contains_key(&k) && (first || self.store.estimates[i].contains_key(&k)) && health;
            r == 0 || sent || self.verdict[i] == r || self.faults.given_up[i] == Some(r)
        })
    }

    /// Which agents have no row at tick k. An agent listed in the roster whose command is missing
    /// although the world moved on was given up by the world (it missed the tick deadline).
    pub(super) fn absent_at(
        &mut self,
        children: &mut Children,
        k: u64,
        roster: &[u32],
        estimates: &[Option<&Estimate>],
        commands: &[Option<Command>],
    ) -> Result<Vec<bool>, CoordError> {
        let mut absent = vec![false; self.m];
        for i in 0..self.m {
            let r = roster.get(i).copied().unwrap_or(1);
            if r != 0 && commands[i].is_none() && self.faults.given_up[i] != Some(r) {
                self.given_up(children, i + 1, k, r)?;
            }
            let gone = r == 0 || self.faults.given_up[i] == Some(r);
            self.held[i] += u64::from(gone);
            if let Some(h) = self.health.as_mut() {
                h.absent_ticks[i] += u64::from(gone);
            }
            // A rejoined agent's first tick has its command but no estimate yet.
            absent[i] = gone || (estimates[i].is_none() && self.faults.fates[i].restarts > 0);
        }
        Ok(absent)
    }

    /// The world gave up on agent `i` at tick k: a planned hang is detected (SIGKILL, treated as
    /// crashed); anything else fails the run.
    pub(super) fn given_up(&mut self, children: &mut Children, i: usize, k: u64, incarnation: u32) -> Result<(), CoordError> {
        let Some(stopped) = self.faults.stopped[i - 1].take() else {
            let label = children.agent(i).map_or(format!("agent {i}"), |n| children.procs[n].label());
            return Err(CoordError::Failed(format!(
                "{label} hangs: no command for tick {k} within the tick deadline of {:.1} s (not a fault of the scenario)",
                self.scenario.timing.tick_deadline
            )));
        };
        let detected_after = stopped.elapsed().as_secs_f64();
        children.kill_agent(i);
        self.cleanup_dead_nodes();
        self.faults.given_up[i - 1] = Some(incarnation);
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

    pub(super) fn health_rows(&mut self, k: u64, t: f64, weights: &[f64]) -> Result<(), CoordError> {
        let Some(log) = self.health.as_mut() else { return Ok(()) };
        for (i, reports) in self.store.health.iter_mut().enumerate() {
            if let Some((iso, edges)) = reports.remove(&k) {
                log.add(t, i + 1, iso, &edges, weights).map_err(|e| CoordError::Io { path: links::FILE.into(), source: e })?;
            }
            drop_through(reports, k);
        }
        Ok(())
    }
}

/// Removes the entries of ticks ≤ k (the map's oldest).
fn drop_through<V>(map: &mut BTreeMap<u64, V>, k: u64) {
    while map.first_key_value().is_some_and(|(&t, _)| t <= k) {
        map.pop_first();
    }
}
