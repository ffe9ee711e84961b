//! Follower dynamics, as two traits and one file per model.
//!
//! [`Dynamics`] is what the world integrates: a state, an applied input and ẋ. Any vehicle is one
//! (Chapter 5's 6-DOF quadrotor, [`sixdof`], is one and nothing more). [`StrictFeedback`] is the
//! canonical form (6.1) that the Chapter 6 observer, sliding surface, feasible law and LMPC are written against:
//! ẋ_1 = x_2, …, ẋ_{r−1} = x_r, ẋ_r = f(x) + G(x)·v, with y = x_1 ∈ ℝⁿ.
//!
//! `v` is the *virtual* input that enters (6.1) affinely. For the third-order systems of (6.75)
//! ([`third_order`]) it is the applied input itself, which is what the default methods assume.
//! For the UAV (6.80) ([`uav`]) it is the specific thrust vector w = r(η)·F/m with F = m·g + u_F,
//! so that v̇ = −g + w is linear in w; the applied input (u_F, φ, θ, ψ) is recovered in closed
//! form with ψ = 0.
//!
//! [`FollowerModel`] is the closed set of (6.1) models a scenario can name (`ModelSpec`),
//! dispatched statically; [`PlantModel`] is what the world integrates: any `FollowerModel` or
//! the 6-DOF quadrotor (`ModelSpec::Quadrotor6Dof`), which Chapter 6's law refuses. A new model
//! is a new file here, a variant of `ModelSpec` and of `FollowerModel` (or, without the form
//! (6.1), of `PlantModel` only).

/// `impl Dynamics` for a closed set of models (an enum of one model per variant), forwarding every
/// method, defaults included, so a model's own override is the one that runs: one list of the
/// trait's methods for every set.
macro_rules! forward_dynamics {
    ($set:ident { $($variant:ident),+ $(,)? }) => {
        impl $crate::model::Dynamics for $set {
            fn n(&self) -> usize {
                match self { $($set::$variant(m) => m.n()),+ }
            }

            fn nx(&self) -> usize {
                match self { $($set::$variant(m) => m.nx()),+ }
            }

            fn nu(&self) -> usize {
                match self { $($set::$variant(m) => m.nu()),+ }
            }

            fn to_virtual(&self, u: &[f64]) -> nalgebra::DVector<f64> {
                match self { $($set::$variant(m) => m.to_virtual(u)),+ }
            }

            fn rhs_virtual_into(&self, x: &[f64], v: &[f64], out: &mut [f64]) {
                match self { $($set::$variant(m) => m.rhs_virtual_into(x, v, out)),+ }
            }
        }
    };
}

mod follower;
pub mod kinematic;
mod plant_model;
pub mod sixdof;
pub mod third_order;
pub mod uav;

use nalgebra::{DMatrix, DVector};

pub use follower::{FollowerModel, NotStrictFeedback};
pub use kinematic::PlanarKinematic;
pub use plant_model::PlantModel;
pub use sixdof::SixDof;
pub use third_order::{ThirdOrderA, ThirdOrderB, ThirdOrderC};
pub use uav::Uav;

/// Convex set of admissible virtual inputs: `a·v ≤ b` rows and `‖v‖ ≤ radius` balls.
#[derive(Debug, Clone, PartialEq)]
pub struct VirtualInputSet {
    /// Half-spaces (a, b): a·v ≤ b.
    pub rows: Vec<(Vec<f64>, f64)>,
    /// Radii of the balls ‖v‖ ≤ radius.
    pub balls: Vec<f64>,
}

/// What the world's plant integrates. The applied input is held over a tick, so it is mapped
/// once ([`Dynamics::to_virtual`]) and the right-hand side ([`Dynamics::rhs_virtual_into`]) is
/// evaluated on the mapped input at every RK4 stage.
pub trait Dynamics {
    /// Output dimension n: the first n states are the position y.
    fn n(&self) -> usize;

    /// State dimension.
    fn nx(&self) -> usize;

    /// Applied input dimension.
    fn nu(&self) -> usize;

    /// Virtual input produced by an applied input (default: the applied input itself).
    fn to_virtual(&self, u: &[f64]) -> DVector<f64> {
        DVector::from_column_slice(u)
    }

    /// ẋ for a virtual input v, written into `out` without allocating (the world's hot path).
    fn rhs_virtual_into(&self, x: &[f64], v: &[f64], out: &mut [f64]);
}

/// The strict-feedback form (6.1). The defaults are the case of (6.75): G = I, v = u, box bounds.
pub trait StrictFeedback: Dynamics {
    /// Relative degree r (the state dimension is rn).
    fn r(&self) -> usize;

    /// f(x) of (6.1), length n.
    fn f(&self, x: &[f64]) -> DVector<f64>;

    /// G(x) of (6.1), n × n (identity for every model of the seed's examples).
    fn g(&self, _x: &[f64]) -> DMatrix<f64> {
        DMatrix::identity(self.n(), self.n())
    }

    /// Whether ẋ is affine in (x, v), so that the Jacobians of a sub-step map are the same at
    /// every point (the LMPC then computes them once).
    fn is_affine(&self) -> bool {
        false
    }

    /// ẋ for a virtual input v.
    fn rhs_virtual(&self, x: &[f64], v: &[f64]) -> DVector<f64> {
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

    /// ẋ for an applied input u.
    fn rhs_applied(&self, x: &[f64], u: &[f64]) -> DVector<f64> {
        let v = self.to_virtual(u);
        self.rhs_virtual(x, v.as_slice())
    }

    /// Applied input that realises a virtual input (default: the virtual input itself).
    fn to_applied(&self, v: &[f64]) -> DVector<f64> {
        DVector::from_column_slice(v)
    }

    /// The admissible virtual inputs for applied bounds `[lo, hi]` (default: the box itself).
    fn virtual_set(&self, lo: &[f64], hi: &[f64]) -> VirtualInputSet {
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

    /// The saturation of (6.15a) mapped onto the admissible virtual set (default: for boxes this
    /// is the χ·v of (3.19)).
    fn saturate_virtual(&self, v: &[f64], lo: &[f64], hi: &[f64]) -> DVector<f64> {
        DVector::from_iterator(v.len(), v.iter().zip(lo.iter().zip(hi)).map(|(x, (l, h))| x.clamp(*l, *h)))
    }

    /// ‖u‖²_R on the applied input, approximated as a quadratic in the virtual input around the
    /// reference returned here: ‖u‖²_R ≈ (v − v_ref)ᵀ R_v (v − v_ref) (default, exact for v = u:
    /// R_v = diag(r), v_ref = 0).
    fn virtual_input_weight(&self, r: &[f64]) -> (DMatrix<f64>, DVector<f64>) {
        (DMatrix::from_diagonal(&DVector::from_column_slice(r)), DVector::zeros(r.len()))
    }
}

/// The integrator chain of (6.1), ẋ_l = x_{l+1} for l < r, written into `out`; returns the last
/// block ẋ_r for the model to fill.
fn chain_into<'a>(n: usize, r: usize, x: &[f64], out: &'a mut [f64]) -> &'a mut [f64] {
    out[..(r - 1) * n].copy_from_slice(&x[n..r * n]);
    &mut out[(r - 1) * n..r * n]
}
