//! The adaptive inner rate layer (5.27)–(5.29) (lines 2320–2338), spec §2.7:
//!
//! ```text
//! e_ω = ω − ωᵈ                                                              (5.27)
//! u_τ = diag(ϑ̂_ω)·(−c_ω e_ω + f_ω(ω) − ϑ̂⁰_ω + ω̇ᵈ),   f_ω(ω) = J⁻¹(ω × Jω)     (5.28)
//! dϑ̂_ω,j/dt = −k_ω,j · ϑ̂_ω,j⁻¹ · u_τ,j · e_ω,j      (element-wise, D5.16)    (5.29a)
//! dϑ̂⁰_ω/dt  = +k⁰_ω · e_ω                          (sign corrected, D5.17)   (5.29b)
//! ```
//!
//! Readings adopted (spec §2.7, each proved there by the Lyapunov derivative):
//! - ϑ_ω = (Jxx/ϑ_cl, Jyy/ϑ_cl, Jzz/ϑ_cr), not the printed J·ϑ (D5.15): only then does (5.28)
//!   cancel the plant ω̇ = −f_ω + J⁻¹Θu + J⁻¹ϑ_τ0. The fault-free value is J's diagonal, the
//!   initial estimate here (D5.27, \[D\]); ϑ⁰_ω = J⁻¹ϑ_τ0 as printed, initially 0.
//! - (5.29b) is printed with −k; that makes the error system a saddle (spec §0 item 5 saw UAV 1's
//!   error double by 30 s). The sign here is +k.
//! - The plant's −f_ω governs, not (5.35e)'s +f_ω (D5.20).
//!
//! The layer is "continuous" in the seed (line 2308). Here it is sample-and-hold at the inner
//! period h_in: u_τ is computed at each inner sample and held, and each estimate moves by
//! h_in·rate then is projected onto a box \[D\]. Spec §0 item 3 found that with adaptation on,
//! the desired-angle steps at each outer update wind ϑ̂_ω up (under pure feedback
//! −ϑ̂⁻¹u_τe_ω = c_ω e_ω² > 0, so ϑ̂_ω only grows) until the sampled loop's gain c_ω·h_in·ϑ̂_ω/ϑ_ω
//! passes its limit, and that 20 ms and 10 ms inner periods went non-finite. The projection keeps
//! ϑ̂_ω in [0.5, 2]·J by default ([`RateProjection::for_inertia`]); with the ω̇ᵈ feed-forward the
//! sampled loop's limit is (c_ω + c_η)·h_in·ϑ̂_ω/ϑ_ω ≈ 2, which a 2 ms period never nears but a
//! 20 ms one passes below 2J, so [`RateProjection::for_period`] lowers the upper bound for a slow
//! period. The default h_in is 2 ms (§2.8; §0 requires ≤ 5 ms with adaptation on).

use super::{gyroscopic, project};

/// Default inner period h_in of the angle and rate layers, s (spec §2.8 and §6: h_in ≤ 2 ms,
/// the world step; spec §0 item 3 requires ≤ 5 ms with adaptation on) \[D\].
pub const DEFAULT_INNER_PERIOD: f64 = 0.002;

/// The box ϑ̂_ω and ϑ̂⁰_ω are projected onto after every update \[D\] (the seed states none).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateProjection {
    /// Lower bound of ϑ̂_ω per axis, kg·m² (must be > 0: (5.29a) divides by ϑ̂_ω).
    pub mult_lower: [f64; 3],
    /// Upper bound of ϑ̂_ω per axis, kg·m².
    pub mult_upper: [f64; 3],
    /// Bound of |ϑ̂⁰_ω,j| per axis, rad/s².
    pub add_bound: [f64; 3],
}

impl RateProjection {
    /// Default lower bound of ϑ̂_ω as a multiple of J's diagonal.
    pub const DEFAULT_LOWER: f64 = 0.5;
    /// Default upper bound of ϑ̂_ω as a multiple of J's diagonal: J/ϑ for an effectiveness
    /// ϑ ≥ 0.5, twice the seed's 10 % loss's J/0.9.
    pub const DEFAULT_UPPER: f64 = 2.0;
    /// Default bound of |ϑ̂⁰_ω,j|, rad/s²: about twice the seed fault's |J⁻¹ϑ_τφ0| = 14.18 for
    /// UAV 1 (spec §1.3).
    pub const DEFAULT_ADD_BOUND: f64 = 30.0;

    /// The cap on (c_ω + c_η)·h_in·ϑ̂_ω/J in [`RateProjection::for_period`]. Linearised about
    /// hover, one axis of the sampled angle+rate cascade (torque held over h_in, ω̇ᵈ ≈ −c_η ω fed
    /// forward) has a root crossing −1 when (c_ω + c_η)·h_in·ϑ̂/ϑ ≈ 2 (at h_in = 20 ms, c_ω = 35,
    /// c_η = 20: ϑ̂/ϑ ≈ 1.82); 1.5 leaves a spectral radius of about 0.74.
    pub const SAMPLED_GAIN_CAP: f64 = 1.5;

    /// The default box for a vehicle of principal inertia `inertia` (kg·m²), right for an inner
    /// period of a few ms (at 2 ms [`RateProjection::for_period`] gives the same box).
    pub fn for_inertia(inertia: [f64; 3]) -> RateProjection {
        RateProjection {
            mult_lower: inertia.map(|j| Self::DEFAULT_LOWER * j),
            mult_upper: inertia.map(|j| Self::DEFAULT_UPPER * j),
            add_bound: [Self::DEFAULT_ADD_BOUND; 3],
        }
    }

    /// The default box with its upper bound lowered to J·[`RateProjection::SAMPLED_GAIN_CAP`]/
    /// ((c_ω + c_η)·h_in) where that is below [`RateProjection::DEFAULT_UPPER`], so that a
    /// slow inner period `h_in` (s) stays inside the sampled loop's stability limit (spec §0 item 3).
    pub fn for_period(inertia: [f64; 3], c_omega: f64, c_eta: f64, h_in: f64) -> RateProjection {
        let cap = (Self::SAMPLED_GAIN_CAP / ((c_omega + c_eta) * h_in)).min(Self::DEFAULT_UPPER);
        let mut p = Self::for_inertia(inertia);
        p.mult_upper = inertia.map(|j| cap * j);
        p.mult_lower = inertia.map(|j| Self::DEFAULT_LOWER.min(cap) * j);
        p
    }
}

/// The gains of the rate layer: c_ω (Table 5.3) and k_ω, k⁰_ω (Table 5.2, mapped by spec §2.9).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateGains {
    /// c_ω, 1/s.
    pub c_omega: f64,
    /// k_ω of (5.29a) per axis (Table 5.2's K_{ω^m} = 0.002).
    pub k_mult: [f64; 3],
    /// k⁰_ω of (5.29b) per axis (Table 5.2's K_{ω^e} = 1).
    pub k_add: [f64; 3],
}

impl RateGains {
    /// UAV `uav` (1-based) of Tables 5.2–5.3: c_ω = 35, 35.1, 35, 36; `None` otherwise.
    pub fn table_5_3(uav: usize) -> Option<RateGains> {
        let c = [35.0, 35.1, 35.0, 36.0];
        let c_omega = *uav.checked_sub(1).and_then(|i| c.get(i))?;
        Some(RateGains { c_omega, k_mult: [0.002; 3], k_add: [1.0; 3] })
    }
}

/// The rate layer's estimates: ϑ̂_ω (kg·m²) and ϑ̂⁰_ω (rad/s²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateEstimate {
    /// ϑ̂_ω, the multiplicative estimate per axis (true value J/ϑ).
    pub mult: [f64; 3],
    /// ϑ̂⁰_ω, the additive estimate per axis (true value J⁻¹ϑ_τ0).
    pub add: [f64; 3],
}

impl RateEstimate {
    /// The fault-free initial estimates: ϑ̂_ω(0) = diag(J), ϑ̂⁰_ω(0) = 0 (D5.27, \[D\]).
    pub fn nominal(inertia: [f64; 3]) -> RateEstimate {
        RateEstimate { mult: inertia, add: [0.0; 3] }
    }
}

/// The rate layer of one UAV: its nominal inertia (for f_ω), gains, projection and inner period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateLayer {
    /// Nominal principal inertia J used in f_ω(ω) = J⁻¹(ω × Jω), kg·m².
    pub inertia: [f64; 3],
    /// The gains.
    pub gains: RateGains,
    /// The box the estimates are kept in.
    pub projection: RateProjection,
    /// Whether the estimates adapt (false: frozen, the seed's comparison, line 2614).
    pub adapt: bool,
}

impl RateLayer {
    /// The layer of UAV `uav` (1-based) with Table 5.2–5.3 gains, the default projection and
    /// adaptation on, for a vehicle of inertia `inertia`; `None` for an unknown UAV.
    pub fn table_5_3(uav: usize, inertia: [f64; 3]) -> Option<RateLayer> {
        Some(RateLayer { inertia, gains: RateGains::table_5_3(uav)?, projection: RateProjection::for_inertia(inertia), adapt: true })
    }

    /// (5.27)–(5.28): the torque command u_τ (N·m) from the body rates ω, the desired rates ωᵈ
    /// and their derivative ω̇ᵈ, with the estimates `est`.
    pub fn torque(&self, est: &RateEstimate, omega: &[f64; 3], omega_d: &[f64; 3], omega_d_dot: &[f64; 3]) -> [f64; 3] {
        let f = gyroscopic(&self.inertia, omega);
        std::array::from_fn(|k| {
            let e = omega[k] - omega_d[k];
            est.mult[k] * (-self.gains.c_omega * e + f[k] - est.add[k] + omega_d_dot[k])
        })
    }

    /// The rates (5.29a)–(5.29b) at one sample, for the rate error e_ω and the torque u_τ computed
    /// there: (dϑ̂_ω/dt, dϑ̂⁰_ω/dt).
    pub fn estimate_rates(&self, est: &RateEstimate, e_omega: &[f64; 3], u_tau: &[f64; 3]) -> ([f64; 3], [f64; 3]) {
        let g = &self.gains;
        (std::array::from_fn(|k| -g.k_mult[k] * u_tau[k] * e_omega[k] / est.mult[k]), std::array::from_fn(|k| g.k_add[k] * e_omega[k]))
    }

    /// One sample-and-hold step of (5.29) over `h` (the inner period): each estimate moves by
    /// h·rate, rates frozen at the sample, then is projected onto the box. Frozen if `!adapt`.
    pub fn update(&self, est: &RateEstimate, e_omega: &[f64; 3], u_tau: &[f64; 3], h: f64) -> RateEstimate {
        if !self.adapt {
            return *est;
        }
        let (dm, da) = self.estimate_rates(est, e_omega, u_tau);
        let p = &self.projection;
        RateEstimate {
            mult: std::array::from_fn(|k| project(est.mult[k] + h * dm[k], p.mult_lower[k], p.mult_upper[k])),
            add: std::array::from_fn(|k| project(est.add[k] + h * da[k], -p.add_bound[k], p.add_bound[k])),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const J1: [f64; 3] = [0.043, 0.043, 0.063];

    fn layer() -> RateLayer {
        RateLayer::table_5_3(1, J1).expect("UAV 1")
    }

    #[test]
    fn tables_5_2_and_5_3_are_transcribed() {
        let c: Vec<f64> = (1..=4).filter_map(RateGains::table_5_3).map(|g| g.c_omega).collect();
        assert_eq!(c, vec![35.0, 35.1, 35.0, 36.0]);
        let g = layer().gains;
        assert_eq!((g.k_mult, g.k_add), ([0.002; 3], [1.0; 3]));
        assert!(RateGains::table_5_3(5).is_none());
        assert_eq!(RateEstimate::nominal(J1), RateEstimate { mult: J1, add: [0.0; 3] });
    }

    #[test]
    fn with_true_estimates_the_torque_cancels_the_plant_exactly() {
        // Plant ω̇ = −f_ω + J⁻¹(Θ u_τ + ϑ_τ0); with ϑ̂_ω = J/ϑ and ϑ̂⁰_ω = J⁻¹ϑ_τ0, (5.28) gives
        // ω̇ = −c_ω e_ω + ω̇ᵈ, i.e. ė_ω = −c_ω e_ω (the reading D5.15).
        let l = layer();
        let (cl, cr, bias) = (0.9, 0.8, [-0.6, 0.1, 0.02]);
        let theta = [cl, cl, cr];
        let est = RateEstimate { mult: std::array::from_fn(|k| J1[k] / theta[k]), add: std::array::from_fn(|k| bias[k] / J1[k]) };
        let (w, wd, wd_dot) = ([0.3, -0.2, 0.5], [0.1, 0.0, 0.4], [1.0, -2.0, 0.5]);
        let u = l.torque(&est, &w, &wd, &wd_dot);
        let f = gyroscopic(&J1, &w);
        for k in 0..3 {
            let w_dot = -f[k] + (theta[k] * u[k] + bias[k]) / J1[k];
            let want = -35.0 * (w[k] - wd[k]) + wd_dot[k];
            assert!((w_dot - want).abs() < 1e-12, "axis {k}: {w_dot} vs {want}");
        }
    }

    #[test]
    fn the_update_signs_follow_the_corrected_laws() {
        let l = layer();
        let est = RateEstimate::nominal(J1);
        // A negative roll-rate error (the rotor 1 and 4 bias rolls the vehicle negatively):
        // (5.29b) with +k makes ϑ̂⁰_ω,φ fall; pure feedback u = −c ϑ̂ e makes ϑ̂_ω,φ rise.
        let e = [-0.4, 0.0, 0.0];
        let u = l.torque(&est, &e, &[0.0; 3], &[0.0; 3]);
        let next = l.update(&est, &e, &u, 0.002);
        assert!((next.add[0] - (-0.4 * 0.002)).abs() < 1e-15, "{next:?}");
        let want = J1[0] + 0.002 * 0.002 * 35.0 * 0.16;
        assert!((next.mult[0] - want).abs() < 1e-15 && next.mult[1] == J1[1], "{next:?}");
        let frozen = RateLayer { adapt: false, ..l };
        assert_eq!(frozen.update(&est, &e, &u, 0.002), est);
    }

    #[test]
    fn the_projection_keeps_the_estimates_in_their_box() {
        let l = layer();
        let est = RateEstimate::nominal(J1);
        let next = l.update(&est, &[1e3, -1e3, 0.0], &[-1e3, -1e3, 0.0], 1.0);
        assert_eq!(next.mult[0], 2.0 * J1[0], "winds up to the upper bound");
        assert_eq!(next.mult[1], 0.5 * J1[1], "winds down to the lower bound");
        assert_eq!((next.add[0], next.add[1]), (30.0, -30.0));
    }

    #[test]
    fn a_slow_inner_period_lowers_the_upper_bound_only() {
        assert_eq!(RateProjection::for_period(J1, 35.0, 20.0, 0.002), RateProjection::for_inertia(J1));
        let p = RateProjection::for_period(J1, 35.0, 20.0, 0.02);
        let cap = 1.5 / (55.0 * 0.02);
        assert!((p.mult_upper[0] - cap * J1[0]).abs() < 1e-15 && p.mult_lower == [0.5 * J1[0], 0.5 * J1[1], 0.5 * J1[2]]);
        // The seed's fault (ϑ_ω = J/0.9) stays inside the box at 20 ms.
        assert!(p.mult_upper[0] > J1[0] / 0.9);
    }
}
