//! Chapter 5's onboard layers (spec §2.4–§2.7) as pure functions over explicit state: the
//! distributed triple-layer FTMPC of four 6-DOF quadrotors (lines 2026–2633).
//!
//! - [`agent`]: one follower's outer layer tick by tick (`Chapter5Agent`): its in-neighbours'
//!   messages brought to t_k, the leader over the horizon, (5.19) or (5.14), the setpoint, (5.22)
//!   and the assumed inputs (5.21) of its next message.
//! - [`lmpc`]: the outer layer's LMPC (5.19) over the in-neighbours' assumed trajectories, with
//!   the feasible law (5.14) as fallback and the shifted assumed trajectory (5.21) to publish.
//! - [`outer`]: the outer translation layer's errors (5.8)–(5.9), the auxiliary/feasible law
//!   (5.14) and its saturated inversion into (u_F, ηᵈ), and the sampled adaptive laws (5.22).
//! - [`angle`]: the intermediate angle layer (5.25)–(5.26), desired body rates from ηᵈ.
//! - [`rate`]: the adaptive inner rate layer (5.27)–(5.29), torques from rate errors.
//!
//! The outer layer runs every δ = 0.1 s (§2.8); the angle and rate layers at the inner period
//! h_in ([`rate::DEFAULT_INNER_PERIOD`]). Nothing here integrates the plant or reads a clock:
//! the caller holds each command over its period (closed loops are in the tests).

pub mod agent;
pub mod angle;
pub mod lmpc;
pub mod outer;
pub mod rate;

#[cfg(test)]
mod loop_tests;

pub use agent::{Chapter5Agent, ReceivedPlan};
pub use angle::AngleLayer;
pub use outer::{OuterEstimate, OuterGains, OuterLayer};
pub use rate::{RateEstimate, RateGains, RateLayer, RateProjection};

/// f_ω(ω) = J⁻¹(ω × Jω) of (5.28), rad/s², for the principal inertia `j`.
pub fn gyroscopic(j: &[f64; 3], w: &[f64; 3]) -> [f64; 3] {
    let jw = [j[0] * w[0], j[1] * w[1], j[2] * w[2]];
    let cross = [w[1] * jw[2] - w[2] * jw[1], w[2] * jw[0] - w[0] * jw[2], w[0] * jw[1] - w[1] * jw[0]];
    std::array::from_fn(|k| cross[k] / j[k])
}

/// `x` clamped to [lo, hi]: the projection of a scalar estimate onto its interval (no panic on
/// a mis-ordered box, unlike `f64::clamp`; the upper bound wins).
fn project(x: f64, lo: f64, hi: f64) -> f64 {
    x.max(lo).min(hi)
}
