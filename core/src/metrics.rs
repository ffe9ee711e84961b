//! Metrics of the output contract (README): errors per agent per tick, input violation, the
//! closed-loop cost J and percentiles.

use nalgebra::{DMatrix, DVector};

/// form_err = ‖x_i − ξ₀ − Δ_i‖ over the whole state.
pub fn form_err(x: &DVector<f64>, xi0: &DVector<f64>, delta: &DVector<f64>) -> f64 {
    (x - xi0 - delta).norm()
}

/// ‖a − b‖ (vectors) — xi_err, delta_err.
pub fn dist(a: &DVector<f64>, b: &DVector<f64>) -> f64 {
    (a - b).norm()
}

/// ‖Ŝ − S₀‖_F.
pub fn frobenius_dist(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).norm()
}

/// Euclidean distance from u to the box [lo, hi] (0 inside).
pub fn u_violation(u: &[f64], lo: &[f64], hi: &[f64]) -> f64 {
    u.iter()
        .zip(lo.iter().zip(hi))
        .map(|(u, (l, h))| {
            let d = (l - u).max(u - h).max(0.0);
            d * d
        })
        .sum::<f64>()
        .sqrt()
}

/// [`u_violation`] with Chapter 4's torque bound (4.2) too: the Euclidean norm of the box
/// violation and of ‖u[1..4]‖ − `torque_bound` where positive.
pub fn norm_violation(u: &[f64], lo: &[f64], hi: &[f64], torque_bound: f64) -> f64 {
    let norm = u.get(1..4).map_or(0.0, |t| t.iter().map(|v| v * v).sum::<f64>().sqrt());
    u_violation(u, lo, hi).hypot((norm - torque_bound).max(0.0))
}

/// ‖s‖²_Q + ‖u‖²_R with diagonal weights.
pub fn stage_cost(s: &DVector<f64>, q: &[f64], u: &[f64], r: &[f64]) -> f64 {
    let sq: f64 = s.iter().zip(q).map(|(s, q)| q * s * s).sum();
    let ur: f64 = u.iter().zip(r).map(|(u, r)| r * u * u).sum();
    sq + ur
}

/// The closed-loop cost J = Σ_i Σ_k (‖s_i‖²_Q + ‖u_i‖²_R)·δ at MPC instants, over the whole run
/// and from `settled_from` on.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ClosedLoopCost {
    /// J over the whole run.
    pub total: f64,
    /// J over t ≥ `settled_from`.
    pub settled: f64,
    /// Start of the settled part, s.
    pub settled_from: f64,
}

impl ClosedLoopCost {
    /// An empty cost whose settled part starts at `settled_from` seconds.
    pub fn new(settled_from: f64) -> Self {
        ClosedLoopCost { total: 0.0, settled: 0.0, settled_from }
    }

    /// Adds `stage`·`delta` (stage cost times MPC period δ) at time `t`.
    pub fn add(&mut self, t: f64, stage: f64, delta: f64) {
        self.total += stage * delta;
        if t >= self.settled_from - 1e-9 {
            self.settled += stage * delta;
        }
    }
}

/// Nearest-rank percentile (p in [0, 100]) of unsorted samples; NaN when empty.
pub fn percentile(samples: &[f64], p: f64) -> f64 {
    if samples.is_empty() {
        return f64::NAN;
    }
    let mut v = samples.to_vec();
    v.sort_by(f64::total_cmp);
    let rank = ((p / 100.0) * v.len() as f64).ceil().max(1.0) as usize;
    v[rank.min(v.len()) - 1]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chapter_4_s_torque_norm_bound_counts_inside_the_box() {
        let (lo, hi) = ([23.68, -2.0, -2.0, -2.0], [27.68, 2.0, 2.0, 2.0]);
        // Inside the box, outside ‖u_τ‖ ≤ 2: ‖(1.5, 1.5, 0)‖ − 2 = 0.1213.
        let v = norm_violation(&[25.0, 1.5, 1.5, 0.0], &lo, &hi, 2.0);
        assert!((v - (4.5f64.sqrt() - 2.0)).abs() < 1e-12 && u_violation(&[25.0, 1.5, 1.5, 0.0], &lo, &hi) == 0.0);
        assert_eq!(norm_violation(&[25.0, 1.0, 1.0, 0.0], &lo, &hi, 2.0), 0.0);
        // Both: the box's 0.32 and the norm's combine in quadrature.
        let both = norm_violation(&[28.0, 2.0, 2.0, 0.0], &lo, &hi, 2.0);
        assert!((both - 0.32f64.hypot(8f64.sqrt() - 2.0)).abs() < 1e-9, "{both}");
    }

    #[test]
    fn violation_is_zero_inside_and_distance_outside() {
        assert_eq!(u_violation(&[0.5, -1.0], &[-1.0, -1.0], &[1.0, 1.0]), 0.0);
        assert!((u_violation(&[4.0, -5.0], &[-1.0, -1.0], &[1.0, 1.0]) - 5.0).abs() < 1e-12);
    }

    #[test]
    fn percentiles_by_nearest_rank() {
        let v: Vec<f64> = (1..=100).map(f64::from).collect();
        assert_eq!(percentile(&v, 50.0), 50.0);
        assert_eq!(percentile(&v, 99.0), 99.0);
        assert_eq!(percentile(&v, 100.0), 100.0);
    }
}
