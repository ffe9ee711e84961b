//! `configs/ch4.toml` and its variants: they validate as Chapter 4's law, and a bad `[chapter4]`,
//! `[[disturbances]]` or waypoint field is named.

use std::path::Path;

use crate::scenario::{Law, ScenarioError};
use crate::Scenario;

const CH4: &str = include_str!("../../../configs/ch4.toml");

fn field_of(overrides: &[(&str, &str)]) -> String {
    let set: Vec<(String, String)> = overrides.iter().map(|(p, v)| (p.to_string(), v.to_string())).collect();
    match Scenario::from_toml_str(CH4, &set) {
        Err(ScenarioError::Invalid { field, .. }) => field,
        other => panic!("expected an invalid field, got {other:?}"),
    }
}

#[test]
fn ch4_and_its_variants_validate_as_chapter_4_s_law_and_every_tick_is_a_sync_tick() {
    let s = Scenario::from_toml_str(CH4, &[]).expect("ch4 is valid");
    assert_eq!((s.law(), s.n_agents(), s.ticks_per_mpc()), (Law::Chapter4, 1, 5));
    assert!((0..12).all(|k| s.is_sync_tick(k)));
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs/ch4");
    for name in ["gust", "mass-loss", "far-start", "corners"] {
        let v = Scenario::from_file(&root.join(format!("{name}.toml")), &[]).expect("a valid variant");
        assert!(v.law() == Law::Chapter4 && v.faults.is_empty(), "{name}");
    }
}

#[test]
fn a_bad_chapter_4_field_is_named() {
    assert_eq!(field_of(&[("chapter4.epsilon", "1.5")]), "chapter4.epsilon");
    assert_eq!(field_of(&[("chapter4.c_eta", "0.0")]), "chapter4.c_eta");
    assert_eq!(field_of(&[("chapter4.bias_bound", "2.0")]), "chapter4.bias_bound");
    assert_eq!(field_of(&[("chapter4.inner_mult_box", "[2.0, 1.0]")]), "chapter4.inner_mult_box[1]");
    assert_eq!(field_of(&[("timing.mpc_dt", "0.05")]), "timing.mpc_dt");
    assert_eq!(field_of(&[("graph.pinning", "[0.0]")]), "graph"); // the world refuses a leader that reaches no agent first
    assert_eq!(field_of(&[("controller.c", "1.0")]), "controller.c");
    let both = Scenario::from_toml_str(
        &format!("{CH4}\n[chapter5]\nc_eta = [1.0]\nc_omega = [1.0]\nk_omega = [0.0, 0.0, 0.0]\nk_omega_add = [0.0, 0.0, 0.0]\n"),
        &[],
    );
    assert!(matches!(both, Err(ScenarioError::Invalid { ref field, .. }) if field == "chapter5"), "{both:?}");
}

#[test]
fn a_bad_disturbance_or_waypoint_is_named() {
    let gust = "\n[[disturbances]]\nkind = \"gust\"\nagent = 1\nstart = 1.0\nduration = 2.0\npeak = [0.0, 1.0, 0.0]\n";
    assert!(Scenario::from_toml_str(&format!("{CH4}{gust}"), &[]).is_ok());
    for (o, field) in [
        (("disturbances.0.agent", "2"), "disturbances[0].agent"),
        (("disturbances.0.duration", "0.0"), "disturbances[0].duration"),
        (("disturbances.0.start", "-1.0"), "disturbances[0].start"),
    ] {
        let set = vec![(o.0.to_string(), o.1.to_string())];
        match Scenario::from_toml_str(&format!("{CH4}{gust}"), &set) {
            Err(ScenarioError::Invalid { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{o:?}: {other:?}"),
        }
    }
    let loss = "\n[[disturbances]]\nkind = \"mass_loss\"\nagent = 1\nstart = 0.0\nduration = 30.0\nfraction = 1.0\n";
    assert!(
        matches!(Scenario::from_toml_str(&format!("{CH4}{loss}"), &[]), Err(ScenarioError::Invalid { field, .. }) if field == "disturbances[0].fraction")
    );
    // Waypoints need the constant-velocity exosystem: the spiral's S₀ is refused.
    assert_eq!(field_of(&[("leader.waypoints", "[[0.0, 10.0, 0.0, 20.0], [1.0, 10.0, 1.0, 20.0]]")]), "leader.s0");
}
