//! The protocol state machines on their own: unit cases for each rule, and properties over
//! random roster histories.

use proptest::prelude::*;

use super::*;

// ---- agent schedule -------------------------------------------------------------------------

#[test]
fn an_agent_waits_for_every_present_in_neighbour() {
    let s = AgentSchedule::new(vec![1, 3], 4, 0);
    assert_eq!(s.expected(0, &[1, 1]), vec![Expect::Wait, Expect::Wait]);
    assert_eq!(s.expected(0, &[1, 0]), vec![Expect::Wait, Expect::Ignore], "an absent neighbour is not read");
}

#[test]
fn a_rejoined_neighbour_is_read_again_one_tick_after_it_rejoins() {
    let mut s = AgentSchedule::new(vec![2], 3, 0);
    s.served(vec![0]);
    assert_eq!(s.expected(10, &[2]), vec![Expect::Ignore], "it has published nothing for this tick");
    s.served(vec![2]);
    assert_eq!(s.expected(11, &[2]), vec![Expect::Wait]);
}

#[test]
fn a_given_up_incarnation_is_never_waited_for_but_its_successor_is() {
    let mut s = AgentSchedule::new(vec![2], 3, 0);
    s.served(vec![1]);
    s.merge_verdict(&[0, 1, 0]);
    assert_eq!(s.expected(5, &[1]), vec![Expect::Ignore]);
    s.merge_verdict(&[0, 0, 0]);
    assert_eq!(s.expected(5, &[1]), vec![Expect::Ignore], "a verdict never takes a give-up back");
    s.served(vec![2]);
    assert_eq!(s.expected(7, &[2]), vec![Expect::Wait]);
}

#[test]
fn a_restarted_agent_waits_for_nobody_on_its_first_tick() {
    let s = AgentSchedule::new(vec![1, 2], 3, 12);
    assert_eq!(s.expected(12, &[1, 1]), vec![Expect::IfPresent, Expect::IfPresent]);
    assert_eq!(s.expected(13, &[1, 1]), vec![Expect::Wait, Expect::Wait]);
}

#[test]
fn inputs_are_ready_only_when_every_awaited_estimate_is_in() {
    let e = [Expect::Wait, Expect::IfPresent, Expect::Ignore];
    assert_eq!(AgentSchedule::inputs(&e, &[None, Some(2), Some(3)]), None);
    assert_eq!(AgentSchedule::inputs(&e, &[Some(1), None, Some(3)]), Some(vec![Some(1), None, None]));
}

#[test]
fn only_a_present_smaller_id_in_neighbour_takes_over_the_world_wake_up() {
    let mut s = AgentSchedule::new(vec![2, 5], 5, 0);
    assert!(!s.upstream_wakes(3), "before the first tick served, the world wakes it");
    s.served(vec![1, 1]);
    assert!(s.upstream_wakes(3));
    assert!(!s.upstream_wakes(1), "agent 1 has no smaller in-neighbour");
    s.served(vec![0, 1]);
    assert!(!s.upstream_wakes(3), "agent 2 is absent, agent 5 is downstream");
    s.served(vec![1, 1]);
    s.merge_verdict(&[0, 1, 0, 0, 0]);
    assert!(!s.upstream_wakes(3), "a given-up agent 2 wakes nobody");
}

// ---- world schedule -------------------------------------------------------------------------

/// 1 → 2 → 3 (agent 1 pinned), as in-neighbour lists.
fn chain() -> WorldSchedule {
    WorldSchedule::new(vec![vec![], vec![1], vec![2]])
}

#[test]
fn the_world_waits_at_sync_ticks_and_at_a_roster_change_only() {
    let mut w = chain();
    assert_eq!(w.begin(&[1, 1, 1], false), vec![true; 3], "the first tick changes every entry");
    w.end(&[1, 1, 1]);
    assert_eq!(w.begin(&[1, 1, 1], false), vec![false; 3]);
    w.end(&[1, 1, 1]);
    assert_eq!(w.begin(&[1, 1, 1], true), vec![true; 3]);
    w.end(&[1, 1, 1]);
    assert_eq!(w.begin(&[1, 0, 2], false), vec![false, false, true], "absent: no wait; new incarnation: wait");
}

#[test]
fn only_the_hung_agent_is_blamed_not_those_waiting_for_it() {
    let mut w = chain();
    let roster = [1, 1, 1];
    w.begin(&roster, true);
    for i in 0..3 {
        w.note_command(i, 0);
    }
    w.end(&roster);
    // Agent 2 hangs after tick 0; agent 3 served tick 1 (with 2's estimate valid at t_1) and
    // now waits for 2's estimate valid at t_2; agent 1 is fine.
    w.note_command(0, 9);
    w.note_command(2, 1);
    w.begin(&roster, true);
    assert_eq!(w.give_up(&[1, 2], &roster, 0), vec![1]);
    assert!(!w.present(1, &roster));
    assert_eq!(w.gave_up(), &[0, 1, 0]);
    assert_eq!(w.give_up(&[2], &roster, 1), vec![2], "with its in-neighbour given up, agent 3's lateness is its own");
}

#[test]
fn after_enough_extensions_everyone_missing_is_given_up() {
    let mut w = chain();
    let roster = [1, 1, 1];
    w.begin(&roster, true);
    w.note_command(0, 5);
    // Agents 2 and 3 both wait on 1, which served; 3 waits on 2.
    assert_eq!(w.give_up(&[2], &roster, 0), Vec::<usize>::new());
    assert_eq!(w.give_up(&[2], &roster, world_schedule::MAX_EXTENSIONS), vec![2]);
}

proptest! {
    /// Over any roster history, an agent never waits for an in-neighbour that is absent, given
    /// up, or of another incarnation than at its last served tick.
    #[test]
    fn an_agent_never_waits_for_an_absent_or_new_neighbour(
        history in prop::collection::vec(prop::collection::vec(0u32..3, 3), 1..30),
        verdict in prop::collection::vec(0u32..3, 3),
    ) {
        let mut s = AgentSchedule::new(vec![1, 2, 3], 4, 0);
        s.merge_verdict(&verdict);
        let mut prev: Option<Vec<u32>> = None;
        for (k, roster) in history.iter().enumerate() {
            for (n, e) in s.expected(k as u64, roster).iter().enumerate() {
                let r = roster[n];
                let same = prev.as_ref().is_none_or(|p| p[n] == r);
                let waits = *e == Expect::Wait;
                prop_assert_eq!(waits, r != 0 && same && verdict[n] != r);
            }
            s.served(roster.clone());
            prev = Some(roster.clone());
        }
    }

    /// The world waits only for present agents, gives up only missing ones, and always gives
    /// up everyone missing once the extensions run out.
    #[test]
    fn the_world_blames_only_the_missing_and_eventually_all_of_them(
        roster in prop::collection::vec(0u32..3, 4),
        served in prop::collection::vec(prop::option::of(0u64..5), 4),
        missing_mask in prop::collection::vec(any::<bool>(), 4),
        sync: bool,
    ) {
        let mut w = WorldSchedule::new(vec![vec![], vec![1], vec![1, 2], vec![3]]);
        w.end(&roster);
        let wait = w.begin(&roster, sync);
        for (i, s) in served.iter().enumerate() {
            if let Some(t) = s { w.note_command(i, *t); }
        }
        let missing: Vec<usize> = (0..4).filter(|&i| missing_mask[i] && wait[i]).collect();
        for &i in &missing { prop_assert!(w.present(i, &roster)); }
        let first = w.give_up(&missing, &roster, 0);
        prop_assert!(first.iter().all(|i| missing.contains(i)));
        let rest: Vec<usize> = missing.iter().copied().filter(|i| !first.contains(i)).collect();
        let last = w.give_up(&rest, &roster, world_schedule::MAX_EXTENSIONS);
        prop_assert_eq!(last, rest);
        for &i in &missing { prop_assert!(!w.present(i, &roster)); }
    }
}
