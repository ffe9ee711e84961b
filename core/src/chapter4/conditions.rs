//! The stability conditions of Theorem 4.1 (lines 1864–1947, spec §3.5), as a calculator:
//!
//! ```text
//! (C1)  (1/ε) c_ζ c_η > α²/4
//! (C2)  ϵ/δ + δ(κ_ζ1 N + κ_ζ2 (N−1) + κ_η) ≤ 2 λ_min(C)(ρ_s − μ) − c_ζ κ_ζ3 (N−1) δ,
//!       C = [[c_ζ, −α/2], [−α/2, c_η/ε]]
//! ```
//!
//! (C1) prints ϵ (the step) for ε (D4.21). μ ≈ 0.06 is taken as printed: its expression (4.41)
//! is garbled (D4.19).

/// The constants of line 1943 and the rates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Constants {
    /// ϵ, the convergence step size.
    pub step: f64,
    /// δ, s.
    pub delta: f64,
    /// N.
    pub ratio: f64,
    /// ε.
    pub epsilon: f64,
    /// α.
    pub alpha: f64,
    /// ρ_s.
    pub rho_s: f64,
    /// μ.
    pub mu: f64,
    /// κ_ζ1, κ_ζ2, κ_ζ3, κ_η.
    pub kappa: [f64; 4],
}

impl Constants {
    /// Line 1943's values with δ = 0.02 s, N = 5, ε = 0.2.
    pub fn section_4_5_2() -> Constants {
        Constants {
            step: 0.001,
            delta: 0.02,
            ratio: 5.0,
            epsilon: 0.2,
            alpha: 10.2,
            rho_s: 0.4,
            mu: 0.06,
            kappa: [22.99, 5.2, 1.54, 19.52],
        }
    }

    /// (C1) at (c_ζ, c_η).
    pub fn c1(&self, c_zeta: f64, c_eta: f64) -> bool {
        c_zeta * c_eta / self.epsilon > self.alpha * self.alpha / 4.0
    }

    /// (C2)'s two sides at (c_ζ, c_η): (left, right).
    pub fn c2(&self, c_zeta: f64, c_eta: f64) -> (f64, f64) {
        let [k1, k2, k3, ke] = self.kappa;
        let (d, n) = (self.delta, self.ratio);
        let lhs = self.step / d + d * (k1 * n + k2 * (n - 1.0) + ke);
        let (a, b, off) = (c_zeta, c_eta / self.epsilon, self.alpha / 2.0);
        let lambda_min = 0.5 * (a + b) - (0.25 * (a - b) * (a - b) + off * off).sqrt();
        (lhs, 2.0 * lambda_min * (self.rho_s - self.mu) - c_zeta * k3 * (n - 1.0) * d)
    }

    /// The least c = c_ζ = c_η in [lo, hi] at which (C2) holds (bisection; it holds from there up).
    pub fn least_gain(&self, lo: f64, hi: f64) -> f64 {
        let holds = |c: f64| {
            let (l, r) = self.c2(c, c);
            l <= r
        };
        let (mut lo, mut hi) = (lo, hi);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if holds(mid) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        hi
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn c2_reproduces_the_seeds_c_zeta_of_at_least_7_and_c1_holds_at_eps_0_2() {
        let k = Constants::section_4_5_2();
        let (l, r) = k.c2(6.5, 6.5);
        assert!((l - 3.155).abs() < 1e-3 && (r - 2.963).abs() < 2e-3 && l > r, "{l} {r}");
        let (l, r) = k.c2(7.0, 7.0);
        assert!((r - 3.286).abs() < 2e-3 && l <= r, "{l} {r}");
        let c_min = k.least_gain(1.0, 20.0);
        assert!((6.7..6.9).contains(&c_min), "{c_min}");
        assert!(k.c1(7.0, 7.0));
        let eps_max = 4.0 * 7.0 * 7.0 / (k.alpha * k.alpha);
        assert!((eps_max - 1.88).abs() < 0.01 && !Constants { epsilon: 1.9, ..k }.c1(7.0, 7.0));
    }
}
