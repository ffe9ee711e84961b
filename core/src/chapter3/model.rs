//! The prediction model (3.17c): ẋ_rᵖ = f(xᵖ) + G(xᵖ)(Θ̂⁻¹u_cᵖ + ϑ̂⁰), i.e. the plant's form (6.1)
//! with f' = f + Gϑ̂⁰ and G' = GΘ̂⁻¹, and the virtual input the command u_c itself. Chapter 6's
//! LMPC and feasible law written against (6.1) then become Chapter 3's (3.17) and (3.18).

use nalgebra::{DMatrix, DVector};

use crate::model::{Dynamics, StrictFeedback};

use super::Estimates;

/// A plant model `M` with the estimates Θ̂(t_k), ϑ̂⁰(t_k) folded in.
#[derive(Debug, Clone)]
pub struct EstimatedModel<M> {
    /// The plant's model (3.3) without the fault.
    pub plant: M,
    /// Θ̂(t_k), ϑ̂⁰(t_k).
    pub est: Estimates,
}

impl<M: StrictFeedback> EstimatedModel<M> {
    /// `plant` with the estimates `est`.
    pub fn new(plant: M, est: Estimates) -> Self {
        EstimatedModel { plant, est }
    }

    fn top(&self, x: &[f64], v: &[f64]) -> DVector<f64> {
        let u =
            DVector::from_iterator(v.len(), v.iter().zip(self.est.theta.iter().zip(self.est.offset.iter())).map(|(uc, (t, o))| uc / t + o));
        self.plant.f(x) + self.plant.g(x) * u
    }
}

impl<M: StrictFeedback> Dynamics for EstimatedModel<M> {
    fn n(&self) -> usize {
        self.plant.n()
    }

    fn nx(&self) -> usize {
        self.plant.nx()
    }

    /// The command u_c, one per channel.
    fn nu(&self) -> usize {
        self.plant.n()
    }

    fn rhs_virtual_into(&self, x: &[f64], v: &[f64], out: &mut [f64]) {
        let (n, r) = (self.n(), self.r());
        out[..(r - 1) * n].copy_from_slice(&x[n..r * n]);
        let top = self.top(x, v);
        out[(r - 1) * n..r * n].copy_from_slice(top.as_slice());
    }
}

impl<M: StrictFeedback> StrictFeedback for EstimatedModel<M> {
    fn r(&self) -> usize {
        self.plant.r()
    }

    /// f + Gϑ̂⁰.
    fn f(&self, x: &[f64]) -> DVector<f64> {
        self.plant.f(x) + self.plant.g(x) * &self.est.offset
    }

    /// GΘ̂⁻¹.
    fn g(&self, x: &[f64]) -> DMatrix<f64> {
        let inv = DMatrix::from_diagonal(&self.est.theta.map(|t| 1.0 / t));
        self.plant.g(x) * inv
    }

    fn rhs_virtual(&self, x: &[f64], v: &[f64]) -> DVector<f64> {
        let mut out = DVector::zeros(self.nx());
        self.rhs_virtual_into(x, v, out.as_mut_slice());
        out
    }
}
