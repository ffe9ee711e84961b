//! What the serve loop counts for its debug log (`served`): ticks served, wake-ups (and those
//! that served nothing), waits left to an upstream in-neighbour that ran out, wall time waiting,
//! and the CPU of the loop and of the law in it.

use std::time::{Duration, Instant};

/// The serve loop's counters.
pub(super) struct ServeLog {
    pub served: u64,
    pub wakes: u64,
    idle_wakes: u64,
    served_at_wake: u64,
    pub upstream_timeouts: u64,
    t_wait: Duration,
    t_start: Instant,
    /// Thread CPU at the start of the loop, when the log is on.
    cpu_start: Option<Duration>,
}

impl ServeLog {
    pub fn start(cpu: bool) -> Self {
        ServeLog {
            served: 0,
            wakes: 0,
            idle_wakes: 0,
            served_at_wake: 0,
            upstream_timeouts: 0,
            t_wait: Duration::ZERO,
            t_start: Instant::now(),
            cpu_start: cpu.then(swarm_msgs::thread_cpu),
        }
    }

    /// A wait begins: counts the previous wake-up as idle if it served nothing.
    pub fn before_wait(&mut self) {
        if self.wakes > 0 && self.served == self.served_at_wake {
            self.idle_wakes += 1;
        }
        self.served_at_wake = self.served;
    }

    /// A wait that began at `w0` ended.
    pub fn after_wait(&mut self, w0: Instant) {
        self.t_wait += w0.elapsed();
        self.wakes += 1;
    }

    /// The `served` line: `t_step`/`cpu_step` are the law's wall and CPU time.
    pub fn log(&self, agent: usize, t_step: Duration, cpu_step: Option<Duration>) {
        let (served, wakes, idle_wakes, upstream_timeouts, t_wait) =
            (self.served, self.wakes, self.idle_wakes, self.upstream_timeouts, self.t_wait);
        let cpu_loop = self.cpu_start.map(|c| swarm_msgs::thread_cpu().saturating_sub(c));
        let total = self.t_start.elapsed();
        tracing::debug!(agent, served, wakes, idle_wakes, upstream_timeouts, ?t_wait, ?t_step, ?total, ?cpu_step, ?cpu_loop, "served");
    }
}
