//! The `[chapter3]` table: Chapter 3's single-vehicle adaptive fault-tolerant LMPC (spec §4).
//! Its presence selects that law. The sliding gains λ, the decay rate c, k_s, Q, R, the horizon
//! and the solver are `[controller]`'s (the seed's (3.17) is (6.14) with the estimates folded
//! into the model); this table holds what Chapter 3 adds: the adaptive laws (3.12), Assumption
//! 3.2's set (which gives the tightened input set (3.4) and the projection's box) and the
//! initial estimates. The agent's `u_min`/`u_max` are the physical input set Ω_u (3.2).

use serde::{Deserialize, Serialize};

/// Chapter 3's gains and sets, one entry per input channel (n of them).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Chapter3Spec {
    /// kᵢ of the multiplicative law (3.12a), ≥ 0, per channel.
    pub k: Vec<f64>,
    /// k⁰ of the additive law (3.12b), ≥ 0, per channel.
    pub k0: Vec<f64>,
    /// ϑ̄ᵢ of Assumption 3.2: ϑᵢ ∈ [1/ϑ̄ᵢ, ϑ̄ᵢ], ≥ 1, per channel.
    pub theta_bar: Vec<f64>,
    /// ϑ̄⁰ᵢ of Assumption 3.2: |ϑ⁰ᵢ| ≤ ϑ̄⁰ᵢ, ≥ 0, per channel.
    pub offset_bar: Vec<f64>,
    /// Θ̂(0) \[D\]. Default ones.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theta_hat0: Option<Vec<f64>>,
    /// ϑ̂⁰(0) \[D\]. Default zeros.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset_hat0: Option<Vec<f64>>,
    /// γ of line 1332: analysis-only (Theorem 3.1's level ρ_ϑ) unless `leakage`. Default 0.01.
    #[serde(default = "d_gamma")]
    pub gamma: f64,
    /// γ⁰ of line 1332, the same for ϑ̂⁰. Default 0.01.
    #[serde(default = "d_gamma")]
    pub gamma0: f64,
    /// σ-modification \[D\] (reading (b) of spec §4.3): the laws gain −kγ(ϑ̂ − ϑ̂(0)) and
    /// −k⁰γ⁰(ϑ̂⁰ − ϑ̂⁰(0)). Default false (γ, γ⁰ analysis-only).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub leakage: bool,
    /// What `controller.kind = "fallback"` runs: the seed's comparison method 1, the
    /// certainty-equivalent auxiliary law (3.10) unsaturated (`unsaturated`, the default: the
    /// seed says it "tends to exceed the maximum allowable bounds"), or the saturated feasible
    /// law (3.18) (`saturated`). The LMPC's own fallback is always the saturated (3.18).
    #[serde(default, skip_serializing_if = "Auxiliary::is_default")]
    pub auxiliary: Auxiliary,
}

fn d_gamma() -> f64 {
    0.01
}

/// The baseline law of `controller.kind = "fallback"`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Auxiliary {
    /// (3.10) with Θ̂, ϑ̂⁰ (certainty equivalent), not clipped.
    #[default]
    Unsaturated,
    /// (3.18) with k_s = `controller.k_s`, clipped to the tightened set (3.4).
    Saturated,
}

impl Auxiliary {
    /// Whether this is the default (left out of the resolved scenario).
    pub fn is_default(&self) -> bool {
        *self == Auxiliary::default()
    }
}

/// How an input fault's `theta` is read (spec §4.3, D3.10).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FaultReading {
    /// Chapter 3's notation: Θ = diag(theta) is the *inverse* efficiency, u = Θ⁻¹u_c + ϑ⁰.
    #[default]
    Literal,
    /// `theta` is the efficiency: u = diag(theta)·u_c + ϑ⁰ (so Θ = 1/theta).
    Efficiency,
}

impl FaultReading {
    /// Whether this is the default (left out of the resolved scenario).
    pub fn is_default(&self) -> bool {
        *self == FaultReading::default()
    }
}

/// An input fault of Chapter 3's form (3.3) on one vehicle without rotors:
/// u = Θ⁻¹u_c + ϑ⁰ with Θ = diag(ϑᵢ) (the reading of `theta` per [`FaultReading`]).
#[derive(Debug, Clone, PartialEq)]
pub struct InputFault {
    /// Θ's diagonal in Chapter 3's notation (inverse efficiency), > 0.
    pub theta: Vec<f64>,
    /// ϑ⁰.
    pub offset: Vec<f64>,
}

impl InputFault {
    /// The fault of a `[[faults]] kind = "input"` entry.
    pub fn new(theta: &[f64], offset: &[f64], reading: FaultReading) -> InputFault {
        let theta = match reading {
            FaultReading::Literal => theta.to_vec(),
            FaultReading::Efficiency => theta.iter().map(|t| 1.0 / t).collect(),
        };
        InputFault { theta, offset: offset.to_vec() }
    }

    /// The healthy actuator: Θ = I, ϑ⁰ = 0.
    pub fn healthy(n: usize) -> InputFault {
        InputFault { theta: vec![1.0; n], offset: vec![0.0; n] }
    }

    /// u = Θ⁻¹u_c + ϑ⁰ into `applied` (channels beyond the fault's pass unchanged).
    pub fn apply(&self, commanded: &[f64], applied: &mut [f64]) {
        for (c, (a, uc)) in applied.iter_mut().zip(commanded).enumerate() {
            *a = match (self.theta.get(c), self.offset.get(c)) {
                (Some(t), Some(o)) => uc / t + o,
                _ => *uc,
            };
        }
    }
}
