#![warn(missing_docs)]
//! The one closed loop of the swarm. A lockstep tick k is three pure steps over explicit state:
//!
//! 1. the **world step** ([`world_step`]): the world tick (t_k, ξ₀(t_k), every x_i(t_k)), sealed;
//! 2. the **agent step** ([`agent_step`]) of every follower: its in-edges' link faults and
//!    integrity filter ([`links`]), then its control law ([`law`]; Chapter 6's observer + LMPC
//!    of `swarm_core::agent::AgentCore`), giving its command, its neighbour payload valid at
//!    t_{k+1} (the estimate) and, at MPC instants, its assumed plan ([`messages`]);
//! 3. the **row assembly** ([`rows`], [`health`]): the metrics rows of `timeseries.csv`,
//!    `mpc.csv` and `links.csv`.
//!
//! Process faults are fates in the same schedule ([`fates`]). Three schedulers drive these steps
//! and nothing else: one thread and k threads ([`threads`], `coordinator --in-process`), and the
//! processes (the `world` and `agent` crates, with the coordinator assembling the rows). No step
//! here has a port or a clock: time is passed in ([`Clock`]).

pub mod actuator;
pub mod agent_step;
pub mod fates;
pub mod health;
pub mod law;
pub mod links;
pub mod messages;
pub mod protocol;
pub mod rows;
pub mod threads;
mod worker;
pub mod world_step;

pub use agent_step::AgentStep;
pub use law::{ControlLaw, NeighbourPayload};
pub use messages::{estimate_message, InEdges, TickInput, TickOutput};
pub use threads::{default_threads, run_into, run_lockstep, InProcessRun, LockstepError};
pub use world_step::{WireCounters, WorldStep};

/// A monotonic clock in nanoseconds: what the agent step times its control law with.
pub trait Clock {
    /// Nanoseconds since an arbitrary origin, never decreasing.
    fn now_ns(&self) -> u64;
    /// CPU time of the calling thread, ns (a system call: read at MPC instants only).
    fn cpu_ns(&self) -> u64;
}

/// The wall clock of the schedulers.
#[derive(Debug, Clone, Copy, Default)]
pub struct WallClock;

impl Clock for WallClock {
    fn now_ns(&self) -> u64 {
        use std::sync::OnceLock;
        static ORIGIN: OnceLock<std::time::Instant> = OnceLock::new();
        ORIGIN.get_or_init(std::time::Instant::now).elapsed().as_nanos() as u64
    }

    fn cpu_ns(&self) -> u64 {
        swarm_msgs::thread_cpu().as_nanos() as u64
    }
}
