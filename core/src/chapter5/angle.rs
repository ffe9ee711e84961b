//! The intermediate angle layer (5.25)–(5.26) (lines 2306–2318), spec §2.6:
//!
//! ```text
//! e_η = η − ηᵈ                                   (5.25)
//! ωᵈ  = W⁻¹(η)·(−c_η e_η + η̇ᵈ)                   (5.26)
//! ```
//!
//! With ω = ωᵈ this gives ė_η = −c_η e_η exactly (5.39). W is the corrected one of spec §1.1
//! (D2.3). ηᵈ is piecewise constant by (5.20b), so η̇ᵈ = 0 between outer updates (D5.14, \[D\]);
//! [`AngleLayer::desired_rates`] still takes η̇ᵈ for a caller that differences the outer samples.
//!
//! The rate layer (5.28) needs ω̇ᵈ, which the seed never writes. With η̇ᵈ = 0 it is analytic
//! (spec §2.7): ω̇ᵈ = −c_η·(d/dt[W⁻¹(η)]·e_η + ω), using W⁻¹(η)·η̇ = ω and η̇ = W(η)ω.
//!
//! No wrapping of the yaw error: ψᵈ is fixed at 0 (§6) and |ψ| stays small, as in the seed.

use crate::model::sixdof::{euler_rate_matrix, euler_rate_matrix_inv};

/// A bad angle-layer gain.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("angle-layer gain c_eta = {0} 1/s: must be finite and > 0")]
pub struct AngleGainError(pub f64);

/// The angle layer of one UAV: its gain c_η (Table 5.3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AngleLayer {
    gain: f64,
}

fn mat_vec(m: &[[f64; 3]; 3], v: &[f64; 3]) -> [f64; 3] {
    m.map(|row| row[0] * v[0] + row[1] * v[1] + row[2] * v[2])
}

impl AngleLayer {
    /// The layer with gain `c_eta` (c_η, 1/s).
    pub fn new(c_eta: f64) -> Result<AngleLayer, AngleGainError> {
        if !(c_eta.is_finite() && c_eta > 0.0) {
            return Err(AngleGainError(c_eta));
        }
        Ok(AngleLayer { gain: c_eta })
    }

    /// UAV `uav` (1-based) of Table 5.3 (lines 2564–2581): c_η = 20, 20.2, 20, 21; `None` otherwise.
    pub fn table_5_3(uav: usize) -> Option<AngleLayer> {
        let c = [20.0, 20.2, 20.0, 21.0];
        uav.checked_sub(1).and_then(|i| c.get(i)).map(|&gain| AngleLayer { gain })
    }

    /// The gain c_η, 1/s.
    pub fn gain(&self) -> f64 {
        self.gain
    }

    /// (5.25): e_η = η − ηᵈ, rad.
    pub fn error(eta: &[f64; 3], eta_d: &[f64; 3]) -> [f64; 3] {
        std::array::from_fn(|k| eta[k] - eta_d[k])
    }

    /// (5.26): the desired body rates ωᵈ = W⁻¹(η)·(−c_η e_η + η̇ᵈ), rad/s.
    pub fn desired_rates(&self, eta: &[f64; 3], eta_d: &[f64; 3], eta_d_dot: &[f64; 3]) -> [f64; 3] {
        let e = AngleLayer::error(eta, eta_d);
        let euler_rates: [f64; 3] = std::array::from_fn(|k| -self.gain * e[k] + eta_d_dot[k]);
        mat_vec(&euler_rate_matrix_inv(eta), &euler_rates)
    }

    /// ω̇ᵈ of (5.26) for a held ηᵈ (η̇ᵈ = 0, spec §2.7): −c_η·(d/dt[W⁻¹(η)]·e_η + ω), rad/s²,
    /// with η̇ = W(η)ω taken from the body rates `omega`.
    pub fn desired_rates_derivative(&self, eta: &[f64; 3], eta_d: &[f64; 3], omega: &[f64; 3]) -> [f64; 3] {
        let e = AngleLayer::error(eta, eta_d);
        let [phi_dot, theta_dot, _] = mat_vec(&euler_rate_matrix(eta), omega);
        let (sp, cp) = eta[0].sin_cos();
        let (st, ct) = eta[1].sin_cos();
        let w_inv_dot = [
            [0.0, 0.0, -ct * theta_dot],
            [0.0, -sp * phi_dot, cp * ct * phi_dot - sp * st * theta_dot],
            [0.0, -cp * phi_dot, -sp * ct * phi_dot - cp * st * theta_dot],
        ];
        let d = mat_vec(&w_inv_dot, &e);
        std::array::from_fn(|k| -self.gain * (d[k] + omega[k]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_5_3_gains_and_validation() {
        let gains: Vec<f64> = (1..=4).filter_map(AngleLayer::table_5_3).map(|a| a.gain()).collect();
        assert_eq!(gains, vec![20.0, 20.2, 20.0, 21.0]);
        assert!(AngleLayer::table_5_3(0).is_none() && AngleLayer::table_5_3(5).is_none());
        assert_eq!(AngleLayer::new(-1.0), Err(AngleGainError(-1.0)));
        assert!(AngleLayer::new(f64::NAN).is_err());
    }

    #[test]
    fn at_level_attitude_the_desired_rates_are_minus_c_eta_e_eta() {
        let a = AngleLayer::new(20.0).expect("valid gain");
        let wd = a.desired_rates(&[0.0; 3], &[0.1, -0.05, 0.02], &[0.0; 3]);
        let expected = [2.0, -1.0, 0.4];
        assert!(wd.iter().zip(&expected).all(|(a, b)| (a - b).abs() < 1e-12), "{wd:?}");
    }

    #[test]
    fn with_omega_equal_omega_d_the_euler_error_decays_at_c_eta() {
        // (5.39): W(η)·ωᵈ = −c_η e_η + η̇ᵈ at any non-singular attitude.
        let a = AngleLayer::new(20.0).expect("valid gain");
        let (eta, eta_d, eta_d_dot) = ([0.3, -0.4, 0.2], [0.1, 0.1, 0.0], [0.5, 0.0, -0.1]);
        let wd = a.desired_rates(&eta, &eta_d, &eta_d_dot);
        let eta_dot = mat_vec(&euler_rate_matrix(&eta), &wd);
        for k in 0..3 {
            let want = -20.0 * (eta[k] - eta_d[k]) + eta_d_dot[k];
            assert!((eta_dot[k] - want).abs() < 1e-12, "axis {k}: {} vs {want}", eta_dot[k]);
        }
    }

    #[test]
    fn the_analytic_derivative_matches_a_finite_difference_along_the_motion() {
        let a = AngleLayer::new(20.0).expect("valid gain");
        let (eta, eta_d, omega) = ([0.3, -0.2, 0.1], [0.0, 0.1, 0.0], [0.7, -0.4, 0.9]);
        let h = 1e-6;
        let eta_dot = mat_vec(&euler_rate_matrix(&eta), &omega);
        let eta_plus: [f64; 3] = std::array::from_fn(|k| eta[k] + h * eta_dot[k]);
        let eta_minus: [f64; 3] = std::array::from_fn(|k| eta[k] - h * eta_dot[k]);
        let (wp, wm) = (a.desired_rates(&eta_plus, &eta_d, &[0.0; 3]), a.desired_rates(&eta_minus, &eta_d, &[0.0; 3]));
        let an = a.desired_rates_derivative(&eta, &eta_d, &omega);
        for k in 0..3 {
            let fd = (wp[k] - wm[k]) / (2.0 * h);
            assert!((fd - an[k]).abs() < 1e-5 * (1.0 + fd.abs()), "axis {k}: fd {fd} vs analytic {}", an[k]);
        }
    }
}
