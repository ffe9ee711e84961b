//! The lockstep protocol as pure state machines: what each side decides from the rosters, the
//! verdicts and what has arrived, with no port and no clock. The processes ask them through their
//! transports; the in-process scheduler asks the same schedules.
//!
//! - [`AgentSchedule`]: is tick k ready for an agent, and with which in-neighbour estimates;
//! - [`WorldSchedule`]: whom the world waits for at tick k, and whom it gives up at a deadline;
//! - [`RowFinaliser`]: the coordinator's rows: is row k final, whom to give up at it, who is
//!   absent from it, and the inputs the world held.

mod agent_schedule;
pub mod row_finaliser;
mod tick_queue;
pub mod world_schedule;

pub use agent_schedule::{AgentSchedule, Expect};
pub use row_finaliser::{Close, Open, OpenRow, Payloads, Row, RowFinaliser};
pub use world_schedule::WorldSchedule;

/// Above this many agents per core the world wakes the agents once per burst of ticks, not every
/// tick (measured on 2 cores: per-tick wakes are 10 % faster for ch6's 5 agents, bursts 25 %
/// faster at 100 agents, equal at 10–20), and agents with an upstream in-neighbour leave the
/// world's wake-up to it ([`AgentSchedule::upstream_wakes`]).
pub const BURST_AGENTS_PER_CORE: usize = 8;

/// Whether a run of `m` agents on this machine runs in burst mode (see [`BURST_AGENTS_PER_CORE`]).
pub fn burst_mode(m: usize) -> bool {
    m > BURST_AGENTS_PER_CORE * std::thread::available_parallelism().map_or(1, |n| n.get())
}

#[cfg(test)]
mod row_finaliser_tests;
#[cfg(test)]
mod tests;
