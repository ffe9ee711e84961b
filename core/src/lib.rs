#![warn(missing_docs)]
//! Pure core of the swarm: the mathematics of Chapter 6 of the seed (Xu, 2024) with no IPC, no
//! processes and no clock. Process crates (`world`, `agent`, `coordinator`) are thin shells around it.
//!
//! Equation numbers in comments refer to the seed: B. Xu, *An Integrated Fault-tolerant Model
//! Predictive Control Framework for UAV Systems* (2024).

pub mod agent;
pub mod fallback;
pub mod faults;
pub mod graph;
pub mod integrate;
pub mod leader;
pub mod links;
pub mod metrics;
pub mod model;
pub mod mpc;
pub mod observer;
pub mod plant;
pub mod scenario;
pub mod sliding;

pub use scenario::{Scenario, ScenarioError};
