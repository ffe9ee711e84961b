//! The actuator stage: what happens between an agent's command and its vehicle. The world step
//! applies it to every command before the plant integrates it, so an actuator fault (Chapter 5's
//! rotor faults) is a new stage here and nothing else: the agent step never sees the true
//! actuator, only its own command and the measured state.
//!
//! Stages: [`Ideal`] (the default) and [`RotorActuators`] ([`rotor_faults`]): Chapter 5's rotors,
//! mixer, clip and the rotor fault of one vehicle over a window, for the 6-DOF plant's wrench.
//! Ahead of the stage a vehicle may have an onboard loop ([`onboard`], Chapter 5's angle and rate
//! layers): the world then actuates its wrench command at every inner sample.

pub mod onboard;
pub mod rotor_faults;

pub use onboard::{OnboardLoop, OnboardLoops};
pub use rotor_faults::{RotorActuators, RotorFaultEvent, RotorStageError, SaturationLog, SaturationTotal};

/// Maps a commanded input to the input the vehicle actually receives.
pub trait ActuatorStage: Send {
    /// The input vehicle `i` (0-based) receives over the tick starting at tick `k`, for the
    /// command `commanded`; `applied` has the same length.
    fn actuate(&mut self, i: usize, k: u64, commanded: &[f64], applied: &mut [f64]);

    /// The rotor thrusts (N) vehicle `i`'s last actuation delivered, for the telemetry; `None`
    /// for a stage or vehicle without rotors.
    fn rotor_thrusts(&self, _i: usize) -> Option<[f64; 4]> {
        None
    }

    /// Vehicle `i`'s rotor clipping so far, each actuation lasting `period` s; `None` for a
    /// stage or vehicle without rotors.
    fn saturation_total(&self, _i: usize, _period: f64) -> Option<SaturationTotal> {
        None
    }
}

/// Healthy actuators: every vehicle receives its command.
#[derive(Debug, Clone, Copy, Default)]
pub struct Ideal;

impl ActuatorStage for Ideal {
    fn actuate(&mut self, _i: usize, _k: u64, commanded: &[f64], applied: &mut [f64]) {
        applied.copy_from_slice(commanded);
    }
}
