//! `configs/ch5.toml`: it validates as Chapter 5's law, its leader is the seed's spiral (5.53),
//! and a bad Chapter 5 field is named.

use crate::leader::LinearLeader;
use crate::Scenario;

const CH5: &str = include_str!("../../../configs/ch5.toml");

fn set(overrides: &[(&str, &str)]) -> Vec<(String, String)> {
    overrides.iter().map(|(p, v)| (p.to_string(), v.to_string())).collect()
}

fn field_of(overrides: &[(&str, &str)]) -> String {
    match Scenario::from_toml_str(CH5, &set(overrides)) {
        Err(crate::scenario::ScenarioError::Invalid { field, .. }) => field,
        other => panic!("expected an invalid field, got {other:?}"),
    }
}

#[test]
fn ch5_validates_as_chapter_5_s_law_without_an_observer() {
    let s = Scenario::from_toml_str(CH5, &[]).expect("ch5 is valid");
    assert!(s.chapter5.is_some() && s.observer.is_none());
    assert_eq!(s.n_agents(), 4);
    // Table 5.1's masses filled in by agent number.
    assert!(matches!(s.agents[3].model, crate::scenario::ModelSpec::Quadrotor6Dof { mass: Some(m), .. } if m == 2.70));
}

#[test]
fn the_leader_is_the_spiral_5_53_and_its_second_row_the_acceleration() {
    let s = Scenario::from_toml_str(CH5, &[]).expect("ch5 is valid");
    let leader = LinearLeader::new(&s.leader, s.timing.comm_dt);
    let pi = std::f64::consts::PI;
    for t in [0.0, 3.7, 15.0, 22.2, 30.0] {
        let x = leader.state_at(t);
        let (c60, s60, c15, s15) = ((pi * t / 60.0).cos(), (pi * t / 60.0).sin(), (pi * t / 15.0).cos(), (pi * t / 15.0).sin());
        let zeta = [10.0 * c60 * c15, 10.0 * c60 * s15, 20.0 * c60];
        let v = [
            -(pi / 6.0) * s60 * c15 - (2.0 * pi / 3.0) * c60 * s15,
            -(pi / 6.0) * s60 * s15 + (2.0 * pi / 3.0) * c60 * c15,
            -(pi / 3.0) * s60,
        ];
        for k in 0..3 {
            assert!((x[k] - zeta[k]).abs() < 1e-9, "t = {t}: ζ₀[{k}] = {} vs {}", x[k], zeta[k]);
            assert!((x[3 + k] - v[k]).abs() < 1e-9, "t = {t}: v₀[{k}] = {} vs {}", x[3 + k], v[k]);
        }
    }
}

#[test]
fn a_bad_chapter_5_field_is_named() {
    assert_eq!(field_of(&[("chapter5.c_zeta", "[5.0, 5.1, 5.2]")]), "chapter5.c_zeta");
    assert_eq!(field_of(&[("chapter5.c_omega", "[35.0, 35.1, -1.0, 36.0]")]), "chapter5.c_omega[2]");
    assert_eq!(field_of(&[("chapter5.inner_period", "0.003")]), "chapter5.inner_period");
    assert_eq!(field_of(&[("chapter5.bias_bound", "[14.4, 0.0, 0.0, 0.0]")]), "chapter5.bias_bound[0]");
    assert_eq!(field_of(&[("timing.mpc_dt", "0.2")]), "timing.mpc_dt");
    assert_eq!(field_of(&[("controller.c", "2.0")]), "controller.c");
    assert_eq!(field_of(&[("agents.1.displacement", "[0.0, 2.0, 0.0]")]), "agents[1].displacement");
    // Without [chapter5] the scenario is Chapter 6's, which refuses the 6-DOF vehicles.
    let s = Scenario::parse_toml(CH5, &[]).expect("typed");
    let s = Scenario { chapter5: None, ..s }.resolve();
    assert!(matches!(s, Err(crate::scenario::ScenarioError::Invalid { field, .. }) if field == "agents[0].model.kind"));
}

const CH6_6DOF: &str = include_str!("../../../configs/ch6-6dof.toml");

fn field_of_6dof(overrides: &[(&str, &str)]) -> String {
    match Scenario::from_toml_str(CH6_6DOF, &set(overrides)) {
        Err(crate::scenario::ScenarioError::Invalid { field, .. }) => field,
        other => panic!("expected an invalid field, got {other:?}"),
    }
}

#[test]
fn ch6_6dof_runs_chapter_6_s_law_on_the_translational_part_of_each_vehicle() {
    let s = Scenario::from_toml_str(CH6_6DOF, &[]).expect("ch6-6dof is valid");
    assert_eq!(s.law(), crate::scenario::Law::Chapter6);
    assert!(s.observer.is_some() && s.chapter5.is_some());
    let m = s.chapter6_model(0).expect("a (6.1) model");
    assert_eq!(m, crate::model::FollowerModel::Uav(crate::model::Uav { mass: 2.618, gravity: 9.81 }));
    assert!((s.agents[0].model.outer_thrust_offset() - 2.618 * 9.81).abs() < 1e-12);
    // Chapter 5's own file still selects Chapter 5's law.
    assert_eq!(Scenario::from_toml_str(CH5, &[]).expect("ch5").law(), crate::scenario::Law::Chapter5);
}

#[test]
fn under_chapter_6_s_outer_layer_a_chapter_5_outer_field_or_a_bad_bound_is_named() {
    for (path, value, field) in [
        ("chapter5.lambda", "[0.2, 0.2, 0.2, 0.2, 0.2]", "chapter5.lambda"),
        ("chapter5.k_zeta", "0.05", "chapter5.k_zeta"),
        ("chapter5.assumed_inputs", "\"held\"", "chapter5.assumed_inputs"),
        ("chapter5.c_eta", "[20.0]", "chapter5.c_eta"),
        ("agents.0.u_max", "[33.0, 0.5, 0.5, 0.1]", "agents[0].u_max[0]"),
        ("agents.1.u_min", "[26.0, -0.5, -0.5, -0.1]", "agents[1].u_min[0]"),
    ] {
        assert_eq!(field_of_6dof(&[(path, value)]), field, "{path} = {value}");
    }
    // Without [chapter5] a 6-DOF vehicle has no (6.1) form, and the error says what to add.
    let without = &CH6_6DOF[..CH6_6DOF.find("[chapter5]\n").expect("a [chapter5] table")];
    match Scenario::from_toml_str(without, &[]) {
        Err(crate::scenario::ScenarioError::Invalid { field, reason, .. }) => {
            assert_eq!(field, "agents[0].model.kind");
            assert!(reason.contains("outer = \"chapter6\""), "{reason}");
        }
        other => panic!("expected agents[0].model.kind to be named, got {other:?}"),
    }
}

#[test]
fn chapter_5_s_outer_layer_still_requires_its_gains() {
    let without = CH5.replace("k_zeta = 0.05\n", "");
    match Scenario::from_toml_str(&without, &[]) {
        Err(crate::scenario::ScenarioError::Invalid { field, .. }) => assert_eq!(field, "chapter5.k_zeta"),
        other => panic!("expected chapter5.k_zeta to be named, got {other:?}"),
    }
}
