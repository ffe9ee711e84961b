//! The closed set of models the world's plant integrates: every [`FollowerModel`] (the form
//! (6.1) of Chapter 6's law) and Chapter 5's 6-DOF quadrotor [`SixDof`], which has no such form.
//! The plant needs [`Dynamics`] only, so it takes any of them; a law that needs (6.1) asks
//! [`FollowerModel::new`], which refuses the 6-DOF quadrotor.

use super::{FollowerModel, SixDof};
use crate::scenario::ModelSpec;

/// The dynamics the world integrates for one vehicle, as its scenario's `ModelSpec` names it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PlantModel {
    /// A model of the strict-feedback form (6.1).
    Follower(FollowerModel),
    /// (2.5) = (5.1), input the wrench (F, τ_φ, τ_θ, τ_ψ).
    SixDof(SixDof),
}

impl PlantModel {
    /// The model of a scenario's `ModelSpec`. A 6-DOF quadrotor's mass and inertia come filled
    /// in on a resolved scenario (`ModelSpec::with_agent_defaults`); missing ones are NaN, which
    /// validation refuses before any plant is built.
    pub fn new(spec: ModelSpec) -> Self {
        match spec {
            ModelSpec::Quadrotor6Dof { mass, inertia, gravity, euler_rates, .. } => PlantModel::SixDof(SixDof {
                mass: mass.unwrap_or(f64::NAN),
                inertia: inertia.unwrap_or([f64::NAN; 3]),
                gravity,
                euler: euler_rates,
            }),
            _ => match FollowerModel::new(spec) {
                Ok(m) => PlantModel::Follower(m),
                // Unreachable: every other spec has the form (6.1).
                Err(_) => {
                    PlantModel::SixDof(SixDof { mass: f64::NAN, inertia: [f64::NAN; 3], gravity: f64::NAN, euler: Default::default() })
                }
            },
        }
    }
}

impl PlantModel {
    /// Dimension of the leader state ξ₀ and of the displacement Δᵢ this vehicle tracks: its
    /// state for a model of the form (6.1), the translational (ζ, v) for the 6-DOF quadrotor
    /// (Chapter 5's leader (5.53) and formation are positions and velocities).
    pub fn reference_dim(&self) -> usize {
        match self {
            PlantModel::Follower(m) => super::Dynamics::nx(m),
            PlantModel::SixDof(_) => 6,
        }
    }
}

forward_dynamics!(PlantModel { Follower, SixDof });

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Dynamics;

    fn six_dof(agent: usize) -> ModelSpec {
        let spec = ModelSpec::Quadrotor6Dof {
            mass: None,
            inertia: None,
            gravity: 9.81,
            arm: 0.30486,
            kappa: 0.02,
            thrust_bound: 28.8,
            euler_rates: Default::default(),
        };
        spec.with_agent_defaults(agent)
    }

    #[test]
    fn a_6dof_spec_is_table_5_1_s_uav_of_its_agent() {
        assert_eq!(PlantModel::new(six_dof(2)), PlantModel::SixDof(SixDof::table_5_1(2).expect("UAV 2")));
        let m = PlantModel::new(six_dof(1));
        assert_eq!((m.n(), m.nx(), m.nu()), (3, 12, 4));
        // Hover: F = m·g holds every state still.
        let mut dx = [1.0; 12];
        m.rhs_virtual_into(&[0.0; 12], &[2.62 * 9.81, 0.0, 0.0, 0.0], &mut dx);
        assert!(dx.iter().all(|d| d.abs() < 1e-12), "{dx:?}");
    }

    #[test]
    fn a_follower_spec_integrates_as_its_follower_model() {
        let spec = ModelSpec::Uav { mass: 2.618, gravity: 9.81 };
        let (p, f) = (PlantModel::new(spec), FollowerModel::new(spec).expect("(6.1) form"));
        let (x, u) = ([1.0, -2.0, 3.0, 0.1, 0.2, -0.3], [0.5, 0.1, -0.1, 0.0]);
        let (mut a, mut b) = ([0.0; 6], [0.0; 6]);
        p.rhs_virtual_into(&x, p.to_virtual(&u).as_slice(), &mut a);
        f.rhs_virtual_into(&x, f.to_virtual(&u).as_slice(), &mut b);
        assert_eq!((a, p.nx(), p.nu()), (b, f.nx(), f.nu()));
    }

    #[test]
    fn agents_beyond_table_5_1_keep_no_default() {
        let ModelSpec::Quadrotor6Dof { mass, inertia, .. } = six_dof(5) else { panic!("a 6-DOF spec") };
        assert_eq!((mass, inertia), (None, None));
        let PlantModel::SixDof(m) = PlantModel::new(six_dof(5)) else { panic!("a 6-DOF plant") };
        assert!(m.mass.is_nan());
    }
}
