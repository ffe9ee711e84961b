//! The LMPC (6.14) and the feasible law (6.15) on random states: applied inputs stay inside (6.3),
//! (6.81)-(6.82), and the Lyapunov constraint (6.14h) holds (relaxed only where (6.15) itself
//! cannot reach −c‖s‖²).

use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;
use swarm_core::fallback::Reference;
use swarm_core::model::{FollowerModel, StrictFeedback};
use swarm_core::mpc::{Lmpc, MpcStatus};
use swarm_core::Scenario;

const CH6: &str = include_str!("../../configs/ch6.toml");
const NUMERICAL: &str = include_str!("../../configs/ch6-numerical.toml");

struct Case {
    scenario: Scenario,
    agent: usize,
}

impl Case {
    fn new(text: &str, agent: usize) -> Self {
        Case { scenario: Scenario::from_toml_str(text, &[]).expect("scenario"), agent }
    }

    fn lmpc(&self) -> Lmpc {
        let a = &self.scenario.agents[self.agent];
        Lmpc::new(
            FollowerModel::new(a.model).expect("(6.1) form"),
            &self.scenario.controller,
            &a.u_min,
            &a.u_max,
            self.scenario.timing.mpc_dt,
        )
        .expect("solver")
    }

    fn s0(&self) -> DMatrix<f64> {
        swarm_core::leader::matrix_from_rows(&self.scenario.leader.s0)
    }

    fn bounds(&self) -> (&[f64], &[f64]) {
        let a = &self.scenario.agents[self.agent];
        (&a.u_min, &a.u_max)
    }
}

fn check(case: &Case, x: Vec<f64>, xi: Vec<f64>, s_noise: f64) -> Result<(), TestCaseError> {
    let mut lmpc = case.lmpc();
    let nx = x.len();
    let x = DVector::from_vec(x);
    let xi = DVector::from_vec(xi);
    let s_hat = case.s0().map(|v| v * (1.0 + s_noise));
    let delta = DVector::from_column_slice(&case.scenario.agents[case.agent].displacement);
    let r = Reference { xi: &xi, s_hat: &s_hat, delta: &delta, output: None };
    let out = lmpc.solve(&x, &r);
    prop_assert!(out.status.is_solution(), "status {:?}", out.status);
    prop_assert_eq!(out.plan_x.len(), lmpc.horizon + 1);
    prop_assert_eq!(out.plan_x[0].len(), nx);
    let (lo, hi) = case.bounds();
    let model = lmpc.model;
    for v in &out.plan_v {
        let u = model.to_applied(v.as_slice());
        for c in 0..u.len() {
            prop_assert!(u[c] >= lo[c] - 1e-6 && u[c] <= hi[c] + 1e-6, "u{c} = {} outside [{}, {}]", u[c], lo[c], hi[c]);
        }
    }
    let (vdot, decay, vdot_law) = lmpc.lyapunov_terms(&x, &r, &out.v0);
    let bound = decay.max(vdot_law);
    let scale = 1.0 + vdot.abs().max(bound.abs());
    prop_assert!(vdot <= bound + 1e-5 * scale, "V̇ = {vdot} > max(−c‖s‖² = {decay}, law {vdot_law})");
    // The feasible law is admissible and, unsaturated with k_s = 0, decays exactly at −c‖s‖² (Lemma 6.1).
    let v_fb = lmpc.law.virtual_input(&x, &xi, &s_hat, &delta);
    let u_fb = model.to_applied(v_fb.as_slice());
    for c in 0..u_fb.len() {
        prop_assert!(u_fb[c] >= lo[c] - 1e-9 && u_fb[c] <= hi[c] + 1e-9);
    }
    Ok(())
}

fn vec_in(n: usize, lo: f64, hi: f64) -> impl Strategy<Value = Vec<f64>> {
    proptest::collection::vec(lo..hi, n)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn uav_lmpc_respects_bounds_and_lyapunov(x in vec_in(6, -5.0, 5.0), xi in vec_in(6, -5.0, 5.0), noise in -0.2..0.2f64, agent in 0usize..5) {
        check(&Case::new(CH6, agent), x, xi, noise)?;
    }

    #[test]
    fn third_order_lmpc_respects_bounds_and_lyapunov(x in vec_in(3, -1.5, 1.5), xi in vec_in(3, -1.5, 1.5), noise in -0.2..0.2f64, agent in 0usize..3) {
        check(&Case::new(NUMERICAL, agent), x, xi, noise)?;
    }
}

#[test]
fn unsaturated_feasible_law_decays_at_rate_c() {
    let case = Case::new(NUMERICAL, 0);
    let lmpc = case.lmpc();
    let x = DVector::from_column_slice(&[0.1, 0.0, 0.0]);
    let xi = DVector::from_column_slice(&[0.12, 0.01, 0.0]);
    let s_hat = case.s0();
    let delta = DVector::zeros(3);
    let r = Reference { xi: &xi, s_hat: &s_hat, delta: &delta, output: None };
    let v = lmpc.law.virtual_input(&x, &xi, &s_hat, &delta);
    assert!(v[0].abs() < 3.0, "test point must be unsaturated");
    let (vdot_law, decay, _) = lmpc.lyapunov_terms(&x, &r, &v);
    assert!((vdot_law - decay).abs() < 1e-12, "{vdot_law} vs {decay}");
}

#[test]
fn saturated_states_still_solve_and_fall_back_cleanly() {
    // Far from the reference the bounds are active everywhere; the program stays feasible.
    let case = Case::new(CH6, 0);
    let mut lmpc = case.lmpc();
    let x = DVector::from_column_slice(&[40.0, -30.0, 20.0, 5.0, -5.0, 3.0]);
    let xi = DVector::zeros(6);
    let s_hat = case.s0();
    let delta = DVector::zeros(6);
    let out = lmpc.solve(&x, &Reference { xi: &xi, s_hat: &s_hat, delta: &delta, output: None });
    assert!(out.status.is_solution(), "{:?}", out.status);
    let fb = lmpc.fallback_outcome(&x, &Reference { xi: &xi, s_hat: &s_hat, delta: &delta, output: None }, MpcStatus::Baseline, 0);
    assert_eq!(fb.plan_v.len(), lmpc.horizon);
}
