//! Chapter 4's stability conditions (Theorem 4.1), with the seed's analysis constants of Section
//! 4.5.2:
//!
//! ```text
//! (C1)  (1/ε) c_ζ c_η > α²/4
//! (C2)  ϵ/δ + δ(κ_ζ1 N + κ_ζ2 (N−1) + κ_η) ≤ 2 λ_min(C)(ρ_s − μ) − c_ζ κ_ζ3 (N−1) δ,
//!       C = [[c_ζ, −α/2], [−α/2, c_η/ε]]
//! ```
//!
//! ε is the time-scale parameter (the seed's (C1) prints ϵ, spec §3.5), ϵ the convergence step,
//! δ the inner period and N the rate ratio. μ ≈ 0.06 is the seed's value; its expression (4.41)
//! is garbled and cannot be recomputed.

use super::Condition;

/// The seed's analysis constants of Section 4.5.2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Constants {
    /// ρ_s.
    pub rho_s: f64,
    /// ϵ, the convergence step size.
    pub step: f64,
    /// μ.
    pub mu: f64,
    /// α.
    pub alpha: f64,
    /// κ_ζ1, κ_ζ2, κ_ζ3.
    pub kappa_zeta: [f64; 3],
    /// κ_η.
    pub kappa_eta: f64,
}

/// Section 4.5.2's values (ρ_s = 0.4, ϵ = 0.001, μ ≈ 0.06, α ≈ 10.2, κ_ζ ≈ (22.99, 5.2, 1.54),
/// κ_η ≈ 19.52).
pub const SEED: Constants = Constants { rho_s: 0.4, step: 0.001, mu: 0.06, alpha: 10.2, kappa_zeta: [22.99, 5.2, 1.54], kappa_eta: 19.52 };

/// The gains and rates a Chapter 4 scenario sets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains {
    /// c_ζ.
    pub c_zeta: f64,
    /// c_η.
    pub c_eta: f64,
    /// ε.
    pub eps: f64,
    /// δ, s (the inner period).
    pub delta: f64,
    /// N (outer period Nδ).
    pub n: f64,
}

/// (C2)'s two sides (left, right).
pub fn c2_sides(g: &Gains, k: &Constants) -> (f64, f64) {
    let (a, b, d) = (g.c_zeta, -k.alpha / 2.0, g.c_eta / g.eps);
    // λ_min of the symmetric 2×2 C.
    let lambda_min = (a + d) / 2.0 - (((a - d) / 2.0).powi(2) + b * b).sqrt();
    let left = k.step / g.delta + g.delta * (k.kappa_zeta[0] * g.n + k.kappa_zeta[1] * (g.n - 1.0) + k.kappa_eta);
    let right = 2.0 * lambda_min * (k.rho_s - k.mu) - g.c_zeta * k.kappa_zeta[2] * (g.n - 1.0) * g.delta;
    (left, right)
}

/// The smallest c_ζ = c_η for which (C2) holds at ε, δ, N (bisection on [0.1, 1000]); None if
/// even 1000 fails.
pub fn min_equal_gain(g: &Gains, k: &Constants) -> Option<f64> {
    let holds = |c: f64| {
        let (l, r) = c2_sides(&Gains { c_zeta: c, c_eta: c, ..*g }, k);
        l <= r
    };
    let (mut lo, mut hi) = (0.1, 1000.0);
    if !holds(hi) {
        return None;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if holds(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(hi)
}

/// (C1), (C2) at the scenario's gains, and the c_ζ = c_η that (C2) needs.
pub fn conditions(g: &Gains, k: &Constants) -> Vec<Condition> {
    let c1 = g.c_zeta * g.c_eta / g.eps;
    let (left, right) = c2_sides(g, k);
    let mut out = vec![
        Condition::at_least("c1", "(C1) of Theorem 4.1", "(1/ε) c_ζ c_η > α²/4", c1, k.alpha * k.alpha / 4.0),
        Condition::at_most(
            "c2",
            "(C2) of Theorem 4.1",
            "ϵ/δ + δ(κ_ζ1 N + κ_ζ2 (N−1) + κ_η) ≤ 2 λ_min(C)(ρ_s − μ) − c_ζ κ_ζ3 (N−1) δ",
            left,
            right,
        ),
    ];
    if let Some(c) = min_equal_gain(g, k) {
        out.push(Condition::at_least(
            "c2_c_zeta_min",
            "(C2) of Theorem 4.1",
            "c_ζ ≥ the smallest c_ζ = c_η for which (C2) holds",
            g.c_zeta,
            c,
        ));
    }
    out
}

/// A Chapter 4 scenario's (C1)–(C2): its c_ζ, c_η, ε, δ = `comm_dt` and N = `mpc_dt / comm_dt`.
pub fn of_scenario(s: &crate::Scenario) -> Vec<Condition> {
    let Some(c4) = &s.chapter4 else { return Vec::new() };
    let t = &s.timing;
    let g = Gains { c_zeta: c4.c_zeta, c_eta: c4.c_eta, eps: c4.epsilon, delta: t.comm_dt, n: (t.mpc_dt / t.comm_dt).round() };
    conditions(&g, &SEED)
}
