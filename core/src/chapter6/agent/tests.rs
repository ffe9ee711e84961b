use super::*;

const CH6: &str = include_str!("../../../../configs/ch6.toml");

#[test]
fn only_pinned_agents_know_the_leader() {
    let s = Scenario::from_toml_str(CH6, &[]).expect("ch6");
    let a1 = AgentCore::new(&s, 1).expect("agent 1");
    let a5 = AgentCore::new(&s, 5).expect("agent 5");
    assert!(a1.is_pinned() && !a5.is_pinned());
    assert_eq!(a5.in_neighbours(), &[3, 4]);
    assert!(AgentCore::new(&s, 6).is_err());
}

#[test]
fn control_holds_between_mpc_instants_and_respects_bounds() {
    let s = Scenario::from_toml_str(CH6, &[]).expect("ch6");
    let mut a = AgentCore::new(&s, 1).expect("agent 1");
    let x = s.agents[0].x0.clone();
    let first = a.control(0, &x);
    assert!(first.mpc.is_some() && first.plan.is_some());
    let held = a.control(1, &x);
    assert!(held.mpc.is_none());
    assert_eq!(first.u, held.u);
    for c in 0..4 {
        assert!(first.u[c] >= s.agents[0].u_min[c] && first.u[c] <= s.agents[0].u_max[c]);
    }
}
