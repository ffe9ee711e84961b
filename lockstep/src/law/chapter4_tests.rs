use swarm_core::Scenario;

use super::*;
use crate::rows::PayloadRow;

const CH4: &str = include_str!("../../../configs/ch4.toml");

#[test]
fn the_one_vehicle_commands_a_wrench_every_tick_and_publishes_its_estimates() {
    let s = Scenario::from_toml_str(CH4, &[]).expect("ch4");
    let mut a = Chapter4Agent::build(&s, 1).expect("agent 1");
    assert_eq!((ControlLaw::dims(&a), ControlLaw::is_pinned(&a)), ((12, 4), true));
    assert!(a.is_mpc_instant(0) && !a.is_mpc_instant(1) && a.is_mpc_instant(5));
    let pin = PinSample { weight: 1.0, xi0: &s.leader.xi0 };
    let x = &s.agents[0].x0;
    let out = ControlLaw::control(&mut a, 0, x, Some(pin));
    assert!(out.mpc.expect("an outer instant").status.is_solution());
    let (lo, hi) = (&s.agents[0].u_min, &s.agents[0].u_max);
    assert!((0..4).all(|c| out.u[c].is_finite() && out.u[c] >= lo[c] && out.u[c] <= hi[c]), "{:?}", out.u);
    assert!(out.u.rows(1, 3).norm() <= 2.0 + 1e-12);
    // Between outer instants: the torque is new, the thrust held, no MPC report.
    let between = ControlLaw::control(&mut a, 1, x, Some(pin));
    assert!(between.mpc.is_none() && between.u[0] == out.u[0]);
    assert!(!a.observe(&[], Some(pin)).isolated && a.observe(&[], None).isolated);
    // The payload: sealed, the estimates after tick 1, for the record only.
    let p = a.payload(2, 0.04, false);
    assert_eq!(NeighbourPayload::check(&p, 1, 12, None), Ok(()));
    assert_eq!(FlightEstimate::decode(&p.encode().expect("encode")), Ok(p));
    assert_eq!(p.inner_mult, a.inner_estimate().mult);
    let inner = p.inner_estimates().expect("carried");
    let outer = p.outer_estimates().expect("carried");
    assert_eq!((inner[0], outer[0], &outer[4..]), (p.inner_mult[0], p.outer_mult, &[0.0; 3][..]));
    assert!(!a.receive(1, &p), "Chapter 4 has no in-neighbour");
}
