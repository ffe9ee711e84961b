//! The row finaliser on its own: unit cases for each rule, and properties over random arrival
//! orders, rosters and verdicts.

use super::*;

mod proptests;

/// Every payload is the tick it belongs to, so a row shows whose inputs it carries.
struct Bare;

impl Payloads for Bare {
    type Tick = u64;
    type Estimate = u64;
    type Command = u64;
    type Health = u64;
    type Weights = ();
}

type Rows = RowFinaliser<Bare>;

/// What the caller saw, in order.
#[derive(Debug, Clone, PartialEq)]
enum Seen {
    Lost(u64),
    /// (row, agent index, incarnation)
    GaveUp(u64, usize, u32),
    /// (row, absent, which agents have a command in force)
    Row(u64, Vec<bool>, Vec<bool>),
}

/// Closes every final row, giving up whom the finaliser names (as for a planned hang).
fn close_all(f: &mut Rows) -> Vec<Seen> {
    let mut seen = Vec::new();
    while let Some(open) = f.open() {
        let mut row = match open {
            Open::Lost(k) => {
                seen.push(Seen::Lost(k));
                continue;
            }
            Open::Row(row) => row,
        };
        loop {
            match f.close(row) {
                Close::GiveUp(open, i, r) => {
                    seen.push(Seen::GaveUp(open.k(), i, r));
                    f.gave_up(i, r);
                    row = open;
                }
                Close::Done(done) => {
                    assert!(done.estimates.iter().chain(&done.health).all(|x| x.is_none_or(|t| t == done.k)));
                    assert!(
                        done.commands.iter().all(|x| x.is_none_or(|t| t <= done.k)),
                        "a command in force is of the row's tick or before"
                    );
                    seen.push(Seen::Row(done.k, done.absent, done.commands.iter().map(Option::is_some).collect()));
                    break;
                }
            }
        }
    }
    seen
}

/// Agent index `i` sends everything of tick k.
fn sends(f: &mut Rows, i: usize, k: u64) {
    f.command_in(i, k, k);
    f.estimate_in(i, k, k);
    f.health_in(i, k, k);
}

/// Two agents, ticks 0..=last, every roster `roster`, every input of ticks before `upto` in.
fn swarm(last: u64, roster: &[u32], upto: u64) -> Rows {
    let mut f = Rows::new(2, last);
    for k in 0..=last {
        f.published(k, (), roster.to_vec());
    }
    for k in 0..upto {
        f.tick_in(k, k);
        for i in 0..2 {
            sends(&mut f, i, k);
        }
    }
    f
}

fn row(k: u64, absent: [bool; 2], commands: [bool; 2]) -> Seen {
    Seen::Row(k, absent.to_vec(), commands.to_vec())
}

#[test]
fn a_row_is_final_once_its_successor_tick_and_every_input_are_in() {
    let mut f = swarm(3, &[1, 1], 1);
    assert!(close_all(&mut f).is_empty(), "tick 1 is not in yet");
    f.tick_in(1, 1);
    assert_eq!(close_all(&mut f), vec![row(0, [false; 2], [true; 2])]);
    f.command_in(0, 1, 1);
    f.health_in(0, 1, 1);
    sends(&mut f, 1, 1);
    f.tick_in(2, 2);
    assert!(close_all(&mut f).is_empty(), "agent 1's estimate valid at t_1 is missing");
    f.estimate_in(0, 1, 1);
    assert_eq!(close_all(&mut f), vec![row(1, [false; 2], [true; 2])]);
    assert_eq!((f.next_row(), f.held()), (2, &[0, 0][..]));
}

#[test]
fn the_last_row_waits_for_the_shutdown_header_and_nothing_comes_after_it() {
    let mut f = swarm(1, &[1, 1], 2);
    assert_eq!(close_all(&mut f).len(), 1);
    assert!(!f.done());
    f.tick_in(2, 2);
    assert_eq!(close_all(&mut f).len(), 1);
    assert!(f.done());
    f.tick_in(3, 3);
    assert!(close_all(&mut f).is_empty());
}

#[test]
fn a_rejoined_incarnation_needs_no_estimate_on_its_first_tick_and_has_no_row_there() {
    let mut f = Rows::new(2, 10);
    for k in 0..=10 {
        f.published(
            k,
            (),
            vec![
                1,
                if k < 2 {
                    1
                } else if k < 4 {
                    0
                } else {
                    2
                },
            ],
        );
    }
    for k in 0..6 {
        f.tick_in(k, k);
        sends(&mut f, 0, k);
        if k < 2 {
            sends(&mut f, 1, k);
        }
    }
    f.health_in(1, 3, 3); // the hello of the restart at tick 3
    f.restarted(1, 3);
    f.command_in(1, 4, 4);
    f.health_in(1, 4, 4);
    let seen = close_all(&mut f);
    assert_eq!(seen[2..], [row(2, [false, true], [true, false]), row(3, [false, true], [true, false]), row(4, [false, true], [true; 2])]);
    assert_eq!(f.held(), &[0, 2], "held while out of the roster, not on the first tick back");
    f.command_in(1, 5, 5);
    f.health_in(1, 5, 5);
    f.tick_in(6, 6);
    assert!(close_all(&mut f).is_empty(), "from its second tick on its estimate is waited for");
    f.estimate_in(1, 5, 5);
    assert_eq!(close_all(&mut f), vec![row(5, [false; 2], [true; 2])]);
}

#[test]
fn a_verdict_lets_the_row_close_and_names_the_agent_to_give_up() {
    let mut f = swarm(5, &[1, 1], 2);
    f.tick_in(2, 2);
    sends(&mut f, 0, 2);
    f.tick_in(3, 3);
    assert_eq!(close_all(&mut f).len(), 2, "agent 2 hangs after tick 1");
    f.merge_verdict(&[0, 1]);
    f.merge_verdict(&[0, 0]); // a verdict is never taken back
    let seen = close_all(&mut f);
    assert_eq!(seen, vec![Seen::GaveUp(2, 1, 1), row(2, [false, true], [true, false])]);
    sends(&mut f, 0, 3);
    f.tick_in(4, 4);
    assert_eq!(close_all(&mut f), vec![row(3, [false, true], [true, false])], "given up once, not again");
    assert_eq!(f.held(), &[0, 2]);
}

#[test]
fn an_absent_roster_entry_is_not_waited_for_and_has_its_input_held() {
    let mut f = swarm(3, &[1, 0], 0);
    for k in 0..3 {
        f.tick_in(k, k);
        sends(&mut f, 0, k);
    }
    assert_eq!(close_all(&mut f), vec![row(0, [false, true], [true, false]), row(1, [false, true], [true, false])]);
    assert_eq!(f.held(), &[0, 2]);
}

#[test]
fn a_tick_served_late_for_the_deadline_but_before_the_row_is_used_and_one_after_it_is_dropped() {
    let mut f = swarm(5, &[1, 1], 2);
    f.tick_in(2, 2);
    sends(&mut f, 0, 2);
    f.merge_verdict(&[0, 1]);
    f.command_in(1, 2, 2);
    f.health_in(1, 2, 2);
    f.tick_in(3, 3);
    let seen = close_all(&mut f);
    assert_eq!(seen[2..], [row(2, [false; 2], [true; 2])], "no give-up: it served tick 2");
    sends(&mut f, 0, 3);
    f.tick_in(4, 4);
    assert_eq!(close_all(&mut f), vec![Seen::GaveUp(3, 1, 1), row(3, [false, true], [true, false])]);
    f.command_in(1, 3, 3);
    f.health_in(1, 3, 3);
    sends(&mut f, 0, 4);
    f.tick_in(5, 5);
    assert_eq!(close_all(&mut f), vec![row(4, [false, true], [true, false])], "tick 3's command belongs to no later row");
    assert_eq!(f.last_health(1), Some(3));
}

#[test]
fn between_the_commands_an_agent_sends_its_rows_hold_the_last_one() {
    let mut f = swarm(5, &[1, 1], 1);
    for k in 1..4 {
        f.tick_in(k, k);
        for i in 0..2 {
            if i == 0 || k == 3 {
                f.command_in(i, k, k);
            }
            f.estimate_in(i, k, k);
            f.health_in(i, k, k);
        }
    }
    f.tick_in(4, 4);
    let commands = |f: &mut Rows| {
        let mut out = Vec::new();
        while let Some(Open::Row(open)) = f.open() {
            let Close::Done(row) = f.close(open) else { panic!("nobody is given up") };
            out.push(row.commands);
        }
        out
    };
    let held = commands(&mut f);
    assert_eq!(held, vec![vec![Some(0), Some(0)], vec![Some(1), Some(0)], vec![Some(2), Some(0)], vec![Some(3), Some(3)]]);
}

#[test]
fn a_missing_health_report_holds_the_row_until_a_later_one_shows_it_was_rejected() {
    let mut f = swarm(5, &[1, 1], 1);
    f.tick_in(1, 1);
    sends(&mut f, 0, 1);
    f.command_in(1, 1, 1);
    f.estimate_in(1, 1, 1);
    f.tick_in(2, 2);
    assert_eq!(close_all(&mut f).len(), 1, "row 1 waits for agent 2's health of tick 1");
    assert!(!f.has_health_from(1, 1));
    f.health_in(1, 2, 2);
    assert!(f.has_health_from(1, 1));
    assert_eq!(close_all(&mut f), vec![row(1, [false; 2], [true; 2])]);
}

#[test]
fn a_world_tick_that_never_came_makes_a_lost_row() {
    // Only tick 0 can be lost so: a later row waits for its successor tick, which it then holds.
    let mut f = swarm(5, &[1, 1], 0);
    for i in 0..2 {
        sends(&mut f, i, 0);
        sends(&mut f, i, 1);
    }
    f.tick_in(1, 1);
    f.tick_in(2, 2);
    assert_eq!(close_all(&mut f), vec![Seen::Lost(0), row(1, [false; 2], [true; 2])]);
    assert_eq!((f.next_row(), f.held()), (2, &[0, 0][..]));
}

#[test]
fn an_open_row_is_not_opened_twice() {
    let mut f = swarm(3, &[1, 1], 2);
    let open = f.open();
    assert!(matches!(open, Some(Open::Row(_))));
    assert!(f.final_row().is_none() && f.open().is_none());
}

#[test]
fn an_agent_has_served_a_tick_once_its_health_report_is_in() {
    let mut f = swarm(3, &[1, 1], 1);
    assert!(f.served_through(0, 0) && !f.served_through(0, 1));
    f.command_in(0, 1, 1);
    f.estimate_in(0, 1, 1);
    assert!(!f.served_through(0, 1), "the command is in, the health report (published after it) is not");
    f.health_in(0, 1, 1);
    assert!(f.served_through(0, 1));
    sends(&mut f, 1, 1);
    f.tick_in(1, 1);
    f.tick_in(2, 2);
    close_all(&mut f);
    assert_eq!(f.next_row(), 2);
    assert!(f.served_through(0, 1) && f.served_through(1, 1), "a closed row was served by everyone in it");
}
