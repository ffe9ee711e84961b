//! The adaptive laws (3.12), which cancel the cross terms of
//! V = ½‖s‖² + ‖ϑ̃⁰‖²/(2k⁰) + Σ ϑ̃ᵢ²/(2kᵢϑᵢ) (spec §4.2 [chk]):
//!
//! ```text
//! dϑ̂ᵢ/dt  = −kᵢ ϑ̂ᵢ⁻¹ sᵀgᵢ(x) u_cᵢ
//! dϑ̂⁰/dt = +k⁰ Gᵀ(x) s
//! ```
//!
//! integrated between samples by explicit Euler on the agent's tick (`timing.comm_dt`), with s,
//! x and u_c of the tick held. Optional σ-modification \[D\]: −kᵢγ(ϑ̂ᵢ − ϑ̂ᵢ(0)) and
//! −k⁰γ⁰(ϑ̂⁰ − ϑ̂⁰(0)). Optional projection (on by default): after each step Θ̂ is clipped to
//! [1/ϑ̄, ϑ̄] and ϑ̂⁰ to [−ϑ̄⁰, ϑ̄⁰], Assumption 3.2's set. Clipping an Euler step is the
//! discrete projection onto a box, which never increases the distance to any point of the box,
//! so it keeps the Lyapunov argument (spec §0 item 9 for why it is needed at δ = 0.2 s).

use nalgebra::{DMatrix, DVector};

use crate::scenario::Chapter3Spec;

/// Θ̂ = diag(ϑ̂ᵢ) and ϑ̂⁰.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimates {
    /// ϑ̂ᵢ, the diagonal of Θ̂.
    pub theta: DVector<f64>,
    /// ϑ̂⁰.
    pub offset: DVector<f64>,
}

/// The gains and sets of (3.12).
#[derive(Debug, Clone, PartialEq)]
pub struct AdaptiveLaws {
    /// kᵢ.
    pub k: DVector<f64>,
    /// k⁰ (per channel).
    pub k0: DVector<f64>,
    /// ϑ̄ᵢ.
    pub theta_bar: DVector<f64>,
    /// ϑ̄⁰ᵢ.
    pub offset_bar: DVector<f64>,
    /// Project onto Assumption 3.2's set after every step.
    pub projection: bool,
    /// σ-modification rates (kγ, k⁰γ⁰ per channel) towards the initial estimates; None: off.
    pub leakage: Option<(DVector<f64>, DVector<f64>)>,
    /// ϑ̂(0), ϑ̂⁰(0).
    pub initial: Estimates,
}

impl AdaptiveLaws {
    /// The laws of a `[chapter3]` table for `n` channels; `projection` from `[adaptation]`.
    pub fn from_spec(c3: &Chapter3Spec, n: usize, projection: bool) -> AdaptiveLaws {
        let v = |x: &[f64]| DVector::from_column_slice(x);
        let theta0 = c3.theta_hat0.clone().unwrap_or_else(|| vec![1.0; n]);
        let offset0 = c3.offset_hat0.clone().unwrap_or_else(|| vec![0.0; n]);
        let leakage = c3.leakage.then(|| (v(&c3.k) * c3.gamma, v(&c3.k0) * c3.gamma0));
        AdaptiveLaws {
            k: v(&c3.k),
            k0: v(&c3.k0),
            theta_bar: v(&c3.theta_bar),
            offset_bar: v(&c3.offset_bar),
            projection,
            leakage,
            initial: Estimates { theta: v(&theta0), offset: v(&offset0) },
        }
    }

    /// (dϑ̂/dt, dϑ̂⁰/dt) at sliding variable s, input gain G(x) and command u_c.
    pub fn rates(&self, est: &Estimates, s: &DVector<f64>, g: &DMatrix<f64>, uc: &DVector<f64>) -> (DVector<f64>, DVector<f64>) {
        let n = est.theta.len();
        let mut dtheta = DVector::from_fn(n, |i, _| -self.k[i] / est.theta[i] * s.dot(&g.column(i)) * uc[i]);
        let mut doffset = g.transpose() * s;
        doffset.component_mul_assign(&self.k0);
        if let Some((lt, lo)) = &self.leakage {
            dtheta -= (&est.theta - &self.initial.theta).component_mul(lt);
            doffset -= (&est.offset - &self.initial.offset).component_mul(lo);
        }
        (dtheta, doffset)
    }

    /// One Euler step of `h` seconds, then the projection (when on).
    pub fn step(&self, est: &mut Estimates, s: &DVector<f64>, g: &DMatrix<f64>, uc: &DVector<f64>, h: f64) {
        let (dt, d0) = self.rates(est, s, g, uc);
        est.theta += dt * h;
        est.offset += d0 * h;
        if self.projection {
            self.project(est);
        }
    }

    /// Clips Θ̂ to [1/ϑ̄, ϑ̄] and ϑ̂⁰ to [−ϑ̄⁰, ϑ̄⁰] (a NaN stays NaN and is caught by the agent).
    pub fn project(&self, est: &mut Estimates) {
        for i in 0..est.theta.len() {
            let tb = self.theta_bar[i];
            est.theta[i] = est.theta[i].clamp(1.0 / tb, tb);
            est.offset[i] = est.offset[i].clamp(-self.offset_bar[i], self.offset_bar[i]);
        }
    }
}
