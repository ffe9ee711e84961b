//! The closed set of models a scenario can name, dispatched statically to the model files.

use nalgebra::{DMatrix, DVector};
use thiserror::Error;

use super::{PlanarKinematic, StrictFeedback, ThirdOrderA, ThirdOrderB, ThirdOrderC, Uav, VirtualInputSet};
use crate::scenario::ModelSpec;

/// The dynamics of one follower, as its scenario's `ModelSpec` names it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FollowerModel {
    /// (6.75a).
    ThirdOrderA(ThirdOrderA),
    /// (6.75b).
    ThirdOrderB(ThirdOrderB),
    /// (6.75c).
    ThirdOrderC(ThirdOrderC),
    /// (6.80).
    Uav(Uav),
    /// (3.36): Chapter 3's planar UAV kinematics, ẋ = R(ψ)u.
    PlanarKinematic(PlanarKinematic),
}

/// A model a scenario can name that has no strict-feedback form (6.1) (the world still integrates
/// it, as a `PlantModel`).
#[derive(Debug, Clone, Copy, PartialEq, Error)]
#[error("model `{}` has no strict-feedback form (6.1)", .0.name())]
pub struct NotStrictFeedback(pub ModelSpec);

impl FollowerModel {
    /// The model of a scenario's `ModelSpec`, if it has the form (6.1) (Chapter 5's 6-DOF
    /// quadrotor has not).
    pub fn new(spec: ModelSpec) -> Result<Self, NotStrictFeedback> {
        Ok(match spec {
            ModelSpec::ThirdOrderA => FollowerModel::ThirdOrderA(ThirdOrderA),
            ModelSpec::ThirdOrderB => FollowerModel::ThirdOrderB(ThirdOrderB),
            ModelSpec::ThirdOrderC => FollowerModel::ThirdOrderC(ThirdOrderC),
            ModelSpec::Uav { mass, gravity } => FollowerModel::Uav(Uav { mass, gravity }),
            ModelSpec::PlanarKinematic => FollowerModel::PlanarKinematic(PlanarKinematic),
            ModelSpec::Quadrotor6Dof { .. } => return Err(NotStrictFeedback(spec)),
        })
    }

    /// The model Chapter 6's law is written against for a vehicle the world flies as `spec`:
    /// [`FollowerModel::new`], except that a 6-DOF quadrotor gives its translational part (6.80)
    /// with the same mass and gravity. Chapter 6's observer and LMPC then run as the outer layer
    /// over Chapter 5's onboard angle and rate layers (`chapter5.outer = "chapter6"`), whose
    /// setpoint is (F = m·g + u_F, φᵈ, θᵈ, ψᵈ): see [`ModelSpec::outer_thrust_offset`].
    pub fn outer_layer(spec: ModelSpec) -> Result<Self, NotStrictFeedback> {
        match spec {
            ModelSpec::Quadrotor6Dof { mass: Some(mass), gravity, .. } => Ok(FollowerModel::Uav(Uav { mass, gravity })),
            _ => FollowerModel::new(spec),
        }
    }
}

/// `m.call` on the model inside, whichever it is.
macro_rules! each {
    ($self:ident, $m:ident => $call:expr) => {
        match $self {
            FollowerModel::ThirdOrderA($m) => $call,
            FollowerModel::ThirdOrderB($m) => $call,
            FollowerModel::ThirdOrderC($m) => $call,
            FollowerModel::Uav($m) => $call,
            FollowerModel::PlanarKinematic($m) => $call,
        }
    };
}

forward_dynamics!(FollowerModel { ThirdOrderA, ThirdOrderB, ThirdOrderC, Uav, PlanarKinematic });

// Every method is forwarded, defaults included, so a model's own override is the one that runs.
impl StrictFeedback for FollowerModel {
    fn r(&self) -> usize {
        each!(self, m => m.r())
    }

    fn f(&self, x: &[f64]) -> DVector<f64> {
        each!(self, m => m.f(x))
    }

    fn g(&self, x: &[f64]) -> DMatrix<f64> {
        each!(self, m => m.g(x))
    }

    fn is_affine(&self) -> bool {
        each!(self, m => m.is_affine())
    }

    fn rhs_virtual(&self, x: &[f64], v: &[f64]) -> DVector<f64> {
        each!(self, m => m.rhs_virtual(x, v))
    }

    fn rhs_applied(&self, x: &[f64], u: &[f64]) -> DVector<f64> {
        each!(self, m => m.rhs_applied(x, u))
    }

    fn to_applied(&self, v: &[f64]) -> DVector<f64> {
        each!(self, m => m.to_applied(v))
    }

    fn virtual_set(&self, lo: &[f64], hi: &[f64]) -> VirtualInputSet {
        each!(self, m => m.virtual_set(lo, hi))
    }

    fn saturate_virtual(&self, v: &[f64], lo: &[f64], hi: &[f64]) -> DVector<f64> {
        each!(self, m => m.saturate_virtual(v, lo, hi))
    }

    fn virtual_input_weight(&self, r: &[f64]) -> (DMatrix<f64>, DVector<f64>) {
        each!(self, m => m.virtual_input_weight(r))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Dynamics;

    fn uav() -> FollowerModel {
        FollowerModel::new(ModelSpec::Uav { mass: 2.618, gravity: 9.81 }).expect("(6.1) form")
    }

    #[test]
    fn uav_virtual_round_trip() {
        let m = uav();
        let u = [1.3, 0.2, -0.3, 0.0];
        let w = m.to_virtual(&u);
        let back = m.to_applied(w.as_slice());
        for (a, b) in u.iter().zip(back.iter()) {
            assert!((a - b).abs() < 1e-12, "{u:?} vs {back:?}");
        }
    }

    #[test]
    fn uav_virtual_set_maps_inside_applied_bounds() {
        let m = uav();
        let (lo, hi) = ([-4.0, -0.5, -0.5, -0.1], [4.0, 0.5, 0.5, 0.1]);
        for v in [[30.0, -30.0, 50.0], [0.0, 0.0, 0.0], [-5.0, 5.0, 9.0], [3.0, 4.0, -2.0]] {
            let w = m.saturate_virtual(&v, &lo, &hi);
            let set = m.virtual_set(&lo, &hi);
            for (a, b) in &set.rows {
                let lhs: f64 = a.iter().zip(w.iter()).map(|(x, y)| x * y).sum();
                assert!(lhs <= b + 1e-9);
            }
            assert!(w.norm() <= set.balls[0] + 1e-9);
            let u = m.to_applied(w.as_slice());
            for c in 0..4 {
                assert!(u[c] >= lo[c] - 1e-9 && u[c] <= hi[c] + 1e-9, "{u:?}");
            }
        }
    }

    #[test]
    fn dimensions_of_every_model() {
        let dims = |s| {
            let m = FollowerModel::new(s).expect("(6.1) form");
            (m.n(), m.r(), m.nx(), m.nu(), m.is_affine())
        };
        assert_eq!(dims(ModelSpec::ThirdOrderA), (1, 3, 3, 1, false));
        assert_eq!(dims(ModelSpec::ThirdOrderC), (1, 3, 3, 1, false));
        assert_eq!(dims(ModelSpec::Uav { mass: 1.0, gravity: 9.81 }), (3, 2, 6, 4, true));
    }

    #[test]
    fn the_6dof_quadrotor_is_no_follower_model() {
        let spec = ModelSpec::Quadrotor6Dof {
            mass: None,
            inertia: None,
            gravity: 9.81,
            arm: 0.3,
            kappa: 0.02,
            thrust_bound: 28.8,
            euler_rates: Default::default(),
        };
        let err = FollowerModel::new(spec).expect_err("no (6.1) form");
        assert_eq!(err.to_string(), "model `quadrotor_6dof` has no strict-feedback form (6.1)");
    }

    #[test]
    fn the_uav_plant_rhs_matches_the_strict_feedback_form() {
        let m = uav();
        let (x, v) = ([1.0, -2.0, 3.0, 0.1, 0.2, -0.3], [0.5, -0.4, 10.1]);
        let mut out = [0.0; 6];
        m.rhs_virtual_into(&x, &v, &mut out);
        assert_eq!(out.as_slice(), m.rhs_virtual(&x, &v).as_slice());
    }
}
