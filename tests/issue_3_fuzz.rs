//! Issue 3: no receive path and no scenario parser panics on arbitrary input (run briefly).

use proptest::prelude::*;
use swarm_core::Scenario;
use swarm_msgs::{codec, Estimate, Measurement, TickHeader};

const CH6: &str = include_str!("../configs/ch6.toml");

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes_never_panic_the_codec_or_the_integrity_check(bytes in proptest::collection::vec(any::<u8>(), 0..2000)) {
        if let Ok(e) = codec::decode::<Estimate>(&bytes) {
            let _ = e.check(e.agent as usize, e.nx as usize, None);
            let _ = e.xi().len() + e.s().len() + e.delta().len();
        }
        if let Ok((h, p)) = codec::decode::<(TickHeader, Vec<Measurement>)>(&bytes) {
            let _ = h.check(&p, None);
        }
    }

    #[test]
    fn a_framed_estimate_with_any_bit_flipped_is_rejected(bit in 0usize..(8 * 1414), seed in any::<u64>()) {
        let mut e = Estimate { agent: 3, nx: 6, tick: seed % 1000, seq: seed % 1000, ..Estimate::default() };
        e.xi[0] = (seed % 97) as f64;
        let e = e.sealed();
        let mut bytes = codec::encode(&e).expect("encode");
        let bit = bit % (bytes.len() * 8);
        bytes[bit / 8] ^= 1 << (bit % 8);
        let accepted = codec::decode::<Estimate>(&bytes).is_ok_and(|d| d.check(3, 6, None).is_ok());
        prop_assert!(!accepted, "flipped bit {} accepted", bit);
    }

    #[test]
    fn arbitrary_scenario_text_never_panics(text in "[a-z_\\[\\]=\\.0-9 \"{},\\n-]{0,400}") {
        let _ = Scenario::from_toml_str(&text, &[]);
    }

    #[test]
    fn mangled_ch6_never_panics(cut in 0usize..CH6.len(), junk in "[a-z0-9=\\[\\]\\.\"{}, -]{0,40}") {
        // Cut on a character boundary (ch6.toml has non-ASCII comments).
        let cut = (0..=cut).rev().find(|&c| CH6.is_char_boundary(c)).unwrap_or(0);
        let mut text = CH6[..cut].to_string();
        text.push_str(&junk);
        text.push_str(&CH6[cut..]);
        let _ = Scenario::from_toml_str(&text, &[]);
    }
}
