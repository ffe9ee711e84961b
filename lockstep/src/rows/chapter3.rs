//! What Chapter 3's vehicle adds to its row (the columns
//! `swarm_record::columns::timeseries::CHAPTER3`): the tracking error e = y − yᵈ, the input
//! u = Θ⁻¹u_c + ϑ⁰ the world applied after the fault, both input sets' violations, and the
//! estimates Θ̂, ϑ̂⁰ next to their true values; with the aggregates of `summary.json`. The true
//! fault is the world's own schedule (`RotorActuators::input_fault_at`), so the applied input
//! is the one the vehicle flew.

use nalgebra::DVector;
use swarm_core::chapter3::TightenedSet;
use swarm_core::metrics::u_violation;
use swarm_core::model::{Dynamics, FollowerModel};
use swarm_core::scenario::InputFault;
use swarm_core::Scenario;

/// Channels per group of columns.
const CHANNELS: usize = 3;

/// A Chapter 3 vehicle's aggregates.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Chapter3Stats {
    /// ‖e‖ at the first and last rows.
    pub track_err_initial: f64,
    /// ‖e‖ at the last row.
    pub track_err_final: f64,
    /// (t, ‖e‖) of every row from `duration − 10 s` on, summed: (sum, count).
    pub last_10s: (f64, u64),
    /// Largest ‖e‖ from the first fault's start on.
    pub peak_after_fault: f64,
    /// Largest distance of u_c from Ω_uc.
    pub max_uc_violation: f64,
    /// Largest distance of u from Ω_u.
    pub max_ua_violation: f64,
    /// Estimates at the last row.
    pub theta_hat: Vec<f64>,
    /// ϑ̂⁰ at the last row.
    pub offset_hat: Vec<f64>,
    rows: u64,
}

impl Chapter3Stats {
    /// Mean ‖e‖ over the last 10 s.
    pub fn mean_last_10s(&self) -> f64 {
        self.last_10s.0 / self.last_10s.1.max(1) as f64
    }
}

/// One row's inputs.
pub(super) struct Chapter3Row<'a> {
    pub t: f64,
    /// x(t_k).
    pub x: &'a [f64],
    /// The reference state C₀ξ₀(t_k) (its first n entries are yᵈ).
    pub reference: &'a DVector<f64>,
    /// The command u_c.
    pub uc: &'a [f64],
    /// (Θ̂, ϑ̂⁰) from the payload.
    pub est: Option<(Vec<f64>, Vec<f64>)>,
    /// The input fault in force over [t_k, t_{k+1}).
    pub fault: Option<&'a InputFault>,
}

/// What the rows know about the Chapter 3 vehicle.
#[derive(Debug, Clone)]
pub(super) struct Chapter3Truth {
    n: usize,
    set: TightenedSet,
    u_min: Vec<f64>,
    u_max: Vec<f64>,
    fault_start: Option<f64>,
    last_from: f64,
    pub stats: Chapter3Stats,
}

impl Chapter3Truth {
    /// Agent `i`'s truth in a `[chapter3]` run (None otherwise).
    pub fn new(scenario: &Scenario, i: usize) -> Option<Chapter3Truth> {
        let c3 = scenario.chapter3.as_ref()?;
        let a = scenario.agents.get(i)?;
        let n = FollowerModel::new(a.model).ok()?.n();
        let fault_start = scenario
            .faults
            .iter()
            .filter(|f| f.fault.input_fault().is_some() && f.target == swarm_core::scenario::FaultTarget::Agent(i + 1))
            .map(|f| f.window.map_or(0.0, |w| w[0]))
            .fold(None, |m: Option<f64>, s| Some(m.map_or(s, |m| m.min(s))));
        Some(Chapter3Truth {
            n,
            set: TightenedSet::new(&a.u_min, &a.u_max, &c3.theta_bar, &c3.offset_bar),
            u_min: a.u_min.clone(),
            u_max: a.u_max.clone(),
            fault_start,
            last_from: scenario.duration - 10.0,
            stats: Chapter3Stats { ..Chapter3Stats::default() },
        })
    }

    /// The cells of `CHAPTER3` for one row; updates the aggregates.
    pub fn cells(&mut self, row: &Chapter3Row<'_>) -> Vec<Option<f64>> {
        let n = self.n;
        let e: Vec<f64> = (0..n).map(|c| row.x[c] - row.reference[c]).collect();
        let track = e.iter().map(|v| v * v).sum::<f64>().sqrt();
        let healthy = InputFault::healthy(n);
        let fault = row.fault.unwrap_or(&healthy);
        let mut ua = vec![0.0; n];
        fault.apply(&row.uc[..n], &mut ua);
        let uc_viol = u_violation(&row.uc[..n], &self.set.lo, &self.set.hi);
        let ua_viol = u_violation(&ua, &self.u_min, &self.u_max);
        let ch = |v: &[f64], c: usize| v.get(c).copied();
        let mut cells = vec![Some(track)];
        cells.extend((0..CHANNELS).map(|c| ch(&e, c)));
        cells.push(Some(uc_viol));
        cells.extend((0..CHANNELS).map(|c| ch(&ua, c)));
        cells.push(Some(ua_viol));
        let (th, of) = row.est.clone().unwrap_or_default();
        cells.extend((0..CHANNELS).map(|c| ch(&th, c)));
        cells.extend((0..CHANNELS).map(|c| ch(&fault.theta, c).filter(|_| c < n)));
        cells.extend((0..CHANNELS).map(|c| ch(&of, c)));
        cells.extend((0..CHANNELS).map(|c| ch(&fault.offset, c).filter(|_| c < n)));
        let st = &mut self.stats;
        if st.rows == 0 {
            st.track_err_initial = track;
        }
        st.rows += 1;
        st.track_err_final = track;
        if row.t >= self.last_from - 1e-9 {
            st.last_10s.0 += track;
            st.last_10s.1 += 1;
        }
        if self.fault_start.is_some_and(|s| row.t >= s - 1e-9) {
            st.peak_after_fault = st.peak_after_fault.max(track);
        }
        st.max_uc_violation = st.max_uc_violation.max(uc_viol);
        st.max_ua_violation = st.max_ua_violation.max(ua_viol);
        st.theta_hat = th;
        st.offset_hat = of;
        cells
    }
}
