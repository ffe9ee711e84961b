//! The dispositions of `signals::install`, in a process of their own (the flag is global).

use std::time::{Duration, Instant};

use iceoryx2::prelude::*;
use swarm_msgs::signals::{attach_wake, check, install, termination_requested};
use swarm_msgs::{create_waitset, RuntimeError};

#[test]
fn dispositions_after_install() {
    install().expect("install");
    // Job control is ignored: the test process is neither stopped nor interrupted.
    signal_hook::low_level::raise(libc::SIGTSTP).expect("raise SIGTSTP");
    signal_hook::low_level::raise(libc::SIGTTOU).expect("raise SIGTTOU");
    assert!(!termination_requested());
    assert!(check().is_ok());
    let waitset = create_waitset::<ipc::Service>().expect("waitset");
    let guard = attach_wake(&waitset).expect("attach").expect("installed");
    // SIGTERM sets the flag, does not kill, and wakes a wait that had not seen it.
    signal_hook::low_level::raise(libc::SIGTERM).expect("raise SIGTERM");
    assert!(termination_requested());
    assert!(matches!(check(), Err(RuntimeError::Interrupted)));
    let start = Instant::now();
    let mut woken = false;
    waitset
        .wait_and_process_once_with_timeout(
            |id| {
                woken |= id.has_event_from(&guard);
                CallbackProgression::Continue
            },
            Duration::from_secs(10),
        )
        .expect("wait");
    assert!(woken, "the wait was not woken by the termination wake-up");
    assert!(start.elapsed() < Duration::from_secs(5), "woken only after {:?}", start.elapsed());
}
