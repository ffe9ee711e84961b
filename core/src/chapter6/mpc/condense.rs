//! Condensing of the prediction (6.14c)-(6.14f) and the cost (6.14a) into ½VᵀPV + qᵀV + const.

use nalgebra::{DMatrix, DVector};

use super::propagate;
use crate::fallback::Reference;
use crate::model::StrictFeedback;
use crate::scenario::ControllerSpec;
use crate::sliding::SlidingSurface;

/// Central-difference step for the sensitivities of the RK4 sub-step map.
const FD_STEP: f64 = 1e-6;

/// Fixed data of the condensed problem.
#[derive(Debug, Clone)]
pub struct Condensed {
    /// Horizon steps N.
    pub horizon: usize,
    /// Trapezoid points per period δ for the cost integral (at least 1).
    pub quadrature: usize,
    delta: f64,
    q: DMatrix<f64>,
    rv: DMatrix<f64>,
    v_ref: DVector<f64>,
    surface: SlidingSurface,
    /// (A, B) of the sub-step map when the model is linear in (x, v) (the UAV): computed once.
    linear: Option<(DMatrix<f64>, DMatrix<f64>)>,
    /// For such a model the M_p and P do not depend on the instant: computed once (they were
    /// rebuilt at every instant, 9 % of an agent's CPU).
    fixed: Option<(Vec<DMatrix<f64>>, DMatrix<f64>)>,
}

/// The condensed program of one instant.
#[derive(Debug, Clone)]
pub struct QpData {
    /// Hessian P (full, symmetric), nV × nV.
    pub p: DMatrix<f64>,
    pub q: DVector<f64>,
    pub constant: f64,
}

impl QpData {
    /// ½VᵀPV + qᵀV + const: the predicted cost (6.14a) of inputs V under the linearised prediction.
    pub fn cost_of(&self, v: &[f64]) -> f64 {
        let v = DVector::from_column_slice(v);
        0.5 * v.dot(&(&self.p * &v)) + self.q.dot(&v) + self.constant
    }
}

impl Condensed {
    /// The fixed data for `model` and `spec` over `horizon` periods of `delta` seconds.
    pub fn new(model: &impl StrictFeedback, spec: &ControllerSpec, horizon: usize, delta: f64) -> Self {
        let quadrature = spec.quadrature.max(1) as usize;
        let (rv, v_ref) = model.virtual_input_weight(&spec.r);
        let q = DMatrix::from_diagonal(&DVector::from_column_slice(&spec.q));
        let surface = SlidingSurface::new(model, &spec.lambda);
        let mut c = Condensed { horizon, quadrature, delta, q, rv, v_ref, surface, linear: None, fixed: None };
        if model.is_affine() {
            let x = DVector::zeros(model.nx());
            let v = DVector::zeros(model.n());
            c.linear = Some(c.jacobians(model, &x, &v));
            let xbar = vec![x; horizon * quadrature + 1];
            let mps = c.sensitivities(model, &xbar, &vec![v; horizon]);
            let p = c.hessian(&mps);
            c.fixed = Some((mps, p));
        }
        c
    }

    fn h(&self) -> f64 {
        self.delta / self.quadrature as f64
    }

    /// ∂F/∂x, ∂F/∂v of the sub-step map F(x, v) = RK4 over h, by central differences.
    fn jacobians(&self, model: &impl StrictFeedback, x: &DVector<f64>, v: &DVector<f64>) -> (DMatrix<f64>, DMatrix<f64>) {
        let (nx, n, h) = (model.nx(), model.n(), self.h());
        let mut a = DMatrix::zeros(nx, nx);
        let mut b = DMatrix::zeros(nx, n);
        for j in 0..nx {
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[j] += FD_STEP;
            xm[j] -= FD_STEP;
            let d = (propagate(model, &xp, v.as_slice(), h, 1) - propagate(model, &xm, v.as_slice(), h, 1)) / (2.0 * FD_STEP);
            a.set_column(j, &d);
        }
        for j in 0..n {
            let (mut vp, mut vm) = (v.clone(), v.clone());
            vp[j] += FD_STEP;
            vm[j] -= FD_STEP;
            let d = (propagate(model, x, vp.as_slice(), h, 1) - propagate(model, x, vm.as_slice(), h, 1)) / (2.0 * FD_STEP);
            b.set_column(j, &d);
        }
        (a, b)
    }

    /// Leader prediction (6.14d) at every sub-step point, from ξ̂_i (6.14f).
    fn leader_points(&self, r: &Reference<'_>) -> Vec<DVector<f64>> {
        let phi = (r.s_hat * self.h()).exp();
        let mut out = Vec::with_capacity(self.horizon * self.quadrature + 1);
        out.push(r.xi.clone());
        for p in 0..self.horizon * self.quadrature {
            let next = &phi * &out[p];
            out.push(next);
        }
        if r.output.is_some() {
            return out.iter().map(|p| r.point(p)).collect();
        }
        out
    }

    /// Trapezoid weight of sub-step point p of P.
    fn weight(&self, p: usize) -> f64 {
        let last = self.horizon * self.quadrature;
        if p == 0 || p == last {
            self.h() / 2.0
        } else {
            self.h()
        }
    }

    /// Nominal states x̄_p at every sub-step point, from x(t_k) along `nominal` (6.14c).
    fn trajectory(&self, model: &impl StrictFeedback, x0: &DVector<f64>, nominal: &[DVector<f64>]) -> Vec<DVector<f64>> {
        let last = self.horizon * self.quadrature;
        let mut out = Vec::with_capacity(last + 1);
        out.push(x0.clone());
        for p in 0..last {
            let next = propagate(model, &out[p], nominal[p / self.quadrature].as_slice(), self.h(), 1);
            out.push(next);
        }
        out
    }

    /// M_p = C·S_p = ∂s_p/∂V at every sub-step point, with S_p the state sensitivities along x̄.
    #[allow(clippy::needless_range_loop)] // p indexes x̄ and picks the period.
    fn sensitivities(&self, model: &impl StrictFeedback, xbar: &[DVector<f64>], nominal: &[DVector<f64>]) -> Vec<DMatrix<f64>> {
        let (nx, n) = (model.nx(), model.n());
        let last = self.horizon * self.quadrature;
        let mut sens = DMatrix::zeros(nx, n * self.horizon);
        let mut out = Vec::with_capacity(last + 1);
        for p in 0..=last {
            out.push(&self.surface.c * &sens);
            if p == last {
                break;
            }
            let k = p / self.quadrature;
            let (a, b) = match &self.linear {
                Some(ab) => ab.clone(),
                None => self.jacobians(model, &xbar[p], &nominal[k]),
            };
            sens = &a * &sens;
            let mut block = sens.columns_mut(k * n, n);
            block += &b;
        }
        out
    }

    /// P = 2(Σ_p w_p M_pᵀQM_p + δ·blockdiag(R_v)): the Hessian of (6.14a) in V.
    fn hessian(&self, mps: &[DMatrix<f64>]) -> DMatrix<f64> {
        let n = self.rv.nrows();
        let nv = n * self.horizon;
        let mut hess = DMatrix::zeros(nv, nv);
        for (p, mp) in mps.iter().enumerate() {
            hess += mp.transpose() * (&self.q * mp) * self.weight(p);
        }
        for k in 0..self.horizon {
            let mut blk = hess.view_mut((k * n, k * n), (n, n));
            blk += &self.rv * self.delta;
        }
        hess * 2.0
    }

    /// Builds the condensed program linearised along `nominal` (one virtual input per period).
    /// For an affine model P does not depend on the instant and is the one of [`Condensed::new`].
    pub fn build(&self, model: &impl StrictFeedback, x0: &DVector<f64>, r: &Reference<'_>, nominal: &[DVector<f64>]) -> QpData {
        let n = model.n();
        let xi = self.leader_points(r);
        let xbar = self.trajectory(model, x0, nominal);
        let vbar = DVector::from_iterator(n * self.horizon, nominal.iter().flat_map(|v| v.iter().copied()));
        let owned;
        let (mps, p) = match &self.fixed {
            Some((mps, p)) => (mps, p.clone()),
            None => {
                owned = self.sensitivities(model, &xbar, nominal);
                (&owned, self.hessian(&owned))
            }
        };
        let mut grad = DVector::zeros(n * self.horizon);
        let mut constant = 0.0;
        for (pt, mp) in mps.iter().enumerate() {
            // s_p = M_p V + m_p with m_p = C(x̄_p − ξ_p − Δ̂) − M_p V̄.
            let m0 = self.surface.s(&xbar[pt], &xi[pt], r.delta) - mp * &vbar;
            let qm0 = &self.q * &m0 * self.weight(pt);
            grad += mp.transpose() * &qm0;
            constant += m0.dot(&qm0);
        }
        for k in 0..self.horizon {
            let g = &self.rv * &self.v_ref * self.delta;
            let mut gk = grad.rows_mut(k * n, n);
            gk -= g;
            constant += self.delta * self.v_ref.dot(&(&self.rv * &self.v_ref));
        }
        QpData { p, q: grad * 2.0, constant }
    }

    /// Cost (6.14a) of a plan under the nonlinear prediction (used for the feasible law's plan).
    #[allow(clippy::needless_range_loop)] // p indexes the leader grid and picks the period.
    pub fn plan_cost(
        &self,
        model: &impl StrictFeedback,
        surface: &SlidingSurface,
        plan: &[DVector<f64>],
        x0: &DVector<f64>,
        r: &Reference<'_>,
    ) -> f64 {
        let xi = self.leader_points(r);
        let mut x = x0.clone();
        let mut cost = 0.0;
        for p in 0..=self.horizon * self.quadrature {
            let s = surface.s(&x, &xi[p], r.delta);
            cost += self.weight(p) * s.dot(&(&self.q * &s));
            if p == self.horizon * self.quadrature {
                break;
            }
            x = propagate(model, &x, plan[p / self.quadrature].as_slice(), self.h(), 1);
        }
        for v in plan {
            let e = v - &self.v_ref;
            cost += self.delta * e.dot(&(&self.rv * &e));
        }
        cost
    }
}
