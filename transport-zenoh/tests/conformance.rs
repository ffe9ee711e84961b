//! The Zenoh transport against the seam's contract (the iceoryx2 suite's cases that hold for a
//! network: order, slices, readiness, no history, wake-ups, deadlines), plus what only a
//! network has: a damaged frame is counted and dropped, never decoded. Every test has a run of
//! its own: a router and a client on a free loopback port, under a unique run key.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use swarm_msgs::{Estimate, Measurement, TickHeader};
use swarm_transport::{Drain, Notify, Publish, Topology, Transport, Wait, LOOKAHEAD};
use swarm_transport_zenoh::{Keys, Zenoh};
use zenoh::Wait as _;

struct Run {
    a: Zenoh,
    b: Zenoh,
    key: String,
    router: String,
}

impl Run {
    fn new() -> Self {
        static NEXT: AtomicUsize = AtomicUsize::new(0);
        let key = format!("tz{}x{}", std::process::id(), NEXT.fetch_add(1, Ordering::Relaxed));
        let (a, router) = Zenoh::loopback_router(&key, "a").expect("router");
        let b = Zenoh::client(&key, "b", &router).expect("client");
        Run { a, b, key, router }
    }
}

fn topo() -> Topology {
    Topology::from_edges(5, [(0, 1), (1, 2), (1, 3), (2, 4), (3, 4), (3, 5), (4, 5)], LOOKAHEAD)
}

/// Polls `f` until it holds (what crosses a network arrives a little later).
fn eventually(what: &str, mut f: impl FnMut() -> bool) {
    let start = Instant::now();
    while !f() {
        assert!(start.elapsed() < Duration::from_secs(5), "never: {what}");
        std::thread::sleep(Duration::from_millis(2));
    }
}

fn drain_ticks(sub: &mut impl Drain<Estimate>, into: &mut Vec<u64>) {
    sub.drain(|e, items| {
        assert!(items.is_empty());
        into.push(e.tick);
    })
    .expect("drain");
}

#[test]
fn fixed_messages_arrive_once_in_order() {
    let run = Run::new();
    let ch = topo().estimate::<Estimate>(1);
    let mut sub = run.b.subscriber(&ch).expect("sub");
    let mut publisher = run.a.publisher(&ch).expect("pub");
    eventually("the reader is counted", || publisher.readers() == 1);
    for k in 0..50 {
        publisher.publish(&Estimate { tick: k, ..Estimate::default() }, &[]).expect("publish");
    }
    let mut got = Vec::new();
    eventually("all 50 arrived", || {
        drain_ticks(&mut sub, &mut got);
        got.len() >= 50
    });
    assert_eq!(got, (0..50).collect::<Vec<_>>());
    std::thread::sleep(Duration::from_millis(20));
    drain_ticks(&mut sub, &mut got);
    assert_eq!(got.len(), 50, "a message is drained once");
}

#[test]
fn sliced_messages_carry_their_header_and_items() {
    let run = Run::new();
    let t = topo();
    let mut sub = run.b.subscriber(&t.world_tick()).expect("sub");
    let mut publisher = run.a.publisher(&t.world_tick()).expect("pub");
    eventually("the reader is counted", || publisher.readers() == 1);
    let items: Vec<Measurement> = (0..t.m).map(|i| Measurement { x: swarm_msgs::pack(&[i as f64]), ..Measurement::default() }).collect();
    publisher.publish(&TickHeader { tick: 7, ..TickHeader::default() }, &items).expect("publish");
    publisher.publish(&TickHeader { tick: 8, shutdown: 1, ..TickHeader::default() }, &[]).expect("publish empty");
    let mut got = Vec::new();
    eventually("both arrived", || {
        sub.drain(|h, items| got.push((h.tick, h.shutdown, items.iter().map(|m| m.x[0]).collect::<Vec<_>>()))).expect("drain");
        got.len() == 2
    });
    assert_eq!(got, vec![(7, 0, vec![0.0, 1.0, 2.0, 3.0, 4.0]), (8, 1, vec![])]);
}

#[test]
fn readiness_counts_what_connected_and_forgets_what_left() {
    let run = Run::new();
    let t = topo();
    let publisher = run.a.publisher(&t.command(2)).expect("pub");
    assert_eq!(publisher.readers(), 0);
    let sub = run.b.subscriber(&t.command(2)).expect("sub");
    eventually("one reader, one writer", || (publisher.readers(), sub.writers()) == (1, 1));
    drop(publisher);
    eventually("a writer that left is not counted", || sub.writers() == 0);
    let notifier = run.a.notifier(&t.links_event()).expect("notifier");
    let l = run.b.listener(&t.links_event()).expect("listener");
    run.a.wait_until("the listener", Duration::from_secs(5), || notifier.listeners() == 1).expect("ready");
    drop((l, run.b));
    eventually("a closed session's ports are not counted", || notifier.listeners() == 0);
}

#[test]
fn a_late_reader_gets_only_what_was_sent_after_it_connected() {
    let run = Run::new();
    let ch = topo().estimate::<Estimate>(3);
    let mut publisher = run.a.publisher(&ch).expect("pub");
    publisher.publish(&Estimate { tick: 1, ..Estimate::default() }, &[]).expect("publish");
    let mut sub = run.b.subscriber(&ch).expect("late sub");
    eventually("the late reader is counted", || publisher.readers() == 1);
    publisher.publish(&Estimate { tick: 2, ..Estimate::default() }, &[]).expect("publish");
    let mut got = Vec::new();
    eventually("the second arrived", || {
        drain_ticks(&mut sub, &mut got);
        !got.is_empty()
    });
    assert_eq!(got, vec![2], "no history: a restarted reader starts from now");
}

#[test]
fn a_notification_wakes_the_wait_and_the_data_before_it_is_there() {
    let run = Run::new();
    let t = topo();
    let ev = t.world_tick_event();
    let listeners = [run.b.listener(&ev).expect("listener")];
    let mut sub = run.b.subscriber(&t.estimate::<Estimate>(2)).expect("sub");
    let notifier = run.a.notifier(&ev).expect("notifier");
    let mut publisher = run.a.publisher(&t.estimate::<Estimate>(2)).expect("pub");
    eventually("connected", || notifier.listeners() == 1 && publisher.readers() == 1);
    let ws = run.b.wait_set().expect("waitset");
    let mut waiter = Zenoh::waiter(&ws, &listeners, &[true], None).expect("waiter");
    publisher.publish(&Estimate { tick: 4, ..Estimate::default() }, &[]).expect("publish");
    notifier.notify().expect("notify");
    notifier.notify().expect("notify");
    assert_eq!(waiter.wait(Some(Duration::from_secs(5))).expect("wait"), &[true]);
    let mut got = Vec::new();
    drain_ticks(&mut sub, &mut got);
    assert_eq!(got, vec![4], "what was sent before the wake-up is there when it wakes");
    std::thread::sleep(Duration::from_millis(20));
    let fired = waiter.wait(Some(Duration::from_millis(10))).expect("wait").to_vec();
    let again = waiter.wait(Some(Duration::from_millis(10))).expect("wait").to_vec();
    assert!(fired == [true] || fired == [false], "the second notify may land after the first wait");
    assert_eq!(again, [false], "the wake-ups were consumed");
}

#[test]
fn an_unwatched_listener_does_not_wake_and_can_be_consumed() {
    let run = Run::new();
    let t = topo();
    let listeners = [run.b.listener(&t.world_tick_event()).expect("tick"), run.b.listener(&t.links_event()).expect("links")];
    let (tick, links) = (run.a.notifier(&t.world_tick_event()).expect("n1"), run.a.notifier(&t.links_event()).expect("n2"));
    eventually("connected", || tick.listeners() == 1 && links.listeners() == 1);
    let ws = run.b.wait_set().expect("waitset");
    let mut waiter = Zenoh::waiter(&ws, &listeners, &[true, false], None).expect("waiter");
    links.notify().expect("notify");
    std::thread::sleep(Duration::from_millis(50));
    assert_eq!(waiter.wait(Some(Duration::from_millis(10))).expect("wait"), &[false, false]);
    waiter.watch(1, true).expect("watch");
    assert_eq!(waiter.wait(Some(Duration::from_secs(5))).expect("wait"), &[false, true], "a pending wake-up is not lost");
    links.notify().expect("notify");
    std::thread::sleep(Duration::from_millis(50));
    waiter.consume(1).expect("consume");
    tick.notify().expect("notify");
    assert_eq!(waiter.wait(Some(Duration::from_secs(5))).expect("wait"), &[true, false]);
}

#[test]
fn a_wait_ends_at_its_deadline_or_interval() {
    let run = Run::new();
    let listeners = [run.b.listener(&topo().world_progress_event()).expect("listener")];
    let ws = run.b.wait_set().expect("waitset");
    let mut waiter = Zenoh::waiter(&ws, &listeners, &[true], None).expect("waiter");
    let start = Instant::now();
    assert_eq!(waiter.wait(Some(Duration::from_millis(30))).expect("wait"), &[false]);
    assert!(start.elapsed() >= Duration::from_millis(25), "returned before its deadline");
    let mut waiter = Zenoh::waiter(&ws, &listeners, &[true], Some(Duration::from_millis(5))).expect("waiter");
    assert_eq!(waiter.wait(None).expect("the interval ends an unlimited wait"), &[false]);
}

#[test]
fn a_damaged_frame_is_counted_and_dropped_never_decoded() {
    let run = Run::new();
    let ch = topo().estimate::<Estimate>(4);
    let mut sub = run.b.subscriber(&ch).expect("sub");
    let mut publisher = run.a.publisher(&ch).expect("pub");
    eventually("connected", || publisher.readers() == 1);
    // A stranger on the same key: garbage, a truncated frame, a frame with one bit flipped.
    let good =
        swarm_msgs::codec::encode_sealed(&(&Estimate { tick: 9, ..Estimate::default() }, &[] as &[swarm_transport::NoItems])).expect("enc");
    let mut flipped = good.clone();
    flipped[20] ^= 1;
    let stranger = stranger(&run.router);
    let key = Keys::new(&run.key).data(&ch.name);
    for bad in [b"junk".to_vec(), good[..good.len() - 3].to_vec(), flipped] {
        stranger.put(&key, bad).wait().expect("raw put");
    }
    publisher.publish(&Estimate { tick: 10, ..Estimate::default() }, &[]).expect("publish");
    let mut got = Vec::new();
    eventually("the good one arrived", || {
        drain_ticks(&mut sub, &mut got);
        !got.is_empty()
    });
    assert_eq!(got, vec![10]);
    assert_eq!(sub.damaged, 3, "three damaged frames counted");
}

/// A plain Zenoh client of the run's router, outside the transport.
fn stranger(router: &str) -> zenoh::Session {
    let mut c = zenoh::Config::default();
    for (k, v) in [
        ("mode", r#""client""#.to_string()),
        ("scouting/multicast/enabled", "false".into()),
        ("connect/endpoints", format!("[{router:?}]")),
    ] {
        c.insert_json5(k, &v).expect("config");
    }
    zenoh::open(c).wait().expect("stranger session")
}
