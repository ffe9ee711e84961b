//! Chapter 3: the adaptive fault-tolerant Lyapunov-based MPC of one nonlinear system of the
//! strict-feedback form (3.3), ẋ_r = f(x) + G(x)Θ⁻¹u_c + G(x)ϑ⁰ (spec §4).
//!
//! - [`TightenedSet`]: the command set Ω_uc of (3.4) from Ω_u and Assumption 3.2's bounds.
//! - [`AdaptiveLaws`]: the laws (3.12), integrated between samples on the agent's tick, with the
//!   projection onto Assumption 3.2's set (a scenario field, on by default: spec §0 item 9) and
//!   the optional σ-modification (reading (b) of γ, γ⁰).
//! - [`EstimatedModel`]: the prediction model (3.17c), the plant with Θ̂⁻¹ folded into G and ϑ̂⁰
//!   into f. With it the LMPC (3.17) *is* Chapter 6's LMPC (6.14) (`crate::mpc::Lmpc`) on the
//!   reference yᵈ = C₀ξ₀ and its derivatives C₀S₀ᵏξ₀ (spec §4.6), its Lyapunov row (3.17f) in
//!   the relative form (no slower than the feasible law, spec §4.2 caveats), and the feasible law
//!   (3.18)–(3.21) *is* (6.15) on it: v_c = Θ̂G⁻¹(v_cᵃ + v_cᵈ), saturated to Ω_uc.
//! - [`Chapter3Agent`]: the single vehicle tick by tick.

mod adaptive;
mod agent;
mod model;
mod sets;

pub use adaptive::{AdaptiveLaws, Estimates};
pub use agent::Chapter3Agent;
pub use model::EstimatedModel;
pub use sets::TightenedSet;

#[cfg(test)]
mod tests;
