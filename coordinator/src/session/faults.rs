//! Process faults of the scenario executed at their tick, and the reports of children that hang
//! or die.

use super::*;

/// How long a verdict on an agent of another host waits for news of that host (three Zenoh
/// leases).
const HOST_LOSS_WAIT: Duration = Duration::from_secs(3);

impl<T: Transport, P: Wire + PayloadRow + NeighbourPayload> Session<T, P> {
    /// Executes every process fault whose tick has come (see `process_faults` for the order).
    pub(super) fn apply_process_faults(&mut self, children: &mut Children) -> Result<bool, CoordError> {
        let mut any = false;
        while let Some(ev) = self.faults.due(self.next_weights) {
            let i = ev.agent;
            // Everything of the tick before the fault's is in (`RowFinaliser::served_through`).
            let finished = ev.tick == 0 || self.rows.served_through(i - 1, ev.tick - 1);
            let alive = children.agent(i).is_some();
            match ev.fault {
                ProcessFault::Crash | ProcessFault::Hang if alive && !finished => break,
                ProcessFault::Crash if alive => {
                    children.kill_agent(i);
                    self.cleanup_dead_nodes();
                    self.faults.incarnation[i - 1] = 0;
                    self.faults.record(i, ev.tick, ev.fault, serde_json::json!({}));
                }
                ProcessFault::Hang if alive => {
                    children.stop_agent(i);
                    self.faults.stopped[i - 1] = Some(Instant::now());
                    self.faults.record(i, ev.tick, ev.fault, serde_json::json!({}));
                }
                ProcessFault::Restart if alive && self.faults.stopped[i - 1].is_some() => break, // hang not detected yet
                ProcessFault::Restart if !alive => {
                    if self.rows.latest_tick().is_none_or(|t| t < ev.tick) {
                        break;
                    }
                    self.restart(children, i, ev.tick)?;
                }
                _ => {
                    tracing::warn!(agent = i, tick = ev.tick, fault = ?ev.fault, "process fault skipped (the agent is not in a state it applies to)")
                }
            }
            self.faults.done();
            any = true;
        }
        if any {
            self.publish_weights(self.rows.next_row() + self.lookahead)?;
        }
        Ok(any)
    }

    /// Starts agent `i` again at tick k: it serves from k+1 and is in the roster from k+1.
    pub(super) fn restart(&mut self, children: &mut Children, i: usize, k: u64) -> Result<(), CoordError> {
        self.cleanup_dead_nodes();
        children.respawn_agent(i, k + 1).map_err(|e| CoordError::Failed(e.to_string()))?;
        let start = Instant::now();
        // The rejoined agent says hello (a health report of tick k) once it listens to world/tick.
        while !self.rows.has_health_from(i - 1, k) {
            self.drain()?;
            if let Some(n) = children.poll() {
                return Err(self.child_failed(children, n));
            }
            if start.elapsed() > STARTUP_TIMEOUT {
                return Err(CoordError::Failed(format!("restarted agent {i} did not connect within {} s", STARTUP_TIMEOUT.as_secs())));
            }
            interrupted()?;
            self.transport.pause(Duration::from_millis(1)); // EINTR: the loop checks again
        }
        self.rows.restarted(i - 1, k);
        if let Some(log) = self.health.as_mut() {
            log.restarted(i);
        }
        let n = self.faults.fates[i - 1].restarts + 2;
        self.faults.rejoin_at[i - 1] = Some((k + 1, n));
        self.faults.record(
            i,
            k,
            ProcessFault::Restart,
            serde_json::json!({ "first_tick": k + 1, "connect_s": start.elapsed().as_secs_f64() }),
        );
        Ok(())
    }

    /// A process whose host became unreachable (`--hosts`): an agent is reported lost and the
    /// run goes on without it (the world gives up on it at the tick deadline); without the
    /// world the run cannot go on.
    pub(super) fn lost_with_host(&mut self, children: &mut Children, n: usize) -> Result<(), CoordError> {
        let p = &mut children.procs[n];
        p.retired = true;
        let host = p.child.host().unwrap_or("?").to_owned();
        let tick = self.rows.latest_tick().unwrap_or(0);
        eprintln!("coordinator: host {host} is unreachable: {} lost with it at tick {tick}", p.label());
        match p.role {
            Role::Agent(i) => {
                self.faults.record(i, tick, ProcessFault::Crash, serde_json::json!({ "lost_with_host": host }));
                // As after a planned hang: the world's verdict at the tick deadline is expected.
                self.faults.stopped[i - 1] = Some(Instant::now());
                Ok(())
            }
            Role::World => Err(CoordError::Failed(format!("host {host} is unreachable: the world was lost with it at tick {tick}"))),
        }
    }

    /// The world gave up on agent i, which no fault of the scenario stopped: if it runs on
    /// another host, that host may be lost without the coordinator knowing yet (Zenoh's lease
    /// and the tick deadline are alike), so the host's verdict is awaited before the agent is
    /// called hung. When it was lost: when (as for a planned hang).
    pub(super) fn lost_host_of(&mut self, children: &mut Children, i: usize) -> Result<Option<Instant>, CoordError> {
        let Some(n) = children.agent(i).filter(|&n| children.procs[n].child.host().is_some()) else { return Ok(None) };
        let start = Instant::now();
        while start.elapsed() < HOST_LOSS_WAIT {
            if children.reap(n) {
                if !children.procs[n].lost {
                    return Ok(None);
                }
                self.lost_with_host(children, n)?;
                return Ok(self.faults.stopped[i - 1].take());
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        Ok(None)
    }

    pub(super) fn saw_shutdown(&self) -> bool {
        self.rows.latest_tick().is_some_and(|t| t > self.last)
    }

    /// Agents that have not served the pending tick (no health report of it, the last thing an
    /// agent publishes of a tick).
    pub(super) fn not_served(&self) -> Vec<usize> {
        let Some(p) = self.rows.latest_tick() else { return Vec::new() };
        (0..self.m).filter(|&i| self.rows.last_health(i).is_none_or(|c| c < p)).map(|i| i + 1).collect()
    }

    pub(super) fn hang_report(&self, children: &Children, limit: Duration) -> String {
        let label = |role: Role| children.procs.iter().find(|p| p.role == role).map_or(role.to_string(), |p| p.label());
        let secs = limit.as_secs_f64();
        let Some(p) = self.rows.latest_tick() else {
            return format!("{} hangs: no tick 0 within {secs:.1} s of start-up", label(Role::World));
        };
        if self.saw_shutdown() {
            let (k, waits) = self.next_row_waits(8);
            return format!("the run stalled after the world's shutdown: row {k} of {} waits for {waits}", self.last);
        }
        let missing = self.not_served();
        let state = self.row_state();
        if missing.is_empty() {
            return format!("{} hangs: every agent served tick {p} but no tick {} within {secs:.1} s ({state})", label(Role::World), p + 1);
        }
        let names: Vec<String> = missing.iter().map(|&i| label(Role::Agent(i))).collect();
        format!("{} hang(s): tick {p} not served within {secs:.1} s ({state})", names.join(", "))
    }

    /// Where the coordinator's own side stands, for a hang report: the next row and what it
    /// lacks, and how far the link weights are out (a stall in either stops everyone).
    fn row_state(&self) -> String {
        let (k, waits) = self.next_row_waits(4);
        format!("next row {k} waits for {waits}; weights out up to tick {}", self.next_weights.saturating_sub(1))
    }

    /// The next row, and what it waits for: the world's next tick, up to `most` missing pieces.
    fn next_row_waits(&self, most: usize) -> (u64, String) {
        let (k, successor, lacking) = self.rows.waiting_for(most);
        let lacking: Vec<String> = lacking.iter().map(|(i, what)| format!("agent {} {what}", i + 1)).collect();
        let agents = if lacking.is_empty() { "nothing of the agents".into() } else { lacking.join(", ") };
        (k, format!("{}{agents}", if successor { "" } else { "world tick k + 1; " }))
    }

    /// The failure report for child `i`, which just exited, naming every child that died on
    /// its own (the others are stopped by the caller). A child's death is the run's
    /// interruption only when the coordinator itself was asked to terminate (Ctrl-C reaches
    /// the whole process group).
    pub(super) fn child_failed(&self, children: &mut Children, i: usize) -> CoordError {
        if signals::termination_requested() {
            return CoordError::Interrupted;
        }
        let mut dead = vec![i];
        dead.extend(children.reap_within(DEATH_GRACE));
        if signals::termination_requested() {
            return CoordError::Interrupted;
        }
        let reports: Vec<String> = dead.iter().map(|&n| self.death_report(&children.procs[n])).collect();
        CoordError::Failed(format!("{} before the run ended", reports.join("; ")))
    }

    /// "agent 3 (pid 1234) was killed by signal 11 (SIGSEGV)", with a hint where one helps.
    fn death_report(&self, p: &crate::children::Proc) -> String {
        let Some(status) = p.status else { return format!("{} ended", p.label()) };
        let mut msg = format!("{} {}", p.label(), describe(status));
        if status.code() == Some(2) {
            msg.push_str(" (it rejected the resolved scenario or its arguments: are the world/agent binaries stale? rebuild with `cargo build --release --workspace`)");
        }
        if status.code() == Some(130) {
            msg.push_str(" (it was sent SIGINT or SIGTERM; a run is interrupted through the coordinator)");
        }
        if p.role == Role::World && status.code() == Some(3) {
            let names: Vec<String> = self.not_served().iter().map(|i| format!("agent {i}")).collect();
            msg.push_str(&format!(" (tick deadline missed; tick not served by {})", names.join(", ")));
        }
        msg
    }
}
