//! The linear exosystem ξ̇₀ = S₀ξ₀ (6.2), propagated exactly: ξ₀(t) = exp(S₀t)·ξ₀(0).

use nalgebra::{DMatrix, DVector};

use super::{matrix_from_rows, LeaderModel};
use crate::observer::expm_scaled;
use crate::scenario::LeaderSpec;

/// The leader of `[leader]`: S₀ and ξ₀(0), on a tick grid of `tick_dt` seconds.
#[derive(Debug, Clone)]
pub struct LinearLeader {
    /// S₀ of (6.2).
    pub s0: DMatrix<f64>,
    /// ξ₀(0), the leader's initial state.
    pub xi0: DVector<f64>,
    tick_dt: f64,
    /// `[leader].waypoints`: (t, position) rows of a piecewise-linear path (empty: none).
    waypoints: Vec<[f64; 4]>,
}

impl LinearLeader {
    /// The leader of `[leader]` on ticks of `tick_dt` seconds (`timing.comm_dt`).
    pub fn new(spec: &LeaderSpec, tick_dt: f64) -> Self {
        LinearLeader {
            s0: matrix_from_rows(&spec.s0),
            xi0: DVector::from_column_slice(&spec.xi0),
            tick_dt,
            waypoints: spec.waypoints.clone(),
        }
    }

    /// ξ₀(t) in closed form: exp(S₀t)ξ₀(0), or on a waypoint path (position, the segment's
    /// velocity) over [t_j, t_{j+1}), the last point held at rest after the last time.
    pub fn state_at(&self, t: f64) -> DVector<f64> {
        match waypoint_state(&self.waypoints, t) {
            Some(xi) => DVector::from_row_slice(&xi),
            None => (&self.s0 * t).exp() * &self.xi0,
        }
    }
}

impl LeaderModel for LinearLeader {
    fn nx(&self) -> usize {
        self.xi0.len()
    }

    /// The same closed form at t_k, so that a run's ticks are cheap and reproducible (no
    /// accumulated rounding from repeated one-tick products).
    fn state_at_tick(&self, k: u64) -> DVector<f64> {
        self.state_at(k as f64 * self.tick_dt)
    }

    /// exp(S₀·(t_k − t_j))·ξ₀(t_j): the leader is autonomous and linear, and a pinned agent knows
    /// S₀ (the observer's own propagator, [`expm_scaled`]).
    fn extrapolate(&self, xi0: &[f64], ticks: u64) -> DVector<f64> {
        expm_scaled(&self.s0, ticks as f64 * self.tick_dt) * DVector::from_column_slice(xi0)
    }
}

/// (ζ, v) at `t` on the piecewise-linear path through `points` (rows (t, x, y, z)); None
/// without a path.
pub fn waypoint_state(points: &[[f64; 4]], t: f64) -> Option<[f64; 6]> {
    let last = points.last()?;
    let seg = points.windows(2).find(|w| t < w[1][0]);
    let Some([a, b]) = seg.map(|w| [w[0], w[1]]) else { return Some([last[1], last[2], last[3], 0.0, 0.0, 0.0]) };
    let v: [f64; 3] = std::array::from_fn(|c| (b[1 + c] - a[1 + c]) / (b[0] - a[0]));
    let s = (t - a[0]).max(0.0);
    Some([a[1] + s * v[0], a[2] + s * v[1], a[3] + s * v[2], v[0], v[1], v[2]])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn oscillator(w: f64) -> LinearLeader {
        LinearLeader::new(
            &LeaderSpec { s0: vec![vec![0.0, 1.0], vec![-w * w, 0.0]], xi0: vec![1.0, 0.0], output: None, waypoints: vec![] },
            0.01,
        )
    }

    #[test]
    fn matches_closed_form_of_a_harmonic_oscillator() {
        // ẍ = −ω²x: x(t) = cos(ωt), ẋ = −ω sin(ωt).
        let w: f64 = 0.26;
        let leader = oscillator(w);
        for k in [0u64, 1, 157, 3000] {
            let t = k as f64 * 0.01;
            let x = leader.state_at_tick(k);
            assert!((x[0] - (w * t).cos()).abs() < 1e-12, "t={t}");
            assert!((x[1] + w * (w * t).sin()).abs() < 1e-12, "t={t}");
        }
    }

    #[test]
    fn extrapolating_a_sample_follows_the_trajectory() {
        let leader = oscillator(0.26);
        let (j, k) = (40u64, 43u64);
        let ahead = leader.extrapolate(leader.state_at_tick(j).as_slice(), k - j);
        assert!((ahead - leader.state_at_tick(k)).norm() < 1e-12);
        assert_eq!(leader.nx(), 2);
    }

    #[test]
    fn a_waypoint_path_is_piecewise_linear_with_the_segment_s_velocity() {
        let p = [[0.0, 0.0, 0.0, 0.0], [2.0, 2.0, 0.0, 0.0], [4.0, 2.0, 4.0, 0.0]];
        assert_eq!(waypoint_state(&p, 1.0), Some([1.0, 0.0, 0.0, 1.0, 0.0, 0.0]));
        assert_eq!(waypoint_state(&p, 3.0), Some([2.0, 2.0, 0.0, 0.0, 2.0, 0.0]));
        assert_eq!(waypoint_state(&p, 5.0), Some([2.0, 4.0, 0.0, 0.0, 0.0, 0.0]));
        assert_eq!(waypoint_state(&[], 1.0), None);
    }
}
