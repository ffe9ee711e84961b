//! The transport's conformance suite: every test is written once, generic over the iceoryx2
//! service kind, and instantiated for `ipc::Service` (between processes) and `local::Service`
//! (inside one), as iceoryx2's own suites are.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use iceoryx2::prelude::Service;
use swarm_msgs::{Command, Estimate, Measurement, RunLock, RuntimeError, TickHeader};
use swarm_transport::{Channel, Drain, EventChannel, Iox, NoItems, Notify, Publish, Topology, Transport, Wait, LOOKAHEAD};

/// A run of its own (prefix and private root), and its two peers.
struct Run<S: Service> {
    a: Iox<S>,
    b: Iox<S>,
    lock: Option<RunLock>,
}

impl<S: Service> Run<S> {
    fn new() -> Self {
        // Tests run in parallel threads: each gets a prefix of its own (kept short: event socket
        // paths are limited to ~107 bytes).
        static NEXT: AtomicUsize = AtomicUsize::new(0);
        let n = NEXT.fetch_add(1, Ordering::Relaxed);
        let lock = RunLock::acquire(&format!("tc{n}x{}_", std::process::id()), None).expect("run lock");
        let open = |name| Iox::<S>::open(&lock.record().prefix, lock.root(), name).expect("node");
        Run { a: open("a"), b: open("b"), lock: Some(lock) }
    }
}

impl<S: Service> Drop for Run<S> {
    fn drop(&mut self) {
        if let Some(lock) = self.lock.take() {
            lock.release();
        }
    }
}

fn topo() -> Topology {
    Topology::from_edges(5, [(0, 1), (1, 2), (1, 3), (2, 4), (3, 4), (3, 5), (4, 5)], LOOKAHEAD)
}

fn estimate(tick: u64) -> Estimate {
    Estimate { tick, ..Estimate::default() }
}

fn drained<T: Drain<Estimate>>(sub: &mut T) -> Vec<u64> {
    let mut ticks = Vec::new();
    sub.drain(|e, items| {
        assert!(items.is_empty(), "a fixed message has no items");
        ticks.push(e.tick);
    })
    .expect("drain");
    ticks
}

fn every_channel_opens_with_identical_sizes_in_two_peers<S: Service>()
where
    Iox<S>: Transport,
{
    let run = Run::<S>::new();
    let t = topo();
    for peer in [&run.a, &run.b] {
        peer.subscriber(&t.world_tick()).expect("world/tick");
        peer.subscriber(&t.world_verdict()).expect("world/verdict");
        peer.subscriber(&t.links()).expect("links");
        peer.subscriber(&t.roster()).expect("roster");
        for ev in [t.world_tick_event(), t.world_progress_event(), t.command_event(), t.links_event(), t.roster_event()] {
            peer.listener(&ev).expect(&ev.name);
        }
        for i in 1..=t.m {
            peer.subscriber(&t.estimate::<Estimate>(i)).expect("estimate");
            peer.subscriber(&t.plan(i)).expect("plan");
            peer.subscriber(&t.command(i)).expect("command");
            peer.subscriber(&t.health(i)).expect("health");
            peer.listener(&t.estimate_event(i)).expect("estimate event");
        }
    }
}

fn an_opener_asking_for_more_than_the_creator_granted_is_refused_by_name<S: Service>()
where
    Iox<S>: Transport,
{
    let run = Run::<S>::new();
    let small: Channel<Command> = Channel::fixed("agent/9/command", 2, 8, 8);
    let _sub = run.a.subscriber(&small).expect("creator");
    let big: Channel<Command> = Channel::fixed("agent/9/command", 3, 8, 8);
    match run.b.subscriber(&big) {
        Err(RuntimeError::Ipc { what, .. }) => assert!(what.contains("agent/9/command"), "{what}"),
        Err(e) => panic!("unexpected error {e}"),
        Ok(_) => panic!("an opener got more readers than the creator granted"),
    }
}

fn fixed_messages_arrive_once_in_order<S: Service>()
where
    Iox<S>: Transport,
{
    let run = Run::<S>::new();
    let ch = topo().estimate::<Estimate>(1);
    let mut sub = run.b.subscriber(&ch).expect("sub");
    let mut publisher = run.a.publisher(&ch).expect("pub");
    for k in 0..3 {
        publisher.publish(&estimate(k), &[]).expect("publish");
    }
    assert_eq!(drained(&mut sub), vec![0, 1, 2]);
    assert!(drained(&mut sub).is_empty(), "a message is drained once");
}

fn sliced_messages_carry_their_header_and_items<S: Service>()
where
    Iox<S>: Transport,
{
    let run = Run::<S>::new();
    let t = topo();
    let mut sub = run.b.subscriber(&t.world_tick()).expect("sub");
    let mut publisher = run.a.publisher(&t.world_tick()).expect("pub");
    let items: Vec<Measurement> = (0..t.m).map(|i| Measurement { x: swarm_msgs::pack(&[i as f64]), ..Measurement::default() }).collect();
    publisher.publish(&TickHeader { tick: 7, ..TickHeader::default() }, &items).expect("publish");
    publisher.publish(&TickHeader { tick: 8, shutdown: 1, ..TickHeader::default() }, &[]).expect("publish empty");
    let mut got = Vec::new();
    let n = sub.drain(|h, items| got.push((h.tick, h.shutdown, items.iter().map(|m| m.x[0]).collect::<Vec<_>>()))).expect("drain");
    assert_eq!(n, 2);
    assert_eq!(got, vec![(7, 0, vec![0.0, 1.0, 2.0, 3.0, 4.0]), (8, 1, vec![])]);
}

fn readiness_counts_what_connected<S: Service>()
where
    Iox<S>: Transport,
{
    let run = Run::<S>::new();
    let t = topo();
    let publisher = run.a.publisher(&t.command(2)).expect("pub");
    assert_eq!(publisher.readers(), 0);
    let sub = run.b.subscriber(&t.command(2)).expect("sub");
    assert_eq!((publisher.readers(), sub.writers()), (1, 1));
    drop(publisher);
    assert_eq!(sub.writers(), 0, "a writer that left is not counted");
    let notifier = run.a.notifier(&t.links_event()).expect("notifier");
    assert_eq!(notifier.listeners(), 0);
    let _l = run.b.listener(&t.links_event()).expect("listener");
    assert_eq!(notifier.listeners(), 1);
    run.a.wait_until("the listener", Duration::from_secs(1), || notifier.listeners() == 1).expect("ready");
    match run.a.wait_until("a second listener", Duration::from_millis(20), || notifier.listeners() == 2) {
        Err(RuntimeError::Timeout { what, .. }) => assert_eq!(what, "a second listener"),
        other => panic!("expected a timeout naming what was awaited, got {other:?}"),
    }
}

fn a_late_reader_gets_only_what_was_sent_after_it_connected<S: Service>()
where
    Iox<S>: Transport,
{
    let run = Run::<S>::new();
    let ch = topo().estimate::<Estimate>(3);
    let mut publisher = run.a.publisher(&ch).expect("pub");
    publisher.publish(&estimate(1), &[]).expect("publish");
    let mut sub = run.b.subscriber(&ch).expect("late sub");
    publisher.publish(&estimate(2), &[]).expect("publish");
    assert_eq!(drained(&mut sub), vec![2], "no history: a restarted reader starts from now");
}

fn a_full_buffer_keeps_the_newest_and_never_blocks_the_writer<S: Service>()
where
    Iox<S>: Transport,
{
    let run = Run::<S>::new();
    let ch: Channel<Estimate, NoItems> = Channel::fixed("agent/1/estimate", 2, 4, 8);
    let mut sub = run.b.subscriber(&ch).expect("sub");
    let mut publisher = run.a.publisher(&ch).expect("pub");
    for k in 0..10 {
        publisher.publish(&estimate(k), &[]).expect("a full reader must not block the writer");
    }
    assert_eq!(drained(&mut sub), vec![6, 7, 8, 9]);
}

fn a_notification_wakes_the_wait_once<S: Service>()
where
    Iox<S>: Transport,
{
    let run = Run::<S>::new();
    let ev = EventChannel { name: "world/tick".into(), notifiers: 1, listeners: 2, max_peers: 8 };
    let listeners = [run.b.listener(&ev).expect("listener")];
    let notifier = run.a.notifier(&ev).expect("notifier");
    let ws = run.b.wait_set().expect("waitset");
    let mut waiter = Iox::<S>::waiter(&ws, &listeners, &[true], None).expect("waiter");
    notifier.notify().expect("notify");
    notifier.notify().expect("notify");
    assert_eq!(waiter.wait(Some(Duration::from_secs(5))).expect("wait"), &[true]);
    assert_eq!(waiter.wait(Some(Duration::from_millis(10))).expect("wait"), &[false], "the wake-ups were consumed");
}

fn an_unwatched_listener_does_not_wake_and_can_be_consumed<S: Service>()
where
    Iox<S>: Transport,
{
    let run = Run::<S>::new();
    let t = topo();
    let listeners = [run.b.listener(&t.world_tick_event()).expect("tick"), run.b.listener(&t.links_event()).expect("links")];
    let (tick, links) = (run.a.notifier(&t.world_tick_event()).expect("n1"), run.a.notifier(&t.links_event()).expect("n2"));
    let ws = run.b.wait_set().expect("waitset");
    let mut waiter = Iox::<S>::waiter(&ws, &listeners, &[true, false], None).expect("waiter");
    links.notify().expect("notify");
    assert_eq!(waiter.wait(Some(Duration::from_millis(10))).expect("wait"), &[false, false]);
    waiter.watch(1, true).expect("watch");
    assert_eq!(waiter.wait(Some(Duration::from_secs(5))).expect("wait"), &[false, true], "a pending wake-up is not lost");
    links.notify().expect("notify");
    waiter.consume(1).expect("consume");
    tick.notify().expect("notify");
    assert_eq!(waiter.wait(Some(Duration::from_secs(5))).expect("wait"), &[true, false]);
}

fn a_wait_ends_at_its_deadline_or_interval<S: Service>()
where
    Iox<S>: Transport,
{
    let run = Run::<S>::new();
    let listeners = [run.b.listener(&topo().world_progress_event()).expect("listener")];
    let ws = run.b.wait_set().expect("waitset");
    let mut waiter = Iox::<S>::waiter(&ws, &listeners, &[true], None).expect("waiter");
    let start = Instant::now();
    assert_eq!(waiter.wait(Some(Duration::from_millis(30))).expect("wait"), &[false]);
    assert!(start.elapsed() >= Duration::from_millis(25), "returned before its deadline");
    drop(waiter);
    let ws = run.b.wait_set().expect("waitset");
    let mut waiter = Iox::<S>::waiter(&ws, &listeners, &[true], Some(Duration::from_millis(5))).expect("waiter");
    assert_eq!(waiter.wait(None).expect("the interval ends an unlimited wait"), &[false]);
}

macro_rules! conformance {
    ($kind:ident, $svc:ty: $($test:ident),* $(,)?) => {
        mod $kind {
            $(
                #[test]
                fn $test() {
                    super::$test::<$svc>();
                }
            )*
        }
    };
}

macro_rules! suite {
    ($($kind:ident: $svc:ty),*) => {
        $(
            conformance!($kind, $svc:
                every_channel_opens_with_identical_sizes_in_two_peers,
                an_opener_asking_for_more_than_the_creator_granted_is_refused_by_name,
                fixed_messages_arrive_once_in_order,
                sliced_messages_carry_their_header_and_items,
                readiness_counts_what_connected,
                a_late_reader_gets_only_what_was_sent_after_it_connected,
                a_full_buffer_keeps_the_newest_and_never_blocks_the_writer,
                a_notification_wakes_the_wait_once,
                an_unwatched_listener_does_not_wake_and_can_be_consumed,
                a_wait_ends_at_its_deadline_or_interval,
            );
        )*
    };
}

suite!(over_ipc: iceoryx2::prelude::ipc::Service, over_local: iceoryx2::prelude::local::Service);
