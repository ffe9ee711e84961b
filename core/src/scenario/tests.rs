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
    let faults = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/faults/corrupt10.toml"));
    let extended = Scenario::from_file(faults, &[]).expect("valid");
    for (text, overrides) in [(CH6, vec![]), (NUMERICAL, vec![]), (swarm, set("generate.agents", "37")), (&extended.to_toml(), vec![])] {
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

#[test]
fn non_finite_numbers_are_rejected_anywhere_by_path() {
    // Fields no typed check looks at: before issue 10 they reached the children as JSON null.
    assert_eq!(field_of(CH6, &set("links.rule.bias", "nan")), "links.rule.bias");
    assert_eq!(field_of(CH6, &set("links.rule.phase", "-inf")), "links.rule.phase");
    assert_eq!(field_of(CH6, &set("leader.s0.1.0", "nan")), "leader.s0[1][0]");
    let weight = "[{target = {all_edges = true}, fault = {kind = 'weight', amplitude = nan}}]";
    assert_eq!(field_of(CH6, &set("faults", weight)), "faults[0].fault.amplitude");
    let in_file = CH6.replace("c_xi = 1.2", "c_xi = inf");
    assert_eq!(field_of(&in_file, &[]), "observer.c_xi");
}

#[test]
fn costs_beyond_the_bounds_name_their_field() {
    assert_eq!(field_of(CH6, &set("timing.tick_deadline", "1e300")), "timing.tick_deadline");
    assert_eq!(field_of(CH6, &set("timing.tick_deadline", "1e-300")), "timing.tick_deadline");
    assert_eq!(field_of(CH6, &set("timing.world_dt", "1e-9")), "timing.world_dt");
    assert_eq!(field_of(CH6, &set("observer.substeps", "4000000000")), "observer.substeps");
    assert_eq!(field_of(CH6, &set("controller.quadrature", "4000000000")), "controller.quadrature");
    assert_eq!(field_of(CH6, &set("duration", "1e300")), "duration");
    assert_eq!(field_of(CH6, &set("links.rule.rand_interval", "1e-300")), "links.rule.rand_interval");
    assert_eq!(field_of(CH6, &set("links.faults.0.rand_interval", "1e-300")), "links.faults[0].rand_interval");
    let weight = "[{target = {all_edges = true}, fault = {kind = 'weight', amplitude = 0.1, rand_interval = 1e-300}}]";
    assert_eq!(field_of(CH6, &set("faults", weight)), "faults[0].fault.rand_interval");
    // u32 ticks + jitter wrapped to 0 and passed the ≤ 1000 check.
    let delay = "[{target = {all_edges = true}, fault = {kind = 'delay', ticks = 4294967295, jitter = 1}}]";
    assert_eq!(field_of(CH6, &set("faults", delay)), "faults[0].fault.ticks");
    let swarm = include_str!("../../../configs/swarm.toml");
    assert_eq!(field_of(swarm, &set("generate.agents", "20000")), "agents");
    let spin = "{kind = 'random_tree', max_in_degree = 2, extra_edges = 9223372036854775807}";
    let o = vec![("generate.agents".to_string(), "5".to_string()), ("generate.topology".to_string(), spin.to_string())];
    assert_eq!(field_of(swarm, &o), "generate.topology.extra_edges");
}

#[test]
fn shipped_scenarios_are_far_from_the_bounds() {
    let s = Scenario::from_toml_str(CH6, &[]).expect("ch6");
    // Three listed edges, 32 knots each over 30 s at 1 s, 16 bytes a knot.
    assert_eq!(s.link_signal_bytes(), 16.0 * 32.0 * 3.0);
    let slow = Scenario::from_toml_str(CH6, &set("timing.world_dt", "1e-5")).expect("1000 world steps per tick are fine");
    assert_eq!(slow.world_steps_per_tick(), 1000);
}

#[test]
fn the_sparse_graph_is_the_dense_one_and_its_errors_name_the_field() {
    // ch6's graph (6.84) as `graph.edges`: the same scenario once resolved.
    let dense = Scenario::from_toml_str(CH6, &[]).expect("ch6");
    let mut sparse = dense.clone();
    sparse.graph.adjacency.clear();
    sparse.graph.edges = vec![(1, 2, 1.0), (1, 3, 1.0), (2, 4, 1.0), (3, 4, 1.0), (3, 5, 1.0), (4, 5, 1.0)];
    let sparse = Scenario::from_toml_str(&sparse.to_toml(), &[]).expect("the sparse form validates");
    let (a, b) = (crate::graph::Graph::from_spec(&dense.graph), crate::graph::Graph::from_spec(&sparse.graph));
    assert_eq!(a, b);
    let text = sparse.to_toml();
    assert_eq!(field_of(&text, &set("graph.edges.0.1", "7")), "graph.edges[0].to");
    assert_eq!(field_of(&text, &set("graph.edges.1.0", "3")), "graph.edges[1]", "a self-loop");
    assert_eq!(field_of(&text, &set("graph.edges.1", "[1, 2, 1.0]")), "graph.edges[1]", "listed twice");
    assert_eq!(field_of(&text, &set("graph.edges.2.2", "-1.0")), "graph.edges[2].weight");
    assert_eq!(field_of(&text, &set("graph.adjacency", "[[0.0]]")), "graph.edges", "both forms");
}
