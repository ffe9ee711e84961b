//! An exact shortcut past clarabel for the convex program (6.14).
//!
//! (6.14) is min ½VᵀPV + qᵀV subject to the Lyapunov row (6.14h) a·v_0 ≤ b and the
//! virtual-input set (6.14g) of every period, with P ≻ 0. At most instants of Chapter 6 no
//! constraint but (6.14h) is active, so the optimum is the minimiser of the cost alone or the
//! minimiser on the hyperplane a·v_0 = b. Both come from one Cholesky factor of P. A candidate is
//! returned only when it passes the KKT conditions of the whole convex program (stationarity,
//! primal feasibility of every row and ball, a multiplier ≥ 0, complementarity); such a point IS
//! the optimum, so clarabel may be skipped. Otherwise the caller solves with clarabel.

use nalgebra::{Cholesky, DMatrix, DVector, Dyn};

use crate::model::VirtualInputSet;

/// Relative tolerance of the KKT check (clarabel itself stops at 1e-8).
const KKT_TOL: f64 = 1e-9;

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
    chol: Cholesky<f64, Dyn>,
    p: DMatrix<f64>,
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

/// The optimum of (6.14) if no constraint or only the Lyapunov row (6.14h) is active there.
/// `a` and `b` are the row's (normalised) coefficients on v_0 and right-hand side; `n` the
/// dimension of one virtual input.
pub fn solve(factor: &Factor, q: &DVector<f64>, a: &DVector<f64>, b: f64, set: &VirtualInputSet, n: usize) -> Option<ShortcutSolution> {
    let nv = q.len();
    let free = -factor.chol.solve(q);
    let row_free = a.dot(&free.rows(0, n));
    if row_free <= b {
        // Minimiser of the cost alone: optimal if it satisfies every constraint (all multipliers 0).
        return accept(factor, q, a, b, set, n, free, 0.0);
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
    accept(factor, q, a, b, set, n, free - pa * mu, mu)
}

/// The candidate if it satisfies the KKT conditions of (6.14) with multiplier `mu` on (6.14h)
/// and zero on every other constraint.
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
) -> Option<ShortcutSolution> {
    if !(mu >= 0.0) || v.iter().any(|x| !x.is_finite()) {
        return None;
    }
    // Stationarity P V + q + μ ā = 0, relative to the size of the data.
    let mut residual = &factor.p * &v + q;
    let mut head = residual.rows_mut(0, n);
    head += a * mu;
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
    // Primal feasibility of the virtual-input set (6.14g) for every period (multipliers 0).
    if !v.as_slice().chunks(n).all(|w| inside(set, w)) {
        return None;
    }
    Some(ShortcutSolution { v: v.as_slice().to_vec(), mu })
}

/// Whether w satisfies every row and ball of the set exactly (no tolerance: a point on or past a
/// boundary goes to clarabel, whose multiplier there may be non-zero).
fn inside(set: &VirtualInputSet, w: &[f64]) -> bool {
    let rows = set.rows.iter().all(|(a, rhs)| a.iter().zip(w).map(|(x, y)| x * y).sum::<f64>() < *rhs);
    let norm2: f64 = w.iter().map(|x| x * x).sum();
    rows && set.balls.iter().all(|r| norm2 < r * r)
}
