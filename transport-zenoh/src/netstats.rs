//! What the network did to each channel a process reads: every message carries its send time
//! and its writer's sequence number (a Zenoh attachment, outside the swarm frame), so the reader
//! measures the latency of each message and counts the ones that never came. When the reading
//! port closes, its figures are put on `swarm/{run}/netstats/{reader}/{channel}` for the
//! coordinator, which writes them into `network.json`. The send time is the writer's wall clock:
//! across machines the latencies are as good as their clocks' agreement (NTP or PTP).

use std::time::{SystemTime, UNIX_EPOCH};

use serde::Serialize;

/// Bytes of the attachment: send time (ns since the epoch) and sequence number, both u64 LE.
pub const STAMP_LEN: usize = 16;

/// Now, ns since the Unix epoch.
pub fn now_ns() -> u64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_nanos() as u64)
}

/// The attachment of the `seq`-th message of a writer, sent now.
pub fn stamp(seq: u64) -> [u8; STAMP_LEN] {
    let mut a = [0u8; STAMP_LEN];
    a[..8].copy_from_slice(&now_ns().to_le_bytes());
    a[8..].copy_from_slice(&seq.to_le_bytes());
    a
}

/// One reading port's measurements.
#[derive(Debug, Default)]
pub struct Meter {
    latencies_us: Vec<f64>,
    last_seq: Option<u64>,
    lost: u64,
    unstamped: u64,
}

impl Meter {
    /// Takes in one arrival with its attachment (if any), received at `at_ns`.
    pub fn arrived(&mut self, attachment: Option<&[u8]>, at_ns: u64) {
        let Some(a) = attachment.filter(|a| a.len() == STAMP_LEN) else {
            self.unstamped += 1;
            return;
        };
        let word = |r: std::ops::Range<usize>| a.get(r).and_then(|b| <[u8; 8]>::try_from(b).ok()).map_or(0, u64::from_le_bytes);
        let (sent, seq) = (word(0..8), word(8..16));
        self.latencies_us.push(at_ns.saturating_sub(sent) as f64 / 1e3);
        // A lower number is a new writer (a restarted agent): nothing was lost.
        if let Some(last) = self.last_seq.filter(|&l| seq > l) {
            self.lost += seq - last - 1;
        }
        self.last_seq = Some(seq);
    }

    /// The figures so far.
    pub fn report(&self, channel: &str, reader: &str) -> Report {
        let mut v = self.latencies_us.clone();
        v.sort_by(f64::total_cmp);
        let q = |p: f64| v.get(((v.len() as f64 - 1.0) * p).round() as usize).copied();
        Report {
            channel: channel.into(),
            reader: reader.into(),
            messages: v.len() as u64,
            lost_by_network: self.lost,
            unstamped: self.unstamped,
            latency_us_p50: q(0.5),
            latency_us_p99: q(0.99),
            latency_us_max: v.last().copied(),
        }
    }
}

/// One channel as one reader saw it.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct Report {
    /// The channel (`agent/3/estimate`, `world/tick`, ...).
    pub channel: String,
    /// The reading process (`agent-4`, `coordinator`, ...).
    pub reader: String,
    /// Messages received.
    pub messages: u64,
    /// Messages its writer sent that never arrived (gaps in the writer's sequence).
    pub lost_by_network: u64,
    /// Messages without a stamp (not from this transport).
    pub unstamped: u64,
    /// Send-to-receive latency, µs.
    pub latency_us_p50: Option<f64>,
    /// Send-to-receive latency, µs.
    pub latency_us_p99: Option<f64>,
    /// Send-to-receive latency, µs.
    pub latency_us_max: Option<f64>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaps_count_as_lost_and_a_new_writer_does_not() {
        let mut m = Meter::default();
        for seq in [0, 1, 2, 5, 6, 0, 1] {
            let mut a = stamp(seq);
            a[..8].copy_from_slice(&1_000u64.to_le_bytes());
            m.arrived(Some(&a), 3_000);
        }
        m.arrived(None, 0);
        let r = m.report("agent/1/estimate", "agent-2");
        assert_eq!((r.messages, r.lost_by_network, r.unstamped), (7, 2, 1));
        assert_eq!(r.latency_us_p50, Some(2.0));
    }
}
