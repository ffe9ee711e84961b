use super::*;

#[test]
fn checked_bounds_the_length_before_the_check_runs() {
    let v = [1u32, 2, 3];
    assert_eq!(checked(&v, 3, |_| Ok(())), Ok(&v[..]));
    let mut ran = false;
    assert_eq!(
        checked(&v, 2, |_| {
            ran = true;
            Ok(())
        }),
        Err(Reject::Dimension)
    );
    assert!(!ran, "an over-long payload is never handed to the check");
    assert_eq!(checked(&v, 3, |_| Err(Reject::Checksum)), Err(Reject::Checksum));
}

fn est() -> Estimate {
    let mut e = Estimate { agent: 2, nx: 2, tick: 5, seq: 5, t: 0.05, ..Estimate::default() };
    e.xi[0] = 1.0;
    e.sealed()
}

/// `n` spread-out words, the sum of them, and a check that flipping any one of five bits of any
/// word, or the sign bits of each pair in `pairs`, changes the sum.
fn assert_flips_change(n: u64, pairs: &[(usize, usize)], sum: impl Fn(&[u64]) -> u64) -> (Vec<u64>, u64) {
    let words: Vec<u64> = (0..n).map(|i| i.wrapping_mul(0x9e37_79b9_7f4a_7c15)).collect();
    let base = sum(&words);
    for i in 0..words.len() {
        for bit in [0, 1, 31, 52, 63] {
            let mut w = words.clone();
            w[i] ^= 1 << bit;
            assert_ne!(sum(&w), base, "word {i} bit {bit}");
        }
    }
    for &(i, j) in pairs {
        let mut w = words.clone();
        w[i] ^= 1 << 63;
        w[j] ^= 1 << 63;
        assert_ne!(sum(&w), base, "sign bits of words {i} and {j}");
    }
    (words, base)
}

#[test]
fn any_single_word_change_and_paired_sign_flips_change_the_sum() {
    // Without the rotation, flipping bit 63 of two words cancels out (multiplication only
    // carries upwards): two sign flips must be caught.
    assert_flips_change(64, &[(0, 1), (3, 40), (10, 63)], |w| w.iter().fold(Fnv64::default(), |h, v| h.u64(*v)).finish());
    assert_ne!(Fnv64::default().bytes(b"a").finish(), Fnv64::default().bytes(b"a\0").finish());
}

#[test]
fn the_four_lane_sum_catches_the_same_changes_and_the_length() {
    let sum = |w: &[u64]| Fnv64::default().words(w, |x| x).finish();
    let (words, base) = assert_flips_change(67, &[(0, 1), (0, 4), (3, 40), (10, 63), (64, 66)], sum);
    let mut swapped = words.clone();
    swapped.swap(0, 1);
    assert_ne!(sum(&swapped), base, "words swapped across lanes");
    assert_ne!(sum(&words[..66]), base, "a dropped word");
    assert_ne!(Fnv64::default().u32s(&[0, 0]).finish(), Fnv64::default().u32s(&[0, 0, 0]).finish(), "a zero appended");
}

#[test]
fn every_reason_is_recognised() {
    let e = est();
    assert_eq!(e.check(2, 2, None), Ok(()));
    assert_eq!(e.check(2, 2, Some(5)), Err(Reject::Duplicate));
    assert_eq!(e.check(2, 2, Some(6)), Err(Reject::Stale));
    assert_eq!(e.check(3, 2, None), Err(Reject::Sender));
    assert_eq!(e.check(2, 3, None), Err(Reject::Dimension));
    let mut bad = e;
    bad.xi[1] = 2.0;
    assert_eq!(bad.check(2, 2, None), Err(Reject::Checksum));
    let nan = Estimate { xi: [f64::NAN; MAX_X], ..e }.sealed();
    assert_eq!(nan.check(2, 2, None), Err(Reject::NonFinite));
    let old = Estimate { version: 1, ..e };
    let old = Estimate { checksum: old.digest(), ..old };
    assert_eq!(old.check(2, 2, None), Err(Reject::Version));
}

#[test]
fn an_agent_checks_the_header_and_its_own_entry() {
    let mut payload = vec![Measurement::default(); 3];
    payload[1].x[0] = 2.0;
    let mut h = TickHeader { tick: 4, seq: 4, n_agents: 3, nx: 2, ..TickHeader::default() };
    h.seal(&mut payload);
    assert_eq!(h.check(&payload, None), Ok(()));
    assert_eq!(h.check_entry(&payload, 1, None), Ok(()));
    let mut other = payload.clone();
    other[2].x[3] = 1e-9;
    assert_eq!(h.check_entry(&other, 1, None), Ok(()), "entry 2 is not agent 2's business");
    assert_eq!(h.check_entry(&other, 2, None), Err(Reject::Checksum));
    assert_eq!(h.check(&other, None), Err(Reject::Checksum));
    // An entry moved to another index or another tick fails its own check.
    let mut moved = payload.clone();
    moved.swap(1, 2);
    assert_eq!(h.check_entry(&moved, 1, None), Err(Reject::Checksum));
    let later = TickHeader { seq: 5, tick: 5, ..h };
    let later = TickHeader { checksum: later.digest(&payload), ..later };
    assert_eq!(later.check_entry(&payload, 1, None), Err(Reject::Checksum), "an entry is bound to its tick's seq");
    assert_eq!(h.check_entry(&payload, 3, None), Err(Reject::Dimension));
}

#[test]
fn unused_entries_are_covered_too() {
    let mut e = est();
    e.s[100] = 1e-300;
    assert_eq!(e.check(2, 2, None), Err(Reject::Checksum));
}

#[test]
fn the_onboard_telemetry_is_covered_by_the_entry_checksum() {
    let mut payload = vec![Measurement::default(); 2];
    payload[0].onboard[crate::ONBOARD_THRUST] = 25.7;
    let mut h = TickHeader { tick: 1, seq: 1, n_agents: 2, nx: 12, ..TickHeader::default() };
    h.seal(&mut payload);
    assert_eq!(h.check_entry(&payload, 0, None), Ok(()));
    let mut tampered = payload.clone();
    tampered[0].onboard[crate::ONBOARD_RATE_ADD.start] = -1e-12;
    assert_eq!(h.check_entry(&tampered, 0, None), Err(Reject::Checksum));
}
