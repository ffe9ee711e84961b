//! The `[chapter4]` table: Chapter 4's dual-rate hierarchical FTMPC of one quadrotor (spec §3).
//! Its presence selects the law (`Law::Chapter4`): the outer LMPC (4.14) every `timing.mpc_dt`
//! = Nδ on the translational model, the inner adaptive rotation law (4.22)–(4.23) every
//! `timing.comm_dt` = δ, both in the agent; its command is the wrench (u_F, u_τ) that the world
//! flies through the rotor mixer and the rotor faults (no onboard loop).

use serde::{Deserialize, Serialize};

/// Chapter 4's gains (Section 4.5.2, line 1960) and sets ((4.2)–(4.5), line 1958).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Chapter4Spec {
    /// λ_ζ of the sliding variable (4.9), 1/s, > 0.
    pub lambda_zeta: f64,
    /// c_ζ of (4.10) and the Lyapunov row (4.14f), 1/s, > 0.
    pub c_zeta: f64,
    /// k_ζ of the multiplicative law (4.13a), ≥ 0.
    pub k_zeta: f64,
    /// k⁰_ζ of the additive law (4.13b), ≥ 0.
    pub k_zeta_add: f64,
    /// λ_η of š_η = λ_η e_η + ε e_ω (4.19), > 0.
    pub lambda_eta: f64,
    /// c_η of the rotation law (4.22), > 0.
    pub c_eta: f64,
    /// k_η of the multiplicative laws (4.23a–c), ≥ 0.
    pub k_eta: f64,
    /// k⁰_η of the additive law (4.23d), ≥ 0.
    pub k_eta_add: f64,
    /// ε ∈ (0, 1], the singular-perturbation parameter.
    pub epsilon: f64,
    /// F̄ of (4.2), N: read as the command bound |u_F − m g| ≤ F̄ − ϑ̄_F0 (spec §3.1, D4.3).
    pub thrust_bound: f64,
    /// τ̄ of (4.2), N·m: ‖u_τ‖₂ ≤ τ̄ − ϑ̄_τ0, a radial saturation of (4.22) (D4.17).
    pub torque_bound: f64,
    /// η̄ of (4.3), rad: the tilt of ηʳ (ψʳ = 0) \[D\] 0.5 (D4.26).
    pub attitude_bound: f64,
    /// ϑ̄_F0 of Assumption 4.1 that tightens (4.5), N, ≥ 0. Default 0 (the command-bound
    /// reading: F̄ is already the bound on the command).
    #[serde(default)]
    pub bias_bound: f64,
    /// ϑ̄_τ0 of Assumption 4.1 that tightens (4.5), N·m, ≥ 0. Default 0.
    #[serde(default)]
    pub torque_bias_bound: f64,
    /// Θ̂_η(0): `inertia` (J, the spec's normalised reading of "diag(1, 1, 1)", D4.25) or
    /// `identity` (the literal diag(1, 1, 1) kg·m², unstable at δ = 0.02 s, spec §3.6).
    #[serde(default)]
    pub inner_init: InnerInit,
    /// The box of ϑ̂_ζ as multiples of m \[D\]. Default [0.5, 2].
    #[serde(default = "d_box")]
    pub outer_mult_box: [f64; 2],
    /// The box of Θ̂_η as multiples of J \[D\] (with `inner_init = "identity"`, of the unit
    /// initial value). Default [0.5, 2].
    #[serde(default = "d_box")]
    pub inner_mult_box: [f64; 2],
    /// Anti-windup \[D\]: the outer estimates ϑ̂_ζ, ϑ̂⁰_ζ hold over an outer period whose
    /// (u_F, ηʳ) was clipped to Ω_F or Ω_η ((4.13) is derived for the unsaturated law).
    /// Default false (the seed's laws as printed).
    #[serde(default)]
    pub anti_windup: bool,
    /// Bound of |ϑ̂⁰_ζ,k|, m/s² \[D\]. Default 5.
    #[serde(default = "d_add")]
    pub outer_add_bound: f64,
    /// Bound of |ϑ̂⁰_η,j|, rad/s² \[D\]. Default 30 (about twice the seed fault's 14.03).
    #[serde(default = "d_inner_add")]
    pub inner_add_bound: f64,
}

fn d_box() -> [f64; 2] {
    [0.5, 2.0]
}
fn d_add() -> f64 {
    5.0
}
fn d_inner_add() -> f64 {
    30.0
}

/// The initial value of the inner multiplicative estimate Θ̂_η(0).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InnerInit {
    /// Θ̂_η(0) = J (the nominal inertia; the spec's reading).
    #[default]
    Inertia,
    /// Θ̂_η(0) = diag(1, 1, 1) kg·m² (the literal print).
    Identity,
}
