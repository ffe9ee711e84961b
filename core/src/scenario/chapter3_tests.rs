//! The `[chapter3]` table, the input fault and the leader's output map, as validation sees them.

use super::{Law, Scenario};

const NUMERICAL: &str = include_str!("../../../configs/ch3-numerical.toml");
const KINEMATIC: &str = include_str!("../../../configs/ch3-kinematic.toml");

fn with(text: &str, sets: &[(&str, &str)]) -> Result<Scenario, super::ScenarioError> {
    let o: Vec<(String, String)> = sets.iter().map(|(a, b)| (a.to_string(), b.to_string())).collect();
    let s = Scenario::from_toml_str(text, &o)?;
    s.validate()?;
    Ok(s)
}

fn refused(text: &str, sets: &[(&str, &str)], field: &str) {
    match with(text, sets) {
        Err(super::ScenarioError::Invalid { field: f, .. }) => assert!(f.starts_with(field), "{f} for {sets:?}"),
        other => panic!("{sets:?}: expected {field} refused, got {other:?}"),
    }
}

#[test]
fn both_examples_select_chapter_3_s_law_and_validate() {
    for text in [NUMERICAL, KINEMATIC] {
        let s = with(text, &[]).expect("valid");
        assert_eq!(s.law(), Law::Chapter3);
        assert!(s.adaptation.projection && s.adaptation.enabled);
        assert_eq!(s.faults[0].fault.name(), "input");
    }
    let s = with(KINEMATIC, &[]).expect("valid");
    assert_eq!((s.leader.xi0.len(), s.leader.reference_dim()), (6, 3));
    // The comparison switches are fields.
    assert!(!with(NUMERICAL, &[("adaptation.enabled", "false")]).expect("valid").adaptation.enabled);
    assert!(!with(NUMERICAL, &[("adaptation.projection", "false")]).expect("valid").adaptation.projection);
}

#[test]
fn chapter_3_s_tables_are_checked() {
    refused(NUMERICAL, &[("chapter3.k", "[5.0, 5.0]")], "chapter3.k");
    refused(NUMERICAL, &[("chapter3.theta_bar", "[0.5]")], "chapter3.theta_bar[0]");
    // ϑ̄⁰ = 3 leaves (3.4) = [0.4, 0.6], which does not contain 0.
    refused(NUMERICAL, &[("chapter3.offset_bar", "[3.0]")], "chapter3.offset_bar[0]");
    refused(NUMERICAL, &[("faults.0.fault.theta", "[0.9, 0.9]")], "faults[0].fault.theta");
    refused(NUMERICAL, &[("faults.0.fault.theta", "[0.0]")], "faults[0].fault.theta[0]");
    refused(KINEMATIC, &[("leader.output", "[[1.0, 0.0]]")], "leader.output[0]");
    refused(KINEMATIC, &[("leader.output", "[[1.0, 0.0, 1.0, 0.0, 0.0, 0.0]]")], "agents[0].model");
    refused(NUMERICAL, &[("graph.pinning", "[0.0]")], "graph");
}
