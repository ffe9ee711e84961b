//! Validation of `[graph]`: the dense `adjacency` or the sparse `edges`, the pinning gains, and
//! Assumption 6.4 (every agent reachable from the leader).

use super::validate::{finite_vec, non_negative, Check};
use super::{Scenario, ScenarioError};
use crate::graph::Graph;

impl Scenario {
    pub(super) fn validate_graph(&self) -> Check {
        let m = self.n_agents();
        let g = &self.graph;
        if !g.edges.is_empty() {
            if !g.adjacency.is_empty() {
                return Err(ScenarioError::invalid("graph.edges", g.edges.len(), "give graph.adjacency or graph.edges, not both"));
            }
            self.validate_sparse_edges()?;
        } else if !g.adjacency.is_empty() && g.adjacency.len() != m {
            return Err(ScenarioError::invalid("graph.adjacency", g.adjacency.len(), format!("must have {m} rows, one per agent")));
        }
        for (i, row) in g.adjacency.iter().enumerate() {
            finite_vec(&format!("graph.adjacency[{i}]"), row, m)?;
            // The field name is formatted only on failure: N² entries (10⁴ at N = 100, in every
            // process) made this loop most of a generated scenario's validation.
            for (j, w) in row.iter().enumerate().filter(|(_, w)| !(w.is_finite() && **w >= 0.0)) {
                non_negative(&format!("graph.adjacency[{i}][{j}]"), *w)?;
            }
            if let Some(&w) = row.get(i).filter(|w| **w != 0.0) {
                return Err(ScenarioError::invalid(format!("graph.adjacency[{i}][{i}]"), w, "self-loops are not allowed"));
            }
        }
        finite_vec("graph.pinning", &g.pinning, m)?;
        for (i, b) in g.pinning.iter().enumerate() {
            non_negative(&format!("graph.pinning[{i}]"), *b)?;
        }
        let lost = Graph::from_spec(g).unreachable_from_leader();
        if !lost.is_empty() {
            return Err(ScenarioError::invalid("graph", &lost, "these agents have no directed path from the leader (Assumption 6.4)"));
        }
        Ok(())
    }

    /// `graph.edges`: `[from, to, weight]` with agents in 1..=M, no self-loop, no edge twice.
    fn validate_sparse_edges(&self) -> Check {
        let m = self.n_agents();
        let mut seen = std::collections::HashSet::with_capacity(self.graph.edges.len());
        for (k, &(j, i, w)) in self.graph.edges.iter().enumerate() {
            let p = format!("graph.edges[{k}]");
            for (name, v) in [("from", j), ("to", i)] {
                if !(1..=m).contains(&v) {
                    return Err(ScenarioError::invalid(
                        format!("{p}.{name}"),
                        v,
                        format!("must be an agent, 1..={m} (the leader's edges are graph.pinning)"),
                    ));
                }
            }
            if i == j {
                return Err(ScenarioError::invalid(&p, [j, i], "self-loops are not allowed"));
            }
            non_negative(&format!("{p}.weight"), w)?;
            if !seen.insert((j, i)) {
                return Err(ScenarioError::invalid(&p, [j, i], "is listed twice"));
            }
        }
        Ok(())
    }
}
