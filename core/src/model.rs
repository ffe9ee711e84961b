//! Follower dynamics in the canonical strict-feedback form (6.1):
//! ẋ_1 = x_2, …, ẋ_{r−1} = x_r, ẋ_r = f(x) + G(x)·v, with y = x_1 ∈ ℝⁿ.
//!
//! `v` is the *virtual* input that enters (6.1) affinely. For the third-order systems of (6.75) it
//! is the applied input itself. For the UAV (6.80) it is the specific thrust vector
//! w = r(η)·F/m with F = m·g + u_F, so that v̇ = −g + w is linear in w; the applied input
//! (u_F, φ, θ, ψ) is recovered in closed form with ψ = 0.

use nalgebra::{DMatrix, DVector};

use crate::scenario::ModelSpec;

/// The dynamics of one follower.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FollowerModel {
    /// Which model of the scenario this is.
    pub spec: ModelSpec,
}

/// Convex set of admissible virtual inputs: `a·v ≤ b` rows and `‖v‖ ≤ radius` balls.
#[derive(Debug, Clone, PartialEq)]
pub struct VirtualInputSet {
    /// Half-spaces (a, b): a·v ≤ b.
    pub rows: Vec<(Vec<f64>, f64)>,
    /// Radii of the balls ‖v‖ ≤ radius.
    pub balls: Vec<f64>,
}

impl FollowerModel {
    /// The model of a scenario's `ModelSpec`.
    pub fn new(spec: ModelSpec) -> Self {
        FollowerModel { spec }
    }

    /// Output dimension n.
    pub fn n(&self) -> usize {
        match self.spec {
            ModelSpec::Uav { .. } => 3,
            _ => 1,
        }
    }

    /// Relative degree r.
    pub fn r(&self) -> usize {
        match self.spec {
            ModelSpec::Uav { .. } => 2,
            _ => 3,
        }
    }

    /// State dimension rn.
    pub fn nx(&self) -> usize {
        self.n() * self.r()
    }

    /// Applied input dimension (1 for (6.75), 4 for the UAV).
    pub fn nu(&self) -> usize {
        match self.spec {
            ModelSpec::Uav { .. } => 4,
            _ => 1,
        }
    }

    /// f(x) of (6.1), length n.
    pub fn f(&self, x: &[f64]) -> DVector<f64> {
        match self.spec {
            ModelSpec::ThirdOrderA => DVector::from_element(1, x[0] * x[1] + x[2] - x[0].powi(3)),
            ModelSpec::ThirdOrderB => DVector::from_element(1, x[0] * x[1].sin() + x[2].cos().powi(2)),
            ModelSpec::ThirdOrderC => {
                let a = x[0] + x[1] - 1.0;
                DVector::from_element(1, -0.5 * a * a * (x[2] - 1.0))
            }
            ModelSpec::Uav { gravity, .. } => DVector::from_column_slice(&[0.0, 0.0, -gravity]),
        }
    }

    /// G(x) of (6.1), n × n (identity for every model of the seed's examples).
    pub fn g(&self, _x: &[f64]) -> DMatrix<f64> {
        DMatrix::identity(self.n(), self.n())
    }

    /// ẋ for a virtual input v.
    pub fn rhs_virtual(&self, x: &[f64], v: &[f64]) -> DVector<f64> {
        let (n, r) = (self.n(), self.r());
        let mut dx = DVector::zeros(n * r);
        for l in 0..r - 1 {
            for c in 0..n {
                dx[l * n + c] = x[(l + 1) * n + c];
            }
        }
        let top = self.f(x) + self.g(x) * DVector::from_column_slice(v);
        for c in 0..n {
            dx[(r - 1) * n + c] = top[c];
        }
        dx
    }

    /// ẋ for a virtual input v, written into `out` without allocating (the world's hot path).
    pub fn rhs_virtual_into(&self, x: &[f64], v: &[f64], out: &mut [f64]) {
        let (n, r) = (self.n(), self.r());
        out[..(r - 1) * n].copy_from_slice(&x[n..r * n]);
        let top = &mut out[(r - 1) * n..r * n];
        match self.spec {
            ModelSpec::Uav { gravity, .. } => {
                top.copy_from_slice(&v[..3]);
                top[2] -= gravity;
            }
            _ => {
                let f = self.f(x);
                top[0] = f[0] + v[0];
            }
        }
    }

    /// ẋ for an applied input u (what the world integrates).
    pub fn rhs_applied(&self, x: &[f64], u: &[f64]) -> DVector<f64> {
        let v = self.to_virtual(u);
        self.rhs_virtual(x, v.as_slice())
    }

    /// Virtual input produced by an applied input.
    pub fn to_virtual(&self, u: &[f64]) -> DVector<f64> {
        match self.spec {
            ModelSpec::Uav { mass, gravity } => {
                let (phi, theta, psi) = (u[1], u[2], u[3]);
                let f = (mass * gravity + u[0]) / mass;
                // r(η) of (2.5).
                DVector::from_column_slice(&[
                    f * (theta.sin() * psi.cos() * phi.cos() + psi.sin() * phi.sin()),
                    f * (theta.sin() * psi.sin() * phi.cos() - psi.cos() * phi.sin()),
                    f * theta.cos() * phi.cos(),
                ])
            }
            _ => DVector::from_column_slice(u),
        }
    }

    /// Applied input that realises a virtual input. For the UAV (ψ = 0):
    /// F = m‖w‖, φ = asin(−w_y/‖w‖), θ = atan2(w_x, w_z).
    pub fn from_virtual(&self, v: &[f64]) -> DVector<f64> {
        match self.spec {
            ModelSpec::Uav { mass, gravity } => {
                let norm = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt().max(1e-9);
                let phi = (-v[1] / norm).clamp(-1.0, 1.0).asin();
                let theta = v[0].atan2(v[2]);
                DVector::from_column_slice(&[mass * norm - mass * gravity, phi, theta, 0.0])
            }
            _ => DVector::from_column_slice(v),
        }
    }

    /// The admissible virtual inputs for applied bounds `[lo, hi]`. For the UAV this is an inner
    /// approximation that keeps every recovered (u_F, φ, θ, 0) inside (6.81)-(6.82):
    /// w_z ≥ (mg + u_F,min)/m, |w_x| ≤ tan(θ_max)·w_z, |w_y| ≤ tan(φ_max)·w_z, ‖w‖ ≤ (mg + u_F,max)/m.
    pub fn virtual_set(&self, lo: &[f64], hi: &[f64]) -> VirtualInputSet {
        match self.spec {
            ModelSpec::Uav { mass, gravity } => {
                let wz_min = (mass * gravity + lo[0]) / mass;
                let w_max = (mass * gravity + hi[0]) / mass;
                let t_phi = hi[1].min(-lo[1]).tan();
                let t_theta = hi[2].min(-lo[2]).tan();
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
            _ => {
                let n = lo.len();
                let mut rows = Vec::with_capacity(2 * n);
                for c in 0..n {
                    let mut e = vec![0.0; n];
                    e[c] = 1.0;
                    rows.push((e.clone(), hi[c]));
                    e[c] = -1.0;
                    rows.push((e, -lo[c]));
                }
                VirtualInputSet { rows, balls: vec![] }
            }
        }
    }

    /// The saturation of (6.15a) mapped onto the admissible virtual set. For boxes this is the
    /// χ·v of (3.19). For the UAV the thrust vector is clipped vertical component first, then the
    /// tilt, then the horizontal part is shortened until ‖w‖ fits.
    pub fn saturate_virtual(&self, v: &[f64], lo: &[f64], hi: &[f64]) -> DVector<f64> {
        match self.spec {
            ModelSpec::Uav { mass, gravity } => {
                let wz_min = (mass * gravity + lo[0]) / mass;
                let w_max = (mass * gravity + hi[0]) / mass;
                let t_phi = hi[1].min(-lo[1]).tan();
                let t_theta = hi[2].min(-lo[2]).tan();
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
            _ => DVector::from_iterator(v.len(), v.iter().zip(lo.iter().zip(hi)).map(|(x, (l, h))| x.clamp(*l, *h))),
        }
    }

    /// ‖u‖²_R on the applied input, approximated as a quadratic in the virtual input around the
    /// reference returned here: ‖u‖²_R ≈ (v − v_ref)ᵀ R_v (v − v_ref). Exact for (6.75). For the UAV,
    /// near hover u_F ≈ m(w_z − g), θ ≈ w_x/g, φ ≈ −w_y/g; ψ = 0 contributes nothing.
    pub fn virtual_input_weight(&self, r: &[f64]) -> (DMatrix<f64>, DVector<f64>) {
        match self.spec {
            ModelSpec::Uav { mass, gravity } => {
                let g2 = gravity * gravity;
                let rv = DMatrix::from_diagonal(&DVector::from_column_slice(&[r[2] / g2, r[1] / g2, r[0] * mass * mass]));
                (rv, DVector::from_column_slice(&[0.0, 0.0, gravity]))
            }
            _ => (DMatrix::from_diagonal(&DVector::from_column_slice(r)), DVector::zeros(r.len())),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn uav() -> FollowerModel {
        FollowerModel::new(ModelSpec::Uav { mass: 2.618, gravity: 9.81 })
    }

    #[test]
    fn uav_virtual_round_trip() {
        let m = uav();
        let u = [1.3, 0.2, -0.3, 0.0];
        let w = m.to_virtual(&u);
        let back = m.from_virtual(w.as_slice());
        for (a, b) in u.iter().zip(back.iter()) {
            assert!((a - b).abs() < 1e-12, "{u:?} vs {back:?}");
        }
    }

    #[test]
    fn uav_virtual_set_maps_inside_applied_bounds() {
        let m = uav();
        let (lo, hi) = ([-4.0, -0.5, -0.5, -0.1], [4.0, 0.5, 0.5, 0.1]);
        for v in [[30.0, -30.0, 50.0], [0.0, 0.0, 0.0], [-5.0, 5.0, 9.0], [3.0, 4.0, -2.0]] {
            let w = m.saturate_virtual(&v, &lo, &hi);
            let set = m.virtual_set(&lo, &hi);
            for (a, b) in &set.rows {
                let lhs: f64 = a.iter().zip(w.iter()).map(|(x, y)| x * y).sum();
                assert!(lhs <= b + 1e-9);
            }
            assert!(w.norm() <= set.balls[0] + 1e-9);
            let u = m.from_virtual(w.as_slice());
            for c in 0..4 {
                assert!(u[c] >= lo[c] - 1e-9 && u[c] <= hi[c] + 1e-9, "{u:?}");
            }
        }
    }

    #[test]
    fn third_order_c_uses_its_own_state() {
        let m = FollowerModel::new(ModelSpec::ThirdOrderC);
        let dx = m.rhs_virtual(&[0.5, 2.0, 3.0], &[0.0]);
        assert_eq!((dx[0], dx[1]), (2.0, 3.0));
        assert!((dx[2] - (-0.5 * 1.5f64.powi(2) * 2.0)).abs() < 1e-12);
    }
}
