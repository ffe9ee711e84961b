//! `[[agents]] model`: which dynamics a follower has, and the defaults of its fields.

use serde::{Deserialize, Serialize};

/// Which follower dynamics (6.1) an agent has.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind", deny_unknown_fields)]
pub enum ModelSpec {
    /// (6.75a): ẋ₃ = x₁x₂ + x₃ − x₁³ + u.
    ThirdOrderA,
    /// (6.75b): ẋ₃ = x₁ sin(x₂) + cos²(x₃) + u.
    ThirdOrderB,
    /// (6.75c) with the typo corrected (ẋ₁ = x₂, ẋ₂ = x₃ of agent 3 itself): ẋ₃ = −½(x₁ + x₂ − 1)²(x₃ − 1) + u.
    ThirdOrderC,
    /// (3.36): Chapter 3's planar UAV kinematics ẋ = R(ψ)u, state (ζ_x, ζ_y, ψ), input
    /// (v_x, v_y, ω_ψ) in the body frame (r = 1, n = 3, G = R(ψ)).
    PlanarKinematic,
    /// (6.80): translational quadrotor, state (ζ, v), inputs (u_F, φ, θ, ψ), F = m·g + u_F.
    Uav {
        /// Mass m, kg.
        mass: f64,
        /// Gravitational acceleration, m/s². Default 9.81.
        #[serde(default = "d_gravity")]
        gravity: f64,
    },
    /// (2.5) = (5.1): Chapter 5's 6-DOF quadrotor, state (ζ, v, η, ω) ∈ ℝ¹², applied input the
    /// wrench (F N, τ_φ, τ_θ, τ_ψ N·m) through four rotors (2.6)–(2.7). It has no strict-feedback
    /// form (6.1): the world integrates it, Chapter 6's law refuses it.
    #[serde(rename = "quadrotor_6dof")]
    Quadrotor6Dof {
        /// Mass m, kg. Default: Table 5.1's UAV of this agent's number (agents 1..=4).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        mass: Option<f64>,
        /// (Jxx, Jyy, Jzz), kg·m². Default: Table 5.1's UAV of this agent's number (agents 1..=4).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        inertia: Option<[f64; 3]>,
        /// Gravitational acceleration gᶻ, m/s². Default 9.81.
        #[serde(default = "d_gravity")]
        gravity: f64,
        /// Rotor arm length l of the mixer (2.6), m. Default 0.30486 (Table 4.1).
        #[serde(default = "d_arm")]
        arm: f64,
        /// Drag-to-thrust ratio κ = c_r / c_l of (2.7), m. Required: the seed never gives it.
        kappa: f64,
        /// Vehicle thrust bound F̄ (5.2), N; each rotor is clipped to [0, F̄/4]. Default 28.8.
        #[serde(default = "d_thrust_bound")]
        thrust_bound: f64,
        /// `full`: η̇ = W(η)ω (5.1c); `hover`: η̇ = ω, Chapter 4's (4.1b). Default `full`.
        #[serde(default, skip_serializing_if = "crate::model::sixdof::EulerRates::is_default")]
        euler_rates: crate::model::sixdof::EulerRates,
    },
}

fn d_gravity() -> f64 {
    9.81
}
fn d_arm() -> f64 {
    crate::rotor::ARM_LENGTH
}
fn d_thrust_bound() -> f64 {
    crate::rotor::THRUST_BOUND
}

impl ModelSpec {
    /// snake_case name, as the `kind` of the TOML table.
    pub fn name(&self) -> &'static str {
        match self {
            ModelSpec::ThirdOrderA => "third_order_a",
            ModelSpec::ThirdOrderB => "third_order_b",
            ModelSpec::ThirdOrderC => "third_order_c",
            ModelSpec::Uav { .. } => "uav",
            ModelSpec::PlanarKinematic => "planar_kinematic",
            ModelSpec::Quadrotor6Dof { .. } => "quadrotor_6dof",
        }
    }

    /// Whether the vehicle flies on rotors the world models (an actuator fault can hit them).
    pub fn has_rotors(&self) -> bool {
        matches!(self, ModelSpec::Quadrotor6Dof { .. })
    }

    /// What the vehicle's command adds to the u_F of Chapter 6's outer model
    /// ([`crate::model::FollowerModel::outer_layer`]): the hover thrust m·g of a 6-DOF
    /// quadrotor, whose command is the absolute thrust setpoint of its onboard layers; 0 for a
    /// model of the form (6.1), whose command is the outer model's own input.
    pub fn outer_thrust_offset(&self) -> f64 {
        match self {
            ModelSpec::Quadrotor6Dof { mass, gravity, .. } => mass.unwrap_or(f64::NAN) * gravity,
            _ => 0.0,
        }
    }

    /// This spec with the defaults that depend on the agent's number `agent` (from 1) filled in:
    /// a 6-DOF quadrotor's mass and inertia from Table 5.1 (agents 1..=4; others keep `None`).
    pub fn with_agent_defaults(self, agent: usize) -> ModelSpec {
        let ModelSpec::Quadrotor6Dof { mass, inertia, gravity, arm, kappa, thrust_bound, euler_rates } = self else { return self };
        let table = crate::model::SixDof::table_5_1(agent);
        ModelSpec::Quadrotor6Dof {
            mass: mass.or(table.map(|t| t.mass)),
            inertia: inertia.or(table.map(|t| t.inertia)),
            gravity,
            arm,
            kappa,
            thrust_bound,
            euler_rates,
        }
    }
}
