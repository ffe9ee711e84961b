#![warn(missing_docs)]
//! Every wire type of the swarm, one file per direction, plus the per-run iceoryx2 configuration,
//! signals and ownership of a run (its channels are `swarm_transport`'s).
//!
//! Payloads are `#[repr(C)]` plain data with fixed capacities, so every process maps the same
//! bytes. The capacities bound what a scenario may ask for; the coordinator checks them with
//! [`check_capacity`] before it spawns anything:
//!
//! * [`MAX_X`] = 12: state dimension nx of a follower (and of the leader ξ₀),
//! * [`MAX_U`] = 4: input dimension nu,
//! * [`MAX_H`] = 16: states of an assumed plan, i.e. horizon steps N = T/δ plus one,
//! * [`MAX_ONBOARD`] = 16: telemetry of a vehicle's onboard loop in a [`Measurement`].
//!
//! Only the first `nx` / `nu` / `horizon` entries of an array are meaningful; the rest are zero.

pub mod agent_to_agent;
pub mod agent_to_coordinator;
pub mod agent_to_world;
pub mod codec;
pub mod coordinator_to_agent;
pub mod integrity;
pub mod ownership;
pub mod runtime;
pub mod signals;
pub mod supervisor;
pub mod world_to_agent;

pub use agent_to_agent::{AdaptiveEstimate, AssumedPlan, Estimate, FlightEstimate, SharedPlan, FLAG_ISOLATED};
pub use agent_to_coordinator::{EdgeHealth, HealthHeader, TickStats};
pub use agent_to_world::Command;
pub use coordinator_to_agent::{LinkHeader, RosterHeader};
pub use integrity::{bounded, checked, Reject, PROTOCOL_VERSION};
pub use ownership::{leftovers, RunLock};
pub use runtime::{create_node, create_waitset, run_config, thread_cpu, RuntimeError};
pub use world_to_agent::{
    Measurement, TickHeader, VerdictHeader, ONBOARD_RATE_ADD, ONBOARD_RATE_MULT, ONBOARD_ROTORS, ONBOARD_SAT_PEAK, ONBOARD_SAT_TIME,
    ONBOARD_THRUST, ONBOARD_TORQUE,
};

use thiserror::Error;

/// Largest state dimension on the wire.
pub const MAX_X: usize = 12;
/// Largest input dimension on the wire.
pub const MAX_U: usize = 4;
/// Largest number of states in an assumed plan (horizon steps + 1).
pub const MAX_H: usize = 16;
/// Entries of a vehicle's onboard telemetry on the wire (`Measurement::onboard`; 14 used).
pub const MAX_ONBOARD: usize = 16;

/// A scenario that does not fit the fixed wire capacities.
#[derive(Debug, Error, Clone, PartialEq)]
#[error("invalid scenario field `{field}` = {value}: {reason}")]
pub struct CapacityError {
    /// Path of the field, e.g. `agents[0].x0`.
    pub field: String,
    /// The offending size, e.g. `13 states`.
    pub value: String,
    /// The capacity it exceeds.
    pub reason: String,
}

/// Checks one agent's dimensions and the plan length against the wire capacities.
/// `agent` counts from 1 and only names the field in the error.
pub fn check_capacity(agent: usize, nx: usize, nu: usize, horizon_steps: usize) -> Result<(), CapacityError> {
    if nx > MAX_X {
        return Err(CapacityError {
            field: format!("agents[{}].x0", agent - 1),
            value: format!("{nx} states"),
            reason: format!("the wire carries at most MAX_X = {MAX_X} states"),
        });
    }
    if nu > MAX_U {
        return Err(CapacityError {
            field: format!("agents[{}].u_min", agent - 1),
            value: format!("{nu} inputs"),
            reason: format!("the wire carries at most MAX_U = {MAX_U} inputs"),
        });
    }
    if horizon_steps + 1 > MAX_H {
        return Err(CapacityError {
            field: "controller.horizon".into(),
            value: format!("{horizon_steps} steps"),
            reason: format!("an assumed plan carries at most MAX_H = {MAX_H} states (horizon/mpc_dt + 1)"),
        });
    }
    Ok(())
}

/// Copies the first `src.len()` entries into a zero-filled fixed array.
pub fn pack<const N: usize>(src: &[f64]) -> [f64; N] {
    let mut out = [0.0; N];
    let n = src.len().min(N);
    out[..n].copy_from_slice(&src[..n]);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn capacity_errors_name_the_field() {
        assert!(check_capacity(1, 6, 4, 4).is_ok());
        assert_eq!(check_capacity(2, 13, 1, 4).err().map(|e| e.field).as_deref(), Some("agents[1].x0"));
        assert_eq!(check_capacity(1, 3, 5, 4).err().map(|e| e.field).as_deref(), Some("agents[0].u_min"));
        assert_eq!(check_capacity(1, 3, 1, 16).err().map(|e| e.field).as_deref(), Some("controller.horizon"));
        assert!(check_capacity(1, 3, 1, 15).is_ok());
    }

    /// Golden sizes: a change here changes the wire format of every process (bump the type names).
    #[test]
    fn wire_sizes_and_alignment_are_stable() {
        use std::mem::{align_of, size_of};
        assert_eq!(size_of::<TickHeader>(), 184);
        assert_eq!(size_of::<Measurement>(), 136 + 8 * MAX_ONBOARD);
        assert_eq!(size_of::<Estimate>(), 1408);
        assert_eq!(size_of::<AssumedPlan>(), 24 + 8 * MAX_H * (MAX_X + MAX_U));
        assert_eq!(size_of::<SharedPlan>(), 56 + 8 * (12 + 3 * MAX_H));
        assert_eq!(size_of::<AdaptiveEstimate>(), 96);
        assert_eq!(size_of::<FlightEstimate>(), 48 + 8 * 10);
        assert_eq!(size_of::<Command>(), 72);
        assert_eq!(size_of::<TickStats>(), 56);
        assert_eq!(size_of::<HealthHeader>(), 104);
        assert_eq!(size_of::<LinkHeader>(), 48);
        assert_eq!(size_of::<RosterHeader>(), 32);
        assert_eq!(size_of::<EdgeHealth>(), 8 * 13);
        for a in [
            align_of::<TickHeader>(),
            align_of::<Measurement>(),
            align_of::<Estimate>(),
            align_of::<AssumedPlan>(),
            align_of::<SharedPlan>(),
            align_of::<AdaptiveEstimate>(),
            align_of::<Command>(),
            align_of::<LinkHeader>(),
            align_of::<RosterHeader>(),
            align_of::<EdgeHealth>(),
        ] {
            assert_eq!(a, 8);
        }
    }

    #[test]
    fn pack_zero_fills() {
        let a: [f64; 4] = pack(&[1.0, 2.0]);
        assert_eq!(a, [1.0, 2.0, 0.0, 0.0]);
    }
}
