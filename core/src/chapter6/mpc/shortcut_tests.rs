//! The exact shortcut against clarabel on random programs of the Chapter 6 shape (N = 4 periods of
//! the UAV's thrust vector, the set (6.81)-(6.82) of `configs/ch6.toml`).

use nalgebra::{DMatrix, DVector};

use super::active_set;
use super::condense::QpData;
use super::qp::{LyapunovRow, Qp};
use super::shortcut::{self, Factor};
use crate::model::{StrictFeedback, Uav};
use crate::scenario::SolverSpec;

const N: usize = 3;
const HORIZON: usize = 4;

/// A small deterministic generator (no dependency): uniform in [lo, hi).
struct Lcg(u64);

impl Lcg {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

fn set() -> crate::model::VirtualInputSet {
    Uav { mass: 2.618, gravity: 9.81 }.virtual_set(&[-4.0, -0.5, -0.5, -0.1], &[4.0, 0.5, 0.5, 0.1])
}

/// P = 4LLᵀ/nV + I, q = −P·V_target with V_target around hover, and a unit Lyapunov row through
/// v_0's target shifted by `offset` (negative: the row cuts the free minimiser off).
fn program(rng: &mut Lcg, spread: f64, offset: f64) -> (QpData, LyapunovRow) {
    let nv = N * HORIZON;
    let l = DMatrix::from_fn(nv, nv, |_, _| rng.uniform(-1.0, 1.0));
    let p = &l * l.transpose() * (4.0 / nv as f64) + DMatrix::identity(nv, nv);
    let target = DVector::from_fn(nv, |i, _| if i % N == 2 { 9.81 + rng.uniform(-spread, spread) } else { rng.uniform(-spread, spread) });
    let q = -(&p * &target);
    let a = DVector::from_fn(N, |_, _| rng.uniform(-1.0, 1.0)).normalize();
    let b = a.dot(&target.rows(0, N)) + offset;
    (QpData { p, q, constant: 0.0 }, LyapunovRow { a, b })
}

fn clarabel(qp: &mut Qp, data: &QpData, lyap: &LyapunovRow) -> Vec<f64> {
    let sol = qp.solve_clarabel(data, lyap).expect("update");
    assert!(sol.status.is_solution(), "{:?}", sol.status);
    sol.v
}

#[test]
fn shortcut_agrees_with_clarabel_where_it_applies() {
    // clarabel at 1e-12: at its default 1e-8 its own error in V reaches 1e-5 on these programs.
    let spec = SolverSpec { tol: 1e-12, ..SolverSpec::default() };
    let mut qp = Qp::new(N, HORIZON, &set(), &spec).expect("setup");
    let mut rng = Lcg(7);
    let (mut free, mut active) = (0, 0);
    for _ in 0..200 {
        let offset = rng.uniform(-0.5, 0.5);
        let (data, lyap) = program(&mut rng, 0.8, offset);
        let factor = Factor::new(&data.p).expect("P ≻ 0");
        let Some(quick) = shortcut::solve(&factor, &data.q, &lyap.a, lyap.b, &set(), N) else { continue };
        if quick.mu > 0.0 {
            active += 1;
        } else {
            free += 1;
        }
        let reference = clarabel(&mut qp, &data, &lyap);
        let gap = quick.v.iter().zip(&reference).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
        assert!(gap < 1e-6, "shortcut and clarabel differ by {gap:e}");
        // The shortcut's point is feasible, so its cost can be no worse than clarabel's optimum.
        let (quick_cost, reference_cost) = (data.cost_of(&quick.v), data.cost_of(&reference));
        assert!(quick_cost <= reference_cost + 1e-12 * reference_cost.abs(), "{quick_cost} vs {reference_cost}");
    }
    // Both branches (free minimiser, (6.14h) active) must have been exercised and compared.
    assert!(free > 20 && active > 20, "free {free}, (6.14h) active {active}");
}

#[test]
fn shortcut_finds_the_optimum_on_the_thrust_ball() {
    let spec = SolverSpec { tol: 1e-12, ..SolverSpec::default() };
    let mut qp = Qp::new(N, HORIZON, &set(), &spec).expect("setup");
    let mut rng = Lcg(11);
    let w_max = (2.618 * 9.81 + 4.0) / 2.618;
    let mut taken = 0;
    for _ in 0..20 {
        // Targets above the thrust ball in some periods: the optimum lies on those balls.
        let (mut data, lyap) = program(&mut rng, 0.3, 10.0);
        let target = DVector::from_fn(N * HORIZON, |i, _| if i % N == 2 { rng.uniform(9.0, 14.0) } else { rng.uniform(-1.0, 1.0) });
        data.q = -(&data.p * &target);
        let factor = Factor::new(&data.p).expect("P ≻ 0");
        let reference = clarabel(&mut qp, &data, &lyap);
        // An instance may also bind a tilt row or need a ball dropped: then clarabel decides.
        let Some(quick) = shortcut::solve(&factor, &data.q, &lyap.a, lyap.b, &set(), N) else { continue };
        taken += 1;
        let gap = quick.v.iter().zip(&reference).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
        // clarabel's second-order cones converge less tightly than its rows: 1e-5 in V, and the
        // shortcut's (feasible) point must cost no more than clarabel's.
        assert!(gap < 1e-5, "shortcut and clarabel differ by {gap:e}");
        let (quick_cost, reference_cost) = (data.cost_of(&quick.v), data.cost_of(&reference));
        assert!(quick_cost <= reference_cost + 1e-12 * reference_cost.abs(), "{quick_cost} vs {reference_cost}");
        let largest = quick.v.chunks(N).map(|w| w.iter().map(|x| x * x).sum::<f64>().sqrt()).fold(0.0, f64::max);
        assert!((largest - w_max).abs() < 1e-9, "‖w‖ = {largest}, ball {w_max}");
    }
    assert!(taken >= 15, "the ball branch applied to {taken} of 20");
}

#[test]
fn shortcut_declines_when_a_tilt_row_is_active() {
    let spec = SolverSpec { tol: 1e-12, ..SolverSpec::default() };
    let mut qp = Qp::new(N, HORIZON, &set(), &spec).expect("setup");
    let mut rng = Lcg(5);
    let t_theta = 0.5f64.tan();
    for _ in 0..20 {
        // w_x far past tan(θ_max)·w_z in every period: the tilt rows of (6.81)-(6.82) bind.
        let (mut data, lyap) = program(&mut rng, 0.3, 10.0);
        let target = DVector::from_fn(N * HORIZON, |i, _| [8.0, 0.0, 9.81][i % N]);
        data.q = -(&data.p * &target);
        let factor = Factor::new(&data.p).expect("P ≻ 0");
        assert!(shortcut::solve(&factor, &data.q, &lyap.a, lyap.b, &set(), N).is_none());
        let v = clarabel(&mut qp, &data, &lyap);
        let tightest = v.chunks(N).map(|w| w[0].abs() - t_theta * w[2]).fold(f64::NEG_INFINITY, f64::max);
        assert!(tightest.abs() < 1e-6, "clarabel's optimum is {tightest} off the tilt row");
        // The working-set iteration finds the same optimum (rows and balls held tight).
        let quick = active_set::solve(&factor, &data.q, &lyap.a, lyap.b, &set(), N).expect("working set");
        let gap = quick.v.iter().zip(&v).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
        assert!(gap < 1e-5, "working set and clarabel differ by {gap:e}");
        assert!(data.cost_of(&quick.v) <= data.cost_of(&v) + 1e-12 * data.cost_of(&v).abs());
    }
}
