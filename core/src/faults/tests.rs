use super::*;

const CH6: &str = include_str!("../../../configs/ch6.toml");

fn with_faults(extra: &str) -> Scenario {
    Scenario::from_toml_str(&format!("{CH6}\n{extra}"), &[]).expect("scenario")
}

#[test]
fn bernoulli_drop_rate_is_close_and_reproducible() {
    let s = with_faults("[[faults]]\ntarget = { all_edges = true }\nfault = { kind = \"drop\", p = 0.3 }\n");
    let mut a = LinkFaultPlan::new(&s);
    let mut b = LinkFaultPlan::new(&s);
    let n = a.edges().len();
    let mut dropped = 0;
    for t in 0..2000 {
        for e in 0..n {
            let ev = a.event(e, t);
            assert_eq!(ev, b.event(e, t));
            dropped += ev.dropped as usize;
        }
    }
    let rate = dropped as f64 / (2000 * n) as f64;
    assert!((rate - 0.3).abs() < 0.02, "rate {rate}");
}

#[test]
fn windows_and_targets_are_respected() {
    let s = with_faults("[[faults]]\ntarget = { edge = [0, 1] }\nwindow = [8.0, 13.0]\nfault = { kind = \"partition\" }\n");
    let mut plan = LinkFaultPlan::new(&s);
    let pin = plan.edges().iter().position(|e| e.from == 0).expect("pinning edge");
    let other = (pin + 1) % plan.edges().len();
    assert!(!plan.event(pin, 799).dropped);
    assert!(plan.event(pin, 800).dropped && plan.event(pin, 1300).dropped);
    assert!(!plan.event(pin, 1301).dropped);
    assert!(!plan.event(other, 1000).dropped);
}

#[test]
fn bursty_loss_comes_in_runs() {
    let s = with_faults(
        "[[faults]]\ntarget = { edge = [1, 2] }\nfault = { kind = \"burst_drop\", p_good_to_bad = 0.02, p_bad_to_good = 0.2 }\n",
    );
    let mut plan = LinkFaultPlan::new(&s);
    let e = plan.edges().iter().position(|e| (e.from, e.to) == (1, 2)).expect("edge");
    let seq: Vec<bool> = (0..5000).map(|t| plan.event(e, t).dropped).collect();
    let losses = seq.iter().filter(|d| **d).count();
    let runs = seq.windows(2).filter(|w| w[1] && !w[0]).count();
    assert!(losses > 0 && losses / runs.max(1) >= 3, "{losses} losses in {runs} runs");
}

#[test]
fn bit_flips_change_exactly_that_many_bits() {
    let mut bytes = vec![0u8; 64];
    flip_bits(&mut bytes, 3, 42);
    assert_eq!(bytes.iter().map(|b| b.count_ones()).sum::<u32>(), 3);
}

#[test]
fn process_events_are_sorted_ticks() {
    let s = with_faults("[[faults]]\ntarget = { agent = 3 }\nwindow = [15.0, 15.0]\nfault = { kind = \"restart\" }\n[[faults]]\ntarget = { agent = 3 }\nwindow = [10.0, 10.0]\nfault = { kind = \"crash\" }\n");
    let ev = process_events(&s);
    assert_eq!(
        ev,
        vec![
            ProcessEvent { tick: 1000, agent: 3, fault: ProcessFault::Crash },
            ProcessEvent { tick: 1500, agent: 3, fault: ProcessFault::Restart },
        ]
    );
}
