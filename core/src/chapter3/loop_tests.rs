//! Chapter 3's closed loops in process, without the lockstep: the plant (3.3) by RK4 at
//! `world_dt` with the scenario's input fault applied, the reference exact, the agent every tick.
//! The same figures come out of the real processes (`tests/issue_13_chapter3.rs`).

use nalgebra::DVector;

use crate::agent::PinSample;
use crate::chapter3::Chapter3Agent;
use crate::integrate::rk4_step;
use crate::leader::LinearLeader;
use crate::model::{Dynamics, FollowerModel, StrictFeedback};
use crate::scenario::InputFault;
use crate::Scenario;

const NUMERICAL: &str = include_str!("../../../configs/ch3-numerical.toml");
const KINEMATIC: &str = include_str!("../../../configs/ch3-kinematic.toml");

/// One run's trace, per tick.
pub(super) struct Trace {
    pub t: Vec<f64>,
    /// ‖e‖ = ‖y − yᵈ‖.
    pub err: Vec<f64>,
    /// Distance of u_c from Ω_uc.
    pub uc_violation: Vec<f64>,
    /// Distance of the applied u from Ω_u.
    pub u_violation: Vec<f64>,
    pub theta: Vec<f64>,
    pub offset: Vec<f64>,
    pub finite: bool,
}

impl Trace {
    /// Mean ‖e‖ over t ∈ [a, b].
    pub fn mean_err(&self, a: f64, b: f64) -> f64 {
        let v: Vec<f64> = self.t.iter().zip(&self.err).filter(|(t, _)| **t >= a - 1e-9 && **t <= b + 1e-9).map(|(_, e)| *e).collect();
        v.iter().sum::<f64>() / v.len().max(1) as f64
    }

    pub fn max(v: &[f64]) -> f64 {
        v.iter().fold(0.0, |m, x| m.max(*x))
    }
}

fn dist(v: &[f64], lo: &[f64], hi: &[f64]) -> f64 {
    v.iter().zip(lo.iter().zip(hi)).map(|(x, (l, h))| (l - x).max(x - h).max(0.0)).fold(0.0, f64::max)
}

pub(super) fn run(text: &str, overrides: &[(&str, &str)]) -> Trace {
    let o: Vec<(String, String)> = overrides.iter().map(|(a, b)| (a.to_string(), b.to_string())).collect();
    let s = Scenario::from_toml_str(text, &o).expect("scenario");
    s.validate().expect("valid");
    let mut agent = Chapter3Agent::new(&s, 1).expect("agent");
    let model = FollowerModel::new(s.agents[0].model).expect("(6.1)");
    let leader = LinearLeader::new(&s.leader, s.timing.comm_dt);
    let c0 = s.leader.output.as_ref().map(|r| crate::leader::matrix_from_rows(r));
    let faults: Vec<([f64; 2], InputFault)> =
        s.faults.iter().filter_map(|f| Some((f.window.unwrap_or([0.0, f64::INFINITY]), f.fault.input_fault()?))).collect();
    let n = model.n();
    let (u_min, u_max) = (s.agents[0].u_min.clone(), s.agents[0].u_max.clone());
    let mut x = DVector::from_column_slice(&s.agents[0].x0);
    let ticks = (s.duration / s.timing.comm_dt).round() as u64;
    let steps = (s.timing.comm_dt / s.timing.world_dt).round() as usize;
    let mut tr = Trace { t: vec![], err: vec![], uc_violation: vec![], u_violation: vec![], theta: vec![], offset: vec![], finite: true };
    for k in 0..=ticks {
        let t = k as f64 * s.timing.comm_dt;
        let xi0 = leader.state_at(t);
        let y = c0.as_ref().map_or_else(|| xi0.clone(), |c| c * &xi0);
        let e: f64 = (0..n).map(|c| (x[c] - y[c]).powi(2)).sum::<f64>().sqrt();
        let out = agent.control(k, x.as_slice(), Some(PinSample { weight: 1.0, xi0: xi0.as_slice() }));
        let uc = out.u.as_slice().to_vec();
        let fault = faults.iter().find(|([a, b], _)| t >= *a - 1e-9 && t < *b - 1e-9).map(|(_, f)| f);
        let mut u = uc.clone();
        if let Some(f) = fault {
            f.apply(&uc, &mut u);
        }
        tr.t.push(t);
        tr.err.push(e);
        tr.uc_violation.push(dist(&uc, &agent.set.lo, &agent.set.hi));
        tr.u_violation.push(dist(&u, &u_min, &u_max));
        tr.theta.push(agent.est.theta[0]);
        tr.offset.push(agent.est.offset[0]);
        tr.finite &= e.is_finite() && uc.iter().chain(&u).all(|v| v.is_finite()) && x.iter().all(|v| v.is_finite());
        if k == ticks || !tr.finite {
            break;
        }
        let h = s.timing.world_dt;
        for _ in 0..steps {
            x = rk4_step(&x, h, |z| model.rhs_virtual(z.as_slice(), &u));
        }
    }
    tr
}

fn figures(name: &str, tr: &Trace, fault: f64) -> String {
    format!(
        "{name}: finite {} |e|(0) {:.3} mean|e| pre-fault [{:.0},{:.0}] {:.4} last10 {:.4} final {:.4}; max uc_viol {:.3e} max u_viol {:.3e}; theta {:.3} offset {:.3}",
        tr.finite,
        tr.err[0],
        fault - 5.0,
        fault,
        tr.mean_err(fault - 5.0, fault),
        tr.mean_err(20.0, 30.0),
        tr.err.last().expect("a row"),
        Trace::max(&tr.uc_violation),
        Trace::max(&tr.u_violation),
        tr.theta.last().expect("a row"),
        tr.offset.last().expect("a row")
    )
}

#[test]
#[ignore = "prints the figures of every configuration (cargo test --release -- --ignored --nocapture)"]
fn chapter3_figures() {
    for (name, text, fault) in [("numerical", NUMERICAL, 10.0), ("kinematic", KINEMATIC, 15.0)] {
        for (label, o) in [
            ("lmpc", vec![]),
            ("aux", vec![("controller.kind", "fallback")]),
            ("aux-sat", vec![("controller.kind", "fallback"), ("chapter3.auxiliary", "saturated")]),
            ("nonadaptive", vec![("adaptation.enabled", "false")]),
            ("noproj", vec![("adaptation.projection", "false")]),
            ("noproj-50Hz", vec![("adaptation.projection", "false"), ("timing.mpc_dt", "0.02"), ("controller.horizon", "0.08")]),
            ("aux-noproj", vec![("controller.kind", "fallback"), ("adaptation.projection", "false")]),
            ("nofault", vec![("faults", "[]")]),
        ] {
            let tr = run(text, &o);
            println!("{}", figures(&format!("{name}/{label}"), &tr, fault));
        }
    }
}

#[test]
fn example_1_tracks_within_its_sets_and_beats_the_non_adaptive_mpc_by_2x() {
    let a = run(NUMERICAL, &[]);
    let b = run(NUMERICAL, &[("adaptation.enabled", "false")]);
    assert!(a.finite && b.finite);
    assert!(Trace::max(&a.uc_violation) < 1e-9 && Trace::max(&a.u_violation) < 1e-9);
    assert!(a.err.last().expect("a row") < &0.05, "{}", figures("lmpc", &a, 10.0));
    let ratio = b.mean_err(20.0, 30.0) / a.mean_err(20.0, 30.0);
    assert!(ratio >= 2.0, "non-adaptive / adaptive = {ratio}");
}

#[test]
fn the_lyapunov_row_3_17f_holds_against_the_feasible_law_on_both_examples() {
    // At several states and estimates, the LMPC's first command makes V̇ = sᵀṡ no larger than the
    // seed's −c‖s‖² or, where the saturated feasible law (3.18) cannot reach it, than (3.18)'s.
    use crate::chapter3::{EstimatedModel, Estimates};
    use crate::fallback::Reference;
    for (text, states) in [
        (NUMERICAL, vec![vec![0.5, 0.0, 0.0], vec![1.4, -0.3, 0.2], vec![-0.2, 0.5, -1.0]]),
        (KINEMATIC, vec![vec![12.0, 0.0, 0.0], vec![9.0, 1.0, -1.2], vec![10.5, -0.5, 0.3]]),
    ] {
        let s = Scenario::from_toml_str(text, &[]).expect("scenario");
        let mut agent = Chapter3Agent::new(&s, 1).expect("agent");
        let n = agent.est.theta.len();
        let leader = LinearLeader::new(&s.leader, s.timing.comm_dt);
        let c0 = s.leader.output.as_ref().map(|r| crate::leader::matrix_from_rows(r));
        let s0 = crate::leader::matrix_from_rows(&s.leader.s0);
        let delta = DVector::zeros(agent.model.nx());
        for (j, x) in states.iter().enumerate() {
            let est =
                Estimates { theta: DVector::from_element(n, 0.9 + 0.1 * j as f64), offset: DVector::from_element(n, -0.1 * j as f64) };
            let em = EstimatedModel::new(agent.model, est);
            agent.lmpc.model = em.clone();
            agent.lmpc.law.model = em;
            let xi0 = leader.state_at(j as f64);
            let r = Reference { xi: &xi0, s_hat: &s0, delta: &delta, output: c0.as_ref() };
            let x = DVector::from_vec(x.clone());
            let out = agent.lmpc.solve(&x, &r);
            assert!(out.status.is_solution(), "{:?}", out.status);
            let (vdot, seed, law) = agent.lmpc.lyapunov_terms(&x, &r, &out.v0);
            assert!(vdot <= seed.max(law) + 1e-6 * (1.0 + seed.abs()), "V̇ {vdot} > max(−c‖s‖² {seed}, (3.18) {law})");
            assert!(out.v0.iter().zip(agent.set.lo.iter().zip(&agent.set.hi)).all(|(v, (l, h))| *v >= l - 1e-7 && *v <= h + 1e-7));
        }
    }
}

#[test]
fn example_2_s_non_adaptive_mpc_is_worse_after_the_fault_and_the_auxiliary_law_leaves_omega_uc() {
    let a = run(KINEMATIC, &[]);
    let b = run(KINEMATIC, &[("adaptation.enabled", "false")]);
    let aux = run(KINEMATIC, &[("controller.kind", "fallback")]);
    assert!(a.finite && b.finite && aux.finite);
    assert!(Trace::max(&a.uc_violation) < 1e-9 && Trace::max(&a.u_violation) < 1e-9);
    assert!(b.mean_err(20.0, 30.0) > 1.5 * a.mean_err(20.0, 30.0));
    assert!(Trace::max(&aux.uc_violation) > 0.1 && Trace::max(&aux.u_violation) < 1e-9);
}

#[test]
fn without_the_projection_the_plain_auxiliary_law_diverges_at_5_hz_and_not_at_50_hz() {
    // Spec §0 item 9, Example 1 after its fault.
    let slow = run(NUMERICAL, &[("controller.kind", "fallback"), ("adaptation.projection", "false")]);
    assert!(!slow.finite || Trace::max(&slow.err) > 1e3, "max |e| {}", Trace::max(&slow.err));
    let fast = run(
        NUMERICAL,
        &[("controller.kind", "fallback"), ("adaptation.projection", "false"), ("timing.mpc_dt", "0.02"), ("controller.horizon", "0.08")],
    );
    assert!(fast.finite && fast.mean_err(20.0, 30.0) < 0.01, "{}", fast.mean_err(20.0, 30.0));
}
