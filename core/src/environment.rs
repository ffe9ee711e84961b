//! The environment of the world's plant (`[[disturbances]]`): the external force and the mass
//! each 6-DOF vehicle has at time t. A vehicle without a disturbance is integrated exactly as
//! before (the plant does not call in here for it).

use crate::scenario::{DisturbanceSpec, Scenario};

/// Every vehicle's disturbances, by vehicle (0-based).
#[derive(Debug, Clone, Default)]
pub struct Environment {
    by_vehicle: Vec<Vec<DisturbanceSpec>>,
}

/// What the environment does to one vehicle at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Conditions {
    /// External force in the earth frame, N.
    pub force: [f64; 3],
    /// The mass as a fraction of the nominal one.
    pub mass_factor: f64,
}

impl Environment {
    /// The scenario's `[[disturbances]]` (validated).
    pub fn from_scenario(s: &Scenario) -> Environment {
        let mut by_vehicle = vec![Vec::new(); s.n_agents()];
        for d in &s.disturbances {
            if let Some(v) = by_vehicle.get_mut(d.agent().wrapping_sub(1)) {
                v.push(*d);
            }
        }
        Environment { by_vehicle }
    }

    /// Whether vehicle `i` (0-based) has any disturbance.
    pub fn acts_on(&self, i: usize) -> bool {
        self.by_vehicle.get(i).is_some_and(|v| !v.is_empty())
    }

    /// Vehicle `i`'s conditions at time `t`.
    pub fn at(&self, i: usize, t: f64) -> Conditions {
        let mut c = Conditions { force: [0.0; 3], mass_factor: 1.0 };
        for d in self.by_vehicle.get(i).into_iter().flatten() {
            match *d {
                DisturbanceSpec::Gust { start, duration, peak, .. } if (start..=start + duration).contains(&t) => {
                    let shape = 0.5 * (1.0 - (2.0 * std::f64::consts::PI * (t - start) / duration).cos());
                    for (f, p) in c.force.iter_mut().zip(peak) {
                        *f += p * shape;
                    }
                }
                DisturbanceSpec::MassLoss { start, duration, fraction, .. } => {
                    c.mass_factor *= 1.0 - fraction * ((t - start) / duration).clamp(0.0, 1.0);
                }
                DisturbanceSpec::Gust { .. } => {}
            }
        }
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_gust_is_a_1_minus_cos_pulse_and_the_mass_falls_linearly() {
        let gust = DisturbanceSpec::Gust { agent: 1, start: 10.0, duration: 2.0, peak: [0.0, 1.0, 0.0] };
        let loss = DisturbanceSpec::MassLoss { agent: 1, start: 0.0, duration: 30.0, fraction: 0.1 };
        let env = Environment { by_vehicle: vec![vec![gust, loss], vec![]] };
        assert!(env.acts_on(0) && !env.acts_on(1) && !env.acts_on(2));
        assert_eq!(env.at(0, 9.99).force, [0.0; 3]);
        assert!((env.at(0, 11.0).force[1] - 1.0).abs() < 1e-12 && (env.at(0, 10.5).force[1] - 0.5).abs() < 1e-12);
        assert_eq!(env.at(0, 12.01).force, [0.0; 3]);
        assert!((env.at(0, 15.0).mass_factor - 0.95).abs() < 1e-12 && (env.at(0, 40.0).mass_factor - 0.9).abs() < 1e-12);
        assert_eq!(env.at(1, 11.0), Conditions { force: [0.0; 3], mass_factor: 1.0 });
    }
}
