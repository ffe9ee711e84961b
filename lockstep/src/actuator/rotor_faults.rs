//! Chapter 5's rotor actuators, with the rotor fault (2.8)–(2.10), (5.3) of one vehicle over a
//! time window. Every vehicle's command is the wrench (u_F, u_τφ, u_τθ, u_τψ) of the 6-DOF
//! plant (`swarm_core::model::sixdof`); each goes through its rotors
//! (`swarm_core::rotor::deliver`: M_nom⁻¹, the fault if active, the clip to [0, F̄/4], the mixer),
//! and the plant receives the delivered wrench (F, τ_φ, τ_θ, τ_ψ). Healthy vehicles pass through
//! the same rotors, so the physical clip holds for all of them (spec §0 item 4); outside any clip
//! their wrench is the command to rounding (M_nom·M_nom⁻¹).
//!
//! The world applies the stage once per tick with the command held over [t_k, t_{k+1}) (or once
//! per inner sample of a vehicle's onboard loop, [`super::onboard`]), so the fault is active over
//! tick k iff t_k = k·δ lies in [start, end): it starts at the first tick
//! boundary at or after `start` (the seed's 15 s is tick 150 at δ = 0.1 s).
//!
//! A scenario's stage ([`RotorActuators::from_scenario`], what every scheduler's world flies
//! with) gives each 6-DOF quadrotor its own rotors (its `arm`, `kappa`, `thrust_bound`) and
//! each `[[faults]] kind = "actuator"` to its vehicle; a vehicle without rotors (every model of
//! Chapter 6) receives its command unchanged, so a run without 6-DOF agents is the ideal one —
//! unless a `[[faults]] kind = "input"` (Chapter 3's (3.3)) gives it u = Θ⁻¹u_c + ϑ⁰ over its
//! window, on the same tick grid as the rotor faults.

use swarm_core::rotor::{deliver_thrusts, wrench_of_delivered, Mixer, MixerError, RotorClip, RotorFault, RotorFaultError, Saturation};
use swarm_core::scenario::{InputFault, ModelSpec};
use swarm_core::Scenario;
use thiserror::Error;

use super::ActuatorStage;

/// Ticks k·δ within this many ticks of a window edge count as on it (15 s / 0.1 s is tick 150
/// whichever way the division rounds).
const EDGE_TOLERANCE: f64 = 1e-9;

/// A rotor stage that cannot be built.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum RotorStageError {
    /// The fault itself is invalid.
    #[error("rotor fault: {0}")]
    Fault(#[from] RotorFaultError),
    /// The window is not start ≥ 0, end > start (both finite; no end is "for ever").
    #[error("rotor fault window [{start}, {end:?}) s: needs 0 <= start < end")]
    Window {
        /// Start, s.
        start: f64,
        /// End, s (`None`: never ends).
        end: Option<f64>,
    },
    /// The tick period must be finite and positive.
    #[error("tick period = {0} s: must be finite and > 0")]
    TickPeriod(f64),
    /// A vehicle's mixer or clip is invalid.
    #[error("rotors of vehicle {vehicle}: {source}")]
    Rotors {
        /// The vehicle, 0-based.
        vehicle: usize,
        /// Why.
        source: MixerError,
    },
    /// A vehicle's onboard loop (`[chapter5]`) lacks a gain or has a bad one.
    #[error("onboard loop of vehicle {vehicle}: {field} = {value} (missing or invalid)")]
    OnboardGain {
        /// The vehicle, 0-based.
        vehicle: usize,
        /// The scenario field.
        field: &'static str,
        /// Its value (NaN: missing).
        value: f64,
    },
}

/// A rotor fault of one vehicle from `start` until `end` (simulated time, s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotorFaultEvent {
    /// The faulty vehicle, 0-based (the seed's UAV 1 is 0).
    pub vehicle: usize,
    /// When the fault begins, s.
    pub start: f64,
    /// When it ends, s; `None` for a fault that lasts to the end of the run (the seed's).
    pub end: Option<f64>,
    /// What the rotors do meanwhile.
    pub fault: RotorFault,
}

impl RotorFaultEvent {
    /// The seed's Chapter 5 fault (lines 2612–2613): UAV 1 (vehicle 0) from t = 15 s on,
    /// [`RotorFault::seed_15s`].
    pub fn seed_chapter5() -> RotorFaultEvent {
        RotorFaultEvent { vehicle: 0, start: 15.0, end: None, fault: RotorFault::seed_15s() }
    }
}

/// How long and how far one vehicle's rotors were clipped. One actuation is a tick, or an
/// inner sample for a vehicle with an onboard loop (`onboard`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SaturationLog {
    /// Actuations.
    pub ticks: u64,
    /// Actuations on which each rotor was clipped.
    pub saturated_ticks: [u64; 4],
    /// Actuations on which any rotor was clipped.
    pub any_saturated: u64,
    /// The largest cut of each rotor over the run, |asked − delivered|, N.
    pub worst: [f64; 4],
    /// The last actuation's cuts.
    pub last: Saturation,
    /// The rotor thrusts the last actuation delivered, N.
    pub delivered: [f64; 4],
}

/// A vehicle's clipping over the run in physical units.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SaturationTotal {
    /// Time during which some rotor was clipped, s.
    pub seconds: f64,
    /// The deepest cut of any rotor, N.
    pub peak: f64,
}

impl SaturationLog {
    fn record(&mut self, s: &Saturation, delivered: &[f64; 4]) {
        self.ticks += 1;
        self.any_saturated += u64::from(s.any());
        for j in 0..4 {
            if s.excess[j] != 0.0 {
                self.saturated_ticks[j] += 1;
                self.worst[j] = self.worst[j].max(s.excess[j].abs());
            }
        }
        self.last = *s;
        self.delivered = *delivered;
    }

    /// The totals for actuations that each last `period` s.
    pub fn total(&self, period: f64) -> SaturationTotal {
        SaturationTotal { seconds: self.any_saturated as f64 * period, peak: self.worst.iter().fold(0.0, |m, w| m.max(*w)) }
    }
}

/// One vehicle's rotors: its mixer and its clip.
type Rotors = (Mixer, RotorClip);

/// The rotors of every vehicle, some faulty over windows: an [`ActuatorStage`].
#[derive(Debug, Clone)]
pub struct RotorActuators {
    /// Each vehicle's rotors (`None`: no rotors, the command passes unchanged); when empty,
    /// `every` for every vehicle.
    vehicles: Vec<Option<Rotors>>,
    every: Option<Rotors>,
    /// (vehicle, first tick, first tick after, fault), windows of one vehicle disjoint.
    events: Vec<(usize, u64, Option<u64>, RotorFault)>,
    /// Chapter 3's input faults (3.3) of vehicles without rotors: (vehicle, first tick, first
    /// tick after, fault).
    inputs: Vec<(usize, u64, Option<u64>, InputFault)>,
    logs: Vec<SaturationLog>,
    mismatched: u64,
}

impl RotorActuators {
    /// Healthy rotors on every vehicle: mixer and clip only.
    pub fn healthy(mixer: Mixer, clip: RotorClip) -> RotorActuators {
        RotorActuators {
            vehicles: Vec::new(),
            every: Some((mixer, clip)),
            events: Vec::new(),
            inputs: Vec::new(),
            logs: Vec::new(),
            mismatched: 0,
        }
    }

    /// Healthy rotors except for `event`, on a world whose ticks last `tick_period` s (δ).
    pub fn with_fault(mixer: Mixer, clip: RotorClip, event: RotorFaultEvent, tick_period: f64) -> Result<RotorActuators, RotorStageError> {
        let mut stage = RotorActuators::healthy(mixer, clip);
        stage.add_fault(event, tick_period)?;
        Ok(stage)
    }

    /// The stage of a validated scenario, the one construction every scheduler's world uses:
    /// each `quadrotor_6dof` agent's rotors (mixer of its `arm` and `kappa`, clip to
    /// [0, `thrust_bound`/4]), other agents' commands passed unchanged, and every
    /// `[[faults]] kind = "actuator"` over its window on ticks of `timing.comm_dt`.
    pub fn from_scenario(s: &Scenario) -> Result<RotorActuators, RotorStageError> {
        let rotors = |(vehicle, a): (usize, &swarm_core::scenario::AgentSpec)| match a.model {
            ModelSpec::Quadrotor6Dof { arm, kappa, thrust_bound, .. } => {
                let bad = |source| RotorStageError::Rotors { vehicle, source };
                Ok::<_, RotorStageError>(Some((
                    Mixer::new(arm, kappa).map_err(bad)?,
                    RotorClip::from_thrust_bound(thrust_bound).map_err(bad)?,
                )))
            }
            _ => Ok(None),
        };
        let vehicles = s.agents.iter().enumerate().map(rotors).collect::<Result<Vec<_>, _>>()?;
        let mut stage = RotorActuators { vehicles, every: None, events: Vec::new(), inputs: Vec::new(), logs: Vec::new(), mismatched: 0 };
        for f in &s.faults {
            let (Some(fault), swarm_core::scenario::FaultTarget::Agent(agent)) = (f.fault.rotor_fault(), f.target) else { continue };
            let (start, end) = f.window.map_or((0.0, None), |[a, b]| (a, Some(b)));
            stage.add_fault(RotorFaultEvent { vehicle: agent - 1, start, end, fault }, s.timing.comm_dt)?;
        }
        for f in &s.faults {
            let (Some(fault), swarm_core::scenario::FaultTarget::Agent(agent)) = (f.fault.input_fault(), f.target) else { continue };
            let (start, end) = f.window.map_or((0.0, None), |[a, b]| (a, Some(b)));
            let tick = |t: f64| (t / s.timing.comm_dt - EDGE_TOLERANCE).ceil().max(0.0) as u64;
            stage.inputs.push((agent - 1, tick(start), end.map(tick), fault));
        }
        Ok(stage)
    }

    /// Adds `event` on a world whose ticks last `tick_period` s (δ); the first event of a
    /// vehicle whose window covers a tick is the one in force.
    pub fn add_fault(&mut self, event: RotorFaultEvent, tick_period: f64) -> Result<(), RotorStageError> {
        event.fault.validate()?;
        if !(tick_period.is_finite() && tick_period > 0.0) {
            return Err(RotorStageError::TickPeriod(tick_period));
        }
        let bad_window = RotorStageError::Window { start: event.start, end: event.end };
        if !(event.start.is_finite() && event.start >= 0.0) || event.end.is_some_and(|e| !(e.is_finite() && e > event.start)) {
            return Err(bad_window);
        }
        let tick = |t: f64| (t / tick_period - EDGE_TOLERANCE).ceil().max(0.0) as u64;
        self.events.push((event.vehicle, tick(event.start), event.end.map(tick), event.fault));
        Ok(())
    }

    /// The fault vehicle `i` has over tick `k`, if any.
    pub fn fault_at(&self, i: usize, k: u64) -> Option<&RotorFault> {
        let active = |(v, start, end, _): &&(usize, u64, Option<u64>, RotorFault)| *v == i && k >= *start && end.is_none_or(|e| k < e);
        self.events.iter().find(active).map(|(.., fault)| fault)
    }

    /// The input fault (3.3) vehicle `i` (without rotors) has over tick `k`, if any.
    pub fn input_fault_at(&self, i: usize, k: u64) -> Option<&InputFault> {
        let active = |(v, start, end, _): &&(usize, u64, Option<u64>, InputFault)| *v == i && k >= *start && end.is_none_or(|e| k < e);
        self.inputs.iter().find(active).map(|(.., fault)| fault)
    }

    /// Vehicle `i`'s rotors, if it has any.
    fn rotors(&self, i: usize) -> Option<Rotors> {
        if self.vehicles.is_empty() {
            self.every
        } else {
            self.vehicles.get(i).copied().flatten()
        }
    }

    /// Vehicle `i`'s clip record so far (`None` before its first tick).
    pub fn saturation(&self, i: usize) -> Option<&SaturationLog> {
        self.logs.get(i).filter(|l| l.ticks > 0)
    }

    /// Commands that were not a 4-entry wrench, passed through unchanged (a misconfigured world).
    pub fn mismatched_inputs(&self) -> u64 {
        self.mismatched
    }
}

impl ActuatorStage for RotorActuators {
    fn actuate(&mut self, i: usize, k: u64, commanded: &[f64], applied: &mut [f64]) {
        let Some((mixer, clip)) = self.rotors(i) else {
            match self.input_fault_at(i, k) {
                Some(f) => f.apply(commanded, applied),
                None => applied.copy_from_slice(commanded),
            }
            return;
        };
        let Ok(wrench) = <&[f64; 4]>::try_from(commanded) else {
            self.mismatched += 1;
            applied.copy_from_slice(commanded);
            return;
        };
        let fault = self.fault_at(i, k).copied();
        let (thrusts, saturation) = deliver_thrusts(&mixer, &clip, fault.as_ref(), wrench);
        applied.copy_from_slice(&wrench_of_delivered(&mixer, fault.as_ref(), &thrusts));
        if self.logs.len() <= i {
            self.logs.resize(i + 1, SaturationLog::default());
        }
        self.logs[i].record(&saturation, &thrusts);
    }

    fn rotor_thrusts(&self, i: usize) -> Option<[f64; 4]> {
        self.saturation(i).map(|l| l.delivered)
    }

    fn saturation_total(&self, i: usize, period: f64) -> Option<SaturationTotal> {
        self.saturation(i).map(|log| log.total(period))
    }
}

#[cfg(test)]
#[path = "rotor_faults_tests.rs"]
mod tests;
