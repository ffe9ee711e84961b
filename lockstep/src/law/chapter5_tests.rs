use swarm_core::Scenario;
use swarm_msgs::codec::HEADER_LEN;

use super::*;

const CH5: &str = include_str!("../../../configs/ch5.toml");

fn measurement(x: &[f64]) -> Measurement {
    let mut m = Measurement::default();
    m.x[..x.len()].copy_from_slice(x);
    m
}

#[test]
fn one_tick_of_exchange_from_uav_1_to_uav_2() {
    let s = Scenario::from_toml_str(CH5, &[]).expect("ch5");
    let (mut a1, mut a2) = (Chapter5Agent::new(&s, 1).expect("UAV 1"), Chapter5Agent::new(&s, 2).expect("UAV 2"));
    assert_eq!((ControlLaw::dims(&a1), a1.is_mpc_instant(3), ControlLaw::is_pinned(&a1)), ((12, 4), true, true));
    // UAV 1's message valid at t_0, published before its first tick: Remark 5.2's hover.
    let sent = a1.payload(0, 0.0, false);
    assert_eq!((sent.agent, sent.tick, sent.seq, sent.horizon), (1, 0, 0, 4));
    assert_eq!((sent.position, sent.velocity), ([0.0; 3], [0.0; 3]), "the receiver assembles the state part");
    let x1 = &s.agents[0].x0;
    let got = sent.assembled(&measurement(x1));
    assert_eq!(NeighbourPayload::check(&got, 1, 12, None), Ok(()));
    assert_eq!((got.position, got.velocity), ([x1[0], x1[1], x1[2]], [x1[3], x1[4], x1[5]]));
    assert!(a2.receive(1, &got));
    assert!(!a2.receive(3, &got), "not an in-neighbour of 2");
    let out = ControlLaw::control(&mut a2, 0, &s.agents[1].x0, None);
    let r = out.mpc.expect("an instant");
    assert!(r.status.is_solution(), "{:?}", r.status);
    let a = &s.agents[1];
    assert!((0..4).all(|c| out.u[c].is_finite() && out.u[c] >= a.u_min[c] && out.u[c] <= a.u_max[c]), "{:?}", out.u);
    let report = a2.observe(&[(1, 1.0)], None);
    assert!(report.stale_used.is_empty() && report.left_out.is_empty() && !report.isolated);
    // UAV 1 at its first tick, pinned: its next message carries its new estimates and plan.
    let pin = PinSample { weight: 1.0, xi0: &s.leader.xi0 };
    let _ = ControlLaw::control(&mut a1, 0, x1, Some(pin));
    let next = a1.payload(1, 0.1, false);
    assert_eq!(NeighbourPayload::check(&next, 1, 12, Some(0)), Ok(()));
    assert_eq!(next.mult, a1.estimate().mult);
    assert_eq!(next.accels(), a1.payload_accels());
    assert!(next.accels().iter().flatten().any(|v| *v != 0.0));
}

#[test]
fn a_bit_flipped_message_fails_the_check() {
    let s = Scenario::from_toml_str(CH5, &[]).expect("ch5");
    let a1 = Chapter5Agent::new(&s, 1).expect("UAV 1");
    let sent = a1.payload(3, 0.3, true).assembled(&measurement(&s.agents[0].x0));
    assert!(sent.is_isolated());
    let bytes = NeighbourPayload::encode(&sent).expect("encode");
    assert_eq!(<SharedPlan as NeighbourPayload>::decode(&bytes), Ok(sent));
    // Bytes 56.. of the body are ζⱼ(t_k), then vⱼ and the accelerations.
    for at in [HEADER_LEN + 3, HEADER_LEN + 60, HEADER_LEN + 150, bytes.len() - 1] {
        let mut flipped = bytes.clone();
        flipped[at] ^= 0x10;
        let back = <SharedPlan as NeighbourPayload>::decode(&flipped).expect("any bits decode");
        assert_eq!(NeighbourPayload::check(&back, 1, 12, None), Err(Reject::Checksum), "byte {at}");
    }
}
