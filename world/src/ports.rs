//! The world's iceoryx2 ports, opened once every agent is there.

use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use swarm_msgs::{wait_until, Command, LinkHeader, Measurement, RuntimeError, TickHeader, Topology, VerdictHeader};

use crate::STARTUP_TIMEOUT;

/// The world's ports.
pub(crate) struct Ports<S: Service = ipc::Service> {
    pub tick: Publisher<S, [Measurement], TickHeader>,
    pub tick_notifier: Notifier<S>,
    pub progress_notifier: Notifier<S>,
    pub commands: Vec<Subscriber<S, Command, ()>>,
    pub command_listener: Listener<S>,
    pub links: Subscriber<S, [f64], LinkHeader>,
    pub links_listener: Listener<S>,
    pub verdict: Publisher<S, [u32], VerdictHeader>,
}

pub(crate) fn open_ports<S: Service>(node: &Node<S>, topo: &Topology) -> Result<Ports<S>, RuntimeError> {
    let tick_svc = topo.world_tick(node)?;
    let tick =
        tick_svc.publisher_builder().initial_max_slice_len(topo.m).create().map_err(|e| RuntimeError::ipc("world/tick publisher", e))?;
    let tick_event = topo.world_tick_event(node)?;
    let tick_notifier = tick_event.notifier_builder().create().map_err(|e| RuntimeError::ipc("world/tick notifier", e))?;
    let progress_notifier =
        topo.world_progress_event(node)?.notifier_builder().create().map_err(|e| RuntimeError::ipc("world/progress notifier", e))?;
    let mut commands = Vec::with_capacity(topo.m);
    for i in 1..=topo.m {
        let svc = topo.command(node, i)?;
        commands
            .push(svc.subscriber_builder().buffer_size(topo.buffer()).create().map_err(|e| RuntimeError::ipc("command subscriber", e))?);
    }
    let command_listener =
        topo.command_event(node)?.listener_builder().create().map_err(|e| RuntimeError::ipc("agents/command listener", e))?;
    let links =
        topo.links(node)?.subscriber_builder().buffer_size(topo.buffer()).create().map_err(|e| RuntimeError::ipc("links subscriber", e))?;
    let links_listener = topo.links_event(node)?.listener_builder().create().map_err(|e| RuntimeError::ipc("links listener", e))?;
    let verdict = topo
        .world_verdict(node)?
        .publisher_builder()
        .initial_max_slice_len(topo.m)
        .create()
        .map_err(|e| RuntimeError::ipc("world/verdict publisher", e))?;
    // Ready when every agent (and the coordinator) listens: agents subscribe to world/tick last.
    wait_until(node, "all agents to subscribe to world/tick", STARTUP_TIMEOUT, || {
        tick_svc.dynamic_config().number_of_subscribers() > topo.m && tick_event.dynamic_config().number_of_listeners() >= topo.m
    })?;
    Ok(Ports { tick, tick_notifier, progress_notifier, commands, command_listener, links, links_listener, verdict })
}
