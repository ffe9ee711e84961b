//! The virtual leader ξ̇₀ = S₀ξ₀ (6.2), propagated exactly: ξ₀(t) = exp(S₀t)·ξ₀(0).

use nalgebra::{DMatrix, DVector};

use crate::scenario::LeaderSpec;

/// Leader with a cached one-tick transition matrix.
#[derive(Debug, Clone)]
pub struct Leader {
    /// S₀ of (6.2).
    pub s0: DMatrix<f64>,
    /// ξ₀(0), the leader's initial state.
    pub xi0: DVector<f64>,
    tick_dt: f64,
    phi_tick: DMatrix<f64>,
}

/// Row-major rows into a matrix.
pub fn matrix_from_rows(rows: &[Vec<f64>]) -> DMatrix<f64> {
    let n = rows.len();
    let m = rows.first().map_or(0, Vec::len);
    DMatrix::from_fn(n, m, |i, j| rows[i][j])
}

impl Leader {
    /// The leader of `[leader]`, with exp(S₀·tick_dt) precomputed for one tick of `tick_dt` seconds.
    pub fn new(spec: &LeaderSpec, tick_dt: f64) -> Self {
        let s0 = matrix_from_rows(&spec.s0);
        let phi_tick = (&s0 * tick_dt).exp();
        Leader { xi0: DVector::from_column_slice(&spec.xi0), s0, tick_dt, phi_tick }
    }

    /// ξ₀(t) in closed form.
    pub fn state_at(&self, t: f64) -> DVector<f64> {
        (&self.s0 * t).exp() * &self.xi0
    }

    /// ξ₀(t_k) for tick k: the same closed form, written so that a run's ticks are cheap and
    /// reproducible (no accumulated rounding from repeated one-tick products).
    pub fn state_at_tick(&self, k: u64) -> DVector<f64> {
        self.state_at(k as f64 * self.tick_dt)
    }

    /// One-tick transition exp(S₀·comm_dt).
    pub fn tick_transition(&self) -> &DMatrix<f64> {
        &self.phi_tick
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_closed_form_of_a_harmonic_oscillator() {
        // ẍ = −ω²x: x(t) = cos(ωt), ẋ = −ω sin(ωt).
        let w: f64 = 0.26;
        let spec = LeaderSpec { s0: vec![vec![0.0, 1.0], vec![-w * w, 0.0]], xi0: vec![1.0, 0.0] };
        let leader = Leader::new(&spec, 0.01);
        for k in [0u64, 1, 157, 3000] {
            let t = k as f64 * 0.01;
            let x = leader.state_at_tick(k);
            assert!((x[0] - (w * t).cos()).abs() < 1e-12, "t={t}");
            assert!((x[1] + w * (w * t).sin()).abs() < 1e-12, "t={t}");
        }
    }
}
