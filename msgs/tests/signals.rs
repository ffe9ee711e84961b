//! The dispositions of `signals::install`, in a process of their own (the flag is global).

use swarm_msgs::signals::{check, install, termination_requested};
use swarm_msgs::RuntimeError;

#[test]
fn dispositions_after_install() {
    install().expect("install");
    // Job control is ignored: the test process is neither stopped nor interrupted.
    signal_hook::low_level::raise(libc::SIGTSTP).expect("raise SIGTSTP");
    signal_hook::low_level::raise(libc::SIGTTOU).expect("raise SIGTTOU");
    assert!(!termination_requested());
    assert!(check().is_ok());
    // SIGTERM sets the flag and does not kill.
    signal_hook::low_level::raise(libc::SIGTERM).expect("raise SIGTERM");
    assert!(termination_requested());
    assert!(matches!(check(), Err(RuntimeError::Interrupted)));
}
