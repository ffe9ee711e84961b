//! `[[disturbances]]`: what the environment does to a vehicle besides its actuators (Chapter 4's
//! variants, spec §3.7 C and D, whose magnitudes the seed never gives): a wind gust, an
//! external force in the earth frame, and a decreasing mass ("fuel consumption"). The world's
//! plant applies them (`swarm_core::environment`); no law reads this.

use serde::{Deserialize, Serialize};

use super::validate::{non_negative, positive, Check};
use super::{ModelSpec, Scenario, ScenarioError};

/// One disturbance on one vehicle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind", deny_unknown_fields)]
pub enum DisturbanceSpec {
    /// A 1 − cos force pulse in the earth frame on a 6-DOF vehicle:
    /// d(t) = peak·(1 − cos(2π(t − start)/duration))/2 over [start, start + duration], else 0.
    Gust {
        /// Vehicle, from 1.
        agent: usize,
        /// Start, s.
        start: f64,
        /// Length of the pulse, s.
        duration: f64,
        /// Peak force (x, y, z), N.
        peak: [f64; 3],
    },
    /// A linear mass loss of a 6-DOF vehicle: m(t) = m·(1 − fraction·clamp((t − start)/duration, 0, 1)).
    /// The inertia is left unchanged \[D\].
    MassLoss {
        /// Vehicle, from 1.
        agent: usize,
        /// Start, s.
        start: f64,
        /// Time over which `fraction` of the mass is lost, s.
        duration: f64,
        /// Fraction of the mass lost in total, in [0, 1).
        fraction: f64,
    },
}

impl DisturbanceSpec {
    /// The vehicle it acts on, from 1.
    pub fn agent(&self) -> usize {
        match *self {
            DisturbanceSpec::Gust { agent, .. } | DisturbanceSpec::MassLoss { agent, .. } => agent,
        }
    }
}

impl Scenario {
    /// Every `[[disturbances]]` entry names a 6-DOF vehicle and has a usable profile.
    pub(super) fn validate_disturbances(&self) -> Check {
        for (n, d) in self.disturbances.iter().enumerate() {
            let p = format!("disturbances[{n}]");
            let i = d.agent();
            if !(1..=self.n_agents()).contains(&i) || !matches!(self.agents[i - 1].model, ModelSpec::Quadrotor6Dof { .. }) {
                return Err(ScenarioError::invalid(format!("{p}.agent"), i, "must name a 6-DOF quadrotor of [[agents]] (from 1)"));
            }
            let (start, duration) = match *d {
                DisturbanceSpec::Gust { start, duration, peak, .. } => {
                    if let Some(c) = peak.iter().position(|v| !v.is_finite()) {
                        return Err(ScenarioError::invalid(format!("{p}.peak[{c}]"), peak[c], "must be finite"));
                    }
                    (start, duration)
                }
                DisturbanceSpec::MassLoss { start, duration, fraction, .. } => {
                    if !(0.0..1.0).contains(&fraction) {
                        return Err(ScenarioError::invalid(format!("{p}.fraction"), fraction, "must lie in [0, 1)"));
                    }
                    (start, duration)
                }
            };
            non_negative(&format!("{p}.start"), start)?;
            positive(&format!("{p}.duration"), duration)?;
        }
        Ok(())
    }
}
