//! Integrity of every wire message: protocol version, sender, sequence number, simulated time and
//! a 64-bit checksum ([`Fnv64`], FNV-1a over words) over the payload fields (field by field, so no `unsafe` byte view of
//! a `#[repr(C)]` struct is needed and padding never enters the sum).
//!
//! The checksum is checked first: it covers the version and sender fields, so a flipped bit
//! anywhere counts as corruption. Receivers call the `check` methods and count each [`Reject`] reason per edge; a rejected
//! sample never reaches the observer or the MPC.

use crate::{Command, Estimate, LinkHeader, Measurement, RosterHeader, TickHeader, VerdictHeader, MAX_X};

/// Protocol version carried by every message; a receiver rejects any other.
pub const PROTOCOL_VERSION: u32 = 9;

/// A 64-bit word hash in the FNV-1a pattern: xor a whole word in, multiply by the FNV prime,
/// rotate so high bits reach the low ones (a byte-wise FNV-1a cost 8 multiplies a word, and
/// was a tenth of a run's CPU). Each step is a bijection of the state, so a change in any one
/// word always changes the sum; a deterministic bit-flip detector, not an authenticator.
#[derive(Debug, Clone, Copy)]
pub struct Fnv64(u64);

impl Default for Fnv64 {
    fn default() -> Self {
        Fnv64(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv64 {
    /// Hashes the length and then `b` in little-endian 8-byte words (the last one zero-padded).
    pub fn bytes(self, b: &[u8]) -> Self {
        let mut h = self.u64(b.len() as u64);
        for chunk in b.chunks(8) {
            let mut w = [0u8; 8];
            w[..chunk.len()].copy_from_slice(chunk);
            h = h.u64(u64::from_le_bytes(w));
        }
        h
    }
    /// Hashes one word.
    pub fn u64(self, v: u64) -> Self {
        Fnv64((self.0 ^ v).wrapping_mul(0x0000_0100_0000_01b3).rotate_left(29))
    }
    /// Hashes `v` widened to a word.
    pub fn u32(self, v: u32) -> Self {
        self.u64(u64::from(v))
    }
    /// Hashes the bit pattern, so -0.0 ≠ 0.0 and every NaN payload counts.
    pub fn f64(self, v: f64) -> Self {
        self.u64(v.to_bits())
    }
    /// Hashes each value's bit pattern in order ([`Fnv64::words`]).
    pub fn f64s(self, v: &[f64]) -> Self {
        self.words(v, |x| x.to_bits())
    }
    /// Hashes each value widened to a word, in order ([`Fnv64::words`]).
    pub fn u32s(self, v: &[u32]) -> Self {
        self.words(v, u64::from)
    }
    /// Hashes the length, then the words in four interleaved lanes (word i into lane i mod 4),
    /// then the four lanes in order. One lane is a serial chain of multiplies (~1.5 ns a word);
    /// four run side by side: the O(N) link-weight and roster checks were 5.6 % of a 1000-agent
    /// run. Each lane step and each final fold is a bijection in the word it takes, so a change
    /// in any one word still always changes the sum.
    pub fn words<T: Copy>(self, v: &[T], word: impl Fn(T) -> u64) -> Self {
        let mut lanes = [1u64, 2, 3, 4].map(|i| Fnv64(self.0 ^ i));
        let chunks = v.chunks_exact(4);
        let rest = chunks.remainder();
        for c in chunks {
            for (lane, &x) in lanes.iter_mut().zip(c) {
                *lane = lane.u64(word(x));
            }
        }
        for (lane, &x) in lanes.iter_mut().zip(rest) {
            *lane = lane.u64(word(x));
        }
        lanes.iter().fold(self.u64(v.len() as u64), |h, lane| h.u64(lane.0))
    }
    /// The hash so far.
    pub fn finish(self) -> u64 {
        self.0
    }
}

/// Why a received sample was rejected.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reject {
    /// Another protocol version.
    Version,
    /// The checksum does not match the payload (corruption), or the bytes do not decode.
    Checksum,
    /// Not from the sender this channel belongs to.
    Sender,
    /// The same sequence number as the last accepted sample (a stuck link repeats itself).
    Duplicate,
    /// An older sequence number than the last accepted sample (reordering, delay).
    Stale,
    /// A NaN or an infinity in a meaningful entry.
    NonFinite,
    /// Dimensions other than the receiver's.
    Dimension,
}

impl Reject {
    /// snake_case name, for logs and counters.
    pub fn name(self) -> &'static str {
        match self {
            Reject::Version => "version",
            Reject::Checksum => "checksum",
            Reject::Sender => "sender",
            Reject::Duplicate => "duplicate",
            Reject::Stale => "stale",
            Reject::NonFinite => "non_finite",
            Reject::Dimension => "dimension",
        }
    }
}

/// A slice payload if it has at most `capacity` elements (what its publisher was built for).
/// iceoryx2 takes a slice's length from the sample header in shared memory, which any process
/// of the user could overwrite: a length past the chunk would make the first read beyond it
/// crash this process, so every reader checks the length before it touches an element.
pub fn bounded<T>(payload: &[T], capacity: usize) -> Result<&[T], Reject> {
    if payload.len() <= capacity {
        Ok(payload)
    } else {
        Err(Reject::Dimension)
    }
}

/// [`bounded`], then the channel's integrity `check` on the bounded payload: the payload only
/// if both pass. Every slice reader goes through it.
pub fn checked<T>(payload: &[T], capacity: usize, check: impl FnOnce(&[T]) -> Result<(), Reject>) -> Result<&[T], Reject> {
    let payload = bounded(payload, capacity)?;
    check(payload)?;
    Ok(payload)
}

fn all_finite<'a>(v: impl IntoIterator<Item = &'a f64>) -> bool {
    v.into_iter().all(|x| x.is_finite())
}

/// Sequence rule shared by every channel: strictly increasing.
/// The stamp of an agent's message, in the order every receiver checks it: checksum (`intact`),
/// protocol version, then sender.
fn check_stamp(intact: bool, version: u32, agent: u32, sender: usize) -> Result<(), Reject> {
    if !intact {
        return Err(Reject::Checksum);
    }
    if version != PROTOCOL_VERSION {
        return Err(Reject::Version);
    }
    if agent as usize != sender {
        return Err(Reject::Sender);
    }
    Ok(())
}

fn check_seq(seq: u64, last: Option<u64>) -> Result<(), Reject> {
    match last {
        Some(l) if seq == l => Err(Reject::Duplicate),
        Some(l) if seq < l => Err(Reject::Stale),
        _ => Ok(()),
    }
}

impl Estimate {
    /// Checksum over every field except `checksum` (all array entries, used or not).
    pub fn digest(&self) -> u64 {
        Fnv64::default()
            .u32(self.version)
            .u32(self.agent)
            .u64(self.seq)
            .u64(self.tick)
            .f64(self.t)
            .f64(self.c_s)
            .f64(self.c_delta)
            .u32(self.nx)
            .u32(self.flags)
            .f64s(&self.xi)
            .f64s(&self.s)
            .f64s(&self.delta)
            .finish()
    }

    /// Stamps version and checksum (call last, after every field is set).
    pub fn sealed(mut self) -> Self {
        self.version = PROTOCOL_VERSION;
        self.checksum = self.digest();
        self
    }

    /// Receiver check: from `sender`, `nx` states, newer than `last_seq`.
    pub fn check(&self, sender: usize, nx: usize, last_seq: Option<u64>) -> Result<(), Reject> {
        check_stamp(self.checksum == self.digest(), self.version, self.agent, sender)?;
        if self.nx as usize != nx || nx > MAX_X {
            return Err(Reject::Dimension);
        }
        if !(all_finite(self.xi()) && all_finite(self.s()) && all_finite(self.delta()) && self.t.is_finite()) {
            return Err(Reject::NonFinite);
        }
        check_seq(self.seq, last_seq)
    }
}

/// Digest, seal and check of a header over one `u32` per agent (`VerdictHeader`,
/// `RosterHeader`: the same fields, the same rules).
macro_rules! per_agent_header {
    ($header:ty) => {
        impl $header {
            /// Checksum over the header fields (not `checksum`) and every payload entry.
            pub fn digest(&self, payload: &[u32]) -> u64 {
                let h = Fnv64::default().u32(self.version).u64(self.seq).u64(self.tick).u32(self.n_agents);
                h.u32s(payload).finish()
            }

            /// Sets `version`, `n_agents` and `checksum` for `payload`; call last, before publishing.
            pub fn seal(&mut self, payload: &[u32]) {
                self.version = PROTOCOL_VERSION;
                self.n_agents = payload.len() as u32;
                self.checksum = self.digest(payload);
            }

            /// Receiver check against `payload` and the last accepted sequence number.
            pub fn check(&self, payload: &[u32], last_seq: Option<u64>) -> Result<(), Reject> {
                if self.checksum != self.digest(payload) {
                    return Err(Reject::Checksum);
                }
                if self.version != PROTOCOL_VERSION {
                    return Err(Reject::Version);
                }
                if self.n_agents as usize != payload.len() {
                    return Err(Reject::Dimension);
                }
                check_seq(self.seq, last_seq)
            }
        }
    };
}

per_agent_header!(VerdictHeader);
per_agent_header!(RosterHeader);

impl Measurement {
    /// Checksum of entry `index` of the world tick with sequence number `seq`.
    pub fn digest(&self, seq: u64, index: usize) -> u64 {
        Fnv64::default().u64(seq).u64(index as u64).f64s(&self.x).f64s(&self.u_prev).f64s(&self.onboard).finish()
    }
}

impl TickHeader {
    /// Checksum over the header fields (except `checksum`). It does not cover the entries: each
    /// carries its own checksum, bound to this tick's `seq` and its index, and an agent checks
    /// the header and its own entry only. Folding every entry's checksum in here made each of
    /// 1000 agents read 1000 cache lines of the world's sample per tick (the largest cost of an
    /// agent's tick at that size). `payload` is covered through its length, `n_agents`.
    pub fn digest(&self, _payload: &[Measurement]) -> u64 {
        Fnv64::default()
            .u32(self.version)
            .u32(self.sender)
            .u64(self.seq)
            .u64(self.tick)
            .f64(self.t)
            .u64(self.wall_ns_prev)
            .u64(self.world_sent)
            .u64(self.world_received)
            .u64(self.held_inputs)
            .u32(self.shutdown)
            .u32(self.n_agents)
            .u32(self.nx)
            .f64s(&self.xi0)
            .finish()
    }

    /// Stamps every entry's checksum, then the header's.
    pub fn seal(&mut self, payload: &mut [Measurement]) {
        self.version = PROTOCOL_VERSION;
        for (i, m) in payload.iter_mut().enumerate() {
            m.checksum = m.digest(self.seq, i);
        }
        self.checksum = self.digest(payload);
    }

    /// Receiver check of the header and of entry `index` only (an agent reads nothing else).
    pub fn check_entry(&self, payload: &[Measurement], index: usize, last_seq: Option<u64>) -> Result<(), Reject> {
        self.check_header(payload, last_seq)?;
        match payload.get(index) {
            Some(m) if m.checksum == m.digest(self.seq, index) => Ok(()),
            Some(_) => Err(Reject::Checksum),
            None => Err(Reject::Dimension),
        }
    }

    /// Receiver check of a whole world tick (the leader data of every pinning edge rides on it).
    pub fn check(&self, payload: &[Measurement], last_seq: Option<u64>) -> Result<(), Reject> {
        if payload.iter().enumerate().any(|(i, m)| m.checksum != m.digest(self.seq, i)) {
            return Err(Reject::Checksum);
        }
        self.check_header(payload, last_seq)
    }

    fn check_header(&self, payload: &[Measurement], last_seq: Option<u64>) -> Result<(), Reject> {
        if self.checksum != self.digest(payload) {
            return Err(Reject::Checksum);
        }
        if self.version != PROTOCOL_VERSION {
            return Err(Reject::Version);
        }
        if self.nx as usize > MAX_X || self.n_agents as usize != payload.len() {
            return Err(Reject::Dimension);
        }
        if !(all_finite(&self.xi0[..self.nx as usize]) && self.t.is_finite()) {
            return Err(Reject::NonFinite);
        }
        check_seq(self.seq, last_seq)
    }
}

impl Command {
    /// Checksum over every field except `checksum` and the padding.
    pub fn digest(&self) -> u64 {
        Fnv64::default().u32(self.version).u32(self.agent).u64(self.seq).u64(self.tick).f64s(&self.u).u32(self.nu).finish()
    }

    /// The command with `version` and `checksum` set; call last, before publishing.
    pub fn sealed(mut self) -> Self {
        self.version = PROTOCOL_VERSION;
        self.checksum = self.digest();
        self
    }

    /// Receiver check of a command from `sender` (the world never applies a rejected input).
    pub fn check(&self, sender: usize, last_seq: Option<u64>) -> Result<(), Reject> {
        check_stamp(self.checksum == self.digest(), self.version, self.agent, sender)?;
        if self.nu as usize > crate::MAX_U {
            return Err(Reject::Dimension);
        }
        if !all_finite(&self.u[..self.nu as usize]) {
            return Err(Reject::NonFinite);
        }
        check_seq(self.seq, last_seq)
    }
}

impl LinkHeader {
    /// Checksum over the header fields (not `checksum`) and the payload.
    pub fn digest(&self, payload: &[f64]) -> u64 {
        Fnv64::default()
            .u32(self.version)
            .u32(self.sender)
            .u64(self.seq)
            .u64(self.tick)
            .f64(self.t)
            .u32(self.n_edges)
            .u32(self.n_agents)
            .f64s(payload)
            .finish()
    }

    /// Sets `version` and `checksum` for `payload`; call last, before publishing.
    pub fn seal(&mut self, payload: &[f64]) {
        self.version = PROTOCOL_VERSION;
        self.checksum = self.digest(payload);
    }

    /// Receiver check of a link-weight vector.
    pub fn check(&self, payload: &[f64], last_seq: Option<u64>) -> Result<(), Reject> {
        if self.checksum != self.digest(payload) {
            return Err(Reject::Checksum);
        }
        if self.version != PROTOCOL_VERSION {
            return Err(Reject::Version);
        }
        if payload.len() != self.n_edges as usize {
            return Err(Reject::Dimension);
        }
        if !all_finite(payload) {
            return Err(Reject::NonFinite);
        }
        check_seq(self.seq, last_seq)
    }
}

mod adaptive_estimate;
mod flight_estimate;
mod shared_plan;

#[cfg(test)]
mod tests;
