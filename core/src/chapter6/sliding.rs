//! The sliding variable (6.14b) and the drift of its derivative, shared by the LMPC (6.14h) and the
//! feasible law (6.15).
//!
//! Reading of the seed: (6.14h) and (6.15c) print Δ̂_{i,l+1} inside the sum over x_{l+2} − ξ_{l+2};
//! differentiating (6.14b) gives Δ̂_{i,l+2} (the derivative segment of the displacement, Assumption
//! 6.3), which is what is implemented. The two agree whenever the displacement has no velocity part
//! … except that with l+1 a constant position offset would enter ṡ, which cannot be intended.

use nalgebra::{DMatrix, DVector};

use crate::model::StrictFeedback;

/// s = C·(x − ξ − Δ̂) with C = [λ₀I, …, λ_{r−2}I, I].
#[derive(Debug, Clone)]
pub struct SlidingSurface {
    /// C = [λ₀I, …, λ_{r−2}I, I], n × n·r.
    pub c: DMatrix<f64>,
    n: usize,
    r: usize,
}

impl SlidingSurface {
    /// The surface of `model` with gains λ₀..λ_{r−2} = `lambda`.
    pub fn new(model: &impl StrictFeedback, lambda: &[f64]) -> Self {
        let (n, r) = (model.n(), model.r());
        let mut c = DMatrix::zeros(n, n * r);
        for l in 0..r {
            let w = if l + 1 < r { lambda[l] } else { 1.0 };
            for k in 0..n {
                c[(k, l * n + k)] = w;
            }
        }
        SlidingSurface { c, n, r }
    }

    /// s for state x, leader estimate ξ and displacement estimate Δ̂.
    pub fn s(&self, x: &DVector<f64>, xi: &DVector<f64>, delta: &DVector<f64>) -> DVector<f64> {
        &self.c * (x - xi - delta)
    }

    /// The part of ṡ that does not depend on the input:
    /// Σ_l λ_l (x_{l+2} − ξ_{l+2} − Δ̂_{l+2}) + f(x) − ξ̇_r, with ξ̇ = Ŝξ.
    /// Then ṡ = drift + G(x)·v.
    pub fn drift(
        &self,
        model: &impl StrictFeedback,
        x: &DVector<f64>,
        xi: &DVector<f64>,
        xi_dot: &DVector<f64>,
        delta: &DVector<f64>,
    ) -> DVector<f64> {
        let (n, r) = (self.n, self.r);
        let e = x - xi - delta;
        let mut d = model.f(x.as_slice()) - xi_dot.rows((r - 1) * n, n);
        for l in 0..r - 1 {
            let lam = self.c[(0, l * n)];
            d += e.rows((l + 1) * n, n) * lam;
        }
        d
    }
}
