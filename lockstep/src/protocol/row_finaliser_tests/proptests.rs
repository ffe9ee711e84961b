//! Properties of the row finaliser over random arrival orders, rosters and verdicts.

use proptest::prelude::*;

use super::*;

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
/// (given a running count) says whether a fact arrives. The shutdown header always does. An
/// agent's command of a tick is seen before its health report of that tick (the coordinator
/// drains the commands after the reports), so the two share a queue.
fn queues(rosters: &[Vec<u32>], mut keep: impl FnMut(usize, Fact) -> bool) -> Vec<Vec<Fact>> {
    let mut q: Vec<Vec<Fact>> = vec![Vec::new(); 1 + 2 * M];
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
            for (s, fact) in [(1, Fact::Command(i, k)), (0, Fact::Estimate(i, k)), (1, Fact::Health(i, k))] {
                if listed && arrives(fact) {
                    q[1 + 2 * i + s].push(fact);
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
    /// tick and every input of their roster are in or a verdict covers the agent, the
    /// coordinator gives up only agents the world gave up that did not serve the row's tick, and
    /// a row's command is the latest of its tick or before.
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
                        prop_assert!(!has(&|a| matches!(a, Fact::Health(j, t) if *j == i && *t >= k)));
                        gave_up[i] = Some(r);
                    }
                    Seen::Row(k, absent, commands) => {
                        prop_assert_eq!(k, next);
                        prop_assert!(has(&|a| matches!(a, Fact::Tick(t) if *t == k + 1)));
                        let roster = &rosters[k as usize];
                        for i in 0..M {
                            let r = roster[i];
                            let first = prev_roster.get(i) != Some(&r);
                            let inputs = (first || has(&|a| matches!(a, Fact::Estimate(j, t) if *j == i && *t == k)))
                                && has(&|a| matches!(a, Fact::Health(j, t) if *j == i && *t >= k));
                            let covered = verdict(i) == Some(r) || gave_up[i] == Some(r);
                            prop_assert!(r == 0 || inputs || covered, "row {} closed without agent {}", k, i + 1);
                            let gone = r == 0 || gave_up[i] == Some(r);
                            prop_assert_eq!(absent[i], gone);
                            let any_command = has(&|a| matches!(a, Fact::Command(j, t) if *j == i && *t <= k));
                            prop_assert!(!commands[i] || any_command, "row {} holds a command agent {} never sent", k, i + 1);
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
