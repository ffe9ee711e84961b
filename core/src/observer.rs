//! The adaptive distributed observer (6.6)-(6.13) of one follower.
//!
//! Over one communication tick the neighbours' estimates are the samples received at t_k, held
//! (zero-order) or propagated with the receiver's own leader model (see [`SampleHold`]); the
//! faulty weights are those of t_k. The observer never sees the fault schedule: it gets the weights
//! its transport layer measured.

use nalgebra::{DMatrix, DVector};

use crate::integrate::rk4_step;
use crate::scenario::SampleHold;

/// ξ̂_i, Ŝ_i, Δ̂_i and the adaptive gains c_S, c_Δ.
#[derive(Debug, Clone, PartialEq)]
pub struct ObserverState {
    pub xi: DVector<f64>,
    pub s: DMatrix<f64>,
    pub delta: DVector<f64>,
    pub c_s: f64,
    pub c_delta: f64,
}

/// A neighbour's estimate as received over edge j → i, with its faulty weight a_ij^f(t_k).
#[derive(Debug, Clone, Copy)]
pub struct NeighbourEstimate<'a> {
    pub weight: f64,
    pub xi: &'a [f64],
    /// Ŝ_j row-major.
    pub s: &'a [f64],
    pub delta: &'a [f64],
    /// Δ_ij = Δ_i − Δ_j, known to agent i for its in-neighbours (Remark 6.3).
    pub delta_ij: &'a [f64],
}

/// The leader's data over the pinning edge 0 → i, with its faulty weight b_i^f(t_k).
#[derive(Debug, Clone, Copy)]
pub struct LeaderLink<'a> {
    pub weight: f64,
    pub xi0: &'a [f64],
    pub s0: &'a DMatrix<f64>,
    pub delta_i: &'a [f64],
}

/// Observer of one agent.
#[derive(Debug, Clone)]
pub struct Observer {
    pub state: ObserverState,
    pub c_xi: f64,
    pub substeps: u32,
    pub hold: SampleHold,
}

/// Row-major slice into an nx × nx matrix.
pub fn matrix_from_row_major(nx: usize, data: &[f64]) -> DMatrix<f64> {
    DMatrix::from_row_slice(nx, nx, data)
}

/// Everything the right-hand side needs, with neighbour ξ̂ values on the half-step grid.
struct TickInputs {
    weights: Vec<f64>,
    xi_grid: Vec<Vec<DVector<f64>>>,
    s: Vec<DMatrix<f64>>,
    delta_target: Vec<DVector<f64>>,
}

impl Observer {
    pub fn nx(&self) -> usize {
        self.state.xi.len()
    }

    /// Integrates (6.7), (6.8), (6.10), (6.11), (6.13) from t_k to t_k + dt.
    pub fn advance(&mut self, dt: f64, neighbours: &[NeighbourEstimate<'_>], pin: Option<LeaderLink<'_>>) {
        let nx = self.nx();
        let steps = self.substeps.max(1) as usize;
        let h = dt / steps as f64;
        let inputs = self.tick_inputs(h, steps, neighbours, pin);
        let mut z = self.pack();
        for k in 0..steps {
            let c_xi = self.c_xi;
            // RK4 stages at τ = k·h, k·h + h/2 (twice), (k+1)·h: grid indices 2k, 2k+1, 2k+2.
            let mut stage = 0usize;
            z = rk4_step(&z, h, |z| {
                let g = 2 * k + [0, 1, 1, 2][stage.min(3)];
                stage += 1;
                rhs(nx, c_xi, z, &inputs, g)
            });
        }
        self.unpack(&z);
    }

    fn tick_inputs(&self, h: f64, steps: usize, nb: &[NeighbourEstimate<'_>], pin: Option<LeaderLink<'_>>) -> TickInputs {
        let nx = self.nx();
        let half = match self.hold {
            SampleHold::Model => Some((&self.state.s * (h / 2.0)).exp()),
            SampleHold::Zoh => None,
        };
        let grid = |x0: DVector<f64>, phi: &Option<DMatrix<f64>>| -> Vec<DVector<f64>> {
            let mut out = Vec::with_capacity(2 * steps + 1);
            out.push(x0);
            for g in 1..=2 * steps {
                let next = match phi {
                    Some(p) => p * &out[g - 1],
                    None => out[g - 1].clone(),
                };
                out.push(next);
            }
            out
        };
        let mut t = TickInputs { weights: vec![], xi_grid: vec![], s: vec![], delta_target: vec![] };
        for n in nb {
            t.weights.push(n.weight);
            t.xi_grid.push(grid(DVector::from_column_slice(n.xi), &half));
            t.s.push(matrix_from_row_major(nx, n.s));
            t.delta_target.push(DVector::from_column_slice(n.delta) + DVector::from_column_slice(n.delta_ij));
        }
        if let Some(p) = pin {
            // The pinned agent knows S₀, so its model hold of ξ₀ is exact.
            let phi = match self.hold {
                SampleHold::Model => Some((p.s0 * (h / 2.0)).exp()),
                SampleHold::Zoh => None,
            };
            t.weights.push(p.weight);
            t.xi_grid.push(grid(DVector::from_column_slice(p.xi0), &phi));
            t.s.push(p.s0.clone());
            t.delta_target.push(DVector::from_column_slice(p.delta_i));
        }
        t
    }

    fn pack(&self) -> DVector<f64> {
        let nx = self.nx();
        let st = &self.state;
        let mut z = DVector::zeros(2 * nx + nx * nx + 2);
        z.rows_mut(0, nx).copy_from(&st.xi);
        z.rows_mut(nx, nx * nx).copy_from_slice(st.s.as_slice());
        z.rows_mut(nx + nx * nx, nx).copy_from(&st.delta);
        z[2 * nx + nx * nx] = st.c_s;
        z[2 * nx + nx * nx + 1] = st.c_delta;
        z
    }

    fn unpack(&mut self, z: &DVector<f64>) {
        let nx = self.nx();
        self.state.xi.copy_from(&z.rows(0, nx));
        self.state.s.copy_from_slice(z.rows(nx, nx * nx).as_slice());
        self.state.delta.copy_from(&z.rows(nx + nx * nx, nx));
        self.state.c_s = z[2 * nx + nx * nx];
        self.state.c_delta = z[2 * nx + nx * nx + 1];
    }
}

/// Right-hand side of the packed observer state at half-step grid point `g`.
fn rhs(nx: usize, c_xi: f64, z: &DVector<f64>, inp: &TickInputs, g: usize) -> DVector<f64> {
    let xi = z.rows(0, nx);
    let s = DMatrix::from_column_slice(nx, nx, z.rows(nx, nx * nx).as_slice());
    let delta = z.rows(nx + nx * nx, nx);
    let (c_s, c_delta) = (z[2 * nx + nx * nx], z[2 * nx + nx * nx + 1]);

    let mut eps_xi = DVector::zeros(nx); // (6.6)
    let mut eps_s = DMatrix::zeros(nx, nx); // (6.9)
    let mut eps_d = DVector::zeros(nx); // (6.12)
    for (k, w) in inp.weights.iter().enumerate() {
        eps_xi += (&xi - &inp.xi_grid[k][g]) * *w;
        eps_s += (&s - &inp.s[k]) * *w;
        eps_d += (&delta - &inp.delta_target[k]) * *w;
    }
    let dc_s = eps_s.norm_squared(); // (6.10)
    let dc_d = eps_d.norm_squared(); // (6.13)
    let dxi = &s * &xi - eps_xi * c_xi; // (6.7)
    let ds = eps_s * -(c_s + dc_s); // (6.8)
    let dd = eps_d * -(c_delta + dc_d); // (6.11)

    let mut out = DVector::zeros(z.len());
    out.rows_mut(0, nx).copy_from(&dxi);
    out.rows_mut(nx, nx * nx).copy_from_slice(ds.as_slice());
    out.rows_mut(nx + nx * nx, nx).copy_from(&dd);
    out[2 * nx + nx * nx] = dc_s;
    out[2 * nx + nx * nx + 1] = dc_d;
    out
}

#[cfg(test)]
mod tests;
