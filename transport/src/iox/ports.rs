//! The four port kinds of the iceoryx2 transport.

use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::{event, publish_subscribe};
use swarm_msgs::RuntimeError;

use super::services;
use crate::{Channel, Drain, EventChannel, Notify, Publish, Wire};

fn ipc<T, E: std::fmt::Debug>(what: &str, name: &str, r: Result<T, E>) -> Result<T, RuntimeError> {
    r.map_err(|e| RuntimeError::ipc(format!("{name} {what}"), e))
}

/// A channel's service: fixed-size payload, or slice with a user header.
enum Service_<S: Service, H: Wire, T: Wire> {
    Fixed(publish_subscribe::PortFactory<S, H, ()>),
    Sliced(publish_subscribe::PortFactory<S, [T], H>),
}

impl<S: Service, H: Wire, T: Wire> Service_<S, H, T> {
    fn open(node: &Node<S>, ch: &Channel<H, T>) -> Result<Self, RuntimeError> {
        Ok(if ch.sliced { Service_::Sliced(services::sliced(node, ch)?) } else { Service_::Fixed(services::fixed(node, ch)?) })
    }

    fn counts(&self) -> (usize, usize) {
        match self {
            Service_::Fixed(s) => (s.dynamic_config().number_of_publishers(), s.dynamic_config().number_of_subscribers()),
            Service_::Sliced(s) => (s.dynamic_config().number_of_publishers(), s.dynamic_config().number_of_subscribers()),
        }
    }
}

enum PubPort<S: Service, H: Wire, T: Wire> {
    Fixed(Publisher<S, H, ()>),
    Sliced(Publisher<S, [T], H>),
}

/// The sending end of a channel.
pub struct IoxPublisher<S: Service, H: Wire, T: Wire> {
    name: String,
    port: PubPort<S, H, T>,
    service: Service_<S, H, T>,
}

impl<S: Service, H: Wire, T: Wire> IoxPublisher<S, H, T> {
    pub(super) fn open(node: &Node<S>, ch: &Channel<H, T>) -> Result<Self, RuntimeError> {
        let service = Service_::open(node, ch)?;
        let port = match &service {
            Service_::Fixed(s) => PubPort::Fixed(ipc("publisher", &ch.name, s.publisher_builder().create())?),
            Service_::Sliced(s) => {
                PubPort::Sliced(ipc("publisher", &ch.name, s.publisher_builder().initial_max_slice_len(ch.max_items.max(1)).create())?)
            }
        };
        Ok(IoxPublisher { name: ch.name.clone(), port, service })
    }
}

impl<S: Service, H: Wire, T: Wire> Publish<H, T> for IoxPublisher<S, H, T> {
    fn publish(&mut self, header: &H, items: &[T]) -> Result<(), RuntimeError> {
        let name = &self.name;
        match &self.port {
            PubPort::Fixed(p) => {
                // A reader that restarted subscribes late: connect it before sending.
                ipc("connections", name, p.update_connections())?;
                ipc("send", name, p.send_copy(*header))?;
            }
            PubPort::Sliced(p) => {
                ipc("connections", name, p.update_connections())?;
                let mut sample = ipc("loan", name, p.loan_slice_uninit(items.len()))?;
                *sample.user_header_mut() = *header;
                ipc("send", name, sample.write_from_slice(items).send())?;
            }
        }
        Ok(())
    }

    fn readers(&self) -> usize {
        self.service.counts().1
    }
}

enum SubPort<S: Service, H: Wire, T: Wire> {
    Fixed(Subscriber<S, H, ()>),
    Sliced(Subscriber<S, [T], H>),
}

/// The receiving end of a channel.
pub struct IoxSubscriber<S: Service, H: Wire, T: Wire> {
    name: String,
    port: SubPort<S, H, T>,
    service: Service_<S, H, T>,
}

impl<S: Service, H: Wire, T: Wire> IoxSubscriber<S, H, T> {
    pub(super) fn open(node: &Node<S>, ch: &Channel<H, T>) -> Result<Self, RuntimeError> {
        let service = Service_::open(node, ch)?;
        let port = match &service {
            Service_::Fixed(s) => SubPort::Fixed(ipc("subscriber", &ch.name, s.subscriber_builder().buffer_size(ch.buffer).create())?),
            Service_::Sliced(s) => SubPort::Sliced(ipc("subscriber", &ch.name, s.subscriber_builder().buffer_size(ch.buffer).create())?),
        };
        Ok(IoxSubscriber { name: ch.name.clone(), port, service })
    }
}

impl<S: Service, H: Wire, T: Wire> Drain<H, T> for IoxSubscriber<S, H, T> {
    fn drain(&mut self, mut f: impl FnMut(&H, &[T])) -> Result<usize, RuntimeError> {
        let mut n = 0;
        match &self.port {
            SubPort::Fixed(p) => {
                while let Some(s) = ipc("receive", &self.name, p.receive())? {
                    f(s.payload(), &[]);
                    n += 1;
                }
            }
            SubPort::Sliced(p) => {
                while let Some(s) = ipc("receive", &self.name, p.receive())? {
                    f(s.user_header(), s.payload());
                    n += 1;
                }
            }
        }
        Ok(n)
    }

    fn writers(&self) -> usize {
        self.service.counts().0
    }
}

/// The sending end of an event channel.
pub struct IoxNotifier<S: Service> {
    name: String,
    port: Notifier<S>,
    service: event::PortFactory<S>,
}

impl<S: Service> IoxNotifier<S> {
    pub(super) fn open(node: &Node<S>, ev: &EventChannel) -> Result<Self, RuntimeError> {
        let service = services::event(node, ev)?;
        let port = ipc("notifier", &ev.name, service.notifier_builder().create())?;
        Ok(IoxNotifier { name: ev.name.clone(), port, service })
    }
}

impl<S: Service> Notify for IoxNotifier<S> {
    fn notify(&self) -> Result<(), RuntimeError> {
        ipc("notify", &self.name, self.port.notify()).map(|_| ())
    }

    fn listeners(&self) -> usize {
        self.service.dynamic_config().number_of_listeners()
    }
}

/// The receiving end of an event channel; waited on through [`super::IoxWaiter`].
pub struct IoxListener<S: Service> {
    pub(super) name: String,
    pub(super) port: Listener<S>,
}

impl<S: Service> IoxListener<S> {
    pub(super) fn open(node: &Node<S>, ev: &EventChannel) -> Result<Self, RuntimeError> {
        let service = services::event(node, ev)?;
        let port = ipc("listener", &ev.name, service.listener_builder().create())?;
        Ok(IoxListener { name: ev.name.clone(), port })
    }

    /// Consumes every pending wake-up without blocking.
    pub(super) fn consume(&self) -> Result<(), RuntimeError> {
        ipc("try_wait", &self.name, self.port.try_wait(|_| {})).map(|_| ())
    }
}
