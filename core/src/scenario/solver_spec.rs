//! The `[controller.solver]` table: clarabel's settings.

use serde::{Deserialize, Serialize};

/// clarabel settings; solver built once per agent, data updated in place.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverSpec {
    /// Absolute/relative gap and feasibility tolerance. Default 1e-8.
    #[serde(default = "d_tol")]
    pub tol: f64,
    /// Iteration limit. Default 50.
    #[serde(default = "d_iter")]
    pub max_iter: u32,
    /// Wall-clock time limit per solve, s. Default: none. `max_iter` bounds a solve (~2 ms for
    /// ch6); a wall-clock limit is reached only by a preempted or stopped process, and then
    /// decides a result of the lockstep by machine load (a run that hit it exits degraded).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_limit: Option<f64>,
    /// clarabel's iterative refinement of the KKT solves. Default true.
    #[serde(default = "d_true")]
    pub iterative_refinement: bool,
}

fn d_true() -> bool {
    true
}

fn d_tol() -> f64 {
    1e-8
}
fn d_iter() -> u32 {
    50
}

impl Default for SolverSpec {
    fn default() -> Self {
        SolverSpec { tol: d_tol(), max_iter: d_iter(), time_limit: None, iterative_refinement: true }
    }
}
