use super::*;
use crate::chapter5::outer::{NeighbourState, OuterEstimate, OuterLayer, PinState};

const M1: f64 = 2.62;

fn layer() -> OuterLayer {
    OuterLayer::table_5_3(1, M1, 2.0).expect("UAV 1")
}

/// The leader of §2.10 moving at constant velocity `v0` from ζ₀ = (10, 0, 20), UAV 1's Δ₁₀ = (−2, 0, 0).
fn leader(v0: [f64; 3], n_p: usize, delta: f64) -> LeaderPlan {
    let z0 = [10.0, 0.0, 20.0];
    let position = (0..=n_p).map(|n| std::array::from_fn(|k| z0[k] + v0[k] * delta * n as f64)).collect();
    LeaderPlan {
        pin: PinState { weight: 1.0, position: z0, velocity: v0, offset: [-2.0, 0.0, 0.0] },
        position,
        velocity: vec![v0; n_p + 1],
        accel: [0.0; 3],
    }
}

fn input<'a>(position: [f64; 3], velocity: [f64; 3], neighbours: &'a [NeighbourPlan], leader: Option<&'a LeaderPlan>) -> LmpcInput<'a> {
    LmpcInput { position, velocity, estimate: OuterEstimate::nominal(M1), mass: M1, neighbours, leader }
}

fn norm(u: &[f64]) -> f64 {
    u.iter().map(|v| v * v).sum::<f64>().sqrt()
}

/// (5.19a) by direct simulation of the plan, independent of the condensing.
fn simulated_cost(layer: &OuterLayer, st: &LmpcSettings, x: &LmpcInput<'_>, plan: &[[f64; 3]]) -> f64 {
    let (d, lam) = (st.delta, layer.gains.lambda);
    let step = |z: [f64; 3], v: [f64; 3], a: [f64; 3]| -> ([f64; 3], [f64; 3]) {
        (std::array::from_fn(|k| z[k] + d * v[k] + 0.5 * d * d * a[k]), std::array::from_fn(|k| v[k] + d * a[k]))
    };
    let (mut own, mut nbs) =
        ((x.position, x.velocity), x.neighbours.iter().map(|n| (n.state.position, n.state.velocity)).collect::<Vec<_>>());
    let f_star = x.mass * layer.gravity;
    let mut cost = 0.0;
    for (n, u) in plan.iter().enumerate() {
        cost += d
            * (st.r_thrust * (u[2] - f_star).powi(2)
                + st.r_attitude[0] * (u[1] / f_star).powi(2)
                + st.r_attitude[1] * (u[0] / f_star).powi(2));
        own = step(own.0, own.1, accel(u, &x.estimate, layer.gravity));
        for (j, nb) in x.neighbours.iter().enumerate() {
            nbs[j] = step(nbs[j].0, nbs[j].1, nb.accel[n.min(nb.accel.len() - 1)]);
        }
        for k in 0..3 {
            let mut s = 0.0;
            for (j, nb) in x.neighbours.iter().enumerate() {
                s += nb.state.weight * (lam * (own.0[k] - nbs[j].0[k] - nb.state.offset[k]) + own.1[k] - nbs[j].1[k]);
            }
            if let Some(l) = x.leader {
                s += l.pin.weight * (lam * (own.0[k] - l.position[n + 1][k] - l.pin.offset[k]) + own.1[k] - l.velocity[n + 1][k]);
            }
            cost += d * st.q[k] * s * s;
        }
    }
    cost
}

fn in_set(layer: &OuterLayer, u: &[f64; 3]) -> bool {
    let (lo, hi) = layer.thrust_set;
    norm(u) <= hi + 1e-6 && u[2] >= lo - 1e-6 && u[0].hypot(u[1]) <= layer.tilt_max.tan() * u[2] + 1e-6
}

#[test]
fn a_pinned_agent_at_rest_on_the_leader_hovers_at_zero_cost() {
    let (l, st) = (layer(), LmpcSettings::table_5_3());
    let lead = leader([0.0; 3], st.horizon, st.delta);
    let out = solve(&l, &st, &input([8.0, 0.0, 20.0], [0.0; 3], &[], Some(&lead)));
    assert_eq!(out.status, MpcStatus::Solved);
    let hover = [0.0, 0.0, M1 * l.gravity];
    for u in &out.plan {
        assert!(norm(&[u[0] - hover[0], u[1] - hover[1], u[2] - hover[2]]) < 1e-5, "{u:?}");
    }
    assert!(out.cost.abs() < 1e-8, "cost {}", out.cost);
    assert!(out.iterations > 0);
    let acc = assumed_accelerations(&out.plan, &OuterEstimate::nominal(M1), l.gravity);
    assert!(acc.iter().all(|a| norm(a) < 1e-5), "the virtual input (acceleration) is zero");
}

#[test]
fn the_condensed_cost_is_the_simulated_cost() {
    let (l, st) = (layer(), LmpcSettings::table_5_3());
    let nb = NeighbourPlan {
        state: NeighbourState { weight: 1.0, position: [8.0, 0.0, 20.0], velocity: [0.0, 2.0, 0.0], offset: [2.0, 2.0, 0.0] },
        accel: vec![[0.1, -0.2, 0.3], [0.0, 0.1, 0.0], [0.2, 0.0, -0.1], [0.0, 0.0, 0.0]],
    };
    let nbs = [nb];
    let x = input([10.5, 1.7, 20.4], [0.3, 1.8, -0.2], &nbs, None);
    let out = solve(&l, &st, &x);
    assert_eq!(out.status, MpcStatus::Solved);
    let sim = simulated_cost(&l, &st, &x, &out.plan);
    assert!((out.cost - sim).abs() < 1e-9 * (1.0 + sim), "{} vs {sim}", out.cost);
    let other: Vec<[f64; 3]> = out.plan.iter().map(|u| [u[0] + 0.3, u[1] - 0.2, u[2] + 1.0]).collect();
    let cond = qp::Condensed::build(&l, &st, &x);
    assert!((cond.cost_of(&other) - simulated_cost(&l, &st, &x, &other)).abs() < 1e-9 * (1.0 + out.cost));
    assert!(cond.cost_of(&other) > out.cost, "the plan is optimal against a perturbation");
}

#[test]
fn b_the_lyapunov_row_holds_against_the_feasible_law() {
    let (l, st) = (layer(), LmpcSettings::table_5_3());
    let lead = leader([0.0, 2.0 * std::f64::consts::PI / 3.0, 0.0], st.horizon, st.delta);
    let nb = NeighbourPlan {
        state: NeighbourState { weight: 1.0, position: [8.0, 0.0, 20.0], velocity: [0.0, 2.0, 0.0], offset: [2.0, 2.0, 0.0] },
        accel: vec![[0.0, 0.5, 0.1]; 4],
    };
    let nbs = [nb];
    for x in [input([8.5, 0.3, 20.2], [0.1, 2.0, 0.0], &[], Some(&lead)), input([10.3, 2.2, 19.8], [0.0, 1.7, 0.1], &nbs, None)] {
        let u_f = feasible_law(&l, &x);
        assert_eq!(saturate(&l, &u_f), u_f, "(5.14) unsaturated here");
        let t = lyapunov_terms(&l, &x);
        assert!((t.vdot(&u_f) - t.target).abs() < 1e-9, "(5.18): V̇ under (5.14) = −c‖s‖²");
        let out = solve(&l, &st, &x);
        assert_eq!(out.status, MpcStatus::Solved);
        let scale = norm(&t.a);
        assert!(t.vdot(&out.thrust_vector) <= t.vdot(&u_f) + 1e-6 * scale, "{} > {}", t.vdot(&out.thrust_vector), t.vdot(&u_f));
    }
}

#[test]
fn c_the_inputs_stay_in_their_set_when_the_error_is_large() {
    let (l, st) = (layer(), LmpcSettings::table_5_3());
    let lead = leader([0.0, 2.0, 0.0], st.horizon, st.delta);
    let x = input([0.0, -10.0, 10.0], [3.0, 0.0, -2.0], &[], Some(&lead));
    let u_f = feasible_law(&l, &x);
    assert!(!in_set(&l, &u_f), "(5.14) itself leaves the set here");
    let out = solve(&l, &st, &x);
    assert_eq!(out.status, MpcStatus::Solved);
    assert!(out.plan.iter().all(|u| in_set(&l, u)), "{:?}", out.plan);
    let cmd = l.command(&out.thrust_vector, 0.0);
    assert!(cmd.attitude[0].abs() <= l.tilt_max + 1e-9 && cmd.attitude[1].abs() <= l.tilt_max + 1e-9);
    let t = lyapunov_terms(&l, &x);
    let u_sat = saturate(&l, &u_f);
    assert!(in_set(&l, &u_sat));
    assert!(t.vdot(&out.thrust_vector) <= t.target.max(t.vdot(&u_sat)) + 1e-6 * norm(&t.a));
}

#[test]
fn d_the_assumed_trajectory_is_the_plan_shifted_with_its_last_input_held() {
    let (l, st) = (layer(), LmpcSettings::table_5_3());
    let lead = leader([0.0, 2.0, 0.0], st.horizon, st.delta);
    let out = solve(&l, &st, &input([7.0, -1.0, 21.0], [0.5, 1.0, 0.0], &[], Some(&lead)));
    assert_eq!((out.plan.len(), out.assumed.len()), (st.horizon, st.horizon));
    assert_eq!(out.assumed[..st.horizon - 1], out.plan[1..]);
    assert_eq!(out.assumed[st.horizon - 1], out.plan[st.horizon - 1]);
    assert_eq!(shift_plan(&[[1.0; 3], [2.0; 3], [3.0; 3]]), vec![[2.0; 3], [3.0; 3], [3.0; 3]]);
    assert!(shift_plan(&[]).is_empty());
    // Remark 5.2: at k = 0 the assumed input is hover, whose acceleration is zero under nominal estimates.
    let init = initial_assumed(M1, l.gravity, 4);
    assert_eq!(init, vec![[0.0, 0.0, M1 * l.gravity]; 4]);
    assert!(assumed_accelerations(&init, &OuterEstimate::nominal(M1), l.gravity).iter().all(|a| norm(a) < 1e-12));
}

#[test]
fn e_no_solution_falls_back_to_the_saturated_feasible_law() {
    let l = layer();
    let st = LmpcSettings { max_iter: 1, ..LmpcSettings::table_5_3() };
    let lead = leader([0.0, 2.0, 0.0], st.horizon, st.delta);
    let x = input([0.0, -10.0, 10.0], [3.0, 0.0, -2.0], &[], Some(&lead));
    let out = solve(&l, &st, &x);
    assert_eq!(out.status, MpcStatus::MaxIterations);
    assert!(!out.status.is_solution());
    let u_sat = saturate(&l, &feasible_law(&l, &x));
    assert_eq!(out.thrust_vector, u_sat);
    assert_eq!(out.plan, vec![u_sat; st.horizon]);
    assert_eq!(out.assumed, out.plan);
    assert!(out.cost.is_finite() && out.cost > 0.0);
    // A non-finite state never reaches the solver.
    let bad = input([f64::NAN, 0.0, 20.0], [0.0; 3], &[], Some(&lead));
    let out = solve(&l, &LmpcSettings::table_5_3(), &bad);
    assert_eq!((out.status, out.iterations), (MpcStatus::NumericalError, 0));
}

#[test]
fn a_closed_loop_on_the_prediction_model_converges_to_the_slot() {
    // The plant is (5.19b) itself with exact estimates; the leader moves at constant velocity.
    let (l, st) = (layer(), LmpcSettings::table_5_3());
    let v0 = [0.0, 2.0 * std::f64::consts::PI / 3.0, 0.0];
    let est = OuterEstimate::nominal(M1);
    let (mut z, mut v) = ([10.0, 2.0, 21.0], [0.0, 2.0, 0.0]);
    let mut worst_row = f64::NEG_INFINITY;
    for k in 0..150 {
        let mut lead = leader(v0, st.horizon, st.delta);
        for p in lead.position.iter_mut() {
            p[1] += v0[1] * st.delta * k as f64;
        }
        lead.pin.position = lead.position[0];
        let x = input(z, v, &[], Some(&lead));
        let out = solve(&l, &st, &x);
        assert_eq!(out.status, MpcStatus::Solved, "k = {k}");
        let t = lyapunov_terms(&l, &x);
        worst_row =
            worst_row.max((t.vdot(&out.thrust_vector) - t.target.max(t.vdot(&saturate(&l, &feasible_law(&l, &x))))) / norm(&t.a).max(1e-9));
        let a = accel(&out.thrust_vector, &est, l.gravity);
        z = std::array::from_fn(|i| z[i] + st.delta * v[i] + 0.5 * st.delta * st.delta * a[i]);
        v = std::array::from_fn(|i| v[i] + st.delta * a[i]);
    }
    let t_end = 150.0 * st.delta;
    let slot = [8.0, v0[1] * t_end, 20.0];
    let err = norm(&std::array::from_fn::<f64, 3, _>(|i| z[i] - slot[i]));
    // From ‖ζ̃₁(0)‖ = 3 the sliding mode s = 0 decays at λ = 0.2/s: 3·e^{−3} = 0.149 at 15 s.
    assert!(err < 0.17, "‖ζ̃₁(15 s)‖ = {err}");
    assert!(worst_row < 1e-6, "(5.19g) violated by {worst_row}");
}
