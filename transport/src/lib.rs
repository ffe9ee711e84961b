#![warn(missing_docs)]
//! The transport seam under the lockstep's schedules.
//!
//! A process of a run talks to the others only through this crate's traits:
//!
//! * [`Publish`] / [`Drain`]: typed messages on a [`Channel`], a message being a header and a
//!   slice of items (a fixed-size message is a header with no items, [`NoItems`]);
//! * [`Notify`] / [`Wait`]: wake-ups on an [`EventChannel`], and a blocking wait with a deadline
//!   that also ends on a termination request;
//! * [`Transport`]: opens the ports of one process, and answers the questions of readiness
//!   (who is connected), liveness (is the supervisor alive) and supervision (clean up dead
//!   peers) that the processes used to read off iceoryx2 and the OS in three places.
//!
//! [`Topology`] is the catalogue of a run's channels with their sizes, the same in every
//! process. [`Iox`] implements the traits over iceoryx2, generic over the service kind
//! (`ipc::Service` between processes, `local::Service` inside one); its conformance suite
//! (`tests/conformance.rs`) runs over both.

use std::fmt::Debug;
use std::time::Duration;

use iceoryx2::prelude::ZeroCopySend;

pub mod channels;
pub mod iox;

pub use channels::{lookahead_for, Channel, EventChannel, Topology, LOOKAHEAD};
pub use iox::Iox;
pub use swarm_msgs::RuntimeError;

/// Why a build without the `zenoh` feature refuses `--transport zenoh`.
pub const NO_ZENOH: &str = "this build has no Zenoh transport: build with `cargo build --release --features zenoh`";

/// Plain data that can travel as bytes: `#[repr(C)]`, `Copy`, marked zero-copy safe, with a
/// default (what a loaned header starts as), and encodable by the codec chokepoint
/// (`swarm_msgs::codec`) for the transports that cannot share memory.
pub trait Wire: Copy + Debug + Default + Send + ZeroCopySend + bincode::Encode + bincode::Decode<()> + 'static {}
impl<T: Copy + Debug + Default + Send + ZeroCopySend + bincode::Encode + bincode::Decode<()> + 'static> Wire for T {}

/// The items of a message that is a header alone (every slice of them is empty).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, ZeroCopySend, bincode::Encode, bincode::Decode)]
#[repr(C)]
#[type_name("swarm.NoItems.v1")]
pub struct NoItems;

/// The sending end of a channel of messages `(H, [T])`.
pub trait Publish<H, T = NoItems> {
    /// Sends one message; a reader that connected since the last send gets it too.
    fn publish(&mut self, header: &H, items: &[T]) -> Result<(), RuntimeError>;
    /// Readers connected to the channel now.
    fn readers(&self) -> usize;
}

/// The receiving end of a channel of messages `(H, [T])`.
pub trait Drain<H, T = NoItems> {
    /// Hands every message received since the last drain to `f`, oldest first; returns how many.
    fn drain(&mut self, f: impl FnMut(&H, &[T])) -> Result<usize, RuntimeError>;
    /// Writers connected to the channel now.
    fn writers(&self) -> usize;
}

/// The sending end of a wake-up.
pub trait Notify {
    /// Wakes every listener of the event channel.
    fn notify(&self) -> Result<(), RuntimeError>;
    /// Listeners connected to the event channel now.
    fn listeners(&self) -> usize;
}

/// A blocking wait over a fixed set of listeners (indexed as they were handed to
/// [`Transport::waiter`]).
pub trait Wait {
    /// Blocks until a watched listener fires, `timeout` passes (`None`: no limit, but the
    /// waiter's interval if it has one) or a termination is requested (`Err(Interrupted)`).
    /// The wake-ups that fired are consumed; `fired[i]` says whether listener i fired. A
    /// notification sent after this consumption wakes the next wait at once, so none is lost.
    fn wait(&mut self, timeout: Option<Duration>) -> Result<&[bool], RuntimeError>;
    /// Starts (`on`) or stops watching listener `i`: a listener that fires often but matters only
    /// now and then need not wake every wait.
    fn watch(&mut self, i: usize, on: bool) -> Result<(), RuntimeError>;
    /// Consumes listener `i`'s pending wake-ups without waiting (an unwatched listener's queue
    /// must not fill up).
    fn consume(&mut self, i: usize) -> Result<(), RuntimeError>;
}

/// One process's access to a run's channels.
pub trait Transport {
    /// The sending end of a channel.
    type Publisher<H: Wire, T: Wire>: Publish<H, T>;
    /// The receiving end of a channel.
    type Subscriber<H: Wire, T: Wire>: Drain<H, T>;
    /// The sending end of an event channel.
    type Notifier: Notify;
    /// The receiving end of an event channel (watched through a [`Wait`]).
    type Listener;
    /// What a [`Wait`] blocks in (owned by the caller, so the waiter can borrow it).
    type WaitSet;
    /// A wait over listeners borrowed for `'a`.
    type Waiter<'a>: Wait
    where
        Self: 'a;

    /// Opens the sending end of `ch`.
    fn publisher<H: Wire, T: Wire>(&self, ch: &Channel<H, T>) -> Result<Self::Publisher<H, T>, RuntimeError>;
    /// Opens the receiving end of `ch`.
    fn subscriber<H: Wire, T: Wire>(&self, ch: &Channel<H, T>) -> Result<Self::Subscriber<H, T>, RuntimeError>;
    /// Opens the sending end of `ev`.
    fn notifier(&self, ev: &EventChannel) -> Result<Self::Notifier, RuntimeError>;
    /// Opens the receiving end of `ev`.
    fn listener(&self, ev: &EventChannel) -> Result<Self::Listener, RuntimeError>;
    /// A wait set for [`Transport::waiter`].
    fn wait_set(&self) -> Result<Self::WaitSet, RuntimeError>;
    /// A waiter over `listeners` in `ws`, watching listener i from the start where `watched[i]`
    /// (missing entries: watched), with a periodic wake-up every `interval` if given.
    fn waiter<'a>(
        ws: &'a Self::WaitSet,
        listeners: &'a [Self::Listener],
        watched: &[bool],
        interval: Option<Duration>,
    ) -> Result<Self::Waiter<'a>, RuntimeError>
    where
        Self: 'a;
    /// Blocks (short sleeps, no spinning) until `ready()` holds, or fails after `timeout` naming
    /// `what`; a termination request ends it with `Interrupted`. The sleeps double from 1 ms to
    /// 32 ms: a thousand agents starting at once polled 10⁶ times a second at a fixed 1 ms and
    /// starved the coordinator that was still spawning them.
    fn wait_until(&self, what: &str, timeout: Duration, mut ready: impl FnMut() -> bool) -> Result<(), RuntimeError> {
        let start = std::time::Instant::now();
        let mut sleep = Duration::from_millis(1);
        while !ready() {
            swarm_msgs::signals::check()?;
            if start.elapsed() >= timeout {
                return Err(RuntimeError::Timeout { what: what.into(), secs: timeout.as_secs_f64() });
            }
            self.pause(sleep);
            sleep = (sleep * 2).min(Duration::from_millis(32));
        }
        Ok(())
    }
    /// Sleeps about `d` (a termination request or a signal may end it early).
    fn pause(&self, d: Duration);
    /// Whether the process that started this one is still the one supervising it.
    fn supervisor_alive(&self) -> bool;
    /// Removes what dead peers of the run left behind (their ports and connections).
    fn reap_dead_peers(&self);
}
