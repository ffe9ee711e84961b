use super::*;

/// ch6 (comm_dt = 0.01 s) with extra `[[faults]]`.
fn ch6_with(faults: &str) -> Scenario {
    let text = format!("{}\n{faults}", include_str!("../../../configs/ch6.toml"));
    Scenario::from_toml_str(&text, &[]).expect("scenario")
}

fn fault(agent: usize, t: f64, kind: &str) -> String {
    format!("[[faults]]\ntarget = {{ agent = {agent} }}\nwindow = [{t}, {t}]\nfault = {{ kind = \"{kind}\" }}\n")
}

#[test]
fn a_crash_takes_the_agent_out_of_the_roster_from_its_tick() {
    let mut f = Fates::new(&ch6_with(&fault(3, 0.05, "crash")));
    for k in 0..5 {
        assert!(f.begin_tick(k).is_empty());
        assert!(f.serves(3));
        assert_eq!(f.roster()[2], 1);
    }
    f.begin_tick(5);
    assert!(!f.serves(3));
    assert_eq!(f.roster(), vec![1, 1, 0, 1, 1]);
    assert_eq!(f.events.len(), 1);
}

#[test]
fn a_hang_stays_in_the_roster_until_the_world_gives_it_up() {
    let s = ch6_with(&fault(2, 0.03, "hang"));
    let mut f = Fates::new(&s);
    for k in 0..=25 {
        f.begin_tick(k);
        assert_eq!(f.serves(2), k < 3, "tick {k}");
        assert_eq!(f.roster()[1], 1, "tick {k}: listed until given up");
    }
    f.given_up(2, 20);
    f.given_up(2, 21);
    assert_eq!(f.roster()[1], 0);
    assert_eq!(f.events[0].detected_tick, Some(20), "the first give-up is the detection");
    assert_eq!(f.lives()[1], Life::Gone);
}

#[test]
fn a_restart_serves_from_the_next_tick_as_a_new_incarnation() {
    let mut f = Fates::new(&ch6_with(&(fault(3, 0.05, "crash") + &fault(3, 0.08, "restart"))));
    for k in 0..=8 {
        assert!(f.begin_tick(k).is_empty(), "tick {k}");
    }
    assert_eq!(f.roster()[2], 0, "still absent at the restart's own tick");
    assert_eq!(f.begin_tick(9), vec![3]);
    assert!(f.serves(3));
    assert_eq!(f.roster()[2], 2);
    assert_eq!(f.events[1].first_tick, Some(9));
}

#[test]
fn a_second_restart_of_a_serving_agent_is_skipped() {
    let faults = fault(1, 0.02, "crash") + &fault(1, 0.03, "restart") + &fault(1, 0.05, "restart");
    let mut f = Fates::new(&ch6_with(&faults));
    let fresh: Vec<Vec<usize>> = (0..=6).map(|k| f.begin_tick(k)).collect();
    assert_eq!(fresh[4], vec![1]);
    assert!(f.serves(1));
    assert_eq!(f.roster()[0], 2, "the second restart made no third incarnation");
    assert_eq!(f.events.len(), 2);
}

#[test]
fn a_restart_before_its_hang_is_detected_is_refused_by_validation() {
    let text = format!("{}\n{}{}", include_str!("../../../configs/ch6.toml"), fault(2, 0.03, "hang"), fault(2, 0.07, "restart"));
    let err = Scenario::from_toml_str(&text, &[]).expect_err("refused").to_string();
    assert!(err.contains("faults[1].window") && err.contains("t = 0.2 s"), "{err}");
    let later = format!("{}\n{}{}", include_str!("../../../configs/ch6.toml"), fault(2, 0.03, "hang"), fault(2, 0.21, "restart"));
    assert!(Scenario::from_toml_str(&later, &[]).is_ok());
}
