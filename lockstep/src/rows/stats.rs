//! The per-agent aggregates of `summary.json`: the tracking errors of a row and their extremes.

/// The four tracking errors of one agent at one tick.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Errors {
    /// ‖x_i − ξ₀ − Δ_i‖.
    pub form_err: f64,
    /// ‖ξ̂_i − ξ₀‖.
    pub xi_err: f64,
    /// ‖Ŝ_i − S₀‖_F.
    pub s_err: f64,
    /// ‖Δ̂_i − Δ_i‖.
    pub delta_err: f64,
}

impl From<Errors> for swarm_record::summary::Errors {
    fn from(e: Errors) -> Self {
        swarm_record::summary::Errors { form_err: e.form_err, xi_err: e.xi_err, s_err: e.s_err, delta_err: e.delta_err }
    }
}

impl Errors {
    pub(super) fn max(self, o: Errors) -> Errors {
        Errors {
            form_err: self.form_err.max(o.form_err),
            xi_err: self.xi_err.max(o.xi_err),
            s_err: self.s_err.max(o.s_err),
            delta_err: self.delta_err.max(o.delta_err),
        }
    }
}

/// Aggregates of one agent over the run.
#[derive(Debug, Clone, Default)]
pub struct AgentStats {
    /// At the agent's first row.
    pub initial: Errors,
    /// At its last row.
    pub last: Errors,
    /// The largest of each over the run.
    pub worst: Errors,
    /// Largest distance of u from its box.
    pub max_u_violation: f64,
    /// MPC instants.
    pub solves: u64,
    /// Instants that ended without a solution (fallback law applied).
    pub fallbacks: u64,
    /// Solves ended by the wall-clock `time_limit` (status `max_time`).
    pub max_time: u64,
    /// Wall time of each solve, µs.
    pub solve_us: Vec<f64>,
    /// Thread CPU time of each solve, µs.
    pub solve_cpu_us: Vec<f64>,
    /// Messages the agent sent (its last command's count).
    pub msgs_sent: u64,
    /// Messages it received.
    pub msgs_received: u64,
    /// Rows written.
    pub rows: u64,
    /// Rows with a non-finite error or input (`f64::max` would hide a NaN in `worst`).
    pub non_finite_rows: u64,
}
