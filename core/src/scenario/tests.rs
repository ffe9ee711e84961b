use super::*;

const CH6: &str = include_str!("../../../configs/ch6.toml");
const NUMERICAL: &str = include_str!("../../../configs/ch6-numerical.toml");

fn set(path: &str, value: &str) -> Vec<(String, String)> {
    vec![(path.to_string(), value.to_string())]
}

fn field_of(text: &str, overrides: &[(String, String)]) -> String {
    match Scenario::from_toml_str(text, overrides) {
        Err(ScenarioError::Invalid { field, .. }) => field,
        other => panic!("expected a validation error, got {other:?}"),
    }
}

#[test]
fn shipped_scenarios_are_valid() {
    let s = Scenario::from_toml_str(CH6, &[]).expect("ch6");
    assert_eq!((s.n_agents(), s.ticks(), s.ticks_per_mpc(), s.world_steps_per_tick()), (5, 3000, 20, 10));
    let n = Scenario::from_toml_str(NUMERICAL, &[]).expect("numerical");
    assert_eq!(n.n_agents(), 3);
}

#[test]
fn json_form_is_the_same_scenario_as_the_toml_form() {
    let swarm = include_str!("../../../configs/swarm.toml");
    let faults = include_str!("../../../configs/faults/corrupt10.toml");
    for (text, overrides) in [(CH6, vec![]), (NUMERICAL, vec![]), (swarm, set("generate.agents", "37")), (faults, vec![])] {
        let s = Scenario::from_toml_str(text, &overrides).expect("valid");
        let from_json = Scenario::from_json_str(&s.to_json()).expect("JSON round trip");
        let from_toml = Scenario::from_toml_str(&s.to_toml(), &[]).expect("TOML round trip");
        assert_eq!(from_json, from_toml);
        assert_eq!(from_json, s);
    }
}

#[test]
fn resolved_scenario_round_trips() {
    let s = Scenario::from_toml_str(CH6, &set("seed", "9")).expect("ch6");
    let again = Scenario::from_toml_str(&s.to_toml(), &[]).expect("round trip");
    assert_eq!(s, again);
    assert_eq!(again.seed, 9);
}

#[test]
fn unknown_keys_fail_with_their_name() {
    let err = Scenario::from_toml_str(&CH6.replace("c_xi = 1.2", "c_xii = 1.2"), &[]).expect_err("must be rejected");
    assert!(err.to_string().contains("c_xii"), "{err}");
}

#[test]
fn errors_name_the_field() {
    assert_eq!(field_of(CH6, &set("observer.c_xi", "-1.0")), "observer.c_xi");
    assert_eq!(field_of(CH6, &set("controller.horizon", "0.1")), "controller.horizon");
    assert_eq!(field_of(CH6, &set("graph.adjacency.1.0", "-2.0")), "graph.adjacency[1][0]");
    assert_eq!(field_of(CH6, &set("agents.2.x0", "[1.0, 2.0]")), "agents[2].x0");
    assert_eq!(field_of(CH6, &set("observer.c_s0", "0.5")), "observer.c_s0");
    assert_eq!(field_of(CH6, &set("links.faults.0.amplitude", "1.5")), "links.faults[0].amplitude");
    assert_eq!(field_of(CH6, &set("timing.mpc_dt", "0.015")), "timing.mpc_dt");
    assert_eq!(field_of(CH6, &set("controller.q", "[1.0, 1.0]")), "controller.q");
}

#[test]
fn graph_without_path_from_leader_is_rejected() {
    // Cut 1 → 3: agent 3 keeps no in-edge; 5 still hears 4 ← 2 ← 1.
    let err = Scenario::from_toml_str(CH6, &set("graph.adjacency.2.0", "0.0")).expect_err("must be rejected");
    match err {
        ScenarioError::Invalid { field, value, .. } => assert_eq!((field.as_str(), value.as_str()), ("graph", "[3]")),
        other => panic!("{other:?}"),
    }
}

#[test]
fn bad_override_paths_are_reported() {
    let err = Scenario::from_toml_str(CH6, &set("agents.9.x0", "[0.0]")).expect_err("must be rejected");
    assert!(matches!(err, ScenarioError::Override(..)), "{err}");
}
