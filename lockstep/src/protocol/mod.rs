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
pub mod world_schedule;

pub use agent_schedule::{AgentSchedule, Expect};
pub use row_finaliser::{Close, Open, OpenRow, Payloads, Row, RowFinaliser};
pub use world_schedule::WorldSchedule;

#[cfg(test)]
mod row_finaliser_tests;
#[cfg(test)]
mod tests;
