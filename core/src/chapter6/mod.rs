//! Chapter 6's control law, the one the shipped scenarios fly: the adaptive distributed observer
//! (6.6)–(6.13), the Lyapunov-based MPC (6.14) with its feasible fallback law (6.15), the sliding
//! variable (6.14b) that both use, and `AgentCore`, which puts them together for one follower. The lockstep
//! reaches it only through its `ControlLaw` trait (`swarm_lockstep::law`), so another chapter's
//! law is a sibling module, not a change here.

pub mod agent;
pub mod fallback;
pub mod mpc;
pub mod observer;
pub mod sliding;
