#![warn(missing_docs)]
//! Pure core of the swarm: the mathematics of the seed (Xu, 2024) with no IPC, no processes and
//! no clock: models (with Chapter 5's rotor mixer in `rotor`), leader, graph, link faults, scenario,
//! Chapter 5's onboard layers in `chapter5` and Chapter 6's law in `chapter6`.
//! Process crates (`world`, `agent`, `coordinator`) are thin shells around it.
//!
//! Equation numbers in comments refer to the seed: B. Xu, *An Integrated Fault-tolerant Model
//! Predictive Control Framework for UAV Systems* (2024).

pub mod chapter3;
pub mod chapter4;
pub mod chapter5;
pub mod chapter6;
pub mod conditions;
pub mod environment;
pub mod faults;
pub mod graph;
pub mod integrate;
pub mod leader;
pub mod links;
pub mod metrics;
pub mod model;
pub mod plant;
pub mod rotor;
pub mod scenario;

// Chapter 6's modules keep their paths (`swarm_core::observer`, ...).
pub use chapter6::{agent, fallback, mpc, observer, sliding};
pub use scenario::{Scenario, ScenarioError};
