//! An exact shortcut past clarabel for the convex program (6.14).
//!
//! (6.14) is min ½VᵀPV + qᵀV subject to the Lyapunov row (6.14h) a·v_0 ≤ b and the
//! virtual-input set (6.14g) of every period, with P ≻ 0. At most instants of Chapter 6 no
//! constraint but (6.14h) is active, so the optimum is the minimiser of the cost alone or the
//! minimiser on the hyperplane a·v_0 = b. Both come from one Cholesky factor of P. In the
//! transient the thrust balls ‖w_k‖ ≤ w_max bind instead: their multipliers solve a small
//! secular equation (Newton, as for a trust-region step). A candidate is
//! returned only when it passes the KKT conditions of the whole convex program (stationarity,
//! primal feasibility of every row and ball, a multiplier ≥ 0, complementarity); such a point IS
//! the optimum, so clarabel may be skipped. Otherwise the caller solves with clarabel.

use nalgebra::{Cholesky, DMatrix, DVector, Dyn};

use crate::model::VirtualInputSet;

/// Relative tolerance of the KKT check (clarabel itself stops at 1e-8).
pub(super) const KKT_TOL: f64 = 1e-9;
/// Newton steps on the ball multipliers before the shortcut gives up.
const NEWTON_STEPS: usize = 30;

/// The minimiser found by the shortcut.
#[derive(Debug, Clone, PartialEq)]
pub struct ShortcutSolution {
    /// V = (v_0, …, v_{N−1}).
    pub v: Vec<f64>,
    /// Multiplier of the Lyapunov row (6.14h): 0 when the row is inactive.
    pub mu: f64,
}

/// The factor of a fixed P, reused at every instant when P does not change.
pub struct Factor {
    pub(super) chol: Cholesky<f64, Dyn>,
    pub(super) p: DMatrix<f64>,
}

impl Factor {
    /// Cholesky of P; `None` when P is not positive definite (then clarabel decides).
    pub fn new(p: &DMatrix<f64>) -> Option<Self> {
        Cholesky::new(p.clone()).map(|chol| Factor { chol, p: p.clone() })
    }

    /// Whether this factor belongs to `p` (P changes per instant for a non-affine model).
    pub fn is_of(&self, p: &DMatrix<f64>) -> bool {
        self.p == *p
    }
}

/// The optimum of (6.14) if no constraint, only the Lyapunov row (6.14h), or only thrust balls
/// are active there (the caller then tries the working set of `active_set`, then clarabel).
/// `a` and `b` are the row's (normalised) coefficients on v_0 and right-hand side; `n` the
/// dimension of one virtual input.
pub fn solve(factor: &Factor, q: &DVector<f64>, a: &DVector<f64>, b: f64, set: &VirtualInputSet, n: usize) -> Option<ShortcutSolution> {
    let nv = q.len();
    let free = -factor.chol.solve(q);
    let row_free = a.dot(&free.rows(0, n));
    if row_free <= b {
        // Minimiser of the cost alone: optimal if it satisfies every constraint (all multipliers 0).
        return accept(factor, q, a, b, set, n, free.clone(), 0.0, &[]).or_else(|| on_balls(factor, q, a, b, set, n, &free));
    }
    // (6.14h) active: V = V_free − μ P⁻¹ā with ā = (a, 0, …, 0) and μ from a·v_0 = b, μ > 0.
    let mut a_full = DVector::zeros(nv);
    a_full.rows_mut(0, n).copy_from(a);
    let pa = factor.chol.solve(&a_full);
    let curvature = a_full.dot(&pa);
    if curvature <= 0.0 || !curvature.is_finite() {
        return None;
    }
    let mu = (row_free - b) / curvature;
    accept(factor, q, a, b, set, n, free - pa * mu, mu, &[])
}

/// A KKT multiplier: ≥ 0 and not NaN.
pub(super) fn is_multiplier(m: f64) -> bool {
    m >= 0.0
}

pub(super) fn norm(w: &[f64]) -> f64 {
    w.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// The optimum with (6.14h) inactive and balls active: starting from the periods where the free
/// minimiser leaves its ball, a period whose ball the result still leaves is added (at most N
/// passes). For the active set the multipliers come from [`ball_multipliers`].
fn on_balls(
    factor: &Factor,
    q: &DVector<f64>,
    a: &DVector<f64>,
    b: f64,
    set: &VirtualInputSet,
    n: usize,
    free: &DVector<f64>,
) -> Option<ShortcutSolution> {
    let radius = set.balls.iter().copied().fold(f64::INFINITY, f64::min);
    if !radius.is_finite() {
        return None;
    }
    let outside = |v: &DVector<f64>| -> Vec<usize> {
        v.as_slice().chunks(n).enumerate().filter(|(_, w)| norm(w) >= radius).map(|(k, _)| k).collect()
    };
    let mut active = outside(free);
    for _ in 0..free.len() / n {
        if active.is_empty() {
            return None;
        }
        let (v, mu) = ball_multipliers(factor, q, n, radius, &active)?;
        let more: Vec<usize> = outside(&v).into_iter().filter(|k| !active.contains(k)).collect();
        if more.is_empty() {
            let balls: Vec<(usize, f64)> = active.iter().copied().zip(mu.iter().copied()).collect();
            return accept(factor, q, a, b, set, n, v, 0.0, &balls);
        }
        active.extend(more);
        active.sort_unstable();
    }
    None
}

/// V(μ) = −(P + Σ μ_k E_kᵀE_k)⁻¹q with 1/w_max − 1/‖w_k(μ)‖ = 0 for every k in `active`, by
/// Newton from μ = 0 (the secular equation of a trust-region step, nearly linear in μ).
fn ball_multipliers(factor: &Factor, q: &DVector<f64>, n: usize, radius: f64, active: &[usize]) -> Option<(DVector<f64>, DVector<f64>)> {
    let mut mu = DVector::<f64>::zeros(active.len());
    for _ in 0..NEWTON_STEPS {
        let mut h = factor.p.clone();
        for (i, &k) in active.iter().enumerate() {
            for c in k * n..(k + 1) * n {
                h[(c, c)] += mu[i];
            }
        }
        let chol = Cholesky::new(h)?;
        let v = -chol.solve(q);
        let norms: Vec<f64> = active.iter().map(|&k| norm(&v.as_slice()[k * n..(k + 1) * n])).collect();
        let phi = DVector::from_iterator(active.len(), norms.iter().map(|r| 1.0 / radius - 1.0 / r));
        if phi.amax() * radius <= 1e-14 {
            return Some((v, mu));
        }
        // ∂φ_i/∂μ_j = w_i·∂w_i/∂μ_j / ‖w_i‖³ with ∂V/∂μ_j = −H⁻¹E_jᵀw_j.
        let mut jac = DMatrix::zeros(active.len(), active.len());
        for (j, &kj) in active.iter().enumerate() {
            let mut e = DVector::zeros(q.len());
            e.rows_mut(kj * n, n).copy_from(&v.rows(kj * n, n));
            let dv = -chol.solve(&e);
            for (i, &ki) in active.iter().enumerate() {
                jac[(i, j)] = v.rows(ki * n, n).dot(&dv.rows(ki * n, n)) / norms[i].powi(3);
            }
        }
        let step = jac.lu().solve(&phi)?;
        mu -= step;
        mu.iter_mut().for_each(|m| *m = m.max(0.0));
    }
    None
}

/// The candidate if it satisfies the KKT conditions of (6.14) with multiplier `mu` on (6.14h),
/// multiplier μ_k on ‖w_k‖² ≤ w_max² (times 2) for the `balls` (k, μ_k), zero on every other one.
#[allow(clippy::too_many_arguments)] // the program's data, passed as it is held.
fn accept(
    factor: &Factor,
    q: &DVector<f64>,
    a: &DVector<f64>,
    b: f64,
    set: &VirtualInputSet,
    n: usize,
    v: DVector<f64>,
    mu: f64,
    balls: &[(usize, f64)],
) -> Option<ShortcutSolution> {
    if !is_multiplier(mu) || balls.iter().any(|(_, m)| !is_multiplier(*m)) || v.iter().any(|x| !x.is_finite()) {
        return None;
    }
    // Stationarity P V + q + μ ā + Σ μ_k E_kᵀw_k = 0, relative to the size of the data.
    let mut residual = &factor.p * &v + q;
    let mut head = residual.rows_mut(0, n);
    head += a * mu;
    for &(k, m) in balls {
        let mut blk = residual.rows_mut(k * n, n);
        blk += v.rows(k * n, n) * m;
    }
    let scale = 1.0 + q.amax() + factor.p.amax() * v.amax();
    if residual.amax() > KKT_TOL * scale {
        return None;
    }
    // Primal feasibility and complementarity of (6.14h).
    let row = a.dot(&v.rows(0, n));
    let row_tol = KKT_TOL * (1.0 + b.abs());
    if row > b + row_tol || (mu > 0.0 && (row - b).abs() > row_tol) {
        return None;
    }
    // Primal feasibility of the virtual-input set (6.14g) for every period; complementarity of
    // the active balls (on the sphere up to the tolerance).
    let feasible = v.as_slice().chunks(n).enumerate().all(|(k, w)| {
        let on_ball = balls.iter().any(|(j, _)| *j == k);
        inside(set, w, on_ball)
    });
    if !feasible {
        return None;
    }
    Some(ShortcutSolution { v: v.as_slice().to_vec(), mu })
}

/// Whether w satisfies every row and ball of the set exactly (no tolerance: a point on or past a
/// boundary goes to clarabel, whose multiplier there may be non-zero), except that with
/// `on_ball` it must lie on the sphere of the smallest ball up to the tolerance.
fn inside(set: &VirtualInputSet, w: &[f64], on_ball: bool) -> bool {
    let rows = set.rows.iter().all(|(a, rhs)| a.iter().zip(w).map(|(x, y)| x * y).sum::<f64>() < *rhs);
    let r = norm(w);
    let radius = set.balls.iter().copied().fold(f64::INFINITY, f64::min);
    let balls = if on_ball { (r - radius).abs() <= KKT_TOL * radius } else { r < radius };
    rows && balls
}
