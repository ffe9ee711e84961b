//! The transport over iceoryx2, generic over the service kind `S`: `ipc::Service` between the
//! processes of a run, `local::Service` inside one process (the conformance suite runs both).
//!
//! A channel is a publish/subscribe service (fixed-size payload `H`, or a slice `[T]` with the
//! user header `H`), an event channel an event service; every service of a run is built with
//! the same QoS in every process (`services.rs`). One process is one node.

use std::path::Path;
use std::time::Duration;

use iceoryx2::port::listener::Listener;
use iceoryx2::prelude::*;
use swarm_msgs::{create_node, create_waitset, run_config, RuntimeError};

use crate::{Channel, EventChannel, Transport, Wire};

mod ports;
mod services;
mod wait;

pub use ports::{IoxListener, IoxNotifier, IoxPublisher, IoxSubscriber};
pub use wait::IoxWaiter;

/// One process's iceoryx2 node in a run.
pub struct Iox<S: Service> {
    node: Node<S>,
    /// The parent process id at start: the supervisor.
    parent: u32,
}

impl<S: Service> Iox<S> {
    /// The node `name` of the run with iceoryx2 prefix `prefix` and private root `root`.
    pub fn open(prefix: &str, root: &Path, name: &str) -> Result<Self, RuntimeError> {
        Iox::with_config(&run_config(prefix, root)?, name)
    }

    /// The node `name` with the iceoryx2 config `cfg`.
    pub fn with_config(cfg: &Config, name: &str) -> Result<Self, RuntimeError> {
        Ok(Iox { node: create_node::<S>(cfg, name)?, parent: std::os::unix::process::parent_id() })
    }

    /// The node (for what only iceoryx2 has: its id, its config).
    pub fn node(&self) -> &Node<S> {
        &self.node
    }
}

impl<S: Service> Transport for Iox<S>
where
    Listener<S>: SynchronousMultiplexing,
{
    type Publisher<H: Wire, T: Wire> = IoxPublisher<S, H, T>;
    type Subscriber<H: Wire, T: Wire> = IoxSubscriber<S, H, T>;
    type Notifier = IoxNotifier<S>;
    type Listener = IoxListener<S>;
    type WaitSet = WaitSet<S>;
    type Waiter<'a>
        = IoxWaiter<'a, S>
    where
        Self: 'a;

    fn publisher<H: Wire, T: Wire>(&self, ch: &Channel<H, T>) -> Result<IoxPublisher<S, H, T>, RuntimeError> {
        IoxPublisher::open(&self.node, ch)
    }

    fn subscriber<H: Wire, T: Wire>(&self, ch: &Channel<H, T>) -> Result<IoxSubscriber<S, H, T>, RuntimeError> {
        IoxSubscriber::open(&self.node, ch)
    }

    fn notifier(&self, ev: &EventChannel) -> Result<IoxNotifier<S>, RuntimeError> {
        IoxNotifier::open(&self.node, ev)
    }

    fn listener(&self, ev: &EventChannel) -> Result<IoxListener<S>, RuntimeError> {
        IoxListener::open(&self.node, ev)
    }

    fn wait_set(&self) -> Result<WaitSet<S>, RuntimeError> {
        create_waitset::<S>()
    }

    fn waiter<'a>(
        ws: &'a WaitSet<S>,
        listeners: &'a [IoxListener<S>],
        watched: &[bool],
        interval: Option<Duration>,
    ) -> Result<IoxWaiter<'a, S>, RuntimeError>
    where
        Self: 'a,
    {
        IoxWaiter::new(ws, listeners, watched, interval)
    }

    fn pause(&self, d: Duration) {
        // The only errors are `Interrupt` (EINTR) and, in another signal mode, `TerminationRequest`:
        // callers check the termination flag.
        let _ = self.node.wait(d);
    }

    fn supervisor_alive(&self) -> bool {
        std::os::unix::process::parent_id() == self.parent
    }

    fn reap_dead_peers(&self) {
        let state = self.node.try_cleanup_dead_nodes();
        tracing::debug!(?state, "dead-node cleanup");
    }
}
