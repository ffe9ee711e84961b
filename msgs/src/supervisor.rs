//! A child of the coordinator binds itself to it at start: the kernel sends SIGTERM when the
//! coordinator dies, however it dies (a SIGKILL or the OOM killer leaves no chance to stop the
//! children), and a child whose coordinator died before that exits at once.
//!
//! The child does this itself, first thing in `main`, rather than between fork and exec: a
//! `pre_exec` hook forces `fork`, which copies the coordinator's page tables (every mapped
//! segment of a 1000-agent run) once per child; without one, `std::process::Command` spawns with
//! `posix_spawn` (a vfork), and 1000 agents start in a fraction of the time.

/// The environment variable that carries the supervising coordinator's pid to its children.
pub const SUPERVISOR_ENV: &str = "SWARM_SUPERVISOR";

/// Names the process `name` (15 bytes at most) in `ps`, `top` and `perf`: the world and the
/// agents are the coordinator's executable, and would all show as `coordinator`.
#[allow(unsafe_code)]
pub fn set_process_name(name: &str) {
    let mut buf = [0u8; 16];
    let n = name.len().min(15);
    buf[..n].copy_from_slice(&name.as_bytes()[..n]);
    // SAFETY: PR_SET_NAME reads a NUL-terminated buffer of at most 16 bytes, which `buf` is.
    let _ = unsafe { libc::prctl(libc::PR_SET_NAME, buf.as_ptr() as libc::c_ulong, 0, 0, 0) };
}

/// Puts this process (and the threads it starts) in the `SCHED_BATCH` class: the scheduler no
/// longer preempts it for a process that just woke up, so a running agent finishes its burst
/// (an MPC solve, a row of ticks) before the one it woke takes the core. The world and the
/// agents block on their events, so they never hold a core long; the coordinator, which gates
/// everyone, stays in the normal class. Measured on 2 cores (paired benches, order alternated):
/// `swarm.toml` N = 20 0.61 → 0.51 s, N = 100 2.09 → 1.99 s wall, the same CPU, the solves'
/// wall p99 a third lower; `ch6.toml` within noise. A refusal (no such class) is logged only.
#[allow(unsafe_code)]
pub fn batch_scheduling() {
    let param = libc::sched_param { sched_priority: 0 };
    // SAFETY: sched_setscheduler reads the sched_param we own and pass by valid pointer; pid 0
    // is the calling process, which needs no privilege to enter SCHED_BATCH.
    if unsafe { libc::sched_setscheduler(0, libc::SCHED_BATCH, &param) } != 0 {
        tracing::debug!(error = %std::io::Error::last_os_error(), "SCHED_BATCH refused; normal scheduling");
    }
}

/// Asks for SIGTERM on the supervisor's death and checks it is still the parent. `Ok(false)`:
/// no supervisor named (a child started by hand); `Err`: the supervisor is already gone.
#[allow(unsafe_code)]
pub fn bind_to_supervisor() -> Result<bool, String> {
    let Some(pid) = std::env::var(SUPERVISOR_ENV).ok().and_then(|v| v.parse::<u32>().ok()) else { return Ok(false) };
    // SAFETY: prctl with PR_SET_PDEATHSIG takes plain integers and touches no memory of ours.
    if unsafe { libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM as libc::c_ulong, 0, 0, 0) } != 0 {
        return Err(format!("prctl(PR_SET_PDEATHSIG): {}", std::io::Error::last_os_error()));
    }
    // After the prctl: a supervisor that died before it is seen here (the child was re-parented).
    if std::os::unix::process::parent_id() != pid {
        return Err(format!("the coordinator (pid {pid}) is gone"));
    }
    Ok(true)
}
