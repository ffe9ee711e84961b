//! Chapter 5's gain rule (5.49): c = λ_min(C_ζ) = ε_η²·λ_min(C_η) = ε_ω²·λ_min(C_ω), with the
//! scaling factors ε_η = 0.5 and ε_ω = 0.378 of Section 5.5. Given c (the smallest c_ζ,i of the
//! scenario; the seed's c = 5), each agent's c_η,i and c_ω,i must be at least c/ε_η² = 20 and
//! c/ε_ω² = 35.0, which is how Table 5.3 was chosen.

use super::Condition;
use crate::scenario::Scenario;

/// ε_η of (5.49), Section 5.5 (analysis-only).
pub const EPS_ETA: f64 = 0.5;
/// ε_ω of (5.49), Section 5.5 (analysis-only).
pub const EPS_OMEGA: f64 = 0.378;

/// The smallest c_η and c_ω that (5.49) allows at c.
pub fn minimum_inner_gains(c: f64) -> (f64, f64) {
    (c / (EPS_ETA * EPS_ETA), c / (EPS_OMEGA * EPS_OMEGA))
}

/// One condition per agent and gain; none without `[chapter5]`'s outer gains.
pub fn rule_5_49(scenario: &Scenario) -> Vec<Condition> {
    let Some(c5) = &scenario.chapter5 else { return Vec::new() };
    let c = c5.c_zeta.iter().copied().fold(f64::INFINITY, f64::min);
    if !c.is_finite() {
        return Vec::new();
    }
    let (eta_min, omega_min) = minimum_inner_gains(c);
    let mut out = Vec::new();
    for (i, (ce, cw)) in c5.c_eta.iter().zip(&c5.c_omega).enumerate() {
        let a = i + 1;
        out.push(Condition::at_least(
            format!("rule_5_49_c_eta[{a}]"),
            "(5.49)",
            format!("c_η,{a} ≥ c/ε_η² with c = min c_ζ = {c}"),
            *ce,
            eta_min,
        ));
        out.push(Condition::at_least(
            format!("rule_5_49_c_omega[{a}]"),
            "(5.49)",
            format!("c_ω,{a} ≥ c/ε_ω² with c = min c_ζ = {c}"),
            *cw,
            omega_min,
        ));
    }
    out
}
