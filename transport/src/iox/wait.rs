//! Blocking in an iceoryx2 WaitSet: the watched listeners, a periodic wake-up, and the
//! termination wake-up of `swarm_msgs::signals` (a SIGINT/SIGTERM that arrives between the
//! flag check and the wait still ends the wait).

use std::time::Duration;

use iceoryx2::port::listener::Listener;
use iceoryx2::prelude::*;
use swarm_msgs::{signals, RuntimeError};

use super::IoxListener;
use crate::Wait;

/// A wait over listeners borrowed for `'a`, in a WaitSet borrowed for `'a`.
pub struct IoxWaiter<'a, S: Service> {
    ws: &'a WaitSet<S>,
    listeners: &'a [IoxListener<S>],
    /// One per listener: attached while watched.
    guards: Vec<Option<WaitSetGuard<'a, 'a, S>>>,
    _interval: Option<WaitSetGuard<'a, 'static, S>>,
    _termination: Option<WaitSetGuard<'a, 'static, S>>,
    fired: Vec<bool>,
}

impl<'a, S: Service> IoxWaiter<'a, S>
where
    Listener<S>: SynchronousMultiplexing,
{
    pub(super) fn new(
        ws: &'a WaitSet<S>,
        listeners: &'a [IoxListener<S>],
        watched: &[bool],
        interval: Option<Duration>,
    ) -> Result<Self, RuntimeError> {
        let interval = interval.map(|d| ws.attach_interval(d).map_err(|e| RuntimeError::ipc("waitset interval", e))).transpose()?;
        let mut waiter = IoxWaiter {
            ws,
            listeners,
            guards: listeners.iter().map(|_| None).collect(),
            _interval: interval,
            _termination: signals::attach_wake(ws)?,
            fired: vec![false; listeners.len()],
        };
        for i in 0..listeners.len() {
            waiter.watch(i, watched.get(i).copied().unwrap_or(true))?;
        }
        Ok(waiter)
    }
}

impl<S: Service> Wait for IoxWaiter<'_, S>
where
    Listener<S>: SynchronousMultiplexing,
{
    fn wait(&mut self, timeout: Option<Duration>) -> Result<&[bool], RuntimeError> {
        signals::check()?;
        self.fired.fill(false);
        let (guards, fired) = (&self.guards, &mut self.fired);
        let on_event = |id: WaitSetAttachmentId<S>| {
            for (f, g) in fired.iter_mut().zip(guards) {
                *f |= g.as_ref().is_some_and(|g| id.has_event_from(g));
            }
            CallbackProgression::Continue
        };
        // `Interrupt` (a stop and continue, any handled signal) only means "look again": the
        // callers loop, and the termination flag is checked below.
        match timeout {
            Some(t) => self.ws.wait_and_process_once_with_timeout(on_event, t),
            None => self.ws.wait_and_process_once(on_event),
        }
        .map_err(|e| RuntimeError::ipc("waitset", e))?;
        signals::check()?;
        for (l, _) in self.listeners.iter().zip(&self.fired).filter(|(_, f)| **f) {
            l.consume()?;
        }
        Ok(&self.fired)
    }

    fn watch(&mut self, i: usize, on: bool) -> Result<(), RuntimeError> {
        let (Some(slot), Some(l)) = (self.guards.get_mut(i), self.listeners.get(i)) else {
            return Err(RuntimeError::ipc("waitset attach", format!("no listener {i}")));
        };
        match (on, slot.is_some()) {
            (true, false) => {
                *slot = Some(self.ws.attach_notification(&l.port).map_err(|e| RuntimeError::ipc(format!("{} attach", l.name), e))?)
            }
            (false, true) => *slot = None,
            _ => {}
        }
        Ok(())
    }

    fn consume(&mut self, i: usize) -> Result<(), RuntimeError> {
        self.listeners.get(i).map_or(Ok(()), IoxListener::consume)
    }
}
