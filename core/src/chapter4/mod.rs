//! Chapter 4's dual-rate hierarchical FTMPC of one 6-DOF quadrotor (spec §3, lines 1432–2025)
//! as pure functions over explicit state.
//!
//! - [`inner`]: the inner adaptive rotation law (4.19)–(4.23) with ε, sampled at δ, with the
//!   radial torque saturation and Remark 4.2's reference derivatives.
//! - [`agent`]: the one agent tick by tick (`Chapter4Agent`): the outer LMPC (4.14) every Nδ
//!   (Chapter 5's outer layer and LMPC with one pinned reference, which is (4.14)), the feasible
//!   law (4.17)–(4.18) as fallback and as `controller.kind = "fallback"`, the adaptive laws
//!   (4.13), and the inner law every δ.
//! - the stability conditions (C1)–(C2) of Section 4.5.2 (spec §3.5) are `crate::conditions::chapter4`.
//!
//! Nothing here integrates the plant or reads a clock: the world holds the wrench over δ.

pub mod agent;
pub mod inner;

pub use agent::{Chapter4Agent, Chapter4Counters};
pub use inner::{InnerEstimate, InnerGains, InnerLaw};
