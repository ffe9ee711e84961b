//! The seed's own numbers, reproduced.

use super::*;

#[test]
fn chapter_4_c2_reproduces_the_seeds_c_zeta_of_at_least_7() {
    let g = chapter4::Gains { c_zeta: 7.0, c_eta: 7.0, eps: 0.2, delta: 0.02, n: 5.0 };
    let (left, right) = chapter4::c2_sides(&g, &chapter4::SEED);
    // Spec §3.5: LHS 3.155, RHS 3.286 at c_ζ = c_η = 7; fails at 6.5 (RHS 2.963).
    assert!((left - 3.155).abs() < 5e-3 && (right - 3.286).abs() < 5e-3, "{left} {right}");
    let (_, r65) = chapter4::c2_sides(&chapter4::Gains { c_zeta: 6.5, c_eta: 6.5, ..g }, &chapter4::SEED);
    assert!((r65 - 2.963).abs() < 5e-3, "{r65}");
    let c_min = chapter4::min_equal_gain(&g, &chapter4::SEED).expect("a bound");
    assert!((6.7..6.9).contains(&c_min), "c_ζ,min = {c_min}");
    let all = chapter4::conditions(&g, &chapter4::SEED);
    assert!(all.iter().all(|c| c.holds), "{all:?}");
    // (C1): ε_max = 4 c_ζ c_η / α² ≈ 1.88 at 7, 7.
    assert!((4.0 * 49.0 / (10.2f64 * 10.2) - 1.88).abs() < 0.01);
}

#[test]
fn chapter_5_rule_5_49_gives_c_eta_20_and_c_omega_35_at_c_5() {
    let (eta, omega) = chapter5::minimum_inner_gains(5.0);
    assert!((eta - 20.0).abs() < 1e-12);
    assert!((omega - 35.0).abs() < 0.01, "{omega}");
}

#[test]
fn chapter_3_tightening_gives_1_25_for_example_1_and_1_25_0_25_for_example_2() {
    // Example 1: Ω_u = [−2.5, 3.75], Ω_uc = [−1, 2] (3.33)–(3.34).
    let (bar, bar0, res) = chapter3::implied_bounds(&[(1.0, 2.5), (2.0, 3.75)]).expect("bounds");
    assert!((bar - 1.25).abs() < 1e-12 && (bar0 - 1.25).abs() < 1e-12 && res < 1e-12, "{bar} {bar0}");
    // Example 2: Ω_u = ±(6.5, 4, 4), Ω_uc = ±(5, 3, 3) (3.37)–(3.38); its ϑ⁰ = −0.3 breaks |ϑ⁰| ≤ 0.25.
    let pairs = [(5.0, 6.5), (5.0, 6.5), (3.0, 4.0), (3.0, 4.0), (3.0, 4.0), (3.0, 4.0)];
    let c = chapter3::conditions(&pairs, &[(0.9, -0.3); 3]);
    assert!((c[0].value - 1.25).abs() < 1e-12 && (c[1].value - 0.25).abs() < 1e-12, "{c:?}");
    assert!(c[2].holds && !c[3].holds, "{c:?}");
}

#[test]
fn ch5_and_ch6_conditions_hold_with_their_margins() {
    let ch5 = Scenario::from_toml_str(include_str!("../../../configs/ch5.toml"), &[]).expect("ch5");
    let c = evaluate(&ch5);
    let eta1 = c.iter().find(|c| c.name == "rule_5_49_c_eta[1]").expect("rule (5.49)");
    assert!((eta1.bound - 20.0).abs() < 1e-12 && eta1.margin.abs() < 1e-12);
    let omega4 = c.iter().find(|c| c.name == "rule_5_49_c_omega[4]").expect("rule (5.49)");
    assert!((omega4.bound - 34.99).abs() < 0.01 && omega4.holds);
    let ch6 = Scenario::from_toml_str(include_str!("../../../configs/ch6.toml"), &[]).expect("ch6");
    let c = evaluate(&ch6);
    assert_eq!(c.len(), 2, "{c:?}");
    assert!(c.iter().all(|c| c.holds && c.value > 0.0), "{c:?}");
    // A swarm cut off from the leader fails Lemma 2.5 (validation refuses it before any run).
    let mut cut = ch6.clone();
    cut.graph.pinning = vec![0.0; 5];
    assert!(!evaluate(&cut)[0].holds);
}

#[test]
fn ch3_numerical_gives_the_seeds_omega_uc_and_bar_theta_1_25_and_ch3_kinematic_flags_its_offset() {
    let s = Scenario::from_toml_str(include_str!("../../../configs/ch3-numerical.toml"), &[]).expect("ch3-numerical");
    let c = evaluate(&s);
    let get = |name: &str| c.iter().find(|c| c.name == name).unwrap_or_else(|| panic!("{name} in {c:?}"));
    // (3.34): Ω_uc = [−1, 2].
    assert!((get("tightening_3_4_uc_min[1]").value + 1.0).abs() < 1e-12 && (get("tightening_3_4_uc_max[1]").value - 2.0).abs() < 1e-12);
    assert!((get("tightening_3_4_bar").value - 1.25).abs() < 1e-12 && (get("tightening_3_4_bar0").value - 1.25).abs() < 1e-12);
    assert!(get("assumption_3_2_theta[1]").holds && get("assumption_3_2_theta0[1]").holds);
    let k = Scenario::from_toml_str(include_str!("../../../configs/ch3-kinematic.toml"), &[]).expect("ch3-kinematic");
    let c = evaluate(&k);
    let bar0 = c.iter().find(|c| c.name == "tightening_3_4_bar0").expect("bar0");
    assert!((bar0.value - 0.25).abs() < 1e-12, "{bar0:?}");
    // Its ϑ⁰ = −0.3 breaks |ϑ⁰| ≤ 0.25 (spec §4.4).
    assert!(c.iter().filter(|c| c.name.starts_with("assumption_3_2_theta0")).all(|c| !c.holds), "{c:?}");
}

#[test]
fn ch4_gives_c_zeta_min_6_8_and_both_conditions_hold() {
    let s = Scenario::from_toml_str(include_str!("../../../configs/ch4.toml"), &[]).expect("ch4");
    let c = evaluate(&s);
    let min = c.iter().find(|c| c.name == "c2_c_zeta_min").expect("c_zeta,min");
    assert!((6.7..6.9).contains(&min.bound) && min.holds, "{min:?}");
    assert!(c.iter().all(|c| c.holds), "{c:?}");
}
