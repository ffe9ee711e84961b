//! The `[generate]` table: a topology, a formation and one follower template, expanded into
//! explicit agents and graph by `generate.rs`.

use serde::{Deserialize, Serialize};

use super::types::d_one;
use super::ModelSpec;

/// `[generate]`: builds `agents` and `graph` for `agents` followers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GenerateSpec {
    /// Number of followers M (`--agents` sets it).
    pub agents: usize,
    /// Communication topology.
    pub topology: TopologySpec,
    /// Formation displacements Δ_i (position part; velocity part zero).
    pub formation: FormationSpec,
    /// Nominal weight of every follower edge a_ij. Default 1.
    #[serde(default = "d_one")]
    pub weight: f64,
    /// Nominal weight of every pinning edge b_i. Default 1.
    #[serde(default = "d_one")]
    pub pinning_weight: f64,
    /// What every follower is.
    pub agent: AgentTemplate,
}

/// Generated topologies. Agent 1 is always pinned; edges run from parents to children.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind", deny_unknown_fields)]
pub enum TopologySpec {
    /// 1 → 2 → … → M.
    Chain,
    /// k-ary tree in breadth-first order: parent of i is (i − 2)/k + 1.
    Tree {
        /// Children per parent, k.
        arity: usize,
    },
    /// Seeded random spanning tree with bounded in-degree plus `extra_edges` random forward edges
    /// (from a lower to a higher number, so the graph stays acyclic and every in-degree ≤ `max_in_degree`).
    RandomTree {
        /// Largest in-degree of any agent.
        max_in_degree: usize,
        /// Forward edges added to the spanning tree.
        extra_edges: usize,
    },
    /// Directed ring 1 → 2 → … → M → 1 with agent 1 pinned.
    Ring,
}

/// Generated formations of position offsets around the leader, `spacing` metres apart.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind", deny_unknown_fields)]
pub enum FormationSpec {
    /// Along x, centred.
    Line {
        /// Distance between neighbouring positions, m.
        spacing: f64,
    },
    /// Row-major square-ish grid in the x–y plane, centred.
    Grid {
        /// Distance between neighbouring positions, m.
        spacing: f64,
    },
    /// Evenly on a circle in the x–y plane whose chord between neighbours is `spacing`.
    Circle {
        /// Distance between neighbouring positions, m.
        spacing: f64,
    },
    /// A V behind the leader: agent 1 at the tip, then alternating left/right.
    Wedge {
        /// Distance between neighbouring positions, m.
        spacing: f64,
    },
}

/// The follower every generated agent is; its initial state is the leader's initial state plus
/// its displacement, offset by `initial_offset` (position part) to give the controller work.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AgentTemplate {
    /// Dynamics of every agent.
    pub model: ModelSpec,
    /// Lower input bounds, length nu.
    pub u_min: Vec<f64>,
    /// Upper input bounds, length nu.
    pub u_max: Vec<f64>,
    /// Added to every agent's initial position, length n. Default zeros.
    #[serde(default)]
    pub initial_offset: Vec<f64>,
}
