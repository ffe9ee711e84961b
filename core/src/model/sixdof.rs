//! The six-degree-of-freedom quadrotor of (2.5) = (5.1), Chapter 5's plant:
//!
//! ```text
//! ζ̇ = v                      (5.1a)   ζ = (x, y, z), earth frame, z up
//! m v̇ = −m g + r(η) F        (5.1b)   v inertial velocity in the earth frame (defect D2.2)
//! η̇ = W(η) ω                 (5.1c)   η = (φ, θ, ψ), ZYX Euler angles (the seed's (2.5c) prints ζ̇: D2.1)
//! J ω̇ = −ω × J ω + τ         (5.1d)   ω = (p, q, r) body rates, J = diag(Jxx, Jyy, Jzz)
//! ```
//!
//! State x = (ζ, v, η, ω) ∈ ℝ¹² (the wire's `MAX_X`), output y = ζ (n = 3). The applied input is
//! the vehicle-level wrench u = (F, τ_φ, τ_θ, τ_ψ) (N, N·m), the quantities (5.1) is written in;
//! the rotor thrusts F₁..F₄ are the actuator's business (`crate::rotor` maps them both ways, and
//! the world's actuator stage applies the rotor faults and the rotor clip before this plant).
//! The arm length l and the drag-to-thrust ratio κ therefore belong to the mixer, not here.
//!
//! W(η) is the corrected one of the spec §1.1: the seed prints cos ψ·tan θ in entry (1,3)
//! (lines 660 and 2073, defect D2.3); it is cos φ·tan θ.
//!
//! The model has no strict-feedback form (6.1) and is not a `FollowerModel`: Chapter 5's
//! layered law does not use Chapter 6's machinery. The scenario names it
//! (`ModelSpec::Quadrotor6Dof`) and the world integrates it as a `PlantModel`.

use serde::{Deserialize, Serialize};

use super::Dynamics;

/// How the Euler angles follow the body rates.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EulerRates {
    /// η̇ = W(η)ω (5.1c), the default.
    #[default]
    Full,
    /// η̇ = ω, Chapter 4's (4.1b): the hover approximation W ≈ I (spec §3.1).
    Hover,
}

impl EulerRates {
    /// Whether this is the default (left out of the resolved scenario).
    pub fn is_default(&self) -> bool {
        *self == EulerRates::Full
    }
}

/// Gravitational acceleration gᶻ, m/s² (Table 4.1, line 1914; Chapter 5 never states it).
pub const GRAVITY: f64 = 9.81;

/// The quadrotor of (5.1) with its mass, principal inertia and gravity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SixDof {
    /// Mass m, kg.
    pub mass: f64,
    /// Principal moments of inertia (Jxx, Jyy, Jzz) about the body axes, kg·m².
    pub inertia: [f64; 3],
    /// Gravitational acceleration gᶻ, m/s² (the z axis points up).
    pub gravity: f64,
    /// (5.1c) or Chapter 4's η̇ = ω.
    pub euler: EulerRates,
}

impl SixDof {
    /// UAV `uav` (1-based, 1..=4) of Table 5.1 (lines 2539–2550) with gᶻ = 9.81; `None` otherwise.
    pub fn table_5_1(uav: usize) -> Option<SixDof> {
        let (mass, jxy, jzz) = match uav {
            1 => (2.62, 0.043, 0.063),
            2 => (2.65, 0.046, 0.066),
            3 => (2.68, 0.049, 0.069),
            4 => (2.70, 0.051, 0.071),
            _ => return None,
        };
        Some(SixDof { mass, inertia: [jxy, jxy, jzz], gravity: GRAVITY, euler: EulerRates::Full })
    }

    /// The hover thrust F* = m·gᶻ of Remark 2.2 (line 680), N.
    pub fn hover_thrust(&self) -> f64 {
        self.mass * self.gravity
    }
}

/// r(η) = R_z(ψ) R_y(θ) R_x(φ) e₃, the body z axis in the earth frame (2.5b).
pub fn thrust_axis(eta: &[f64]) -> [f64; 3] {
    let (sp, cp) = eta[0].sin_cos();
    let (st, ct) = eta[1].sin_cos();
    let (ss, cs) = eta[2].sin_cos();
    [st * cs * cp + ss * sp, st * ss * cp - cs * sp, ct * cp]
}

/// W(η) of (5.1c), row-major, corrected: W₁₃ = cos φ·tan θ (D2.3). Singular at θ = ±π/2.
pub fn euler_rate_matrix(eta: &[f64]) -> [[f64; 3]; 3] {
    let (sp, cp) = eta[0].sin_cos();
    let (st, ct) = eta[1].sin_cos();
    let tt = st / ct;
    [[1.0, sp * tt, cp * tt], [0.0, cp, -sp], [0.0, sp / ct, cp / ct]]
}

/// W⁻¹(η), row-major (spec §1.1, checked there): ω = W⁻¹(η) η̇, used by the angle layer (5.26).
pub fn euler_rate_matrix_inv(eta: &[f64]) -> [[f64; 3]; 3] {
    let (sp, cp) = eta[0].sin_cos();
    let (st, ct) = eta[1].sin_cos();
    [[1.0, 0.0, -st], [0.0, cp, sp * ct], [0.0, -sp, cp * ct]]
}

impl Dynamics for SixDof {
    fn n(&self) -> usize {
        3
    }

    fn nx(&self) -> usize {
        12
    }

    fn nu(&self) -> usize {
        4
    }

    /// x = (ζ, v, η, ω), u = (F, τ_φ, τ_θ, τ_ψ); the virtual input is the applied one.
    fn rhs_virtual_into(&self, x: &[f64], u: &[f64], out: &mut [f64]) {
        let (v, eta, w) = (&x[3..6], &x[6..9], &x[9..12]);
        // (5.1a)
        out[..3].copy_from_slice(v);
        // (5.1b): v̇ = −g e₃ + r(η) F / m
        let r = thrust_axis(eta);
        let a = u[0] / self.mass;
        out[3] = r[0] * a;
        out[4] = r[1] * a;
        out[5] = r[2] * a - self.gravity;
        // (5.1c): η̇ = W(η) ω, or (4.1b): η̇ = ω
        if self.euler == EulerRates::Hover {
            out[6..9].copy_from_slice(w);
        } else {
            let wm = euler_rate_matrix(eta);
            for (row, o) in wm.iter().zip(&mut out[6..9]) {
                *o = row[0] * w[0] + row[1] * w[1] + row[2] * w[2];
            }
        }
        // (5.1d): ω̇ = J⁻¹(−ω × Jω + τ)
        let j = self.inertia;
        let jw = [j[0] * w[0], j[1] * w[1], j[2] * w[2]];
        let cross = [w[1] * jw[2] - w[2] * jw[1], w[2] * jw[0] - w[0] * jw[2], w[0] * jw[1] - w[1] * jw[0]];
        for c in 0..3 {
            out[9 + c] = (u[1 + c] - cross[c]) / j[c];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rhs(m: &SixDof, x: &[f64; 12], u: &[f64; 4]) -> [f64; 12] {
        let mut out = [f64::NAN; 12];
        m.rhs_virtual_into(x, u, &mut out);
        out
    }

    fn uav1() -> SixDof {
        SixDof::table_5_1(1).expect("UAV 1")
    }

    #[test]
    fn chapter_4_s_hover_euler_rates_give_eta_dot_equal_to_omega() {
        let x = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.3, 0.2, 0.1, 1.0, 2.0, 3.0];
        let hover = SixDof { euler: EulerRates::Hover, ..uav1() };
        let (a, b) = (rhs(&hover, &x, &[25.0, 0.1, 0.2, 0.3]), rhs(&uav1(), &x, &[25.0, 0.1, 0.2, 0.3]));
        assert_eq!(&a[6..9], &[1.0, 2.0, 3.0]);
        assert!((b[6] - 1.0).abs() > 0.1, "the full W(η) differs at this tilt: {:?}", &b[6..9]);
        // Everything but η̇ is the same.
        assert!(a.iter().zip(&b).enumerate().all(|(k, (p, q))| (6..9).contains(&k) || p == q));
    }

    #[test]
    fn table_5_1_is_transcribed() {
        let m = SixDof::table_5_1(4).expect("UAV 4");
        assert_eq!((m.mass, m.inertia, m.gravity), (2.70, [0.051, 0.051, 0.071], 9.81));
        assert_eq!(uav1().inertia, [0.043, 0.043, 0.063]);
        assert!(SixDof::table_5_1(0).is_none() && SixDof::table_5_1(5).is_none());
        assert_eq!((m.n(), m.nx(), m.nu()), (3, 12, 4));
    }

    #[test]
    fn hover_has_zero_acceleration_at_any_yaw() {
        let m = uav1();
        assert!((m.hover_thrust() - 25.7022).abs() < 1e-12);
        for psi in [0.0, 0.7, -2.0] {
            let mut x = [0.0; 12];
            x[..3].copy_from_slice(&[10.0, 2.0, 21.0]);
            x[8] = psi;
            let dx = rhs(&m, &x, &[m.hover_thrust(), 0.0, 0.0, 0.0]);
            assert!(dx.iter().all(|d| d.abs() < 1e-12), "{dx:?}");
        }
    }

    #[test]
    fn velocity_drives_position_and_zero_thrust_is_free_fall() {
        let m = uav1();
        let mut x = [0.0; 12];
        x[3..6].copy_from_slice(&[0.0, 2.0, -0.5]);
        let dx = rhs(&m, &x, &[0.0; 4]);
        assert_eq!(&dx[..6], &[0.0, 2.0, -0.5, 0.0, 0.0, -9.81]);
    }

    #[test]
    fn a_pure_roll_torque_gives_tau_over_jxx() {
        let m = uav1();
        let dx = rhs(&m, &[0.0; 12], &[m.hover_thrust(), 0.5, 0.0, 0.0]);
        // φ̈ = ṗ = τ_φ / Jxx = 0.5 / 0.043 at rest (the gyroscopic term vanishes with ω = 0).
        assert!((dx[9] - 0.5 / 0.043).abs() < 1e-12);
        assert_eq!((dx[10], dx[11]), (0.0, 0.0));
        let dx = rhs(&m, &[0.0; 12], &[m.hover_thrust(), 0.0, -0.2, 0.3]);
        assert!((dx[10] + 0.2 / 0.043).abs() < 1e-12 && (dx[11] - 0.3 / 0.063).abs() < 1e-12);
    }

    #[test]
    fn the_gyroscopic_term_is_minus_omega_cross_j_omega() {
        let m = uav1();
        let mut x = [0.0; 12];
        x[9..12].copy_from_slice(&[0.0, 1.0, 2.0]); // q = 1, r = 2
        let dx = rhs(&m, &x, &[m.hover_thrust(), 0.0, 0.0, 0.0]);
        // (ω × Jω)_x = q r (Jzz − Jyy) = 2·0.02 = 0.04; ṗ = −0.04/Jxx.
        assert!((dx[9] + 0.04 / 0.043).abs() < 1e-12);
        assert!(dx[10].abs() < 1e-15 && dx[11].abs() < 1e-15);
    }

    #[test]
    fn tilted_thrust_points_along_r_eta() {
        let m = uav1();
        let mut x = [0.0; 12];
        x[7] = 0.1; // θ = 0.1: the thrust tilts towards +x
        let f = 30.0;
        let dx = rhs(&m, &x, &[f, 0.0, 0.0, 0.0]);
        assert!((dx[3] - f * 0.1f64.sin() / 2.62).abs() < 1e-12);
        assert!(dx[4].abs() < 1e-15);
        assert!((dx[5] - (f * 0.1f64.cos() / 2.62 - 9.81)).abs() < 1e-12);
        // φ = 0.1: towards −y.
        let r = thrust_axis(&[0.1, 0.0, 0.0]);
        assert!((r[1] + 0.1f64.sin()).abs() < 1e-15 && r[0] == 0.0);
    }

    #[test]
    fn rk4_rolls_as_half_tau_over_jxx_t_squared() {
        use crate::integrate::{rk4_in_place, Rk4Work};
        let m = uav1();
        let (u, h) = ([m.hover_thrust(), 0.01, 0.0, 0.0], 0.01);
        let (mut x, mut work) = ([0.0; 12], Rk4Work::default());
        for _ in 0..100 {
            rk4_in_place(&mut x, h, &mut work, |_, x, out| m.rhs_virtual_into(x, &u, out));
        }
        // θ = ψ = 0 and q = r = 0 throughout, so φ̇ = p = (τ_φ/Jxx)·t and φ(1 s) = τ_φ/(2 Jxx).
        assert!((x[9] - 0.01 / 0.043).abs() < 1e-12, "p = {}", x[9]);
        assert!((x[6] - 0.005 / 0.043).abs() < 1e-12, "φ = {}", x[6]);
        assert!(x[7].abs() < 1e-15 && x[8].abs() < 1e-15 && x[10] == 0.0 && x[11] == 0.0);
        assert!(x[1] < 0.0, "a positive roll tilts the thrust towards −y");
    }

    #[test]
    fn w_is_identity_at_zero_and_w_inv_inverts_it() {
        let w0 = euler_rate_matrix(&[0.0, 0.0, 0.0]);
        assert_eq!(w0, [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
        let eta = [0.3, -0.4, 1.1];
        let (w, wi) = (euler_rate_matrix(&eta), euler_rate_matrix_inv(&eta));
        for (r, row) in w.iter().enumerate() {
            for c in 0..3 {
                let p: f64 = row.iter().zip(&wi).map(|(a, wk)| a * wk[c]).sum();
                assert!((p - if r == c { 1.0 } else { 0.0 }).abs() < 1e-12, "({r},{c}) = {p}");
            }
        }
        // The corrected entry (1,3) is cos φ·tan θ (the seed's cos ψ·tan θ is D2.3).
        assert!((w[0][2] - 0.3f64.cos() * (-0.4f64).tan()).abs() < 1e-15);
    }

    #[test]
    fn euler_rates_follow_w_eta_omega() {
        let m = uav1();
        let mut x = [0.0; 12];
        x[6..9].copy_from_slice(&[0.2, 0.1, 0.0]);
        x[9..12].copy_from_slice(&[0.0, 0.0, 1.0]); // pure body yaw rate r = 1
        let dx = rhs(&m, &x, &[m.hover_thrust(), 0.0, 0.0, 0.0]);
        let (sp, cp, tt, ct) = (0.2f64.sin(), 0.2f64.cos(), 0.1f64.tan(), 0.1f64.cos());
        assert!((dx[6] - cp * tt).abs() < 1e-15);
        assert!((dx[7] + sp).abs() < 1e-15);
        assert!((dx[8] - cp / ct).abs() < 1e-15);
    }
}
