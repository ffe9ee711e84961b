//! Signal dispositions of every process of a run, and the termination flag its waits consult.
//!
//! Only SIGINT and SIGTERM end a run: [`install`] turns them into a flag
//! ([`termination_requested`]) that every wait checks, and into a wake-up that every WaitSet
//! attaches ([`attach_wake`]). Every node and WaitSet is created with
//! `SignalHandlingMode::Disabled` (see `runtime`), so iceoryx2 itself never decides that a wait
//! means "stop". A wait that returns `Interrupt` for any other reason is retried.
//!
//! Why this is needed (iceoryx2 0.10, Linux):
//! - epoll_wait (a WaitSet wait) and nanosleep (`Node::wait`) return EINTR whenever a handled
//!   signal arrives, and epoll_wait also after a stop/continue with no handler at all
//!   (signal(7)); iceoryx2 reports both as `WaitSetRunResult::Interrupt` / `NodeWaitFailure::Interrupt`.
//! - iceoryx2's `SignalHandler` is a lazily created singleton (first wait, or the first
//!   zeroed shared-memory segment) that installs a recording handler for SIGCONT, SIGABRT,
//!   SIGINT, SIGQUIT, SIGTERM, SIGTSTP, SIGTTIN, SIGTTOU, SIGUSR1/2, SIGPROF, SIGURG and
//!   SIGVTALRM: such a signal then neither stops nor kills the process, it only interrupts the
//!   wait it is in (and is lost if none). [`install`] creates that singleton first, then puts
//!   every disposition back where it belongs, so iceoryx2 never installs its handlers later.
//! - Rust's runtime handles SIGSEGV and SIGBUS to detect stack overflows; a SIGSEGV sent with
//!   kill(2) is not a guard-page fault, so its handler resets the default and returns: the first
//!   one is swallowed. The default disposition makes any SIGSEGV fatal, and the coordinator
//!   reports a child's death by it (a stack overflow then shows as SIGSEGV, without Rust's
//!   "has overflowed its stack" line).
//! - Job control: SIGTSTP, SIGTTIN and SIGTTOU are ignored (a Ctrl-Z does nothing, the run goes
//!   on). Suspending one process of a lockstep would stall the rest, and a suspension longer
//!   than `tick_deadline` makes the world give up on an agent.

use std::os::fd::IntoRawFd;
use std::os::unix::net::UnixStream;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, OnceLock};

use iceoryx2::prelude::{FileDescriptor, FileDescriptorBased, Service, SynchronousMultiplexing, WaitSet, WaitSetGuard};

use crate::RuntimeError;

/// Set by the SIGINT/SIGTERM handler.
static TERMINATION: OnceLock<Arc<AtomicBool>> = OnceLock::new();
/// The read end of the socket the SIGINT/SIGTERM handler also writes to.
static WAKE: OnceLock<TerminationWake> = OnceLock::new();

/// Becomes readable when SIGINT/SIGTERM arrives. Attached to a WaitSet ([`attach_wake`]) it
/// ends the wait even when the signal came just after the flag was checked and before the
/// wait blocked (otherwise such a wait would sleep until its next event or timeout).
#[derive(Debug)]
pub struct TerminationWake {
    fd: FileDescriptor,
}

impl FileDescriptorBased for TerminationWake {
    fn file_descriptor(&self) -> &FileDescriptor {
        &self.fd
    }
}

impl SynchronousMultiplexing for TerminationWake {}

/// Attaches the termination wake-up to `waitset` (keep the guard as long as the waitset waits).
/// `None` before [`install`]. The socket is never drained: once it fires, the process ends.
pub fn attach_wake<S: Service>(waitset: &WaitSet<S>) -> Result<Option<WaitSetGuard<'_, 'static, S>>, RuntimeError> {
    let Some(wake) = WAKE.get() else { return Ok(None) };
    waitset.attach_notification(wake).map(Some).map_err(|e| RuntimeError::ipc("waitset attach (termination wake-up)", e))
}

/// Signals back to their default action after iceoryx2's singleton exists (see the module doc).
const DEFAULT: [libc::c_int; 10] = [
    libc::SIGCONT,
    libc::SIGABRT,
    libc::SIGQUIT,
    libc::SIGUSR1,
    libc::SIGUSR2,
    libc::SIGPROF,
    libc::SIGURG,
    libc::SIGVTALRM,
    libc::SIGSEGV,
    libc::SIGBUS,
];
/// Job-control stops, ignored (inherited through exec, and set again by every child).
const IGNORED: [libc::c_int; 3] = [libc::SIGTSTP, libc::SIGTTIN, libc::SIGTTOU];
/// The termination requests.
const TERMINATE: [libc::c_int; 2] = [libc::SIGINT, libc::SIGTERM];

/// Sets this process's signal dispositions (module doc). Idempotent; call it first thing in
/// every process of a run, before any iceoryx2 node, WaitSet or shared memory exists.
pub fn install() -> Result<(), RuntimeError> {
    if TERMINATION.get().is_some() {
        return Ok(());
    }
    // Creates iceoryx2's signal-handler singleton now, so that it never replaces what follows.
    let _ = iceoryx2_bb_posix::signal::SignalHandler::last_signal();
    for sig in DEFAULT.iter().chain(&TERMINATE) {
        set_disposition(*sig, libc::SIG_DFL)?;
    }
    for sig in IGNORED {
        set_disposition(sig, libc::SIG_IGN)?;
    }
    let handler = |sig: libc::c_int, e: std::io::Error| RuntimeError::ipc(format!("signal handler for {sig}"), e);
    let (read, write) = UnixStream::pair().map_err(|e| handler(0, e))?;
    for sig in TERMINATE {
        // The flag first: a woken wait must find it set.
        let flag = TERMINATION.get_or_init(|| Arc::new(AtomicBool::new(false)));
        signal_hook::flag::register(sig, Arc::clone(flag)).map_err(|e| handler(sig, e))?;
        let write = write.try_clone().map_err(|e| handler(sig, e))?;
        signal_hook::low_level::pipe::register(sig, write).map_err(|e| handler(sig, e))?;
    }
    read.set_nonblocking(true).map_err(|e| handler(0, e))?;
    if let Some(fd) = FileDescriptor::new(read.into_raw_fd()) {
        let _ = WAKE.set(TerminationWake { fd });
    }
    Ok(())
}

/// Whether SIGINT or SIGTERM arrived since [`install`].
pub fn termination_requested() -> bool {
    TERMINATION.get().is_some_and(|f| f.load(Ordering::SeqCst))
}

/// `Err(Interrupted)` once a termination was requested: call it around every wait, and retry a
/// wait that was merely interrupted.
pub fn check() -> Result<(), RuntimeError> {
    if termination_requested() {
        Err(RuntimeError::Interrupted)
    } else {
        Ok(())
    }
}

#[allow(unsafe_code)]
fn set_disposition(sig: libc::c_int, handler: libc::sighandler_t) -> Result<(), RuntimeError> {
    // SAFETY: SIG_DFL and SIG_IGN are not functions: no code of ours runs in signal context, and
    // sigaction(2) (behind signal(3) on glibc) only changes this process's disposition of `sig`.
    let previous = unsafe { libc::signal(sig, handler) };
    if previous == libc::SIG_ERR {
        return Err(RuntimeError::ipc(format!("disposition of signal {sig}"), std::io::Error::last_os_error()));
    }
    Ok(())
}
