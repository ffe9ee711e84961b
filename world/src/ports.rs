//! The world's ports, opened once every agent is there.

use swarm_msgs::{Command, Measurement, RosterHeader, RuntimeError, TickHeader, VerdictHeader};
use swarm_transport::{Notify, Publish, Topology, Transport};

use crate::STARTUP_TIMEOUT;

/// Index of the `agents/command` listener in [`Ports::listeners`].
pub(crate) const COMMANDS: usize = 0;
/// Index of the `links/roster` listener.
pub(crate) const ROSTER: usize = 1;

/// The world's ports.
pub(crate) struct Ports<T: Transport> {
    pub tick: T::Publisher<TickHeader, Measurement>,
    pub tick_notifier: T::Notifier,
    pub progress_notifier: T::Notifier,
    pub commands: Vec<T::Subscriber<Command, swarm_transport::NoItems>>,
    pub roster: T::Subscriber<RosterHeader, u32>,
    pub verdict: T::Publisher<VerdictHeader, u32>,
}

/// Opens every port and waits until every agent (and the coordinator) listens; the listeners
/// (`COMMANDS`, `ROSTER`) are returned apart, for the waiter to borrow.
pub(crate) fn open_ports<T: Transport>(t: &T, topo: &Topology) -> Result<(Ports<T>, Vec<T::Listener>), RuntimeError> {
    let tick = t.publisher(&topo.world_tick())?;
    let tick_notifier = t.notifier(&topo.world_tick_event())?;
    let progress_notifier = t.notifier(&topo.world_progress_event())?;
    let commands = (1..=topo.m).map(|i| t.subscriber(&topo.command(i))).collect::<Result<_, _>>()?;
    let listeners = vec![t.listener(&topo.command_event())?, t.listener(&topo.roster_event())?];
    let roster = t.subscriber(&topo.roster())?;
    let verdict = t.publisher(&topo.world_verdict())?;
    // Ready when every agent (and the coordinator) listens: agents subscribe to world/tick last.
    t.wait_until("all agents to subscribe to world/tick", STARTUP_TIMEOUT, || {
        tick.readers() > topo.m && tick_notifier.listeners() >= topo.m
    })?;
    Ok((Ports { tick, tick_notifier, progress_notifier, commands, roster, verdict }, listeners))
}
