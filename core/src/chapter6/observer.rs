//! The adaptive distributed observer (6.6)-(6.13) of one follower.
//!
//! Over one communication tick the neighbours' estimates are the samples received at t_k, held
//! (zero-order) or propagated with the receiver's own leader model (see [`SampleHold`]); the
//! faulty weights are those of t_k. The observer never sees the fault schedule: it gets the weights
//! its transport layer measured.

use nalgebra::{DMatrix, DVector};

use crate::integrate::{rk4_in_place, Rk4Work};
use crate::scenario::SampleHold;

/// ξ̂_i, Ŝ_i, Δ̂_i and the adaptive gains c_S, c_Δ.
#[derive(Debug, Clone, PartialEq)]
pub struct ObserverState {
    /// ξ̂_i, estimate of the leader state, length nx.
    pub xi: DVector<f64>,
    /// Ŝ_i, estimate of the leader matrix S₀, nx × nx.
    pub s: DMatrix<f64>,
    /// Δ̂_i, estimate of the own displacement, length nx.
    pub delta: DVector<f64>,
    /// Adaptive gain c_S of the Ŝ_i law.
    pub c_s: f64,
    /// Adaptive gain c_Δ of the Δ̂_i law.
    pub c_delta: f64,
}

/// A neighbour's estimate as received over edge j → i, with its faulty weight a_ij^f(t_k).
#[derive(Debug, Clone, Copy)]
pub struct NeighbourEstimate<'a> {
    /// Faulty weight a_ij^f(t_k).
    pub weight: f64,
    /// ξ̂_j, length nx.
    pub xi: &'a [f64],
    /// Ŝ_j row-major.
    pub s: &'a [f64],
    /// Δ̂_j, length nx.
    pub delta: &'a [f64],
    /// Δ_ij = Δ_i − Δ_j, known to agent i for its in-neighbours (Remark 6.3).
    pub delta_ij: &'a [f64],
}

/// The leader's data over the pinning edge 0 → i, with its faulty weight b_i^f(t_k).
#[derive(Debug, Clone, Copy)]
pub struct LeaderLink<'a> {
    /// Faulty pinning weight b_i^f(t_k).
    pub weight: f64,
    /// ξ₀(t_k), length nx.
    pub xi0: &'a [f64],
    /// S₀, known to a pinned agent.
    pub s0: &'a DMatrix<f64>,
    /// Δ_i, known to a pinned agent.
    pub delta_i: &'a [f64],
}

/// Observer of one agent.
#[derive(Debug, Clone)]
pub struct Observer {
    /// The estimates and adaptive gains.
    pub state: ObserverState,
    /// Constant gain c_ξ of the ξ̂_i law.
    pub c_xi: f64,
    /// RK4 sub-steps per tick (at least 1; more when the adaptive laws are stiff).
    pub substeps: u32,
    /// How neighbours' samples are extended over the tick.
    pub hold: SampleHold,
}

/// Row-major slice into an nx × nx matrix.
pub fn matrix_from_row_major(nx: usize, data: &[f64]) -> DMatrix<f64> {
    DMatrix::from_row_slice(nx, nx, data)
}

/// Upper bound of the adaptive sub-steps of one tick.
const MAX_SUBSTEPS: usize = 200;

/// exp(A·τ): a Taylor series when ‖Aτ‖₁ is small (every observer half-step), nalgebra otherwise.
///
/// The series runs on a stack matrix for the leader sizes the shipped scenarios have (3 and 6
/// states): a heap 6 × 6 product goes through matrixmultiply with a packing buffer each, and
/// this was 14 % of a one-process run's CPU. Any other size takes the heap path.
pub fn expm_scaled(a: &DMatrix<f64>, tau: f64) -> DMatrix<f64> {
    let at = a * tau;
    if at.lp_norm(1) > 0.05 {
        return at.exp();
    }
    match at.nrows() {
        3 => taylor_fixed::<3>(&at),
        6 => taylor_fixed::<6>(&at),
        n => taylor(at, DMatrix::identity(n, n)),
    }
}

/// Σ_{k=0..8} (Aτ)^k / k! of `at`, starting from the identity `one`.
fn taylor<M>(at: M, one: M) -> M
where
    for<'a> &'a M: std::ops::Mul<&'a M, Output = M>,
    M: std::ops::Div<f64, Output = M> + for<'a> std::ops::AddAssign<&'a M> + Clone,
{
    let mut sum = one.clone();
    let mut term = one;
    for k in 1..=8 {
        term = &term * &at / k as f64;
        sum += &term;
    }
    sum
}

/// [`taylor`] on an N × N stack matrix.
fn taylor_fixed<const N: usize>(at: &DMatrix<f64>) -> DMatrix<f64> {
    let at = nalgebra::SMatrix::<f64, N, N>::from_iterator(at.iter().copied());
    let sum = taylor(at, nalgebra::SMatrix::<f64, N, N>::identity());
    DMatrix::from_column_slice(N, N, sum.as_slice())
}

/// The consensus terms of one tick, aggregated: Σ_k w_k (X − X_k) = W·X − Σ_k w_k X_k, so the
/// right-hand side needs the total weight W and the weighted sums only.
struct TickSums {
    w: f64,
    /// Σ w_k ξ̂_k(τ) on the half-step grid τ = g·h/2, g = 0..=2·steps, flattened (nx per point).
    xi_grid: Vec<f64>,
    /// Σ w_k Ŝ_k, column-major.
    s: Vec<f64>,
    /// Σ w_k (Δ̂_k + Δ_ik).
    delta: Vec<f64>,
}

impl Observer {
    /// State dimension nx.
    pub fn nx(&self) -> usize {
        self.state.xi.len()
    }

    /// Integrates (6.7), (6.8), (6.10), (6.11), (6.13) from t_k to t_k + dt.
    pub fn advance(&mut self, dt: f64, neighbours: &[NeighbourEstimate<'_>], pin: Option<LeaderLink<'_>>) {
        let nx = self.nx();
        let mut steps = self.substeps.max(1) as usize;
        let mut sums = self.tick_sums(dt / steps as f64, steps, neighbours, pin);
        // The adaptive laws (6.8)/(6.11) are cubic in the consensus error: while it is large they
        // are stiff, so take as many sub-steps as keep h·rate ≤ 1 (RK4 is stable to 2.78).
        let needed = (dt * self.stiffness(&sums)).ceil() as usize;
        if needed > steps {
            steps = needed.min(MAX_SUBSTEPS);
            sums = self.tick_sums(dt / steps as f64, steps, neighbours, pin);
        }
        let h = dt / steps as f64;
        let mut z = self.pack();
        let mut work = Rk4Work::default();
        let c_xi = self.c_xi;
        for k in 0..steps {
            // RK4 stages at τ = k·h, k·h + h/2 (twice), (k+1)·h: grid points 2k, 2k+1, 2k+1, 2k+2.
            rk4_in_place(&mut z, h, &mut work, |stage, z, out| rhs(nx, c_xi, z, &sums, 2 * k + [0, 1, 1, 2][stage], out));
        }
        self.unpack(&z);
    }

    /// An upper bound of the observer's fastest rate over the coming tick: for ε̇ = −W(c + ‖ε‖²)ε
    /// the Jacobian's largest eigenvalue is W(c + 3‖ε‖²), and c itself grows by at most ‖ε‖².
    fn stiffness(&self, t: &TickSums) -> f64 {
        let st = &self.state;
        let eps_s: f64 = st.s.as_slice().iter().zip(&t.s).map(|(v, sum)| (t.w * v - sum).powi(2)).sum();
        let eps_d: f64 = st.delta.iter().zip(&t.delta).map(|(v, sum)| (t.w * v - sum).powi(2)).sum();
        let rate_s = t.w * (st.c_s + 4.0 * eps_s);
        let rate_d = t.w * (st.c_delta + 4.0 * eps_d);
        let rate_xi = self.c_xi * t.w + st.s.norm();
        rate_s.max(rate_d).max(rate_xi)
    }

    fn tick_sums(&self, h: f64, steps: usize, nb: &[NeighbourEstimate<'_>], pin: Option<LeaderLink<'_>>) -> TickSums {
        let nx = self.nx();
        let points = 2 * steps + 1;
        let mut t = TickSums { w: 0.0, xi_grid: vec![0.0; points * nx], s: vec![0.0; nx * nx], delta: vec![0.0; nx] };
        let add_grid = |x0: DVector<f64>, phi: Option<DMatrix<f64>>, grid: &mut Vec<f64>| {
            let mut x = x0;
            for g in 0..points {
                for c in 0..nx {
                    grid[g * nx + c] += x[c];
                }
                if let Some(p) = &phi {
                    x = p * x;
                }
            }
        };
        let mut nb_xi = DVector::zeros(nx);
        for n in nb {
            t.w += n.weight;
            nb_xi += DVector::from_column_slice(n.xi) * n.weight;
            let sj = matrix_from_row_major(nx, n.s);
            for (acc, v) in t.s.iter_mut().zip(sj.as_slice()) {
                *acc += n.weight * v;
            }
            for c in 0..nx {
                t.delta[c] += n.weight * (n.delta[c] + n.delta_ij[c]);
            }
        }
        // Model hold: the neighbours' ξ̂_j propagate with the receiver's Ŝ_i, linearly, so their
        // weighted sum does too.
        let hold = |a: &DMatrix<f64>| match self.hold {
            SampleHold::Model => Some(expm_scaled(a, h / 2.0)),
            SampleHold::Zoh => None,
        };
        if !nb.is_empty() {
            add_grid(nb_xi, hold(&self.state.s), &mut t.xi_grid);
        }
        if let Some(p) = pin {
            // The pinned agent knows S₀, so its model hold of ξ₀ is exact.
            t.w += p.weight;
            add_grid(DVector::from_column_slice(p.xi0) * p.weight, hold(p.s0), &mut t.xi_grid);
            for (acc, v) in t.s.iter_mut().zip(p.s0.as_slice()) {
                *acc += p.weight * v;
            }
            for c in 0..nx {
                t.delta[c] += p.weight * p.delta_i[c];
            }
        }
        t
    }

    fn pack(&self) -> Vec<f64> {
        let st = &self.state;
        let mut z = Vec::with_capacity(2 * self.nx() + st.s.len() + 2);
        z.extend_from_slice(st.xi.as_slice());
        z.extend_from_slice(st.s.as_slice());
        z.extend_from_slice(st.delta.as_slice());
        z.extend_from_slice(&[st.c_s, st.c_delta]);
        z
    }

    fn unpack(&mut self, z: &[f64]) {
        let nx = self.nx();
        self.state.xi.copy_from_slice(&z[..nx]);
        self.state.s.copy_from_slice(&z[nx..nx + nx * nx]);
        self.state.delta.copy_from_slice(&z[nx + nx * nx..2 * nx + nx * nx]);
        self.state.c_s = z[2 * nx + nx * nx];
        self.state.c_delta = z[2 * nx + nx * nx + 1];
    }
}

/// Right-hand side of the packed observer state [ξ̂, vec(Ŝ), Δ̂, c_S, c_Δ] at grid point `g`.
fn rhs(nx: usize, c_xi: f64, z: &[f64], t: &TickSums, g: usize, out: &mut [f64]) {
    let (xi, rest) = z.split_at(nx);
    let (s, rest) = rest.split_at(nx * nx);
    let (delta, gains) = rest.split_at(nx);
    let (c_s, c_delta) = (gains[0], gains[1]);
    let (dxi, rest) = out.split_at_mut(nx);
    let (ds, rest) = rest.split_at_mut(nx * nx);
    let (dd, dgains) = rest.split_at_mut(nx);
    let grid = &t.xi_grid[g * nx..(g + 1) * nx];
    for r in 0..nx {
        let s_xi: f64 = (0..nx).map(|c| s[c * nx + r] * xi[c]).sum();
        let eps = t.w * xi[r] - grid[r]; // (6.6)
        dxi[r] = s_xi - c_xi * eps; // (6.7)
    }
    let mut dc_s = 0.0;
    for (d, (sv, sum)) in ds.iter_mut().zip(s.iter().zip(&t.s)) {
        *d = t.w * sv - sum; // (6.9), stored until the gain is known
        dc_s += *d * *d; // (6.10)
    }
    for d in ds.iter_mut() {
        *d *= -(c_s + dc_s); // (6.8)
    }
    let mut dc_d = 0.0;
    for (d, (dv, sum)) in dd.iter_mut().zip(delta.iter().zip(&t.delta)) {
        *d = t.w * dv - sum; // (6.12)
        dc_d += *d * *d; // (6.13)
    }
    for d in dd.iter_mut() {
        *d *= -(c_delta + dc_d); // (6.11)
    }
    dgains[0] = dc_s;
    dgains[1] = dc_d;
}

#[cfg(test)]
mod tests;
