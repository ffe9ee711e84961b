//! Integrity of Chapter 3's payload [`AdaptiveEstimate`]: the same rules as `Estimate`'s.

use super::{all_finite, check_seq, check_stamp, Fnv64, Reject, PROTOCOL_VERSION};
use crate::AdaptiveEstimate;

impl AdaptiveEstimate {
    /// Checksum over every field except `checksum`.
    pub fn digest(&self) -> u64 {
        Fnv64::default()
            .u32(self.version)
            .u32(self.agent)
            .u64(self.seq)
            .u64(self.tick)
            .f64(self.t)
            .u32(self.n)
            .u32(self.flags)
            .f64s(&self.theta)
            .f64s(&self.offset)
            .finish()
    }

    /// Stamps version and checksum (call last, after every field is set).
    pub fn sealed(mut self) -> Self {
        self.version = PROTOCOL_VERSION;
        self.checksum = self.digest();
        self
    }

    /// Receiver check: from `sender`, 1..=3 channels, finite, newer than `last_seq`.
    pub fn check(&self, sender: usize, last_seq: Option<u64>) -> Result<(), Reject> {
        check_stamp(self.checksum == self.digest(), self.version, self.agent, sender)?;
        let n = self.n as usize;
        if n == 0 || n > 3 {
            return Err(Reject::Dimension);
        }
        if !(all_finite(self.theta[..n].iter().chain(&self.offset[..n])) && self.t.is_finite()) {
            return Err(Reject::NonFinite);
        }
        check_seq(self.seq, last_seq)
    }

    /// Whether `FLAG_ISOLATED` is set.
    pub fn is_isolated(&self) -> bool {
        self.flags & crate::FLAG_ISOLATED != 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn estimate() -> AdaptiveEstimate {
        AdaptiveEstimate {
            agent: 1,
            tick: 7,
            seq: 7,
            t: 0.07,
            n: 1,
            theta: [0.9, 0.0, 0.0],
            offset: [-1.0, 0.0, 0.0],
            ..Default::default()
        }
        .sealed()
    }

    #[test]
    fn a_sealed_estimate_passes_and_any_change_is_caught() {
        let e = estimate();
        assert_eq!(e.check(1, Some(6)), Ok(()));
        assert!(e.check(1, Some(7)).is_err());
        assert!(e.check(2, None).is_err());
        let bad = AdaptiveEstimate { theta: [0.8, 0.0, 0.0], ..e };
        assert_eq!(bad.check(1, None), Err(Reject::Checksum));
        assert_eq!(AdaptiveEstimate { n: 4, ..e }.sealed().check(1, None), Err(Reject::Dimension));
        assert_eq!(AdaptiveEstimate { offset: [f64::NAN, 0.0, 0.0], ..e }.sealed().check(1, None), Err(Reject::NonFinite));
        let bytes = crate::codec::encode(&e).expect("encode");
        assert_eq!(crate::codec::decode::<AdaptiveEstimate>(&bytes), Ok(e));
    }
}
