use super::*;
use crate::chapter5::lmpc::{feasible_law, saturate};

const CH5: &str = include_str!("../../../configs/ch5.toml");

fn scenario(overrides: &[(&str, &str)]) -> Scenario {
    let set: Vec<(String, String)> = overrides.iter().map(|(p, v)| (p.to_string(), v.to_string())).collect();
    Scenario::from_toml_str(CH5, &set).expect("ch5 is valid")
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

fn within_bounds(s: &Scenario, id: usize, u: &DVector<f64>) -> bool {
    let a = &s.agents[id - 1];
    u.len() == 4 && (0..4).all(|c| u[c].is_finite() && u[c] >= a.u_min[c] && u[c] <= a.u_max[c])
}

/// UAV 1's message at tick 0 as UAV 2 receives it: UAV 1's initial state, some accelerations.
fn plan_of_uav1(s: &Scenario) -> ReceivedPlan {
    let x = &s.agents[0].x0;
    ReceivedPlan {
        position: first3(x, 0),
        velocity: first3(x, 3),
        accel: vec![[0.1, -0.2, 0.3], [0.0, 0.2, -0.1], [-0.3, 0.0, 0.1], [0.2, 0.1, 0.0]],
    }
}

#[test]
fn the_ch5_agents_build_with_figure_5_2_s_graph() {
    let s = scenario(&[]);
    let agents: Vec<Chapter5Agent> = (1..=4).map(|i| Chapter5Agent::new(&s, i).expect("builds")).collect();
    assert!(agents[0].is_pinned() && agents[1..].iter().all(|a| !a.is_pinned()));
    let inn: Vec<Vec<usize>> = agents.iter().map(|a| a.in_neighbours()).collect();
    assert_eq!(inn, vec![vec![], vec![1], vec![1], vec![2]]);
    assert_eq!((agents[0].settings.horizon, agents[0].settings.delta), (4, 0.1));
    assert_eq!((agents[0].layer.thrust_set, agents[1].layer.thrust_set), ((2.0, 26.8), (0.0, 28.8)));
    assert_eq!(agents[1].layer.gains.c_zeta, 5.1);
    // Remark 5.2: the first message is hover under nominal estimates, zero accelerations.
    assert!(agents.iter().all(|a| a.payload_accels().len() == 4 && a.payload_accels().iter().all(|v| norm(v) < 1e-12)));
    assert!(matches!(Chapter5Agent::new(&s, 5), Err(AgentError::NoSuchAgent(5, 4))));
    assert!(matches!(Chapter5Agent::new(&s, 0), Err(AgentError::NoSuchAgent(0, 4))));
}

#[test]
fn uav_1_from_its_initial_state_solves_to_a_finite_setpoint_in_bounds() {
    let s = scenario(&[]);
    let mut a = Chapter5Agent::new(&s, 1).expect("UAV 1");
    let out = a.control(0, &s.agents[0].x0, Some((1.0, &s.leader.xi0)));
    let r = out.mpc.expect("every tick is an instant");
    assert!(r.status.is_solution(), "{:?}", r.status);
    assert!(r.iterations > 0 && r.cost.is_finite());
    assert!(within_bounds(&s, 1, &out.u), "{:?}", out.u);
    // ζ̃₁(0) = (2, 2, 1) with v = v₀ + (0, −0.094, 0): s(0) = λζ̃ + ṽ.
    let sl = a.last_sliding();
    assert!(
        (sl[0] - 0.4).abs() < 1e-12
            && (sl[2] - 0.2).abs() < 1e-12
            && (sl[1] - (0.4 + 2.0 - 2.0 * std::f64::consts::PI / 3.0)).abs() < 1e-12
    );
    assert!(!a.last_report().isolated && out.plan.is_none());
    // s_z > 0 (above its slot): the vertical thrust is below hover.
    assert!(out.u[0] * thrust_axis(&[out.u[1], out.u[2], out.u[3]])[2] < a.mass * a.layer.gravity, "{:?}", out.u);
    assert_ne!(a.estimate(), &OuterEstimate::nominal(a.mass), "(5.22) moved the estimates");
    assert_eq!(a.assumed_inputs().len(), 4);
    // Without the leader sample UAV 1 has no reference: it flies its assumed input.
    let out = a.control(1, &s.agents[0].x0, None);
    assert_eq!(out.mpc.map(|r| r.status), Some(MpcStatus::Baseline));
    assert!(a.last_report().isolated && within_bounds(&s, 1, &out.u));
}

#[test]
fn a_fresh_plan_is_used_as_sent_and_a_stale_one_is_propagated_exactly() {
    let s = scenario(&[]);
    let mut a = Chapter5Agent::new(&s, 2).expect("UAV 2");
    let sent = plan_of_uav1(&s);
    assert!(!a.offer(3, 0, sent.clone(), false), "3 is not an in-neighbour of 2");
    assert!(!a.offer(1, 0, ReceivedPlan { accel: vec![], ..sent.clone() }, false));
    assert!(a.offer(1, 0, sent.clone(), false));
    let x2 = s.agents[1].x0.clone();
    let expected = |plan: &ReceivedPlan, a: &Chapter5Agent| {
        let state = NeighbourState { weight: 1.0, position: plan.position, velocity: plan.velocity, offset: [2.0, 2.0, 0.0] };
        let nbs = [NeighbourPlan { state, accel: plan.accel.clone() }];
        let input = LmpcInput {
            position: first3(&x2, 0),
            velocity: first3(&x2, 3),
            estimate: *a.estimate(),
            mass: a.mass,
            neighbours: &nbs,
            leader: None,
        };
        lmpc::solve(&a.layer, &a.settings, &input)
    };
    let want = expected(&sent, &a);
    let out = a.control(0, &x2, None);
    assert!(within_bounds(&s, 2, &out.u));
    assert_eq!(a.layer.command(&want.thrust_vector, 0.0).thrust, out.u[0]);
    assert_eq!(a.last_report(), &ObserveReport::default());

    // Two periods later with no newer message: ζ = ζ₀ + 2δv + δ²(3a₀ + a₁)/2, v = v₀ + δ(a₀ + a₁).
    let d = a.settings.delta;
    let p = sent.propagated(2, d);
    let (z0, v0, acc) = (sent.position, sent.velocity, &sent.accel);
    for c in 0..3 {
        assert!((p.position[c] - (z0[c] + 2.0 * d * v0[c] + d * d * (1.5 * acc[0][c] + 0.5 * acc[1][c]))).abs() < 1e-12);
        assert!((p.velocity[c] - (v0[c] + d * (acc[0][c] + acc[1][c]))).abs() < 1e-12);
    }
    assert_eq!(p.accel, vec![acc[2], acc[3], acc[3], acc[3]], "shifted, the last held (5.21)");
    let want = expected(&p, &a);
    let out = a.control(2, &x2, None);
    assert_eq!(a.layer.command(&want.thrust_vector, 0.0).thrust, out.u[0]);
    assert_eq!(a.last_report().stale_used, vec![1]);
    assert!(a.last_report().left_out.is_empty() && !a.last_report().isolated);
    assert!(a.offer(1, 0, plan_of_uav1(&s), false), "an older or equal tick is ignored, not refused");

    // Past the staleness limit the edge is left out.
    let late = s.degraded.staleness_ticks + 1;
    let out = a.control(late, &x2, None);
    assert_eq!(a.last_report().left_out, vec![1]);
    assert!(a.last_report().isolated && within_bounds(&s, 2, &out.u));
}

#[test]
fn without_adaptation_the_estimates_stay_where_they_are() {
    let control = |overrides: &[(&str, &str)]| {
        let s = scenario(overrides);
        let mut a = Chapter5Agent::new(&s, 1).expect("UAV 1");
        a.control(0, &s.agents[0].x0, Some((1.0, &s.leader.xi0)));
        (*a.estimate(), OuterEstimate::nominal(a.mass))
    };
    let (all_frozen, nominal) = control(&[("adaptation.enabled", "false"), ("adaptation.freeze_mismatch", "true")]);
    assert_eq!(all_frozen, nominal);
    let (four_frozen, nominal) = control(&[("adaptation.enabled", "false")]);
    assert_eq!((four_frozen.mult, four_frozen.add), (nominal.mult, nominal.add));
    assert!(four_frozen.mismatch.iter().all(|m| *m != 0.0), "ϑ̂ᵃ_ζ still adapts: {:?}", four_frozen.mismatch);
    let (adapted, nominal) = control(&[]);
    assert!(adapted.mult != nominal.mult && adapted.add.iter().all(|v| *v != 0.0));
}

#[test]
fn the_fallback_kind_applies_the_saturated_feasible_law() {
    let s = scenario(&[("controller.kind", "fallback")]);
    let mut a = Chapter5Agent::new(&s, 1).expect("UAV 1");
    // Far from the slot, so that (5.14) leaves the input set.
    let mut x = s.agents[0].x0.clone();
    x[0] -= 10.0;
    x[5] = -2.0;
    let lead = a.leader_plan(1.0, &s.leader.xi0).expect("pinned");
    let input = LmpcInput {
        position: first3(&x, 0),
        velocity: first3(&x, 3),
        estimate: *a.estimate(),
        mass: a.mass,
        neighbours: &[],
        leader: Some(&lead),
    };
    let raw = feasible_law(&a.layer, &input);
    let u_sat = saturate(&a.layer, &raw);
    assert_ne!(raw, u_sat, "saturated here");
    let cmd = a.layer.command(&u_sat, 0.0);
    let out = a.control(0, &x, Some((1.0, &s.leader.xi0)));
    let r = out.mpc.expect("report");
    assert_eq!((r.status, r.iterations), (MpcStatus::Baseline, 0));
    assert!(r.cost.is_finite() && r.cost > 0.0);
    assert_eq!(out.u.as_slice(), &[cmd.thrust, cmd.attitude[0], cmd.attitude[1], cmd.attitude[2]]);
    // ch5.toml publishes the applied input held ("held"): u_sat as the setpoint flies it.
    let held = a.assumed_inputs();
    assert!(held.len() == 4 && held.iter().all(|u| (0..3).all(|c| (u[c] - u_sat[c]).abs() < 1e-9)), "{held:?} vs {u_sat:?}");
}
