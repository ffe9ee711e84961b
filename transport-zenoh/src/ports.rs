//! The four port kinds over Zenoh. A message `(H, [T])` travels as one sealed codec frame
//! (`swarm_msgs::codec::encode_sealed`: magic, version, bincode body, checksum); a wake-up is an
//! empty put on the event channel's key. Every port declares a liveliness token after it is
//! ready, so whoever counts it can rely on it being reachable.

use std::collections::VecDeque;
use std::marker::PhantomData;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, PoisonError};

use swarm_msgs::{codec, RuntimeError};
use swarm_transport::{Drain, Notify, Publish, Wire};
use zenoh::liveliness::LivelinessToken;
use zenoh::pubsub::{Publisher, Subscriber};
use zenoh::qos::CongestionControl;
use zenoh::Wait as _;

use crate::keys::Role;
use crate::netstats::{self, Meter};
use crate::wait::{on_wake, Doorbell};
use crate::Zenoh;

fn zerr(what: &str, name: &str, e: impl std::fmt::Debug) -> RuntimeError {
    RuntimeError::ipc(format!("zenoh {name} {what}"), e)
}

/// A publisher that never blocks: a put that finds its link full (after Zenoh's short wait) is
/// dropped. The lockstep bounds what is in flight far below a link's queue and socket buffers,
/// so in a healthy run nothing is dropped; a full link is a peer that is gone (its host cut
/// off), and blocking on it would stall every other process's traffic behind it. A message
/// dropped for a live peer shows as a missing tick, which the lockstep's deadline handles.
fn publisher(z: &Zenoh, key: String, name: &str) -> Result<Publisher<'static>, RuntimeError> {
    z.session.declare_publisher(key).congestion_control(CongestionControl::Drop).wait().map_err(|e| zerr("publisher", name, e))
}

/// The sending end of a channel.
pub struct ZenohPublisher<H, T> {
    name: String,
    port: Publisher<'static>,
    /// Messages sent (the stamp's sequence number).
    sent: u64,
    readers: String,
    z: Zenoh,
    _token: LivelinessToken,
    _message: PhantomData<fn(H, T)>,
}

impl<H: Wire, T: Wire> ZenohPublisher<H, T> {
    pub(crate) fn open(z: &Zenoh, name: &str) -> Result<Self, RuntimeError> {
        let port = publisher(z, z.keys.data(name), name)?;
        let _token = z.token(Role::Writer, name)?;
        Ok(ZenohPublisher {
            name: name.into(),
            port,
            sent: 0,
            readers: z.keys.live_prefix(Role::Reader, name),
            z: z.clone(),
            _token,
            _message: PhantomData,
        })
    }
}

impl<H: Wire, T: Wire> Publish<H, T> for ZenohPublisher<H, T> {
    fn publish(&mut self, header: &H, items: &[T]) -> Result<(), RuntimeError> {
        let frame = codec::encode_sealed(&(header, items)).map_err(|e| zerr("encode", &self.name, e))?;
        let stamp = netstats::stamp(self.sent);
        self.sent += 1;
        self.port.put(frame).attachment(stamp.to_vec()).wait().map_err(|e| zerr("put", &self.name, e))
    }

    fn readers(&self) -> usize {
        self.z.presence.count(&self.readers)
    }
}

/// Frames received and not yet drained (filled by the receive thread).
type Inbox = Arc<Mutex<VecDeque<Vec<u8>>>>;

/// The receiving end of a channel.
pub struct ZenohSubscriber<H, T> {
    name: String,
    inbox: Inbox,
    batch: VecDeque<Vec<u8>>,
    writers: String,
    z: Zenoh,
    /// Frames that failed their checksum or did not decode: lost by the network.
    pub damaged: u64,
    meter: Arc<Mutex<Meter>>,
    _port: Subscriber<()>,
    _token: LivelinessToken,
    _message: PhantomData<fn() -> (H, T)>,
}

impl<H: Wire, T: Wire> ZenohSubscriber<H, T> {
    pub(crate) fn open(z: &Zenoh, name: &str) -> Result<Self, RuntimeError> {
        let inbox: Inbox = Arc::default();
        let meter: Arc<Mutex<Meter>> = Arc::default();
        let (sink, gauge) = (inbox.clone(), meter.clone());
        let _port = z
            .session
            .declare_subscriber(z.keys.data(name))
            .callback(move |s| {
                let at = netstats::now_ns();
                gauge.lock().unwrap_or_else(PoisonError::into_inner).arrived(s.attachment().map(|a| a.to_bytes()).as_deref(), at);
                sink.lock().unwrap_or_else(PoisonError::into_inner).push_back(s.payload().to_bytes().into_owned());
            })
            .wait()
            .map_err(|e| zerr("subscriber", name, e))?;
        let _token = z.token(Role::Reader, name)?;
        let writers = z.keys.live_prefix(Role::Writer, name);
        Ok(ZenohSubscriber {
            name: name.into(),
            inbox,
            batch: VecDeque::new(),
            writers,
            z: z.clone(),
            damaged: 0,
            meter,
            _port,
            _token,
            _message: PhantomData,
        })
    }
}

impl<H, T> Drop for ZenohSubscriber<H, T> {
    /// Reports what the network did to this channel (for the coordinator's `network.json`).
    fn drop(&mut self) {
        let mut report = self.meter.lock().unwrap_or_else(PoisonError::into_inner).report(&self.name, &self.z.name);
        report.lost_by_network += self.damaged;
        if let Ok(body) = serde_json::to_vec(&report) {
            let _ = self.z.session.put(self.z.keys.netstats(&self.z.name, &self.name), body).wait();
        }
    }
}

impl<H: Wire, T: Wire> Drain<H, T> for ZenohSubscriber<H, T> {
    fn drain(&mut self, mut f: impl FnMut(&H, &[T])) -> Result<usize, RuntimeError> {
        std::mem::swap(&mut self.batch, &mut self.inbox.lock().unwrap_or_else(PoisonError::into_inner));
        let mut n = 0;
        for frame in self.batch.drain(..) {
            match codec::decode_sealed::<(H, Vec<T>)>(&frame) {
                Ok((h, items)) => {
                    f(&h, &items);
                    n += 1;
                }
                // A damaged frame is the network's loss, never a crash: the lockstep's deadline
                // and the receivers' integrity checks see to what is missing.
                Err(e) => {
                    self.damaged += 1;
                    tracing::warn!(channel = %self.name, error = %e, "damaged frame dropped");
                }
            }
        }
        Ok(n)
    }

    fn writers(&self) -> usize {
        self.z.presence.count(&self.writers)
    }
}

/// The sending end of an event channel.
pub struct ZenohNotifier {
    name: String,
    port: Publisher<'static>,
    listeners: String,
    z: Zenoh,
    _token: LivelinessToken,
}

impl ZenohNotifier {
    pub(crate) fn open(z: &Zenoh, name: &str) -> Result<Self, RuntimeError> {
        let port = publisher(z, z.keys.event(name), name)?;
        let _token = z.token(Role::Notifier, name)?;
        Ok(ZenohNotifier { name: name.into(), port, listeners: z.keys.live_prefix(Role::Listener, name), z: z.clone(), _token })
    }
}

impl Notify for ZenohNotifier {
    fn notify(&self) -> Result<(), RuntimeError> {
        self.port.put(Vec::<u8>::new()).wait().map_err(|e| zerr("notify", &self.name, e))
    }

    fn listeners(&self) -> usize {
        self.z.presence.count(&self.listeners)
    }
}

/// The receiving end of an event channel: counts its wake-ups and rings the process's doorbell.
pub struct ZenohListener {
    pending: Arc<AtomicU64>,
    _port: Subscriber<()>,
    _token: LivelinessToken,
}

impl ZenohListener {
    pub(crate) fn open(z: &Zenoh, name: &str) -> Result<Self, RuntimeError> {
        let pending = Arc::new(AtomicU64::new(0));
        let (count, bell): (_, Arc<Doorbell>) = (pending.clone(), z.bell.clone());
        let _port = z
            .session
            .declare_subscriber(z.keys.event(name))
            .callback(move |_| on_wake(&count, &bell))
            .wait()
            .map_err(|e| zerr("listener", name, e))?;
        let _token = z.token(Role::Listener, name)?;
        Ok(ZenohListener { pending, _port, _token })
    }

    /// Takes the wake-ups that arrived since the last take.
    pub(crate) fn take(&self) -> u64 {
        self.pending.swap(0, Ordering::AcqRel)
    }
}
