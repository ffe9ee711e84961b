//! CPU time of the bench's runs (user + system, `getrusage`) and the figures per agent-tick.
//!
//! An in-process run is all in the coordinator: its `RUSAGE_SELF` delta. A multi-process run is
//! the coordinator's `RUSAGE_SELF` delta plus its `RUSAGE_CHILDREN` delta: the world and the
//! agents are its direct children and every one is reaped before `crate::run` returns, so the
//! children's figure holds all of them once the run is over. The bench's memory watcher thread
//! samples `/proc` during a multi run; its own CPU (`RUSAGE_THREAD`) is taken out again.

/// User + system seconds of `who` (`libc::RUSAGE_SELF`, `RUSAGE_CHILDREN`, `RUSAGE_THREAD`).
#[allow(unsafe_code)]
pub fn cpu_s(who: libc::c_int) -> f64 {
    // SAFETY: getrusage only writes into the zeroed struct we own and pass by valid pointer.
    let u = unsafe {
        let mut u: libc::rusage = std::mem::zeroed();
        if libc::getrusage(who, &mut u) != 0 {
            return f64::NAN;
        }
        u
    };
    let s = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    s(u.ru_utime) + s(u.ru_stime)
}

/// CPU of this process and of its reaped children since [`CpuClock::start`].
#[derive(Debug, Clone, Copy)]
pub struct CpuClock {
    own: f64,
    children: f64,
}

impl CpuClock {
    pub fn start() -> CpuClock {
        CpuClock { own: cpu_s(libc::RUSAGE_SELF), children: cpu_s(libc::RUSAGE_CHILDREN) }
    }

    /// (own, children) seconds since the start.
    pub fn elapsed(&self) -> (f64, f64) {
        (cpu_s(libc::RUSAGE_SELF) - self.own, cpu_s(libc::RUSAGE_CHILDREN) - self.children)
    }
}

/// Agent-ticks of a run: agents × ticks executed.
pub fn agent_ticks(agents: usize, ticks: u64) -> f64 {
    agents as f64 * ticks as f64
}

/// CPU per agent-tick, µs; None without agent-ticks or a finite CPU figure.
pub fn per_agent_tick_us(cpu_s: f64, agent_ticks: f64) -> Option<f64> {
    (agent_ticks > 0.0 && cpu_s.is_finite()).then(|| cpu_s * 1e6 / agent_ticks)
}

/// What the processes cost per agent-tick over the in-process run of the same work, µs:
/// (CPU multi − CPU in-process) ÷ agent-ticks. Both runs are of one repeat (same scenario, seed,
/// N, ticks), so the agent-ticks are the same.
pub fn overhead_us(cpu_multi_s: f64, cpu_in_process_s: f64, agent_ticks: f64) -> Option<f64> {
    per_agent_tick_us(cpu_multi_s - cpu_in_process_s, agent_ticks)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn per_agent_tick_is_cpu_over_agents_times_ticks() {
        // 20 agents × 1001 ticks, 2.002 s of CPU: 100 µs per agent-tick.
        let at = agent_ticks(20, 1001);
        assert_eq!(at, 20_020.0);
        assert!((per_agent_tick_us(2.002, at).unwrap_or(f64::NAN) - 100.0).abs() < 1e-9);
        assert_eq!(per_agent_tick_us(1.0, 0.0), None);
        assert_eq!(per_agent_tick_us(f64::NAN, at), None);
    }

    #[test]
    fn overhead_is_the_cpu_difference_per_agent_tick() {
        // 5 agents × 201 ticks; 0.603 s multi against 0.201 s in process: 400 µs over 200 µs.
        let at = agent_ticks(5, 201);
        assert!((overhead_us(0.603, 0.201, at).unwrap_or(f64::NAN) - 400.0).abs() < 1e-9);
        assert!((per_agent_tick_us(0.201, at).unwrap_or(f64::NAN) - 200.0).abs() < 1e-9);
    }

    #[test]
    fn the_clock_sees_this_threads_work() {
        let clock = CpuClock::start();
        let thread0 = cpu_s(libc::RUSAGE_THREAD);
        let mut x = 0u64;
        // Spin on CPU time, not wall time: a loaded machine may preempt this thread.
        while cpu_s(libc::RUSAGE_THREAD) - thread0 < 0.02 {
            x = std::hint::black_box(x.wrapping_mul(6364136223846793005).wrapping_add(1));
        }
        let (own, children) = clock.elapsed();
        assert!(own >= 0.015, "20 ms of this thread's CPU, {own} s of the process's");
        assert!(children >= 0.0);
    }
}
