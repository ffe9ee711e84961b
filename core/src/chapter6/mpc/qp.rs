//! The persistent clarabel program: variables V = (v_0, …, v_{N−1}); rows: the Lyapunov row (6.14h),
//! the linear rows of the virtual-input set for every period (NN cone), then one second-order cone
//! per ball per period. Built once; P, q, the Lyapunov row and its right-hand side are updated in place.
//! Before clarabel runs, the exact shortcut of [`super::shortcut`] is tried: when it returns a
//! KKT point, that is the optimum and clarabel is skipped (the instant reports 0 iterations).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SupportedConeT};
use thiserror::Error;

use super::active_set;
use super::condense::QpData;
use super::shortcut::{self, Factor};
use super::MpcStatus;
use crate::model::VirtualInputSet;
use crate::scenario::SolverSpec;

/// Failure to build or update the program.
#[derive(Debug, Error)]
pub enum QpError {
    /// The first setup of the clarabel solver failed.
    #[error("clarabel setup failed: {0}")]
    Setup(String),
    /// clarabel refused an in-place update of P, q, A or b.
    #[error("clarabel data update refused: {0}")]
    Update(String),
}

/// a·v_0 ≤ b, already normalised.
#[derive(Debug, Clone)]
pub struct LyapunovRow {
    pub a: nalgebra::DVector<f64>,
    pub b: f64,
}

/// Solver output of one instant.
#[derive(Debug, Clone)]
pub struct QpSolution {
    pub status: MpcStatus,
    pub v: Vec<f64>,
    pub iterations: u32,
}

pub struct Qp {
    n: usize,
    nv: usize,
    solver: DefaultSolver<f64>,
    a_nz: Vec<f64>,
    /// Positions in `a_nz` of the Lyapunov row's coefficients (column order).
    lyap_nz: Vec<usize>,
    b: Vec<f64>,
    /// The virtual-input set (6.14g), for the shortcut's feasibility check.
    set: VirtualInputSet,
    /// Cholesky factor of the current P (P is the same at every instant for an affine model).
    factor: Option<Factor>,
    /// The upper triangle of P last handed to clarabel (re-sent only when it changed).
    p_sent: Vec<f64>,
}

fn settings(spec: &SolverSpec) -> Result<DefaultSettings<f64>, QpError> {
    DefaultSettingsBuilder::default()
        .verbose(false)
        .presolve_enable(false)
        .input_sparse_dropzeros(false)
        .max_iter(spec.max_iter)
        .time_limit(spec.time_limit.unwrap_or(f64::INFINITY))
        .tol_gap_abs(spec.tol)
        .tol_gap_rel(spec.tol)
        .tol_feas(spec.tol)
        .iterative_refinement_enable(spec.iterative_refinement)
        .build()
        .map_err(|e| QpError::Setup(format!("{e:?}")))
}

/// Upper triangle of a dense symmetric matrix, every entry kept (fixed pattern), column order.
fn upper_values(p: &nalgebra::DMatrix<f64>) -> Vec<f64> {
    let n = p.ncols();
    let mut out = Vec::with_capacity(n * (n + 1) / 2);
    for j in 0..n {
        for i in 0..=j {
            out.push(0.5 * (p[(i, j)] + p[(j, i)]));
        }
    }
    out
}

fn upper_pattern(n: usize, values: Vec<f64>) -> CscMatrix<f64> {
    let mut colptr = vec![0];
    let mut rowval = Vec::new();
    for j in 0..n {
        rowval.extend(0..=j);
        colptr.push(rowval.len());
    }
    CscMatrix::new(n, n, colptr, rowval, values)
}

impl Qp {
    pub fn new(n: usize, horizon: usize, set: &VirtualInputSet, spec: &SolverSpec) -> Result<Self, QpError> {
        let nv = n * horizon;
        let nrows = set.rows.len();
        let nballs = set.balls.len();
        let nn_rows = 1 + horizon * nrows;
        let m = nn_rows + horizon * nballs * (n + 1);
        let (mut colptr, mut rowval, mut a_nz, mut lyap_nz) = (vec![0], vec![], vec![], vec![]);
        for j in 0..nv {
            let (k, c) = (j / n, j % n);
            if k == 0 {
                lyap_nz.push(a_nz.len());
                rowval.push(0);
                a_nz.push(0.0);
            }
            for (rho, (a, _)) in set.rows.iter().enumerate() {
                rowval.push(1 + k * nrows + rho);
                a_nz.push(a[c]);
            }
            for beta in 0..nballs {
                rowval.push(nn_rows + (k * nballs + beta) * (n + 1) + 1 + c);
                a_nz.push(-1.0);
            }
            colptr.push(rowval.len());
        }
        let a = CscMatrix::new(m, nv, colptr, rowval, a_nz.clone());
        let mut b = vec![0.0; m];
        for k in 0..horizon {
            for (rho, (_, rhs)) in set.rows.iter().enumerate() {
                b[1 + k * nrows + rho] = *rhs;
            }
            for (beta, radius) in set.balls.iter().enumerate() {
                b[nn_rows + (k * nballs + beta) * (n + 1)] = *radius;
            }
        }
        let mut cones = vec![SupportedConeT::NonnegativeConeT(nn_rows)];
        cones.extend((0..horizon * nballs).map(|_| SupportedConeT::SecondOrderConeT(n + 1)));
        let eye = nalgebra::DMatrix::<f64>::identity(nv, nv);
        let p = upper_pattern(nv, upper_values(&eye));
        let q = vec![0.0; nv];
        let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings(spec)?).map_err(|e| QpError::Setup(format!("{e:?}")))?;
        // clarabel's time limit counts its one-off setup time on every later solve, so a setup
        // slowed by start-up contention (100 processes on 2 cores) would make every solve of this
        // agent end in MaxTime. Give the limit back what setup used.
        if let Some(limit) = spec.time_limit {
            let setup = solver.timers.as_ref().map_or(0.0, |t| t.total_time().as_secs_f64());
            let mut relaxed = settings(spec)?;
            relaxed.time_limit = limit + setup;
            solver.update_settings(relaxed).map_err(|e| QpError::Setup(format!("{e:?}")))?;
        }
        Ok(Qp { n, nv, solver, a_nz, lyap_nz, b, set: set.clone(), factor: None, p_sent: upper_values(&eye) })
    }

    /// The optimum by the exact shortcut if it applies, else by clarabel.
    pub fn solve(&mut self, data: &QpData, lyap: &LyapunovRow) -> Result<QpSolution, QpError> {
        if !self.factor.as_ref().is_some_and(|f| f.is_of(&data.p)) {
            self.factor = Factor::new(&data.p);
        }
        let (set, n) = (&self.set, self.n);
        let quick = self.factor.as_ref().and_then(|f| {
            shortcut::solve(f, &data.q, &lyap.a, lyap.b, set, n).or_else(|| active_set::solve(f, &data.q, &lyap.a, lyap.b, set, n))
        });
        match quick {
            Some(sol) => Ok(QpSolution { status: MpcStatus::Solved, v: sol.v, iterations: 0 }),
            None => self.solve_clarabel(data, lyap),
        }
    }

    /// Updates the data in place and solves with clarabel.
    pub fn solve_clarabel(&mut self, data: &QpData, lyap: &LyapunovRow) -> Result<QpSolution, QpError> {
        debug_assert_eq!(data.q.len(), self.nv);
        for (c, pos) in self.lyap_nz.iter().enumerate().take(self.n) {
            self.a_nz[*pos] = lyap.a[c];
        }
        self.b[0] = lyap.b;
        let up = |e: clarabel::solver::DataUpdateError| QpError::Update(format!("{e:?}"));
        let p = upper_values(&data.p);
        if p != self.p_sent {
            self.solver.update_P(&p).map_err(up)?;
            self.p_sent = p;
        }
        self.solver.update_q(&data.q.as_slice().to_vec()).map_err(up)?;
        self.solver.update_A(&self.a_nz).map_err(up)?;
        self.solver.update_b(&self.b).map_err(up)?;
        self.solver.solve();
        let sol = &self.solver.solution;
        let finite = sol.x.iter().all(|v| v.is_finite());
        let status = MpcStatus::from_clarabel(sol.status, finite);
        Ok(QpSolution { status, v: sol.x.clone(), iterations: sol.iterations })
    }
}
