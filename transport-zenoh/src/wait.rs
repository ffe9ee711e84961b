//! Blocking until a wake-up arrives: every listener of a process counts its wake-ups and rings
//! the process's [`Doorbell`]; a [`ZenohWaiter`] sleeps on the doorbell's condition variable.
//! The counters are read under the doorbell's lock, so a ring between the check and the sleep
//! is never lost; the sleep is cut into short slices so a termination request ends it too.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Condvar, Mutex, PoisonError};
use std::time::{Duration, Instant};

use swarm_msgs::{signals, RuntimeError};

use crate::ports::ZenohListener;
use swarm_transport::Wait;

/// Longest sleep between two looks at the termination flag.
const SLICE: Duration = Duration::from_millis(20);

/// What the listeners of one process ring.
#[derive(Debug, Default)]
pub struct Doorbell {
    rings: Mutex<u64>,
    cv: Condvar,
}

impl Doorbell {
    /// Wakes every waiter (called from the transport's receive threads).
    pub fn ring(&self) {
        let mut n = self.rings.lock().unwrap_or_else(PoisonError::into_inner);
        *n = n.wrapping_add(1);
        self.cv.notify_all();
    }
}

/// Counts one listener's wake-ups, then rings the doorbell.
pub(crate) fn on_wake(pending: &AtomicU64, bell: &Doorbell) {
    pending.fetch_add(1, Ordering::AcqRel);
    bell.ring();
}

/// A wait over listeners borrowed for `'a`.
pub struct ZenohWaiter<'a> {
    bell: &'a Arc<Doorbell>,
    listeners: &'a [ZenohListener],
    watched: Vec<bool>,
    interval: Option<Duration>,
    fired: Vec<bool>,
}

impl<'a> ZenohWaiter<'a> {
    pub(crate) fn new(bell: &'a Arc<Doorbell>, listeners: &'a [ZenohListener], watched: &[bool], interval: Option<Duration>) -> Self {
        let watched = (0..listeners.len()).map(|i| watched.get(i).copied().unwrap_or(true)).collect();
        ZenohWaiter { bell, listeners, watched, interval, fired: vec![false; listeners.len()] }
    }

    /// Takes the pending wake-ups of every watched listener; whether any had one.
    fn take(&mut self) -> bool {
        let mut any = false;
        for ((f, l), w) in self.fired.iter_mut().zip(self.listeners).zip(&self.watched) {
            *f = *w && l.take() > 0;
            any |= *f;
        }
        any
    }
}

impl Wait for ZenohWaiter<'_> {
    fn wait(&mut self, timeout: Option<Duration>) -> Result<&[bool], RuntimeError> {
        signals::check()?;
        let limit = match (timeout, self.interval) {
            (Some(t), Some(i)) => Some(t.min(i)),
            (t, i) => t.or(i),
        };
        let deadline = limit.map(|d| Instant::now() + d);
        let mut guard = self.bell.rings.lock().unwrap_or_else(PoisonError::into_inner);
        while !self.take() {
            let now = Instant::now();
            let slice = deadline.map_or(SLICE, |d| d.saturating_duration_since(now).min(SLICE));
            if slice.is_zero() {
                break;
            }
            guard = self.bell.cv.wait_timeout(guard, slice).unwrap_or_else(PoisonError::into_inner).0;
            drop(guard);
            signals::check()?;
            guard = self.bell.rings.lock().unwrap_or_else(PoisonError::into_inner);
        }
        drop(guard);
        Ok(&self.fired)
    }

    fn watch(&mut self, i: usize, on: bool) -> Result<(), RuntimeError> {
        let Some(w) = self.watched.get_mut(i) else { return Err(RuntimeError::ipc("zenoh waiter", format!("no listener {i}"))) };
        *w = on;
        Ok(())
    }

    fn consume(&mut self, i: usize) -> Result<(), RuntimeError> {
        if let Some(l) = self.listeners.get(i) {
            l.take();
        }
        Ok(())
    }
}
