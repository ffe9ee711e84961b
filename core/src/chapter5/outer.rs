//! The outer translation layer without its LMPC (spec §2.3–§2.4): the neighbourhood errors
//! (5.8)–(5.9), the auxiliary law (5.14) used as the feasible fallback, its saturated inversion
//! into (u_F, ηᵈ), and the sample-and-hold adaptive laws (5.22).
//!
//! ```text
//! e_ζi = Σ_j a_ij (ζᵢ − ζⱼ − Δ_ij) + bᵢ (ζᵢ − ζ₀ − Δᵢ₀)      (5.8a, sign of Δ_ij corrected, D5.7)
//! e_vi = Σ_j a_ij (vᵢ − vⱼ) + bᵢ (vᵢ − v₀)                   (5.8b)
//! s_ζi = λᵢ e_ζi + e_vi                                      (5.9)
//! u_ζi = ϑ̂_ζi·( wᵢ⁻¹(−c_ζi s − λᵢ e_v + Σ_j a_ij v̇ⱼᵃ − ϑ̂ᵃ_ζi + bᵢ f₀) + g − ϑ̂⁰_ζi )   (5.14)
//! dϑ̂_ζi/dt  = −k_ζi wᵢ ϑ̂_ζi⁻¹(t_k) s(t_k)ᵀ r(ηᵈ(t_k)) u_F(t_k)      (5.22a)
//! dϑ̂⁰_ζi/dt = +k⁰_ζi wᵢ s(t_k)                                     (5.22b)
//! dϑ̂ᵃ_ζi/dt = +kᵃ_ζi s(t_k)                                        (5.22c)
//! ```
//!
//! ϑ_ζ = m/ϑ_cl (true value ≥ m), ϑ⁰_ζ = m⁻¹r(η)ϑ_F0, ϑᵃ_ζ the assumed-trajectory mismatch.
//! The rates are frozen over [t_k, t_{k+1}), so ϑ̂(t_{k+1}) = ϑ̂(t_k) + δ·rate_k exactly. The seed
//! states no projection for these; a box is kept here \[D\] (ϑ̂_ζ must stay > 0: (5.22a) divides
//! by it). u_ζ = r(ηᵈ)u_F is inverted with Chapter 4's corrected formulas (D4.10) and saturated
//! in norm (Ω_F of (5.4), read as [ϑ̄_F0, F̄ − ϑ̄_F0], D5.3) and in tilt (Ω_η, §6), D4.12.

use super::project;
use crate::model::sixdof::{thrust_axis, GRAVITY};
use crate::rotor::THRUST_BOUND;

/// The gains of the outer layer: λ, c_ζ (Table 5.3) and k_ζ, k⁰_ζ, kᵃ_ζ (Table 5.2, spec §2.9).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OuterGains {
    /// λᵢ of (5.9), 1/s.
    pub lambda: f64,
    /// c_ζi of (5.14), 1/s.
    pub c_zeta: f64,
    /// k_ζi of (5.22a) (Table 5.2's k_{v^m} = 0.05).
    pub k_mult: f64,
    /// k⁰_ζi of (5.22b) per axis (K_{v^a} = 0.1).
    pub k_add: [f64; 3],
    /// kᵃ_ζi of (5.22c) per axis (K_{v^r} = 1e−4).
    pub k_mismatch: [f64; 3],
}

impl OuterGains {
    /// UAV `uav` (1-based) of Tables 5.2–5.3: λ = 0.2, c_ζ = 5, 5.1, 5.2, 5; `None` otherwise.
    pub fn table_5_3(uav: usize) -> Option<OuterGains> {
        let c = [5.0, 5.1, 5.2, 5.0];
        let c_zeta = *uav.checked_sub(1).and_then(|i| c.get(i))?;
        Some(OuterGains { lambda: 0.2, c_zeta, k_mult: 0.05, k_add: [0.1; 3], k_mismatch: [1e-4; 3] })
    }
}

/// The outer estimates ϑ̂_ζ (kg), ϑ̂⁰_ζ (m/s²) and ϑ̂ᵃ_ζ (m/s²); also used for their rates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OuterEstimate {
    /// ϑ̂_ζ, the multiplicative estimate (true value m/ϑ_cl).
    pub mult: f64,
    /// ϑ̂⁰_ζ, the additive estimate (true value m⁻¹r(η)ϑ_F0).
    pub add: [f64; 3],
    /// ϑ̂ᵃ_ζ, the assumed-trajectory mismatch estimate.
    pub mismatch: [f64; 3],
}

impl OuterEstimate {
    /// The initial estimates ϑ̂_ζ(0) = m, ϑ̂⁰_ζ(0) = ϑ̂ᵃ_ζ(0) = 0 (D5.27, \[D\]).
    pub fn nominal(mass: f64) -> OuterEstimate {
        OuterEstimate { mult: mass, add: [0.0; 3], mismatch: [0.0; 3] }
    }
}

/// An in-neighbour j as seen by UAV i at t_k: a_ij, its received ζⱼ, vⱼ, and Δ_ij = Δᵢ₀ − Δⱼ₀.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NeighbourState {
    /// a_ij > 0.
    pub weight: f64,
    /// ζⱼ(t_k), m.
    pub position: [f64; 3],
    /// vⱼ(t_k), m/s.
    pub velocity: [f64; 3],
    /// Δ_ij, m.
    pub offset: [f64; 3],
}

/// The leader as a pinned UAV sees it: bᵢ, ζ₀, v₀ and Δᵢ₀.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PinState {
    /// bᵢ > 0.
    pub weight: f64,
    /// ζ₀(t_k), m.
    pub position: [f64; 3],
    /// v₀(t_k), m/s.
    pub velocity: [f64; 3],
    /// Δᵢ₀, m.
    pub offset: [f64; 3],
}

/// (5.8)–(5.9) for UAV i at (ζᵢ, vᵢ): (e_ζ, e_v, s_ζ) and wᵢ = Σ a_ij + bᵢ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlidingErrors {
    /// e_ζi, m.
    pub e_zeta: [f64; 3],
    /// e_vi, m/s.
    pub e_v: [f64; 3],
    /// s_ζi = λ e_ζ + e_v, m/s.
    pub s: [f64; 3],
    /// wᵢ = Σ_j a_ij + bᵢ.
    pub w: f64,
}

impl SlidingErrors {
    /// The errors of UAV i at position `zeta` and velocity `v` with sliding slope `lambda`.
    pub fn new(lambda: f64, zeta: &[f64; 3], v: &[f64; 3], neighbours: &[NeighbourState], pin: Option<&PinState>) -> SlidingErrors {
        let (mut e_zeta, mut e_v, mut w) = ([0.0; 3], [0.0; 3], 0.0);
        let mut add = |a: f64, p: &[f64; 3], pv: &[f64; 3], off: &[f64; 3]| {
            w += a;
            for k in 0..3 {
                e_zeta[k] += a * (zeta[k] - p[k] - off[k]);
                e_v[k] += a * (v[k] - pv[k]);
            }
        };
        for n in neighbours {
            add(n.weight, &n.position, &n.velocity, &n.offset);
        }
        if let Some(p) = pin {
            add(p.weight, &p.position, &p.velocity, &p.offset);
        }
        let s = std::array::from_fn(|k| lambda * e_zeta[k] + e_v[k]);
        SlidingErrors { e_zeta, e_v, s, w }
    }
}

/// What the outer layer applies over one δ: u_F (N), ηᵈ (rad), and whether it was saturated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThrustCommand {
    /// u_F ∈ Ω_F, N.
    pub thrust: f64,
    /// ηᵈ = (φᵈ, θᵈ, ψᵈ) ∈ Ω_η, rad.
    pub attitude: [f64; 3],
    /// Whether the norm or the tilt of u_ζ was cut.
    pub saturated: bool,
}

/// The box the outer estimates are kept in \[D\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OuterProjection {
    /// Bounds of ϑ̂_ζ, kg (lower > 0).
    pub mult: (f64, f64),
    /// Bound of every |ϑ̂⁰_ζ,k| and |ϑ̂ᵃ_ζ,k|, m/s².
    pub add_bound: f64,
}

impl OuterProjection {
    /// The default box for a vehicle of mass `mass`: ϑ̂_ζ ∈ [m/2, 2m] (an effectiveness ≥ 0.5,
    /// as for the rate layer), |ϑ̂⁰|, |ϑ̂ᵃ| ≤ 5 m/s² (the seed fault's ϑ⁰_ζ is 2/2.62 = 0.76).
    pub fn for_mass(mass: f64) -> OuterProjection {
        OuterProjection { mult: (0.5 * mass, 2.0 * mass), add_bound: 5.0 }
    }
}

/// The outer layer of one UAV, without the LMPC.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OuterLayer {
    /// The gains.
    pub gains: OuterGains,
    /// The box of the estimates.
    pub projection: OuterProjection,
    /// Ω_F = [lower, upper] for u_F, N (D5.3: [ϑ̄_F0, F̄ − ϑ̄_F0]).
    pub thrust_set: (f64, f64),
    /// Ω_η's tilt bound on |φᵈ| and |θᵈ|, rad (0.5, §6).
    pub tilt_max: f64,
    /// Ω_η's bound on |ψᵈ|, rad (0.1, §6).
    pub yaw_max: f64,
    /// gᶻ, m/s².
    pub gravity: f64,
    /// Whether the estimates adapt (false: frozen, the seed's comparison, line 2614).
    pub adapt: bool,
}

impl OuterLayer {
    /// UAV `uav` (1-based) of mass `mass` with Tables 5.2–5.3 gains, F̄ = 28.8 N, the fault bound
    /// ϑ̄_F0 `bias_bound` (2 N for UAV 1, else 0: §6), Ω_η of §6 and adaptation on.
    pub fn table_5_3(uav: usize, mass: f64, bias_bound: f64) -> Option<OuterLayer> {
        Some(OuterLayer {
            gains: OuterGains::table_5_3(uav)?,
            projection: OuterProjection::for_mass(mass),
            thrust_set: (bias_bound, THRUST_BOUND - bias_bound),
            tilt_max: 0.5,
            yaw_max: 0.1,
            gravity: GRAVITY,
            adapt: true,
        })
    }

    /// (5.14): the thrust vector u_ζ = r(ηᵈ)u_F, N. `assumed_accel` is Σ_j a_ij v̇ⱼᵃ and `leader_term`
    /// is bᵢ f₀(t_k), both m/s². Needs wᵢ > 0 (an in-neighbour or the pin; every UAV of Figure 5.2
    /// has wᵢ = 1), else the result is not finite.
    pub fn feasible_thrust_vector(
        &self,
        est: &OuterEstimate,
        err: &SlidingErrors,
        assumed_accel: &[f64; 3],
        leader_term: &[f64; 3],
    ) -> [f64; 3] {
        let g = &self.gains;
        std::array::from_fn(|k| {
            let inner = -g.c_zeta * err.s[k] - g.lambda * err.e_v[k] + assumed_accel[k] - est.mismatch[k] + leader_term[k];
            let gz = if k == 2 { self.gravity } else { 0.0 };
            est.mult * (inner / err.w + gz - est.add[k])
        })
    }

    /// u_ζ → (u_F, φᵈ, θᵈ) at yaw ψᵈ (spec §2.4, D4.10), each then clamped to Ω_F and Ω_η (D4.12).
    pub fn command(&self, u_zeta: &[f64; 3], psi_d: f64) -> ThrustCommand {
        let norm = u_zeta.iter().map(|u| u * u).sum::<f64>().sqrt();
        let psi = psi_d.max(-self.yaw_max).min(self.yaw_max);
        let (sp, cp) = psi.sin_cos();
        let (phi, theta) = if norm > 1e-9 {
            (((u_zeta[0] * sp - u_zeta[1] * cp) / norm).clamp(-1.0, 1.0).asin(), (u_zeta[0] * cp + u_zeta[1] * sp).atan2(u_zeta[2]))
        } else {
            (0.0, 0.0)
        };
        let (lo, hi) = self.thrust_set;
        let thrust = norm.max(lo).min(hi);
        let clamp_tilt = |a: f64| a.max(-self.tilt_max).min(self.tilt_max);
        let attitude = [clamp_tilt(phi), clamp_tilt(theta), psi];
        let saturated = thrust != norm || attitude[0] != phi || attitude[1] != theta || psi != psi_d;
        ThrustCommand { thrust, attitude, saturated }
    }

    /// (5.22): the rates frozen over [t_k, t_{k+1}) from s(t_k), wᵢ and the command just computed.
    pub fn estimate_rates(&self, est: &OuterEstimate, err: &SlidingErrors, cmd: &ThrustCommand) -> OuterEstimate {
        let g = &self.gains;
        let r = thrust_axis(&cmd.attitude);
        let s_r: f64 = err.s.iter().zip(&r).map(|(s, r)| s * r).sum();
        OuterEstimate {
            mult: -g.k_mult * err.w * s_r * cmd.thrust / est.mult,
            add: std::array::from_fn(|k| g.k_add[k] * err.w * err.s[k]),
            mismatch: std::array::from_fn(|k| g.k_mismatch[k] * err.s[k]),
        }
    }

    /// ϑ̂(t_{k+1}) = ϑ̂(t_k) + δ·rate_k, then projected onto the box; unchanged if `!adapt`.
    pub fn advance(&self, est: &OuterEstimate, rates: &OuterEstimate, delta: f64) -> OuterEstimate {
        if !self.adapt {
            return *est;
        }
        let (p, b) = (&self.projection, self.projection.add_bound);
        OuterEstimate {
            mult: project(est.mult + delta * rates.mult, p.mult.0, p.mult.1),
            add: std::array::from_fn(|k| project(est.add[k] + delta * rates.add[k], -b, b)),
            mismatch: std::array::from_fn(|k| project(est.mismatch[k] + delta * rates.mismatch[k], -b, b)),
        }
    }
}

#[cfg(test)]
#[path = "outer_tests.rs"]
mod tests;
