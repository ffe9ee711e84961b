//! Integrity of Chapter 4's message [`FlightEstimate`]: the same rules as `Estimate`'s.

use super::{all_finite, check_seq, check_stamp, Fnv64, Reject, PROTOCOL_VERSION};
use crate::FlightEstimate;

impl FlightEstimate {
    /// Checksum over every field except `checksum`.
    pub fn digest(&self) -> u64 {
        Fnv64::default()
            .u32(self.version)
            .u32(self.agent)
            .u64(self.seq)
            .u64(self.tick)
            .f64(self.t)
            .u32(self.flags)
            .f64(self.outer_mult)
            .f64s(&self.outer_add)
            .f64s(&self.inner_mult)
            .f64s(&self.inner_add)
            .finish()
    }

    /// Stamps version and checksum (call last, after every field is set).
    pub fn sealed(mut self) -> Self {
        self.version = PROTOCOL_VERSION;
        self.checksum = self.digest();
        self
    }

    /// Receiver check: from `sender`, finite, newer than `last_seq`.
    pub fn check(&self, sender: usize, last_seq: Option<u64>) -> Result<(), Reject> {
        check_stamp(self.checksum == self.digest(), self.version, self.agent, sender)?;
        let values = self.outer_add.iter().chain(&self.inner_mult).chain(&self.inner_add);
        if !(all_finite(values) && self.outer_mult.is_finite() && self.t.is_finite()) {
            return Err(Reject::NonFinite);
        }
        check_seq(self.seq, last_seq)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sealed_estimate_passes_and_any_change_is_caught() {
        let e = FlightEstimate { agent: 1, tick: 3, seq: 3, t: 0.06, outer_mult: 2.618, ..FlightEstimate::default() }.sealed();
        assert_eq!(e.check(1, None), Ok(()));
        assert_eq!(e.check(2, None), Err(Reject::Sender));
        assert_eq!(FlightEstimate { inner_add: [1.0, 0.0, 0.0], ..e }.check(1, None), Err(Reject::Checksum));
        assert_eq!(FlightEstimate { outer_mult: f64::NAN, ..e }.sealed().check(1, None), Err(Reject::NonFinite));
        assert_eq!(e.check(1, Some(3)), Err(Reject::Duplicate));
        let bytes = crate::codec::encode(&e).expect("encode");
        assert_eq!(crate::codec::decode::<FlightEstimate>(&bytes), Ok(e));
    }
}
