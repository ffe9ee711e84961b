//! What Chapter 3's law needs (spec §4): one vehicle of the form (6.1) pinned to the leader (the
//! reference yᵈ), `[controller]`'s checks, and per channel the adaptive gains and Assumption
//! 3.2's set, whose tightened input set (3.4) must be non-empty and contain u_c = 0.

use super::validate::{finite_vec, non_negative, Check};
use super::{Scenario, ScenarioError};
use crate::chapter3::TightenedSet;
use crate::model::Dynamics;

impl Scenario {
    /// Chapter 3's checks; the first problem found is returned.
    pub fn validate_chapter3(&self) -> Check {
        let Some(c3) = &self.chapter3 else { return Ok(()) };
        if self.n_agents() != 1 {
            return Err(ScenarioError::invalid("agents", self.n_agents(), "Chapter 3's law is for one vehicle"));
        }
        if self.chapter5.is_some() || self.observer.is_some() {
            return Err(ScenarioError::invalid("chapter3", "with [chapter5] or [observer]", "Chapter 3's law has neither"));
        }
        if self.graph.pinning.first().is_none_or(|b| *b <= 0.0) {
            return Err(ScenarioError::invalid(
                "graph.pinning[0]",
                self.graph.pinning.first(),
                "the vehicle must hear the leader (its reference)",
            ));
        }
        self.validate_controller()?;
        self.validate_costs()?;
        let model = self
            .chapter6_model(0)
            .map_err(|e| ScenarioError::invalid("agents[0].model.kind", self.agents[0].model.name(), e.to_string()))?;
        let n = model.nu();
        for (name, v) in [("k", &c3.k), ("k0", &c3.k0), ("theta_bar", &c3.theta_bar), ("offset_bar", &c3.offset_bar)] {
            finite_vec(&format!("chapter3.{name}"), v, n)?;
            for (c, g) in v.iter().enumerate() {
                non_negative(&format!("chapter3.{name}[{c}]"), *g)?;
            }
        }
        for (c, t) in c3.theta_bar.iter().enumerate() {
            if *t < 1.0 {
                return Err(ScenarioError::invalid(format!("chapter3.theta_bar[{c}]"), t, "must be ≥ 1 (ϑ ∈ [1/ϑ̄, ϑ̄])"));
            }
        }
        if let Some(v) = &c3.theta_hat0 {
            finite_vec("chapter3.theta_hat0", v, n)?;
            if let Some(c) = v.iter().position(|t| *t <= 0.0) {
                return Err(ScenarioError::invalid(format!("chapter3.theta_hat0[{c}]"), v[c], "must be > 0"));
            }
        }
        if let Some(v) = &c3.offset_hat0 {
            finite_vec("chapter3.offset_hat0", v, n)?;
        }
        non_negative("chapter3.gamma", c3.gamma)?;
        non_negative("chapter3.gamma0", c3.gamma0)?;
        let a = &self.agents[0];
        let set = TightenedSet::new(&a.u_min, &a.u_max, &c3.theta_bar, &c3.offset_bar);
        for c in 0..n {
            if !(set.lo[c] < 0.0 && set.hi[c] > 0.0) {
                return Err(ScenarioError::invalid(
                    format!("chapter3.offset_bar[{c}]"),
                    c3.offset_bar[c],
                    format!("leaves a tightened set (3.4) [{}, {}] that does not contain u_c = 0", set.lo[c], set.hi[c]),
                ));
            }
        }
        Ok(())
    }
}
