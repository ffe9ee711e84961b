//! The feasible law (6.15) of Lemma 6.1: the LMPC's fallback and the selectable baseline.
//!
//! v = G⁻¹(v^a + v^d), v^a = −c·s − Σλ_l(x_{l+2} − ξ_{l+2} − Δ̂_{l+2}) − f(x) + ξ̇_r,
//! v^d = −k_s·χ̲⁻¹·sgn(s), u⁰ = sat(v). The saturation maps onto the admissible virtual-input
//! set (the χ·v of (3.19) for boxes; see [`StrictFeedback::saturate_virtual`] for the UAV).

use nalgebra::{DMatrix, DVector};

use crate::model::{FollowerModel, StrictFeedback};
use crate::sliding::SlidingSurface;

/// Gains of (6.15) for a follower of model `M`.
#[derive(Debug, Clone)]
pub struct FeasibleLaw<M = FollowerModel> {
    /// Dynamics of the follower.
    pub model: M,
    /// Sliding surface (6.14b) whose variable s the law drives to zero.
    pub surface: SlidingSurface,
    /// Gain c of the −c·s term.
    pub c: f64,
    /// Gain k_s of the discontinuous term v^d.
    pub k_s: f64,
    /// Lower bounds of the applied input, length nu.
    pub u_min: Vec<f64>,
    /// Upper bounds of the applied input, length nu.
    pub u_max: Vec<f64>,
}

/// What the estimator hands the controller at t_k.
#[derive(Debug, Clone)]
pub struct Reference<'a> {
    /// ξ̂_i, length nx.
    pub xi: &'a DVector<f64>,
    /// Ŝ_i, nx × nx.
    pub s_hat: &'a DMatrix<f64>,
    /// Δ̂_i, length nx.
    pub delta: &'a DVector<f64>,
    /// An output map C₀ from the exosystem's state to the reference state the follower tracks
    /// (Chapter 3's harmonic reference (3.39) needs more exosystem states than it has outputs):
    /// `xi` and `s_hat` are then the exosystem's and the reference is C₀ξ, its derivative C₀Ŝξ.
    /// None (Chapter 6): the identity.
    pub output: Option<&'a DMatrix<f64>>,
}

impl Reference<'_> {
    /// The reference state for an exosystem state ξ: C₀ξ, or ξ itself.
    pub fn point(&self, xi: &DVector<f64>) -> DVector<f64> {
        match self.output {
            Some(c0) => c0 * xi,
            None => xi.clone(),
        }
    }

    /// Its time derivative: C₀Ŝξ, or Ŝξ.
    pub fn point_dot(&self, xi: &DVector<f64>) -> DVector<f64> {
        let d = self.s_hat * xi;
        match self.output {
            Some(c0) => c0 * d,
            None => d,
        }
    }
}

impl<M: StrictFeedback> FeasibleLaw<M> {
    /// Saturated virtual input u⁰ for state x and leader estimate ξ (already propagated to the
    /// instant of interest).
    pub fn virtual_input(&self, x: &DVector<f64>, xi: &DVector<f64>, s_hat: &DMatrix<f64>, delta: &DVector<f64>) -> DVector<f64> {
        self.virtual_input_at(x, xi, &(s_hat * xi), delta)
    }

    /// [`FeasibleLaw::virtual_input`] for the reference state ξ and its derivative ξ̇ given.
    pub fn virtual_input_at(&self, x: &DVector<f64>, xi: &DVector<f64>, xi_dot: &DVector<f64>, delta: &DVector<f64>) -> DVector<f64> {
        let s = self.surface.s(x, xi, delta);
        let drift = self.surface.drift(&self.model, x, xi, xi_dot, delta);
        let va = -&s * self.c - drift; // (6.15c)
        let vd = s.map(|e| -self.k_s * sgn(e)); // (6.15d), χ̲ = I
        let g = self.model.g(x.as_slice());
        let v = g.clone().try_inverse().unwrap_or(g) * (va + vd); // (6.15b)
        self.model.saturate_virtual(v.as_slice(), &self.u_min, &self.u_max) // (6.15a)
    }

    /// The law's closed-loop prediction over `steps` periods of `dt` (for assumed trajectories):
    /// virtual inputs and states at the period boundaries.
    pub fn rollout(
        &self,
        x0: &DVector<f64>,
        r: &Reference<'_>,
        dt: f64,
        steps: usize,
        substeps: usize,
    ) -> (Vec<DVector<f64>>, Vec<DVector<f64>>) {
        let phi = (r.s_hat * dt).exp();
        let (mut x, mut xi) = (x0.clone(), r.xi.clone());
        let (mut xs, mut vs) = (vec![x.clone()], Vec::with_capacity(steps));
        for _ in 0..steps {
            let v = self.virtual_input_at(&x, &r.point(&xi), &r.point_dot(&xi), r.delta);
            x = crate::mpc::propagate(&self.model, &x, v.as_slice(), dt, substeps);
            xi = &phi * xi;
            xs.push(x.clone());
            vs.push(v);
        }
        (vs, xs)
    }
}

fn sgn(e: f64) -> f64 {
    if e > 0.0 {
        1.0
    } else if e < 0.0 {
        -1.0
    } else {
        0.0
    }
}
