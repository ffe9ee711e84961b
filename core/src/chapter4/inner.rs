//! The inner rotation loop (4.19)–(4.23) in standard time t (spec §3.4), sampled at δ:
//!
//! ```text
//! e_η = η − ηʳ,  e_ω = ω − η̇ʳ,  š_η = λ_η e_η + ε e_ω                                  (4.19), (4.24)
//! u_τ = Θ̂_η·( −(c_η/ε²) š_η − (λ_η/ε) e_ω + J⁻¹(ω × Jω) − ϑ̂⁰_η + η̈ʳ )                   (4.22)
//! dΘ̂_η,j/dt = −ε k_η Θ̂_η,j⁻¹ š_η,j u_τ,j   (per axis, D4.14)                          (4.23a–c)
//! dϑ̂⁰_η/dt  = +ε k⁰_η š_η                                                           (4.23d)
//! ```
//!
//! Θ_η = J·diag(ϑ_cl, ϑ_cl, ϑ_cr)⁻¹ is the physical multiplicative parameter (true value J/ϑ),
//! ϑ⁰_η = J⁻¹ϑ_τ0; the fault-free closed loop is dš/dt = −(c_η/ε)š (poles −λ_η/ε, −c_η/ε).
//! The rates are held over [k_iδ, (k_i+1)δ), so Θ̂(k_i+1) = Θ̂(k_i) + δ·rate exactly, then each
//! estimate is projected onto a box \[D\] (Θ̂ > 0: (4.23a) divides by it). The printed law is
//! unsaturated; here u_τ ← u_τ·min(1, ū_τ/‖u_τ‖) (D4.17), and the caller counts when it acts.
//! f_η carries J⁻¹ (D4.4) and ϑ̂_η⁰ replaces the printed ϑ̂_τη (D4.15).

use crate::chapter5::gyroscopic;

/// The gains of (4.22)–(4.23) (Section 4.5.2, line 1960).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InnerGains {
    /// λ_η, 1/s.
    pub lambda: f64,
    /// c_η, 1/s.
    pub c: f64,
    /// ε ∈ (0, 1].
    pub epsilon: f64,
    /// k_η of (4.23a–c).
    pub k_mult: f64,
    /// k⁰_η of (4.23d).
    pub k_add: f64,
}

impl InnerGains {
    /// λ_η = 1, c_η = 7, ε = 0.2, k_η = 0.001, k⁰_η = 5 (line 1960).
    pub fn section_4_5_2() -> InnerGains {
        InnerGains { lambda: 1.0, c: 7.0, epsilon: 0.2, k_mult: 0.001, k_add: 5.0 }
    }
}

/// Θ̂_η (kg·m², per axis) and ϑ̂⁰_η (rad/s²); also used for their rates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InnerEstimate {
    /// Θ̂_η's diagonal.
    pub mult: [f64; 3],
    /// ϑ̂⁰_η.
    pub add: [f64; 3],
}

/// The reference ηʳ with its derivatives at the inner instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AttitudeReference {
    /// ηʳ, rad.
    pub eta: [f64; 3],
    /// η̇ʳ, rad/s.
    pub rate: [f64; 3],
    /// η̈ʳ, rad/s².
    pub accel: [f64; 3],
}

/// ηʳ held over each outer period with Remark 4.2's derivatives read as backward differences of
/// the outer samples, held over the outer interval (spec §3.4, D4.16); 0 at start-up.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ReferenceHistory {
    samples: [Option<[f64; 3]>; 3],
}

impl ReferenceHistory {
    /// Records the outer sample ηʳ\[k_o\] and returns it with η̇ʳ, η̈ʳ over the outer period `period`.
    pub fn push(&mut self, eta: [f64; 3], period: f64) -> AttitudeReference {
        self.samples = [Some(eta), self.samples[0], self.samples[1]];
        let d1 = |a: [f64; 3], b: [f64; 3]| std::array::from_fn(|c| (a[c] - b[c]) / period);
        let rate = self.samples[1].map_or([0.0; 3], |p| d1(eta, p));
        let accel = match (self.samples[1], self.samples[2]) {
            (Some(p), Some(pp)) => std::array::from_fn(|c| (eta[c] - 2.0 * p[c] + pp[c]) / (period * period)),
            _ => [0.0; 3],
        };
        AttitudeReference { eta, rate, accel }
    }
}

/// One inner sample's result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TorqueCommand {
    /// u_τ after the radial saturation, N·m.
    pub torque: [f64; 3],
    /// š_η at the instant.
    pub surface: [f64; 3],
    /// Whether the saturation cut it.
    pub saturated: bool,
}

/// The inner rotation law of one vehicle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InnerLaw {
    /// The gains.
    pub gains: InnerGains,
    /// The nominal inertia J (for f_η), kg·m².
    pub inertia: [f64; 3],
    /// ū_τ = τ̄ − ϑ̄_τ0 of (4.5), N·m.
    pub torque_bound: f64,
    /// Box of Θ̂_η per axis, kg·m².
    pub mult_box: ([f64; 3], [f64; 3]),
    /// Bound of |ϑ̂⁰_η,j|, rad/s².
    pub add_bound: f64,
}

impl InnerLaw {
    /// (4.22) at (η, ω) for the reference `r` and the estimates `est`, saturated radially.
    pub fn torque(&self, est: &InnerEstimate, eta: &[f64; 3], omega: &[f64; 3], r: &AttitudeReference) -> TorqueCommand {
        let g = &self.gains;
        let f = gyroscopic(&self.inertia, omega);
        let e_omega: [f64; 3] = std::array::from_fn(|c| omega[c] - r.rate[c]);
        let surface: [f64; 3] = std::array::from_fn(|c| g.lambda * (eta[c] - r.eta[c]) + g.epsilon * e_omega[c]);
        let raw: [f64; 3] = std::array::from_fn(|c| {
            let v = -g.c / (g.epsilon * g.epsilon) * surface[c] - g.lambda / g.epsilon * e_omega[c] + f[c] - est.add[c] + r.accel[c];
            est.mult[c] * v
        });
        let norm = raw.iter().map(|u| u * u).sum::<f64>().sqrt();
        let scale = if norm > self.torque_bound { self.torque_bound / norm } else { 1.0 };
        TorqueCommand { torque: raw.map(|u| u * scale), surface, saturated: scale < 1.0 }
    }

    /// (4.23): the rates held over the sample, from š_η and the torque applied.
    pub fn rates(&self, est: &InnerEstimate, cmd: &TorqueCommand) -> InnerEstimate {
        let g = &self.gains;
        InnerEstimate {
            mult: std::array::from_fn(|c| -g.epsilon * g.k_mult / est.mult[c] * cmd.surface[c] * cmd.torque[c]),
            add: cmd.surface.map(|s| g.epsilon * g.k_add * s),
        }
    }

    /// Θ̂(t + δ) = Θ̂(t) + δ·rate, ϑ̂⁰ likewise, each projected onto its box.
    pub fn advance(&self, est: &InnerEstimate, rates: &InnerEstimate, delta: f64) -> InnerEstimate {
        let (lo, hi) = self.mult_box;
        let b = self.add_bound;
        InnerEstimate {
            mult: std::array::from_fn(|c| (est.mult[c] + delta * rates.mult[c]).max(lo[c]).min(hi[c])),
            add: std::array::from_fn(|c| (est.add[c] + delta * rates.add[c]).max(-b).min(b)),
        }
    }
}

/// Spectral radius of one axis of the sampled inner loop linearised about hover: plant
/// ė_η = e_ω, J ė_ω = u held over `delta`, u = Θ̂·(−(c/ε²)(λe_η + εe_ω) − (λ/ε)e_ω) (spec §3.6).
pub fn sampled_spectral_radius(g: &InnerGains, inertia: f64, theta_hat: f64, delta: f64) -> f64 {
    let (k_eta, k_omega) = (theta_hat * g.c * g.lambda / (g.epsilon * g.epsilon), theta_hat * (g.c + g.lambda) / g.epsilon);
    let (b1, b2) = (delta * delta / (2.0 * inertia), delta / inertia);
    let m = [[1.0 - b1 * k_eta, delta - b1 * k_omega], [-b2 * k_eta, 1.0 - b2 * k_omega]];
    let (tr, det) = (m[0][0] + m[1][1], m[0][0] * m[1][1] - m[0][1] * m[1][0]);
    let disc = tr * tr / 4.0 - det;
    if disc >= 0.0 {
        let s = disc.sqrt();
        (tr / 2.0 + s).abs().max((tr / 2.0 - s).abs())
    } else {
        det.sqrt()
    }
}

#[cfg(test)]
#[path = "inner_tests.rs"]
mod tests;
