//! (5.19) condensed into ½UᵀPU + qᵀU + const over U = (u_ζ,0, …, u_ζ,N_p−1), and its clarabel
//! program: one nonnegative cone (the Lyapunov row (5.19g), then u_z ≥ ϑ̄_F0 per period), then per
//! period a SOC(4) (‖u‖ ≤ F̄ − ϑ̄_F0) and a SOC(3) (‖(u_x, u_y)‖ ≤ tan(α)u_z) (5.19f).
//!
//! The prediction is exact: each period has a constant acceleration, so with u = 0 the free
//! response is piecewise quadratic, and s at node n gains Σ_{m<n} (w/ϑ̂_ζ)(λδ²(n − m − ½) + δ)·u_m.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SupportedConeT};
use nalgebra::{DMatrix, DVector};

use super::{accel, LmpcInput, LmpcSettings, LyapunovTerms, MpcStatus};
use crate::chapter5::outer::OuterLayer;

/// The condensed cost of one instant.
pub struct Condensed {
    p: DMatrix<f64>,
    q: DVector<f64>,
    constant: f64,
}

/// Node n of a trajectory starting at (ζ, v) under constant accelerations per period (last held).
fn nodes(zeta: &[f64; 3], v: &[f64; 3], acc: &[[f64; 3]], delta: f64, horizon: usize) -> Vec<([f64; 3], [f64; 3])> {
    let mut out = vec![(*zeta, *v)];
    for n in 0..horizon {
        let a = acc.get(n).or(acc.last()).copied().unwrap_or([0.0; 3]);
        let (z, v) = out[n];
        out.push((std::array::from_fn(|k| z[k] + delta * v[k] + 0.5 * delta * delta * a[k]), std::array::from_fn(|k| v[k] + delta * a[k])));
    }
    out
}

/// s_ζᵖ at every node n = 0..N_p under u = 0 (5.19a), with wᵢ.
fn free_surface(layer: &OuterLayer, st: &LmpcSettings, x: &LmpcInput<'_>) -> (Vec<[f64; 3]>, f64) {
    let (n_p, d, lambda) = (st.horizon, st.delta, layer.gains.lambda);
    let own = nodes(&x.position, &x.velocity, &[accel(&[0.0; 3], &x.estimate, layer.gravity)], d, n_p);
    let mut s: Vec<[f64; 3]> = vec![[0.0; 3]; n_p + 1];
    let mut w = 0.0;
    let mut add = |a: f64, traj: &[([f64; 3], [f64; 3])], off: &[f64; 3]| {
        w += a;
        for (n, sn) in s.iter_mut().enumerate() {
            let (z, v) = traj.get(n).or(traj.last()).copied().unwrap_or(own[0]);
            for k in 0..3 {
                sn[k] += a * (lambda * (own[n].0[k] - z[k] - off[k]) + own[n].1[k] - v[k]);
            }
        }
    };
    for nb in x.neighbours {
        let traj = nodes(&nb.state.position, &nb.state.velocity, &nb.accel, d, n_p);
        add(nb.state.weight, &traj, &nb.state.offset);
    }
    if let Some(l) = x.leader {
        let mut traj: Vec<_> = l.position.iter().zip(&l.velocity).map(|(z, v)| (*z, *v)).collect();
        if traj.is_empty() {
            traj.push((l.pin.position, l.pin.velocity));
        }
        add(l.pin.weight, &traj, &l.pin.offset);
    }
    (s, w)
}

impl Condensed {
    /// The cost (5.19a) of instant `x`, condensed.
    pub fn build(layer: &OuterLayer, st: &LmpcSettings, x: &LmpcInput<'_>) -> Condensed {
        let (n_p, d, lambda) = (st.horizon.max(1), st.delta, layer.gains.lambda);
        let st = LmpcSettings { horizon: n_p, ..*st };
        let (s0, w) = free_surface(layer, &st, x);
        let nv = 3 * n_p;
        let (mut p, mut q, mut constant) = (DMatrix::zeros(nv, nv), DVector::zeros(nv), 0.0);
        let gain = |n: usize, m: usize| w / x.estimate.mult * (lambda * d * d * (n as f64 - m as f64 - 0.5) + d);
        for (n, sn) in s0.iter().enumerate().skip(1) {
            for c in 0..3 {
                let qc = 2.0 * d * st.q[c];
                constant += d * st.q[c] * sn[c] * sn[c];
                for m in 0..n {
                    q[3 * m + c] += qc * sn[c] * gain(n, m);
                    for m2 in 0..n {
                        p[(3 * m + c, 3 * m2 + c)] += qc * gain(n, m) * gain(n, m2);
                    }
                }
            }
        }
        let f_star = x.mass * layer.gravity;
        let r = [st.r_attitude[1] / (f_star * f_star), st.r_attitude[0] / (f_star * f_star), st.r_thrust];
        for m in 0..n_p {
            for c in 0..3 {
                p[(3 * m + c, 3 * m + c)] += 2.0 * d * r[c];
            }
            q[3 * m + 2] -= 2.0 * d * st.r_thrust * f_star;
            constant += d * st.r_thrust * f_star * f_star;
        }
        Condensed { p, q, constant }
    }

    /// ½UᵀPU + qᵀU + const of a plan (exact: the prediction is linear).
    pub fn cost_of(&self, plan: &[[f64; 3]]) -> f64 {
        let u = DVector::from_iterator(self.q.len(), plan.iter().flatten().copied().chain(std::iter::repeat(0.0)).take(self.q.len()));
        0.5 * u.dot(&(&self.p * &u)) + self.q.dot(&u) + self.constant
    }

    /// Poses and solves the program; the plan only when the status is a solution with finite values.
    pub fn solve(
        &self,
        layer: &OuterLayer,
        st: &LmpcSettings,
        lyap: &LyapunovTerms,
        u_sat: &[f64; 3],
    ) -> (MpcStatus, Option<Vec<[f64; 3]>>, u32) {
        let nv = self.q.len();
        let n_p = nv / 3;
        let (lo, hi) = layer.thrust_set;
        let tan = layer.tilt_max.tan();
        let (mut ri, mut ci, mut vals, mut b) = (vec![], vec![], vec![], vec![]);
        let mut entry = |r: usize, c: usize, v: f64| {
            ri.push(r);
            ci.push(c);
            vals.push(v);
        };
        // (5.19g) relaxed to the saturated feasible law, normalised (module doc).
        let scale = lyap.a.iter().map(|a| a * a).sum::<f64>().sqrt().max(1e-9);
        let law: f64 = lyap.a.iter().zip(u_sat).map(|(a, u)| a * u).sum();
        let rhs = (lyap.target - lyap.offset).max(law + 1e-9 * scale);
        for c in 0..3 {
            entry(0, c, lyap.a[c] / scale);
        }
        b.push(rhs / scale);
        for m in 0..n_p {
            entry(1 + m, 3 * m + 2, -1.0);
            b.push(-lo);
        }
        for m in 0..n_p {
            let r = b.len();
            for c in 0..3 {
                entry(r + 1 + c, 3 * m + c, -1.0);
            }
            entry(r + 4, 3 * m + 2, -tan);
            entry(r + 5, 3 * m, -1.0);
            entry(r + 6, 3 * m + 1, -1.0);
            b.extend([hi, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        }
        let a = CscMatrix::new_from_triplets(b.len(), nv, ri, ci, vals);
        let mut cones = vec![SupportedConeT::NonnegativeConeT(1 + n_p)];
        for _ in 0..n_p {
            cones.extend([SupportedConeT::SecondOrderConeT(4), SupportedConeT::SecondOrderConeT(3)]);
        }
        let (mut pi, mut pj, mut pv) = (vec![], vec![], vec![]);
        for j in 0..nv {
            for i in 0..=j {
                pi.push(i);
                pj.push(j);
                pv.push(0.5 * (self.p[(i, j)] + self.p[(j, i)]));
            }
        }
        let p = CscMatrix::new_from_triplets(nv, nv, pi, pj, pv);
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .max_iter(st.max_iter)
            .tol_gap_abs(st.tol)
            .tol_gap_rel(st.tol)
            .tol_feas(st.tol)
            .build();
        let finite = b.iter().chain(self.q.iter()).all(|v| v.is_finite());
        let Ok(settings) = settings else { return (MpcStatus::NumericalError, None, 0) };
        let solver = if finite { DefaultSolver::new(&p, self.q.as_slice(), &a, &b, &cones, settings).ok() } else { None };
        let Some(mut solver) = solver else { return (MpcStatus::NumericalError, None, 0) };
        solver.solve();
        let sol = &solver.solution;
        let status = MpcStatus::from_clarabel(sol.status, sol.x.iter().all(|v| v.is_finite()));
        let plan = status.is_solution().then(|| sol.x.chunks(3).map(|u| [u[0], u[1], u[2]]).collect());
        (status, plan, sol.iterations)
    }
}
