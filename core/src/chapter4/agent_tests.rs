use super::*;
use crate::chapter5::lmpc::{feasible_law, lyapunov_terms, saturate};
use crate::integrate::{rk4_in_place, Rk4Work};
use crate::model::sixdof::SixDof;
use crate::model::Dynamics;
use crate::observer::expm_scaled;

const CH4: &str = include_str!("../../../configs/ch4.toml");

fn scenario(overrides: &[(&str, &str)]) -> Scenario {
    let set: Vec<(String, String)> = overrides.iter().map(|(p, v)| (p.to_string(), v.to_string())).collect();
    Scenario::from_toml_str(CH4, &set).expect("ch4 is valid")
}

/// What a closed loop on the 6-DOF plant (ideal actuators, the seed's fault from 15 s applied at
/// vehicle level (spec §1.3)) showed.
struct Flight {
    /// Mean ‖ζ − ζᵈ‖ over [20, 30] s, m.
    late_error: f64,
    /// ‖ζ − ζᵈ‖ at 15 s, m.
    error_at_15: f64,
    /// Largest |u_F − m g| and ‖u_τ‖ commanded.
    worst: (f64, f64),
    finite: bool,
    agent: Chapter4Agent,
}

fn fly(s: &Scenario, seconds: f64) -> Flight {
    let mut agent = Chapter4Agent::new(s, 1).expect("builds");
    let ModelSpec::Quadrotor6Dof { euler_rates: euler, .. } = s.agents[0].model else { panic!("a 6-DOF vehicle") };
    let model = SixDof { mass: 2.618, inertia: [0.043467, 0.043467, 0.063267], gravity: 9.81, euler };
    let (dt, h) = (s.timing.comm_dt, s.timing.world_dt);
    let step = expm_scaled(&crate::leader::matrix_from_rows(&s.leader.s0), dt);
    let mut xi = nalgebra::DVector::from_column_slice(&s.leader.xi0);
    let mut x = s.agents[0].x0.clone();
    let mut work = Rk4Work::default();
    let (mut late, mut n_late, mut at15, mut worst, mut finite) = (0.0, 0, 0.0, (0.0f64, 0.0f64), true);
    for k in 0..(seconds / dt).round() as u64 {
        let t = k as f64 * dt;
        let err = (0..3).map(|c| (x[c] - xi[c]).powi(2)).sum::<f64>().sqrt();
        if t >= 20.0 {
            late += err;
            n_late += 1;
        }
        if (t - 15.0).abs() < 1e-9 {
            at15 = err;
        }
        let u = agent.control(k, &x, Some((1.0, xi.as_slice()))).u;
        worst = (worst.0.max((u[0] - model.hover_thrust()).abs()), worst.1.max(u.rows(1, 3).norm()));
        let w: Vec<f64> =
            if t >= 15.0 { vec![0.9 * u[0] + 2.0, 0.9 * u[1] - 2.0 * 0.30486, 0.9 * u[2], 0.9 * u[3]] } else { u.as_slice().to_vec() };
        for _ in 0..(dt / h).round() as usize {
            rk4_in_place(&mut x, h, &mut work, |_, x, out| model.rhs_virtual_into(x, &w, out));
        }
        finite &= x.iter().chain(u.iter()).all(|v| v.is_finite());
        xi = &step * &xi;
    }
    Flight { late_error: late / n_late.max(1) as f64, error_at_15: at15, worst, finite, agent }
}

#[test]
fn the_ch4_agent_builds_with_section_4_5_2_s_rates_and_sets() {
    let s = scenario(&[]);
    let a = Chapter4Agent::new(&s, 1).expect("builds");
    assert_eq!((a.settings.horizon, a.settings.delta, a.ticks_per_outer), (4, 0.1, 5));
    let mg = 2.618 * 9.81;
    assert!((a.outer.thrust_set.0 - (mg - 2.0)).abs() < 1e-12 && (a.outer.thrust_set.1 - (mg + 2.0)).abs() < 1e-12);
    assert_eq!(a.inner_estimate().mult, [0.043467, 0.043467, 0.063267]);
    assert!(a.is_outer_instant(0) && !a.is_outer_instant(4) && a.is_outer_instant(5));
    let a = Chapter4Agent::new(&scenario(&[("chapter4.inner_init", "\"identity\"")]), 1).expect("builds");
    assert_eq!(a.inner_estimate().mult, [1.0; 3]);
}

#[test]
fn the_lmpc_meets_the_lyapunov_row_against_the_feasible_law_at_the_start() {
    let s = scenario(&[]);
    let a = Chapter4Agent::new(&s, 1).expect("builds");
    let x = &s.agents[0].x0;
    let leader = a.pinning.as_ref().and_then(|p| p.plan(1.0, &s.leader.xi0)).expect("pinned");
    let input = LmpcInput {
        position: first3(x, 0),
        velocity: first3(x, 3),
        estimate: *a.outer_estimate(),
        mass: a.mass,
        neighbours: &[],
        leader: Some(&leader),
    };
    let out = lmpc::solve(&a.outer, &a.settings, &input);
    assert!(out.status.is_solution(), "{:?}", out.status);
    let lyap = lyapunov_terms(&a.outer, &input);
    let u_sat = saturate(&a.outer, &feasible_law(&a.outer, &input));
    let bound = lyap.target.max(lyap.vdot(&u_sat));
    assert!(lyap.vdot(&out.thrust_vector) <= bound + 1e-6 * bound.abs().max(1.0), "{} > {bound}", lyap.vdot(&out.thrust_vector));
    // The plan is in the tightened set (4.5): m g − 2 ≤ u_z, ‖u‖ ≤ m g + 2.
    let (lo, hi) = a.outer.thrust_set;
    for u in &out.plan {
        let norm = u.iter().map(|v| v * v).sum::<f64>().sqrt();
        assert!(u[2] >= lo - 1e-6 && norm <= hi + 1e-6, "{u:?}");
    }
}

#[test]
fn the_closed_loop_tracks_holds_its_bounds_and_adaptation_halves_the_late_error() {
    let adaptive = fly(&scenario(&[]), 30.0);
    let frozen = fly(&scenario(&[("adaptation.enabled", "false")]), 30.0);
    for f in [&adaptive, &frozen] {
        assert!(f.finite && f.agent.counters.non_finite == 0);
        assert!(f.worst.0 <= 2.0 + 1e-9 && f.worst.1 <= 2.0 + 1e-9, "{:?}", f.worst);
        assert!(f.error_at_15 < 0.05, "before the fault {}", f.error_at_15);
    }
    assert!(adaptive.late_error < 0.15, "{}", adaptive.late_error);
    assert!(frozen.late_error >= 2.0 * adaptive.late_error, "{} vs {}", frozen.late_error, adaptive.late_error);
    // The outer multiplicative estimate rises towards m/0.9 = 2.909 (spec §0 item 1).
    assert!(adaptive.agent.outer_estimate().mult > 2.618);
}

#[test]
fn the_literal_identity_inertia_estimate_rides_the_torque_bound() {
    // Spec §0 item 7: Θ̂_η(0) = I chatters on the saturation; Θ̂_η(0) = J barely touches it.
    let literal = fly(&scenario(&[("chapter4.inner_init", "\"identity\"")]), 10.0);
    let read = fly(&scenario(&[]), 10.0);
    assert!(
        literal.agent.counters.torque_saturated > 10 * read.agent.counters.torque_saturated.max(1),
        "{} vs {}",
        literal.agent.counters.torque_saturated,
        read.agent.counters.torque_saturated
    );
}

#[test]
fn the_fallback_kind_applies_the_saturated_feasible_law() {
    let s = scenario(&[("controller.kind", "\"fallback\"")]);
    let f = fly(&s, 30.0);
    assert!(f.finite && f.late_error < 0.5, "{}", f.late_error);
    assert_eq!(f.agent.last_status(), Some(MpcStatus::Baseline));
}
