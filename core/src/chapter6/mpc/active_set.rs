//! The shortcut's last attempt before clarabel: a small active-set iteration over the linear
//! rows of (6.14) (the Lyapunov row (6.14h) and the rows of the set (6.14g) in every period)
//! together with the thrust balls. For a working set W of rows held as equalities and balls B
//! held on their spheres, the minimiser solves the equality-constrained KKT system
//! H(μ)V + q + Gᵀλ = 0, G V = h with H(μ) = P + Σ_B μ_k E_kᵀE_k, and μ solves the secular
//! equation of the balls by Newton. Violated constraints are added, rows with λ < 0 dropped.
//! The result is returned only if it passes the full KKT check (then it IS the optimum).

use nalgebra::{Cholesky, DMatrix, DVector};

use super::shortcut::{is_multiplier, norm, Factor, ShortcutSolution, KKT_TOL};
use crate::model::VirtualInputSet;

/// Working-set changes before the shortcut gives up.
const PASSES: usize = 12;
/// Newton steps on the ball multipliers.
const NEWTON_STEPS: usize = 30;

/// The rows g·V ≤ h of (6.14): row 0 is (6.14h) on v_0, then the set's rows of every period.
fn linear_rows(a: &DVector<f64>, b: f64, set: &VirtualInputSet, n: usize, nv: usize) -> Vec<(DVector<f64>, f64)> {
    let mut rows = Vec::with_capacity(1 + set.rows.len() * nv / n);
    let mut g = DVector::zeros(nv);
    g.rows_mut(0, n).copy_from(a);
    rows.push((g, b));
    for k in 0..nv / n {
        for (coef, rhs) in &set.rows {
            let mut g = DVector::zeros(nv);
            g.rows_mut(k * n, n).copy_from_slice(coef);
            rows.push((g, *rhs));
        }
    }
    rows
}

/// Minimiser, row multipliers λ (of `work`) and ball multipliers μ (of `balls`).
type Point = (DVector<f64>, DVector<f64>, DVector<f64>);

/// The equality-constrained minimiser for rows `work` and balls `balls` (radius `radius`);
/// Newton starts from `warm`, the last multiplier of each period's ball, and updates it.
#[allow(clippy::too_many_arguments)] // the program's data and the working sets, as they are held.
fn equality_point(
    factor: &Factor,
    q: &DVector<f64>,
    rows: &[(DVector<f64>, f64)],
    work: &[usize],
    balls: &[usize],
    radius: f64,
    n: usize,
    warm: &mut [f64],
) -> Option<Point> {
    let nv = q.len();
    let g = DMatrix::from_fn(work.len(), nv, |i, j| rows[work[i]].0[j]);
    let h = DVector::from_iterator(work.len(), work.iter().map(|&i| rows[i].1));
    let mut mu = DVector::<f64>::from_iterator(balls.len(), balls.iter().map(|&k| warm[k]));
    for _ in 0..NEWTON_STEPS {
        let mut hess = factor.p.clone();
        for (i, &k) in balls.iter().enumerate() {
            for c in k * n..(k + 1) * n {
                hess[(c, c)] += mu[i];
            }
        }
        let chol = Cholesky::new(hess)?;
        // Y = H⁻¹Gᵀ, S = GY; λ = S⁻¹(G y₀ − h) with y₀ = −H⁻¹q; V = y₀ − Yλ.
        let y = chol.solve(&g.transpose());
        let s = if work.is_empty() { None } else { Some((&g * &y).cholesky()?) };
        let y0 = -chol.solve(q);
        let lambda = s.as_ref().map_or_else(|| DVector::zeros(0), |s| s.solve(&(&g * &y0 - &h)));
        let v = &y0 - &y * &lambda;
        let norms: Vec<f64> = balls.iter().map(|&k| norm(&v.as_slice()[k * n..(k + 1) * n])).collect();
        // A ball at μ = 0 strictly inside its sphere is slack: no equation for it (step 0).
        let slack = |i: usize| mu[i] == 0.0 && norms[i] < radius;
        let phi = DVector::from_fn(balls.len(), |i, _| if slack(i) { 0.0 } else { 1.0 / radius - 1.0 / norms[i] });
        if balls.is_empty() || phi.amax() * radius <= 1e-14 {
            balls.iter().zip(mu.iter()).for_each(|(&k, m)| warm[k] = *m);
            return Some((v, lambda, mu));
        }
        // ∂V/∂μ_j = −Z E_jᵀw_j with Z = H⁻¹ − Y S⁻¹ Yᵀ (the inverse on G V = h).
        let mut jac = DMatrix::zeros(balls.len(), balls.len());
        for (j, &kj) in balls.iter().enumerate() {
            let mut e = DVector::zeros(nv);
            e.rows_mut(kj * n, n).copy_from(&v.rows(kj * n, n));
            let he = chol.solve(&e);
            let dv = match &s {
                Some(s) => -(&he - &y * s.solve(&(&g * &he))),
                None => -he,
            };
            for (i, &ki) in balls.iter().enumerate() {
                jac[(i, j)] = match slack(i) {
                    true => f64::from(u8::from(i == j)),
                    false => v.rows(ki * n, n).dot(&dv.rows(ki * n, n)) / norms[i].powi(3),
                };
            }
        }
        mu -= jac.lu().solve(&phi)?;
        mu.iter_mut().for_each(|m| *m = m.max(0.0));
    }
    None
}

/// The optimum of (6.14) by a working-set iteration, or `None` (then clarabel decides).
pub fn solve(factor: &Factor, q: &DVector<f64>, a: &DVector<f64>, b: f64, set: &VirtualInputSet, n: usize) -> Option<ShortcutSolution> {
    let nv = q.len();
    let rows = linear_rows(a, b, set, n, nv);
    let radius = set.balls.iter().copied().fold(f64::INFINITY, f64::min);
    let (mut work, mut balls): (Vec<usize>, Vec<usize>) = (vec![], vec![]);
    let mut warm = vec![0.0; nv / n];
    for _ in 0..PASSES {
        let (v, lambda, mu) = equality_point(factor, q, &rows, &work, &balls, radius, n, &mut warm)?;
        // A ball whose multiplier reached 0 strictly inside its sphere leaves the working set.
        let slack: Vec<usize> = balls
            .iter()
            .zip(mu.iter())
            .filter(|(k, m)| **m == 0.0 && norm(&v.as_slice()[**k * n..(**k + 1) * n]) < radius)
            .map(|(k, _)| *k)
            .collect();
        if !slack.is_empty() {
            balls.retain(|k| !slack.contains(k));
            continue;
        }
        if let Some((i, _)) = lambda.iter().enumerate().filter(|(_, l)| **l < 0.0).min_by(|x, y| x.1.total_cmp(y.1)) {
            work.remove(i);
            continue;
        }
        // Every violated row joins at once (one that should not is dropped by its λ < 0).
        let violated: Vec<usize> = (0..rows.len()).filter(|i| !work.contains(i) && rows[*i].0.dot(&v) >= rows[*i].1).collect();
        let outside: Vec<usize> = (0..nv / n).filter(|k| !balls.contains(k) && norm(&v.as_slice()[k * n..(k + 1) * n]) >= radius).collect();
        if violated.is_empty() && outside.is_empty() {
            return verified(factor, q, &rows, &work, &balls, radius, n, (v, lambda, mu));
        }
        work.extend(violated);
        balls.extend(outside);
        balls.sort_unstable();
    }
    None
}

/// The point if it passes the KKT conditions of (6.14): stationarity, λ, μ ≥ 0, the working
/// rows and balls tight, every other row and ball strictly satisfied.
#[allow(clippy::too_many_arguments)] // the program's data and the working sets, as they are held.
fn verified(
    factor: &Factor,
    q: &DVector<f64>,
    rows: &[(DVector<f64>, f64)],
    work: &[usize],
    balls: &[usize],
    radius: f64,
    n: usize,
    point: Point,
) -> Option<ShortcutSolution> {
    let (v, lambda, mu) = point;
    if lambda.iter().chain(mu.iter()).any(|m| !is_multiplier(*m)) || v.iter().any(|x| !x.is_finite()) {
        return None;
    }
    let mut residual = &factor.p * &v + q;
    for (l, &i) in lambda.iter().zip(work) {
        residual += &rows[i].0 * *l;
    }
    for (m, &k) in mu.iter().zip(balls) {
        let mut blk = residual.rows_mut(k * n, n);
        blk += v.rows(k * n, n) * *m;
    }
    if residual.amax() > KKT_TOL * (1.0 + q.amax() + factor.p.amax() * v.amax()) {
        return None;
    }
    let rows_ok = rows.iter().enumerate().all(|(i, (g, h))| {
        let r = g.dot(&v) - h;
        if work.contains(&i) {
            r.abs() <= KKT_TOL * (1.0 + h.abs())
        } else {
            r < 0.0
        }
    });
    let balls_ok = v.as_slice().chunks(n).enumerate().all(|(k, w)| {
        if balls.contains(&k) {
            (norm(w) - radius).abs() <= KKT_TOL * radius
        } else {
            norm(w) < radius
        }
    });
    let mu0 = work.iter().position(|&i| i == 0).map_or(0.0, |p| lambda[p]);
    (rows_ok && balls_ok).then(|| ShortcutSolution { v: v.as_slice().to_vec(), mu: mu0 })
}
