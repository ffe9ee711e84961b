//! The translational quadrotor of (6.80): state (ζ, v) ∈ ℝ⁶ (n = 3, r = 2), applied input
//! (u_F, φ, θ, ψ) with total thrust F = m·g + u_F. The virtual input is the specific thrust
//! vector w = r(η)·F/m, so v̇ = −g·e₃ + w is linear in w; with ψ = 0 the applied input is
//! recovered from w in closed form.

use nalgebra::{DMatrix, DVector};

use super::{chain_into, Dynamics, StrictFeedback, VirtualInputSet};

/// The quadrotor of (6.80) with its mass and gravity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Uav {
    /// Mass m, kg.
    pub mass: f64,
    /// Gravitational acceleration g, m/s².
    pub gravity: f64,
}

impl Uav {
    /// (w_z,min, ‖w‖_max, tan φ_max, tan θ_max) of the applied bounds `[lo, hi]` (6.81)-(6.82).
    fn limits(&self, lo: &[f64], hi: &[f64]) -> (f64, f64, f64, f64) {
        let (mass, gravity) = (self.mass, self.gravity);
        let wz_min = (mass * gravity + lo[0]) / mass;
        let w_max = (mass * gravity + hi[0]) / mass;
        let t_phi = hi[1].min(-lo[1]).tan();
        let t_theta = hi[2].min(-lo[2]).tan();
        (wz_min, w_max, t_phi, t_theta)
    }
}

impl Dynamics for Uav {
    fn n(&self) -> usize {
        3
    }

    fn nx(&self) -> usize {
        self.n() * self.r()
    }

    fn nu(&self) -> usize {
        4
    }

    fn to_virtual(&self, u: &[f64]) -> DVector<f64> {
        let (mass, gravity) = (self.mass, self.gravity);
        let (phi, theta, psi) = (u[1], u[2], u[3]);
        let f = (mass * gravity + u[0]) / mass;
        // r(η) of (2.5).
        DVector::from_column_slice(&[
            f * (theta.sin() * psi.cos() * phi.cos() + psi.sin() * phi.sin()),
            f * (theta.sin() * psi.sin() * phi.cos() - psi.cos() * phi.sin()),
            f * theta.cos() * phi.cos(),
        ])
    }

    fn rhs_virtual_into(&self, x: &[f64], v: &[f64], out: &mut [f64]) {
        let top = chain_into(3, 2, x, out);
        top.copy_from_slice(&v[..3]);
        top[2] -= self.gravity;
    }
}

impl StrictFeedback for Uav {
    fn r(&self) -> usize {
        2
    }

    fn f(&self, _x: &[f64]) -> DVector<f64> {
        DVector::from_column_slice(&[0.0, 0.0, -self.gravity])
    }

    fn is_affine(&self) -> bool {
        true
    }

    /// F = m‖w‖, φ = asin(−w_y/‖w‖), θ = atan2(w_x, w_z), ψ = 0.
    fn to_applied(&self, v: &[f64]) -> DVector<f64> {
        let (mass, gravity) = (self.mass, self.gravity);
        let norm = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt().max(1e-9);
        let phi = (-v[1] / norm).clamp(-1.0, 1.0).asin();
        let theta = v[0].atan2(v[2]);
        DVector::from_column_slice(&[mass * norm - mass * gravity, phi, theta, 0.0])
    }

    /// An inner approximation that keeps every recovered (u_F, φ, θ, 0) inside (6.81)-(6.82):
    /// w_z ≥ (mg + u_F,min)/m, |w_x| ≤ tan(θ_max)·w_z, |w_y| ≤ tan(φ_max)·w_z, ‖w‖ ≤ (mg + u_F,max)/m.
    fn virtual_set(&self, lo: &[f64], hi: &[f64]) -> VirtualInputSet {
        let (wz_min, w_max, t_phi, t_theta) = self.limits(lo, hi);
        VirtualInputSet {
            rows: vec![
                (vec![0.0, 0.0, -1.0], -wz_min),
                (vec![1.0, 0.0, -t_theta], 0.0),
                (vec![-1.0, 0.0, -t_theta], 0.0),
                (vec![0.0, 1.0, -t_phi], 0.0),
                (vec![0.0, -1.0, -t_phi], 0.0),
            ],
            balls: vec![w_max],
        }
    }

    /// The thrust vector is clipped vertical component first, then the tilt, then the
    /// horizontal part is shortened until ‖w‖ fits.
    fn saturate_virtual(&self, v: &[f64], lo: &[f64], hi: &[f64]) -> DVector<f64> {
        let (wz_min, w_max, t_phi, t_theta) = self.limits(lo, hi);
        let wz = v[2].clamp(wz_min, w_max);
        let mut wx = v[0].clamp(-t_theta * wz, t_theta * wz);
        let mut wy = v[1].clamp(-t_phi * wz, t_phi * wz);
        let room = (w_max * w_max - wz * wz).max(0.0).sqrt();
        let horiz = (wx * wx + wy * wy).sqrt();
        if horiz > room {
            let k = room / horiz;
            wx *= k;
            wy *= k;
        }
        DVector::from_column_slice(&[wx, wy, wz])
    }

    /// Near hover u_F ≈ m(w_z − g), θ ≈ w_x/g, φ ≈ −w_y/g; ψ = 0 contributes nothing.
    fn virtual_input_weight(&self, r: &[f64]) -> (DMatrix<f64>, DVector<f64>) {
        let (mass, gravity) = (self.mass, self.gravity);
        let g2 = gravity * gravity;
        let rv = DMatrix::from_diagonal(&DVector::from_column_slice(&[r[2] / g2, r[1] / g2, r[0] * mass * mass]));
        (rv, DVector::from_column_slice(&[0.0, 0.0, gravity]))
    }
}
