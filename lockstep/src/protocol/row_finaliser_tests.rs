//! The row finaliser on its own: unit cases for each rule, and properties over random arrival
//! orders, rosters and verdicts.

use proptest::prelude::*;

use super::*;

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
    /// (row, absent, which agents' commands it carries)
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
                    assert!(done.commands.iter().chain(&done.estimates).chain(&done.health).all(|x| x.is_none_or(|t| t == done.k)));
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
fn a_command_late_for_the_deadline_but_in_before_the_row_is_used_and_one_after_it_is_dropped() {
    let mut f = swarm(5, &[1, 1], 2);
    f.tick_in(2, 2);
    sends(&mut f, 0, 2);
    f.merge_verdict(&[0, 1]);
    f.command_in(1, 2, 2);
    f.tick_in(3, 3);
    let seen = close_all(&mut f);
    assert_eq!(seen[2..], [row(2, [false; 2], [true; 2])], "no give-up: its command is in");
    sends(&mut f, 0, 3);
    f.tick_in(4, 4);
    assert_eq!(close_all(&mut f), vec![Seen::GaveUp(3, 1, 1), row(3, [false, true], [true, false])]);
    f.command_in(1, 3, 3);
    sends(&mut f, 0, 4);
    f.tick_in(5, 5);
    assert_eq!(close_all(&mut f), vec![row(4, [false, true], [true, false])], "tick 3's command belongs to no later row");
    assert_eq!(f.last_command(1), Some(3));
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

// ---- properties ---------------------------------------------------------------------------

const M: usize = 3;
const LAST: u64 = 5;

/// One fact as the transport delivers it.
#[derive(Debug, Clone, Copy)]
enum Fact {
    Tick(u64),
    Command(usize, u64),
    Estimate(usize, u64),
    Health(usize, u64),
    /// The world gave agent index `.0` up at incarnation `.1`.
    Verdict(usize, u32),
}

fn feed(f: &mut Rows, fact: Fact) {
    match fact {
        Fact::Tick(k) => f.tick_in(k, k),
        Fact::Command(i, k) => f.command_in(i, k, k),
        Fact::Estimate(i, k) => f.estimate_in(i, k, k),
        Fact::Health(i, k) => f.health_in(i, k, k),
        Fact::Verdict(i, r) => {
            let mut v = vec![0; M];
            v[i] = r;
            f.merge_verdict(&v);
        }
    }
}

/// Merges the per-source queues (each in its own order, as one subscriber delivers) by `picks`.
fn interleave(mut queues: Vec<Vec<Fact>>, picks: &[usize]) -> Vec<Fact> {
    queues.iter_mut().for_each(|q| q.reverse());
    let (mut out, n) = (Vec::new(), queues.len());
    for &p in picks {
        if let Some(fact) = queues[p % n].pop() {
            out.push(fact);
        }
    }
    out.extend(queues.into_iter().flat_map(|q| q.into_iter().rev()));
    out
}

/// The per-source queues of a run with `rosters`: a listed agent sends everything, and `keep`
/// (given a running count) says whether a fact arrives. The shutdown header always does.
fn queues(rosters: &[Vec<u32>], mut keep: impl FnMut(usize, Fact) -> bool) -> Vec<Vec<Fact>> {
    let mut q: Vec<Vec<Fact>> = vec![Vec::new(); 1 + 3 * M];
    let mut n = 0;
    let mut arrives = |fact| {
        n += 1;
        keep(n, fact)
    };
    for k in 0..=LAST + 1 {
        if arrives(Fact::Tick(k)) || k == LAST + 1 {
            q[0].push(Fact::Tick(k));
        }
        for i in 0..M {
            let listed = rosters.get(k as usize).is_some_and(|r| r[i] != 0);
            for (s, fact) in [Fact::Command(i, k), Fact::Estimate(i, k), Fact::Health(i, k)].into_iter().enumerate() {
                if listed && arrives(fact) {
                    q[1 + 3 * i + s].push(fact);
                }
            }
        }
    }
    q
}

fn published(rosters: &[Vec<u32>]) -> Rows {
    let mut f = Rows::new(M, LAST);
    for (k, r) in rosters.iter().enumerate() {
        f.published(k as u64, (), r.clone());
    }
    f
}

fn rosters() -> impl Strategy<Value = Vec<Vec<u32>>> {
    prop::collection::vec(prop::collection::vec(0u32..3, M), LAST as usize + 1)
}

proptest! {
    /// Whatever arrives in whatever order, rows close in order, never before their successor
    /// tick and every input of their roster are in or a verdict covers the agent, and the
    /// coordinator gives up only agents the world gave up whose command is missing.
    #[test]
    fn rows_close_in_order_and_only_when_their_inputs_are_in_or_covered(
        rosters in rosters(),
        kept in prop::collection::vec(prop::bool::weighted(0.9), 100),
        picks in prop::collection::vec(0usize..1 + 3 * M, 0..200),
        verdicts in prop::collection::vec((0..M, 1u32..3, 0usize..200), 0..4),
    ) {
        let mut facts = interleave(queues(&rosters, |n, _| kept[n % kept.len()]), &picks);
        for &(i, r, at) in &verdicts {
            facts.insert(at.min(facts.len()), Fact::Verdict(i, r));
        }
        let mut f = published(&rosters);
        let mut arrived: Vec<Fact> = Vec::new();
        let (mut next, mut prev_roster, mut gave_up, mut held) = (0u64, Vec::<u32>::new(), vec![None; M], vec![0u64; M]);
        for fact in facts {
            feed(&mut f, fact);
            arrived.push(fact);
            let has = |want: &dyn Fn(&Fact) -> bool| arrived.iter().any(want);
            let verdict = |i: usize| arrived.iter().rev().find_map(|a| match a { Fact::Verdict(j, r) if *j == i => Some(*r), _ => None });
            for seen in close_all(&mut f) {
                match seen {
                    Seen::Lost(k) => {
                        prop_assert_eq!(k, next);
                        prop_assert!(!has(&|a| matches!(a, Fact::Tick(t) if *t == k)));
                        next += 1;
                    }
                    Seen::GaveUp(k, i, r) => {
                        prop_assert_eq!(k, next);
                        prop_assert_eq!(rosters[k as usize][i], r);
                        prop_assert_eq!(verdict(i), Some(r), "the world gave it up");
                        prop_assert!(!has(&|a| matches!(a, Fact::Command(j, t) if *j == i && *t == k)));
                        gave_up[i] = Some(r);
                    }
                    Seen::Row(k, absent, commands) => {
                        prop_assert_eq!(k, next);
                        prop_assert!(has(&|a| matches!(a, Fact::Tick(t) if *t == k + 1)));
                        let roster = &rosters[k as usize];
                        for i in 0..M {
                            let r = roster[i];
                            let first = prev_roster.get(i) != Some(&r);
                            let inputs = commands[i]
                                && (first || has(&|a| matches!(a, Fact::Estimate(j, t) if *j == i && *t == k)))
                                && has(&|a| matches!(a, Fact::Health(j, t) if *j == i && *t >= k));
                            let covered = verdict(i) == Some(r) || gave_up[i] == Some(r);
                            prop_assert!(r == 0 || inputs || covered, "row {} closed without agent {}", k, i + 1);
                            let gone = r == 0 || gave_up[i] == Some(r);
                            prop_assert_eq!(absent[i], gone);
                            held[i] += u64::from(gone);
                        }
                        prev_roster = roster.clone();
                        next += 1;
                    }
                }
            }
            prop_assert_eq!(f.next_row(), next);
            prop_assert_eq!(f.held(), &held[..]);
        }
    }

    /// With every input in (an estimate may be missing only on an incarnation's first tick),
    /// every row closes, nobody is given up, and the rows do not depend on the arrival order.
    #[test]
    fn complete_inputs_close_every_row_the_same_in_any_order(
        rosters in rosters(),
        missing_first in prop::collection::vec(any::<bool>(), 100),
        picks in prop::collection::vec(0usize..1 + 3 * M, 0..200),
    ) {
        // An incarnation's first tick: tick 0, or its roster entry changed.
        let first = |i: usize, k: usize| k == 0 || rosters[k][i] != rosters[k - 1][i];
        let keep = |n: usize, fact| match fact {
            Fact::Estimate(i, k) => !(first(i, k as usize) && missing_first[n % missing_first.len()]),
            _ => true,
        };
        let q = queues(&rosters, keep);
        let in_order = interleave(q.clone(), &[]);
        let mut reference = published(&rosters);
        let mut expected = Vec::new();
        for fact in in_order {
            feed(&mut reference, fact);
            expected.extend(close_all(&mut reference));
        }
        prop_assert!(reference.done());
        prop_assert_eq!(expected.len(), LAST as usize + 1);
        prop_assert!(expected.iter().all(|s| matches!(s, Seen::Row(..))));
        let mut f = published(&rosters);
        let mut got = Vec::new();
        for fact in interleave(q, &picks) {
            feed(&mut f, fact);
            got.extend(close_all(&mut f));
        }
        prop_assert_eq!(got, expected);
        prop_assert_eq!(f.held(), reference.held());
    }
}
