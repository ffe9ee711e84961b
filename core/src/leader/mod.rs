//! The virtual leader: what the world publishes as ξ₀(t_k) over the pinning edges, and what a
//! pinned agent may compute from a sample of it. One file per leader model; today's is the
//! linear exosystem (6.2), [`LinearLeader`].

mod linear;

use nalgebra::{DMatrix, DVector};

pub use linear::{waypoint_state, LinearLeader};

/// A leader trajectory on the tick grid t_k = k·comm_dt.
pub trait LeaderModel {
    /// Dimension of ξ₀.
    fn nx(&self) -> usize;

    /// ξ₀(t_k) for tick k (what the world step publishes).
    fn state_at_tick(&self, k: u64) -> DVector<f64>;

    /// ξ₀(t_k) from a sample `xi0` = ξ₀(t_j) taken `ticks` = k − j ticks earlier: how a pinned
    /// agent, which knows the leader model but not the time origin, brings a late or missing
    /// leader sample forward.
    fn extrapolate(&self, xi0: &[f64], ticks: u64) -> DVector<f64>;
}

/// Row-major rows into a matrix.
pub fn matrix_from_rows(rows: &[Vec<f64>]) -> DMatrix<f64> {
    let n = rows.len();
    let m = rows.first().map_or(0, Vec::len);
    DMatrix::from_fn(n, m, |i, j| rows[i][j])
}
