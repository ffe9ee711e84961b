//! The lockstep protocol as pure state machines: what each side decides from the rosters, the
//! verdicts and what has arrived, with no port and no clock. The processes ask them through their
//! transports; the in-process scheduler asks the same ones.
//!
//! - [`AgentSchedule`]: is tick k ready for an agent, and with which in-neighbour estimates;
//! - [`WorldSchedule`]: whom the world waits for at tick k, and whom it gives up at a deadline.

mod agent_schedule;
pub mod world_schedule;

pub use agent_schedule::{AgentSchedule, Expect};
pub use world_schedule::WorldSchedule;

#[cfg(test)]
mod tests;
