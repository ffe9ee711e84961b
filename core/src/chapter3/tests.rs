//! Chapter 3's laws on their own (the closed loops run in `loop_tests` below).

use nalgebra::{DMatrix, DVector};

use super::*;
use crate::model::{FollowerModel, StrictFeedback, ThirdOrderA};
use crate::scenario::Chapter3Spec;

fn spec(n: usize, offset_bar: f64) -> Chapter3Spec {
    Chapter3Spec {
        k: vec![5.0; n],
        k0: vec![0.5; n],
        theta_bar: vec![1.25; n],
        offset_bar: vec![offset_bar; n],
        theta_hat0: None,
        offset_hat0: None,
        gamma: 0.01,
        gamma0: 0.01,
        leakage: false,
        auxiliary: Default::default(),
    }
}

#[test]
fn the_tightened_set_3_4_reproduces_both_examples_from_theta_bar_1_25() {
    // Example 1: Ω_u = [−2.5, 3.75], ϑ̄ = ϑ̄⁰ = 1.25 → Ω_uc = [−1, 2] (3.34).
    let s = TightenedSet::new(&[-2.5], &[3.75], &[1.25], &[1.25]);
    assert!((s.lo[0] + 1.0).abs() < 1e-12 && (s.hi[0] - 2.0).abs() < 1e-12, "{s:?}");
    // Example 2: Ω_u = ±(6.5, 4, 4), ϑ̄ = 1.25, ϑ̄⁰ = 0.25 → Ω_uc = ±(5, 3, 3) (3.38).
    let s = TightenedSet::new(&[-6.5, -4.0, -4.0], &[6.5, 4.0, 4.0], &[1.25; 3], &[0.25; 3]);
    for (c, b) in [5.0, 3.0, 3.0].iter().enumerate() {
        assert!((s.hi[c] - b).abs() < 1e-12 && (s.lo[c] + b).abs() < 1e-12, "{s:?}");
    }
    // And the worst fault of Assumption 3.2 maps the set back onto Ω_u exactly.
    let (lo, hi) = s.worst_inputs(&[1.25; 3], &[0.25; 3]);
    assert!((hi[0] - 6.5).abs() < 1e-12 && (lo[1] + 4.0).abs() < 1e-12);
}

#[test]
fn the_projection_keeps_the_estimates_in_assumption_3_2_s_set() {
    let laws = AdaptiveLaws::from_spec(&spec(1, 1.25), 1, true);
    let mut est = laws.initial.clone();
    let g = DMatrix::identity(1, 1);
    // A large error pushing ϑ̂ down and ϑ̂⁰ up for a long time.
    for _ in 0..10_000 {
        laws.step(&mut est, &DVector::from_element(1, 3.0), &g, &DVector::from_element(1, 2.0), 0.01);
        assert!(est.theta[0] >= 0.8 - 1e-12 && est.theta[0] <= 1.25 + 1e-12, "{est:?}");
        assert!(est.offset[0].abs() <= 1.25 + 1e-12, "{est:?}");
    }
    assert_eq!((est.theta[0], est.offset[0]), (0.8, 1.25));
    // Without the projection the same history leaves the set.
    let free = AdaptiveLaws { projection: false, ..laws.clone() };
    let mut est = free.initial.clone();
    for _ in 0..10 {
        free.step(&mut est, &DVector::from_element(1, 3.0), &g, &DVector::from_element(1, 2.0), 0.01);
    }
    assert!(est.offset[0] > 0.1 && est.theta[0] < 0.8, "{est:?}");
}

#[test]
fn the_adaptive_laws_cancel_the_cross_terms_of_v() {
    // V = ½‖s‖² + ‖ϑ̃⁰‖²/(2k⁰) + Σ ϑ̃ᵢ²/(2kᵢϑᵢ), ϑ̃ = ϑ̂ − ϑ (spec §4.2 [chk]). With the true
    // input u = Θ⁻¹u_c + ϑ⁰ and the model's Θ̂⁻¹u_c + ϑ̂⁰, the terms of V̇ that hold the unknown
    // parameters, sᵀG(Θ⁻¹ − Θ̂⁻¹)u_c + sᵀG(ϑ⁰ − ϑ̂⁰) + Σ ϑ̃ᵢ(dϑ̂ᵢ/dt)/(kᵢϑᵢ) + ϑ̃⁰ᵀ(dϑ̂⁰/dt)/k⁰,
    // vanish for any s, x and u_c.
    let laws = AdaptiveLaws::from_spec(&spec(3, 0.25), 3, false);
    let est = Estimates { theta: DVector::from_vec(vec![1.1, 0.9, 1.05]), offset: DVector::from_vec(vec![0.1, -0.2, 0.05]) };
    let (theta, offset) = (DVector::from_vec(vec![0.9, 1.2, 0.85]), DVector::from_vec(vec![-0.3, 0.2, 0.1]));
    let g = crate::model::kinematic::rotation(0.7);
    let (s, uc) = (DVector::from_vec(vec![0.4, -1.3, 0.8]), DVector::from_vec(vec![2.0, -1.0, 0.5]));
    let (dt, d0) = laws.rates(&est, &s, &g, &uc);
    let inv = |v: &DVector<f64>| DMatrix::from_diagonal(&v.map(|t| 1.0 / t));
    let mut cross = s.dot(&(&g * (inv(&theta) - inv(&est.theta)) * &uc)) + s.dot(&(&g * (&offset - &est.offset)));
    cross += (&est.offset - &offset).dot(&d0) / 0.5;
    for i in 0..3 {
        cross += (est.theta[i] - theta[i]) * dt[i] / (5.0 * theta[i]);
    }
    assert!(cross.abs() < 1e-12, "cross terms {cross}");
}

#[test]
fn the_estimated_model_folds_the_estimates_into_f_and_g() {
    let est = Estimates { theta: DVector::from_element(1, 0.9), offset: DVector::from_element(1, -1.0) };
    let m = EstimatedModel::new(FollowerModel::ThirdOrderA(ThirdOrderA), est);
    let x = [0.5, 0.1, -0.2];
    let top = m.rhs_virtual(&x, &[1.5])[2];
    let plant = ThirdOrderA.f(&x)[0] + 1.5 / 0.9 - 1.0;
    assert!((top - plant).abs() < 1e-12);
    assert!((m.f(&x)[0] + m.g(&x)[(0, 0)] * 1.5 - plant).abs() < 1e-12);
}

#[path = "loop_tests.rs"]
mod loop_tests;
