//! Integrity of Chapter 5's message [`SharedPlan`]: the same rules as `Estimate`'s.

use super::{all_finite, check_seq, check_stamp, Fnv64, Reject, PROTOCOL_VERSION};
use crate::{SharedPlan, MAX_H};

impl SharedPlan {
    /// Checksum over every field except `checksum` (all array entries, used or not).
    pub fn digest(&self) -> u64 {
        Fnv64::default()
            .u32(self.version)
            .u32(self.agent)
            .u64(self.seq)
            .u64(self.tick)
            .f64(self.t)
            .u32(self.horizon)
            .u32(self.flags)
            .f64s(&self.position)
            .f64s(&self.velocity)
            .f64s(&self.accel)
            .f64(self.mult)
            .f64s(&self.add)
            .f64s(&self.mismatch)
            .finish()
    }

    /// Stamps version and checksum (call last, after every field is set).
    pub fn sealed(mut self) -> Self {
        self.version = PROTOCOL_VERSION;
        self.checksum = self.digest();
        self
    }

    /// Receiver check: from `sender`, 1..=[`MAX_H`] accelerations, finite, newer than `last_seq`.
    pub fn check(&self, sender: usize, last_seq: Option<u64>) -> Result<(), Reject> {
        check_stamp(self.checksum == self.digest(), self.version, self.agent, sender)?;
        let h = self.horizon as usize;
        if h == 0 || h > MAX_H {
            return Err(Reject::Dimension);
        }
        let state = self.position.iter().chain(&self.velocity).chain(&self.accel[..3 * h]);
        let telemetry = self.add.iter().chain(&self.mismatch);
        if !(all_finite(state) && all_finite(telemetry) && self.mult.is_finite() && self.t.is_finite()) {
            return Err(Reject::NonFinite);
        }
        check_seq(self.seq, last_seq)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan() -> SharedPlan {
        let mut p = SharedPlan { agent: 1, tick: 7, seq: 7, t: 0.7, mult: 2.62, ..SharedPlan::default() };
        p.set_accels(&[[0.1, 0.0, -0.2]; 4]);
        p.position = [10.0, 2.0, 21.0];
        p.sealed()
    }

    #[test]
    fn every_reason_is_recognised() {
        let p = plan();
        assert_eq!(p.check(1, None), Ok(()));
        assert_eq!(p.check(1, Some(6)), Ok(()));
        assert_eq!(p.check(1, Some(7)), Err(Reject::Duplicate));
        assert_eq!(p.check(1, Some(8)), Err(Reject::Stale));
        assert_eq!(p.check(2, None), Err(Reject::Sender));
        let mut bad = p;
        bad.accel[5] = 1.0;
        assert_eq!(bad.check(1, None), Err(Reject::Checksum));
        let mut unused = p;
        unused.accel[3 * MAX_H - 1] = 1e-300;
        assert_eq!(unused.check(1, None), Err(Reject::Checksum), "unused entries are covered too");
        let mut nan = p;
        nan.accel[0] = f64::NAN;
        assert_eq!(nan.sealed().check(1, None), Err(Reject::NonFinite));
        let mut nan = p;
        nan.mismatch[2] = f64::INFINITY;
        assert_eq!(nan.sealed().check(1, None), Err(Reject::NonFinite));
        let mut beyond = p;
        beyond.accel[3 * 4] = f64::NAN;
        assert_eq!(beyond.sealed().check(1, None), Ok(()), "entries past the horizon are not read");
        for h in [0, MAX_H as u32 + 1] {
            assert_eq!(SharedPlan { horizon: h, ..p }.sealed().check(1, None), Err(Reject::Dimension));
        }
        let old = SharedPlan { version: 1, ..p };
        let old = SharedPlan { checksum: old.digest(), ..old };
        assert_eq!(old.check(1, None), Err(Reject::Version));
    }

    #[test]
    fn the_accelerations_round_trip_row_major_and_through_the_codec() {
        let p = plan();
        assert_eq!(p.horizon, 4);
        assert_eq!(p.accels(), vec![[0.1, 0.0, -0.2]; 4]);
        assert_eq!(&p.accel[..3], &[0.1, 0.0, -0.2]);
        assert!(p.accel[12..].iter().all(|a| *a == 0.0));
        let bytes = crate::codec::encode(&p).expect("encode");
        assert_eq!(crate::codec::decode::<SharedPlan>(&bytes), Ok(p));
        let mut long = SharedPlan::default();
        long.set_accels(&[[1.0; 3]; MAX_H + 3]);
        assert_eq!(long.horizon as usize, MAX_H);
        assert!(!p.is_isolated() && SharedPlan { flags: crate::FLAG_ISOLATED, ..p }.is_isolated());
    }
}
