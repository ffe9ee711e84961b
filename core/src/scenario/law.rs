//! Which law a scenario's agents run, read from its tables: one place for every process (the
//! agents, the coordinator's session, the in-process schedulers and validation) to dispatch on.

use super::{ModelSpec, OuterLaw, Scenario};
use crate::model::{FollowerModel, NotStrictFeedback};

/// The control law of a scenario's agents.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Law {
    /// Chapter 6's adaptive distributed observer and LMPC (`swarm_core::agent::AgentCore`),
    /// on the models of the form (6.1), or on the translational part of 6-DOF vehicles whose
    /// `[chapter5]` table says `outer = "chapter6"`.
    Chapter6,
    /// Chapter 5's outer translation layer (`swarm_core::chapter5::Chapter5Agent`).
    Chapter5,
    /// Chapter 3's single-vehicle adaptive FT-LMPC (`swarm_core::chapter3::Chapter3Agent`).
    Chapter3,
    /// Chapter 4's dual-rate law of one vehicle (`swarm_core::chapter4::Chapter4Agent`).
    Chapter4,
}

impl Scenario {
    /// The law the agents run: Chapter 3's when `[chapter3]` is present, Chapter 4's when
    /// `[chapter4]` is, Chapter 5's when `[chapter5]` is present with its default `outer`, else
    /// Chapter 6's (validation refuses two of these tables together).
    pub fn law(&self) -> Law {
        if self.chapter3.is_some() {
            return Law::Chapter3;
        }
        if self.chapter4.is_some() {
            return Law::Chapter4;
        }
        match &self.chapter5 {
            Some(c5) if c5.outer == OuterLaw::Chapter5 => Law::Chapter5,
            _ => Law::Chapter6,
        }
    }
}

impl Scenario {
    /// The model Chapter 6's law runs for agent `i` (from 0): its own (6.1) model, or with
    /// `[chapter5]` a 6-DOF vehicle's translational part (`FollowerModel::outer_layer`).
    pub fn chapter6_model(&self, i: usize) -> Result<FollowerModel, NotStrictFeedback> {
        let spec = self.agents.get(i).map_or(ModelSpec::ThirdOrderA, |a| a.model);
        if self.chapter5.is_some() {
            FollowerModel::outer_layer(spec)
        } else {
            FollowerModel::new(spec)
        }
    }
}
