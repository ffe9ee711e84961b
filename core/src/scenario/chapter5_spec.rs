//! The `[chapter5]` and `[adaptation]` tables: Chapter 5's distributed triple-layer FTMPC
//! (spec §2). The presence of `[chapter5]` puts the angle (5.26) and adaptive rate (5.28)–(5.29)
//! layers on board each 6-DOF vehicle at `inner_period`; its `outer` field says which outer
//! translation layer the agents run: Chapter 5's LMPC (5.19) (the default), or Chapter 6's
//! observer and LMPC (6.14) on each vehicle's translational model (6.80) (`configs/ch6-6dof.toml`).

use serde::{Deserialize, Serialize};

/// Chapter 5's gains and sets. Per-agent lists have one entry per agent (Table 5.3's columns).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Chapter5Spec {
    /// Which outer translation layer the agents run. Default `chapter5`. With `chapter6` the
    /// fields marked "outer layer" below must be left out: `[observer]` and `[controller]` set
    /// Chapter 6's layer instead.
    #[serde(default, skip_serializing_if = "OuterLaw::is_default")]
    pub outer: OuterLaw,
    /// Outer layer: λᵢ of the sliding variable (5.9), > 0, per agent.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub lambda: Vec<f64>,
    /// Outer layer: c_ζ,i of (5.14) and the Lyapunov row (5.19g), > 0, per agent.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub c_zeta: Vec<f64>,
    /// c_η,i of the angle layer (5.26), > 0, per agent.
    pub c_eta: Vec<f64>,
    /// c_ω,i of the rate layer (5.28), > 0, per agent.
    pub c_omega: Vec<f64>,
    /// Outer layer: k_ζ of the multiplicative law (5.22a), ≥ 0 (Table 5.2's k_{v^m}).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k_zeta: Option<f64>,
    /// Outer layer: k⁰_ζ of the additive law (5.22b), ≥ 0 (Table 5.2's K_{v^a}).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k_zeta_add: Option<[f64; 3]>,
    /// Outer layer: kᵃ_ζ of the mismatch law (5.22c), ≥ 0 (Table 5.2's K_{v^r}).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k_zeta_mismatch: Option<[f64; 3]>,
    /// k_ω of the multiplicative rate law (5.29a), ≥ 0 (Table 5.2's K_{ω^m}).
    pub k_omega: [f64; 3],
    /// k⁰_ω of the additive rate law (5.29b, sign corrected), ≥ 0 (Table 5.2's K_{ω^e}).
    pub k_omega_add: [f64; 3],
    /// Outer layer: ϑ̄_F0,i of the tightened thrust set (5.4), N, ≥ 0, per agent:
    /// u_F ∈ [ϑ̄, F̄ − ϑ̄].
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub bias_bound: Vec<f64>,
    /// Ω_η: |φᵈ|, |θᵈ| ≤ `tilt_max`, rad. Default 0.5 ((6.81), spec §2.10).
    #[serde(default = "d_tilt")]
    pub tilt_max: f64,
    /// Ω_η: |ψᵈ| ≤ `yaw_max`, rad; ψᵈ = 0 is flown (spec §2.4). Default 0.1.
    #[serde(default = "d_yaw")]
    pub yaw_max: f64,
    /// Sample period of the onboard angle and rate layers, s: a whole multiple of
    /// `timing.world_dt` that divides `timing.comm_dt`, ≤ 0.005 advised (spec §0 item 3).
    /// Default 0.002.
    #[serde(default = "d_inner")]
    pub inner_period: f64,
    /// What an agent tells its out-neighbours it will do (the assumed inputs of its message).
    /// Default `shifted` ((5.21)).
    #[serde(default)]
    pub assumed_inputs: AssumedInputs,
    /// The box of the outer multiplicative estimate ϑ̂_ζ, as multiples of the vehicle's mass
    /// (ϑ_ζ = m/ϑ_cl, so [1, 1/ϑ̲_cl] holds every loss down to ϑ̲_cl) \[D\]. Default [0.5, 2].
    #[serde(default = "d_mult_box")]
    pub outer_mult_box: [f64; 2],
    /// Anti-windup \[D\]: the outer fault estimates ϑ̂_ζ, ϑ̂⁰_ζ hold over a period whose command
    /// saturates (thrust at the bound of (5.4), or the inversion clipped a tilt): (5.22) is
    /// derived for the unsaturated law, and a saturated input's shortfall is not a fault.
    /// Default true.
    #[serde(default = "d_true")]
    pub anti_windup: bool,
    /// Onboard torque allocation \[D\] (`swarm_core::rotor::allocation`): the torques are scaled
    /// into the rotors' nominal range [0, F̄/4], yaw first, keeping the collective thrust; false
    /// sends the unsaturated (5.28) to the rotors and lets the physical clip cut it. Default true.
    #[serde(default = "d_true")]
    pub torque_allocation: bool,
    /// Projection of the rate layer's estimates ϑ̂_ω, ϑ̂⁰_ω onto a box (`RateProjection`).
    /// Default true (spec §0 item 3: without it the estimates wind up at slow inner rates).
    #[serde(default = "d_true")]
    pub inner_projection: bool,
}

pub(super) fn d_tilt() -> f64 {
    0.5
}
pub(super) fn d_yaw() -> f64 {
    0.1
}
pub(super) fn d_mult_box() -> [f64; 2] {
    [0.5, 2.0]
}
fn d_inner() -> f64 {
    0.002
}
fn d_true() -> bool {
    true
}

/// The outer translation layer of a `[chapter5]` run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OuterLaw {
    /// Chapter 5's LMPC (5.19) over the in-neighbours' assumed trajectories.
    #[default]
    Chapter5,
    /// Chapter 6's adaptive distributed observer (6.6)–(6.13) and LMPC (6.14) on the vehicle's
    /// translational model (6.80); the agents exchange observer estimates every `comm_dt`.
    Chapter6,
}

impl OuterLaw {
    /// Whether this is the default (left out of the resolved scenario).
    pub fn is_default(&self) -> bool {
        *self == OuterLaw::default()
    }
}

/// The assumed inputs an agent publishes for t_{k+1}.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AssumedInputs {
    /// (5.21): its optimum from t_k shifted one period, the last input held.
    #[default]
    Shifted,
    /// The input it applies over [t_k, t_{k+1}) held over the horizon (spec §0 item 6).
    Held,
}

/// Which estimators run (the seed's comparison "without adaptive fault estimation", §2.10).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AdaptationSpec {
    /// false freezes the four fault-parameter estimators (ϑ̂_ζ, ϑ̂⁰_ζ, ϑ̂_ω, ϑ̂⁰_ω) at their
    /// initial values. Default true.
    #[serde(default = "d_true")]
    pub enabled: bool,
    /// With `enabled = false`, freeze the mismatch estimator ϑ̂ᵃ_ζ too (the variant that
    /// freezes all five). Default false.
    #[serde(default)]
    pub freeze_mismatch: bool,
    /// Chapter 3: project Θ̂ and ϑ̂⁰ onto Assumption 3.2's set after every step of (3.12)
    /// (spec §0 item 9: at δ = 0.2 s the unprojected gradient laws drive the sampled loop past
    /// its stability limit). Default true.
    #[serde(default = "d_true", skip_serializing_if = "is_true")]
    pub projection: bool,
}

fn is_true(b: &bool) -> bool {
    *b
}

impl AdaptationSpec {
    /// Whether every estimator adapts (the default, left out of the resolved scenario).
    pub fn is_default(&self) -> bool {
        *self == AdaptationSpec::default()
    }
}

impl Default for AdaptationSpec {
    fn default() -> Self {
        AdaptationSpec { enabled: true, freeze_mismatch: false, projection: true }
    }
}
