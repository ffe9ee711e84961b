//! The 6-DOF quadrotor and `[[faults]] kind = "actuator"` in a scenario: defaults, the world's
//! validation, the refusal of Chapter 6's law, and each bad actuator fault naming its field.

use super::*;
use crate::model::{PlantModel, SixDof};
use crate::rotor::RotorFault;

const HOVER: &str = include_str!("../../tests/fixtures/six_dof_hover.toml");
const CH6: &str = include_str!("../../../configs/ch6.toml");

fn set(pairs: &[(&str, &str)]) -> Vec<(String, String)> {
    pairs.iter().map(|(p, v)| (p.to_string(), v.to_string())).collect()
}

fn world(text: &str, overrides: &[(&str, &str)]) -> Result<Scenario, ScenarioError> {
    Scenario::parse_toml(text, &set(overrides))?.resolve_world()
}

/// The field and value of the world's validation error.
fn bad(text: &str, overrides: &[(&str, &str)]) -> (String, String) {
    match world(text, overrides) {
        Err(ScenarioError::Invalid { field, value, .. }) => (field, value),
        other => panic!("expected a validation error, got {other:?}"),
    }
}

#[test]
fn a_6dof_agent_defaults_to_its_table_5_1_uav_and_the_fault_to_the_seed_s() {
    let s = world(HOVER, &[]).expect("a valid world");
    for (i, a) in s.agents.iter().enumerate() {
        assert_eq!(PlantModel::new(a.model), PlantModel::SixDof(SixDof::table_5_1(i + 1).expect("Table 5.1")));
    }
    let ModelSpec::Quadrotor6Dof { arm, kappa, thrust_bound, .. } = s.agents[0].model else { panic!("6-DOF") };
    assert_eq!((arm, kappa, thrust_bound), (0.30486, 0.02, 28.8));
    assert_eq!(s.faults[0].fault.name(), "actuator");
    assert!(!s.faults[0].fault.is_link_fault());
    assert_eq!(s.faults[0].fault.rotor_fault(), Some(RotorFault::seed_15s()));
    // Given parameters win over Table 5.1's.
    let s = world(HOVER, &[("agents.1.model.mass", "3.0"), ("agents.1.model.inertia", "[0.1, 0.2, 0.3]")]).expect("valid");
    assert_eq!(
        PlantModel::new(s.agents[1].model),
        PlantModel::SixDof(SixDof { mass: 3.0, inertia: [0.1, 0.2, 0.3], gravity: 9.81, euler: Default::default() })
    );
}

#[test]
fn the_resolved_scenario_lists_the_model_parameters_and_the_actuator_fault() {
    let s = world(HOVER, &[]).expect("valid");
    let (json, toml) = (s.to_json(), s.to_toml());
    for needle in [
        "\"kind\":\"quadrotor_6dof\"",
        "\"mass\":2.62",
        "\"inertia\":[0.043,0.043,0.063]",
        "\"kind\":\"actuator\"",
        "\"loss\":[0.1,0.1,0.1,0.1]",
    ] {
        assert!(json.contains(needle), "{needle} not in {json}");
    }
    assert!(toml.contains("kind = \"actuator\"") && toml.contains("bias = [1.0, 0.0, 0.0, 1.0]"), "{toml}");
    let back = Scenario::parse_toml(&toml, &[]).expect("typed").resolve_world().expect("valid");
    assert_eq!(back, s);
}

#[test]
fn chapter_6_s_law_refuses_a_6dof_agent_naming_the_field() {
    match Scenario::from_toml_str(HOVER, &[]) {
        Err(ScenarioError::Invalid { field, value, reason }) => {
            assert_eq!((field.as_str(), value.as_str()), ("agents[0].model.kind", "\"quadrotor_6dof\""));
            assert!(reason.contains("strict-feedback form (6.1)"), "{reason}");
        }
        other => panic!("expected the law's refusal, got {other:?}"),
    }
}

#[test]
fn every_bad_actuator_fault_names_its_field_and_value() {
    let f = "faults.0";
    let cases: [(&str, &str, &str, &str); 6] = [
        ("fault.loss", "[0.1, 1.0, 0.1, 0.1]", "faults[0].fault.loss[1]", "1.0"),
        ("fault.loss", "[0.1, 0.1, -0.2, 0.1]", "faults[0].fault.loss[2]", "-0.2"),
        ("window", "[15.0, 15.0]", "faults[0].window", "Some([15.0, 15.0])"),
        ("target", "{ edge = [1, 2] }", "faults[0].target", "Edge([1, 2])"),
        ("target.agent", "3", "faults[0].target.agent", "3"),
        ("window", "[-1.0, 2.0]", "faults[0].window", "[-1.0, 2.0]"),
    ];
    for (path, value, field, shown) in cases {
        assert_eq!(bad(HOVER, &[(&format!("{f}.{path}"), value)]), (field.to_string(), shown.to_string()), "{path} = {value}");
    }
    // A second fault of the same agent overlapping the first.
    let twice = format!("{HOVER}\n[[faults]]\ntarget = {{ agent = 1 }}\nwindow = [18.0, 19.0]\nfault = {{ kind = \"actuator\" }}\n");
    assert_eq!(bad(&twice, &[]), ("faults[1].window".into(), "Some([18.0, 19.0])".into()));
    let after = format!("{HOVER}\n[[faults]]\ntarget = {{ agent = 2 }}\nwindow = [18.0, 19.0]\nfault = {{ kind = \"actuator\" }}\n");
    assert!(world(&after, &[]).is_ok(), "another agent's fault does not overlap");
    // Unknown fields are refused by the types.
    assert!(matches!(world(HOVER, &[("faults.0.fault.rho", "0.1")]), Err(ScenarioError::Parse(_))));
}

#[test]
fn an_actuator_fault_on_a_vehicle_without_rotors_is_refused() {
    let with = format!("{CH6}\n[[faults]]\ntarget = {{ agent = 2 }}\nfault = {{ kind = \"actuator\", bias = [1.0, 0.0, 0.0, 0.0] }}\n");
    match Scenario::from_toml_str(&with, &[]) {
        Err(ScenarioError::Invalid { field, value, reason }) => {
            assert_eq!((field.as_str(), value.as_str()), ("faults[0].target.agent", "2"));
            assert!(reason.contains("`uav` has no rotors"), "{reason}");
        }
        other => panic!("expected a validation error, got {other:?}"),
    }
}

#[test]
fn bad_6dof_parameters_name_their_field() {
    assert_eq!(bad(HOVER, &[("agents.0.model.kappa", "0.0")]), ("agents[0].model.kappa".into(), "0.0".into()));
    assert_eq!(bad(HOVER, &[("agents.1.model.inertia", "[0.1, -0.2, 0.3]")]), ("agents[1].model.inertia[1]".into(), "-0.2".into()));
    assert_eq!(bad(HOVER, &[("agents.0.model.thrust_bound", "-1.0")]), ("agents[0].model.thrust_bound".into(), "-1.0".into()));
    // κ is never given by the seed: it is required.
    assert!(matches!(world(&HOVER.replace(", kappa = 0.02", ""), &[]), Err(ScenarioError::Parse(_))));
}
