//! A run's services, built with identical QoS in every process (an opener may ask for at most
//! what the creator granted).

use std::fmt::Debug;

use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::{event, publish_subscribe};
use swarm_msgs::runtime::retry;
use swarm_msgs::RuntimeError;

use crate::{Channel, EventChannel};

/// A subscriber may hold this many samples at once (a "keep the newest" drain holds two).
const BORROWED: usize = 2;
/// Largest event id of every event service: only id 0 is used, and a small range keeps every
/// `try_wait` cheap (the listener scans a bitset of `EVENT_ID_MAX + 1` entries).
const EVENT_ID_MAX: usize = 1;

fn service_name(name: &str) -> Result<ServiceName, RuntimeError> {
    ServiceName::new(name).map_err(|e| RuntimeError::ipc(name, e))
}

/// The service of a channel of fixed-size messages `H`.
pub(super) fn fixed<S: Service, H: Debug + ZeroCopySend + 'static, T>(
    node: &Node<S>,
    ch: &Channel<H, T>,
) -> Result<publish_subscribe::PortFactory<S, H, ()>, RuntimeError> {
    let service = service_name(&ch.name)?;
    retry(&ch.name, || {
        node.service_builder(&service)
            .publish_subscribe::<H>()
            .max_publishers(1)
            .max_subscribers(ch.max_readers)
            .max_nodes(ch.max_peers)
            .subscriber_max_buffer_size(ch.buffer)
            .subscriber_max_borrowed_samples(BORROWED)
            .history_size(0)
            .enable_safe_overflow(true)
            .open_or_create()
    })
}

/// The service of a channel of a header `H` and a slice `[T]`.
pub(super) fn sliced<S: Service, H: Debug + ZeroCopySend + 'static, T: Debug + ZeroCopySend + 'static>(
    node: &Node<S>,
    ch: &Channel<H, T>,
) -> Result<publish_subscribe::PortFactory<S, [T], H>, RuntimeError> {
    let service = service_name(&ch.name)?;
    retry(&ch.name, || {
        node.service_builder(&service)
            .publish_subscribe::<[T]>()
            .user_header::<H>()
            .max_publishers(1)
            .max_subscribers(ch.max_readers)
            .max_nodes(ch.max_peers)
            .subscriber_max_buffer_size(ch.buffer)
            .subscriber_max_borrowed_samples(BORROWED)
            .history_size(0)
            .enable_safe_overflow(true)
            .open_or_create()
    })
}

/// The service of an event channel.
pub(super) fn event<S: Service>(node: &Node<S>, ev: &EventChannel) -> Result<event::PortFactory<S>, RuntimeError> {
    let service = service_name(&ev.name)?;
    retry(&ev.name, || {
        node.service_builder(&service)
            .event()
            .max_notifiers(ev.notifiers)
            .max_listeners(ev.listeners)
            .max_nodes(ev.max_peers)
            .event_id_max_value(EVENT_ID_MAX)
            .open_or_create()
    })
}
