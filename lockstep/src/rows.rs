//! Metrics of the output contract, one row per agent per tick, streamed to `timeseries.csv` and
//! `mpc.csv`, with the per-agent aggregates of `summary.json`.
//!
//! Floats are written as the shortest text that reads back to the same `f64` (`ryu`; t with
//! `{:.6}`): exact, deterministic (reruns with the same seed give byte-identical files), and a
//! tenth of the cost of a fixed-precision exponent format.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use nalgebra::{DMatrix, DVector};
use swarm_core::leader::matrix_from_rows;
use swarm_core::metrics::{dist, form_err, frobenius_dist, norm_violation, stage_cost, u_violation, ClosedLoopCost};
use swarm_core::model::{Dynamics, PlantModel};
use swarm_core::mpc::MpcStatus;
use swarm_core::observer::matrix_from_row_major;
use swarm_core::scenario::Law;
use swarm_core::sliding::SlidingSurface;
use swarm_core::Scenario;
use swarm_msgs::{Command, Estimate, Measurement, TickHeader, TickStats};
use swarm_record::columns;

use crate::actuator::RotorActuators;

mod chapter3;
mod six_dof;
mod stats;
pub use chapter3::Chapter3Stats;
use chapter3::{Chapter3Row, Chapter3Truth};
pub use six_dof::{FaultResponse, SixDofStats, RETURN_BAND};
use six_dof::{SixDofRow, SixDofTruth};
pub use stats::{AgentStats, Errors};

/// Writes `,v` (shortest round-trip text; `,` alone for a missing entry).
pub fn put(w: &mut impl Write, v: Option<f64>) -> std::io::Result<()> {
    w.write_all(b",")?;
    match v {
        Some(v) => w.write_all(ryu::Buffer::new().format(v).as_bytes()),
        None => Ok(()),
    }
}

/// Writes `,n`.
pub fn put_int(w: &mut impl Write, n: impl itoa::Integer) -> std::io::Result<()> {
    w.write_all(b",")?;
    w.write_all(itoa::Buffer::new().format(n).as_bytes())
}

/// The `{:.6}` text of a tick's time, formatted once for all the rows of the tick.
#[derive(Debug, Default)]
pub struct TimeText {
    t: Option<f64>,
    text: String,
}

impl TimeText {
    /// The text of `t`.
    pub fn get(&mut self, t: f64) -> &[u8] {
        if self.t != Some(t) {
            use std::fmt::Write as _;
            self.text.clear();
            let _ = write!(self.text, "{t:.6}");
            self.t = Some(t);
        }
        self.text.as_bytes()
    }
}

/// What the coordinator knows about one agent for its metrics (the truth, not the agent's view).
struct AgentTruth {
    nx: usize,
    nu: usize,
    u_min: Vec<f64>,
    u_max: Vec<f64>,
    displacement: DVector<f64>,
    /// Entries of x compared with ξ₀ + Δ_i (the whole state, or (ζ, v) of a 6-DOF vehicle).
    reference_dim: usize,
    /// Chapter 6's sliding surface for J; None without the form (6.1) (J is Chapter 6's metric).
    surface: Option<SlidingSurface>,
    /// What the command adds to the outer model's u_F (m·g for a 6-DOF vehicle), off before J.
    thrust_offset: f64,
    /// Chapter 4's ‖u_τ‖ ≤ τ̄ − ϑ̄_τ0 on u[1..4], counted in u_violation with the box.
    torque_norm_bound: Option<f64>,
    /// A 6-DOF vehicle's parameters, faults and aggregates (its `SIX_DOF` columns).
    six_dof: Option<SixDofTruth>,
    /// Chapter 3's vehicle: its sets and aggregates (its `CHAPTER3` columns).
    chapter3: Option<Chapter3Truth>,
}

/// Row assembly and the output files.
pub struct Collector {
    agents: Vec<AgentTruth>,
    s0: DMatrix<f64>,
    q: Vec<f64>,
    r: Vec<f64>,
    mpc_dt: f64,
    ticks_per_mpc: u64,
    max_nx: usize,
    max_nu: usize,
    /// Whether the rows carry the `SIX_DOF` columns (a swarm with 6-DOF vehicles).
    six_dof: bool,
    /// The world's rotor-fault schedule, for the true values of the `SIX_DOF` columns (and its
    /// input faults for the `CHAPTER3` columns).
    rotor_faults: Option<RotorActuators>,
    /// Whether the rows carry the `CHAPTER3` columns (a `[chapter3]` run).
    chapter3: bool,
    /// The leader's output map C₀ (`[leader] output`): the reference is C₀ξ₀.
    output: Option<DMatrix<f64>>,
    ts: BufWriter<File>,
    mpc: BufWriter<File>,
    /// Per agent, its aggregates.
    pub stats: Vec<AgentStats>,
    /// Closed-loop cost J (from the rows at MPC instants).
    pub cost: ClosedLoopCost,
    /// Rows that could not be written because a sample was missing.
    pub lost: u64,
    /// The world's wall time per tick, µs.
    pub tick_wall_us: Vec<f64>,
    /// Agents absent at the tick being added (process faults): no row, none counted lost; set per `add`.
    pub absent: Vec<bool>,
    /// Rows skipped because the agent was absent.
    pub absent_rows: u64,
    time: TimeText,
}

/// What the rows read from a law's neighbour payload (the estimate columns of
/// `timeseries.csv`).
pub trait PayloadRow {
    /// (‖ξ̂_i − ξ₀‖, ‖Ŝ_i − S₀‖_F, ‖Δ̂_i − Δ_i‖) of Chapter 6's observer estimate, for the leader
    /// state `xi0`, its matrix `s0` and the agent's displacement; None for a law without an
    /// observer (the cells stay empty, the aggregates 0).
    fn observer_errors(&self, xi0: &DVector<f64>, s0: &DMatrix<f64>, displacement: &DVector<f64>) -> Option<[f64; 3]>;

    /// Chapter 5's outer estimates (ϑ̂_ζ, ϑ̂⁰_ζ, ϑ̂ᵃ_ζ) where the payload carries them.
    fn outer_estimates(&self) -> Option<[f64; 7]> {
        None
    }

    /// Chapter 3's estimates (ϑ̂ᵢ, ϑ̂⁰ᵢ) per channel where the payload carries them.
    fn adaptive_estimates(&self) -> Option<(Vec<f64>, Vec<f64>)> {
        None
    }

    /// Chapter 4's rotation estimates (Θ̂_η, ϑ̂⁰_η), else None (the onboard loop's telemetry).
    fn inner_estimates(&self) -> Option<[f64; 6]> {
        None
    }
}

impl PayloadRow for Estimate {
    fn observer_errors(&self, xi0: &DVector<f64>, s0: &DMatrix<f64>, displacement: &DVector<f64>) -> Option<[f64; 3]> {
        Some([
            dist(&DVector::from_column_slice(self.xi()), xi0),
            frobenius_dist(&matrix_from_row_major(self.nx as usize, self.s()), s0),
            dist(&DVector::from_column_slice(self.delta()), displacement),
        ])
    }
}

/// One tick's inputs to the metrics; `P` is the law's neighbour payload.
pub struct TickRow<'a, P = Estimate> {
    /// The world tick (t_k, ξ₀(t_k)).
    pub header: &'a TickHeader,
    /// Every x_i(t_k).
    pub measurements: &'a [Measurement],
    /// Every agent's payload valid at t_k (None: missing).
    pub estimates: &'a [Option<&'a P>],
    /// Every agent's command of tick k (None: missing).
    pub commands: &'a [Option<Command>],
    /// Every agent's statistics of tick k (None: missing; then no `mpc.csv` row).
    pub stats: &'a [Option<TickStats>],
}

impl Collector {
    /// `timeseries.csv` and `mpc.csv` in `out_dir`, with their headers.
    pub fn create(scenario: &Scenario, out_dir: &Path) -> std::io::Result<Self> {
        let agents: Vec<AgentTruth> = scenario
            .agents
            .iter()
            .enumerate()
            .map(|(i, a)| {
                let plant = PlantModel::new(a.model);
                let chapter6 = matches!(scenario.law(), Law::Chapter6 | Law::Chapter3).then(|| scenario.chapter6_model(i).ok()).flatten();
                let surface = chapter6.map(|m| SlidingSurface::new(&m, &scenario.controller.lambda));
                Ok(AgentTruth {
                    nx: plant.nx(),
                    nu: plant.nu(),
                    u_min: a.u_min.clone(),
                    u_max: a.u_max.clone(),
                    displacement: DVector::from_column_slice(&a.displacement),
                    reference_dim: plant.reference_dim(),
                    surface,
                    thrust_offset: a.model.outer_thrust_offset(),
                    torque_norm_bound: scenario.chapter4.as_ref().map(|c| c.torque_bound - c.torque_bias_bound),
                    six_dof: SixDofTruth::new(scenario, i),
                    chapter3: Chapter3Truth::new(scenario, i),
                })
            })
            .collect::<std::io::Result<_>>()?;
        let max_nx = agents.iter().map(|a| a.nx).max().unwrap_or(0);
        let max_nu = agents.iter().map(|a| a.nu).max().unwrap_or(0);
        let mut ts = BufWriter::new(File::create(out_dir.join(columns::timeseries::FILE))?);
        let mut mpc = BufWriter::new(File::create(out_dir.join(columns::mpc::FILE))?);
        let six_dof = agents.iter().any(|a| a.six_dof.is_some());
        let chapter3 = agents.iter().any(|a| a.chapter3.is_some());
        if chapter3 {
            writeln!(ts, "{}", columns::timeseries::header_chapter3(max_nx, max_nu))?;
        } else if six_dof {
            writeln!(ts, "{}", columns::timeseries::header_six_dof(max_nx, max_nu))?;
        } else {
            writeln!(ts, "{}", columns::timeseries::header(max_nx, max_nu))?;
        }
        writeln!(mpc, "{}", columns::mpc::header())?;
        Ok(Collector {
            stats: vec![AgentStats::default(); agents.len()],
            agents,
            s0: matrix_from_rows(&scenario.leader.s0),
            q: scenario.controller.q.clone(),
            r: scenario.controller.r.clone(),
            mpc_dt: scenario.timing.mpc_dt,
            ticks_per_mpc: scenario.ticks_per_mpc().max(1),
            max_nx,
            max_nu,
            six_dof,
            rotor_faults: if six_dof || chapter3 { RotorActuators::from_scenario(scenario).ok() } else { None },
            chapter3,
            output: scenario.leader.output.as_ref().map(|rows| matrix_from_rows(rows)),
            ts,
            mpc,
            cost: ClosedLoopCost::new(5.0),
            lost: 0,
            tick_wall_us: Vec::new(),
            absent: vec![false; scenario.n_agents()],
            absent_rows: 0,
            time: TimeText::default(),
        })
    }

    /// Writes the rows of tick k (one per agent) and updates the aggregates.
    pub fn add<P: PayloadRow>(&mut self, row: &TickRow<'_, P>) -> std::io::Result<()> {
        let h = row.header;
        let xi0 = DVector::from_column_slice(&h.xi0[..h.nx as usize]);
        // The reference the followers track: C₀ξ₀, or ξ₀ itself.
        let xi0 = match &self.output {
            Some(c0) => c0 * xi0,
            None => xi0,
        };
        for i in 0..self.agents.len() {
            if self.absent.get(i).copied().unwrap_or(false) {
                self.absent_rows += 1;
                continue;
            }
            let (Some(m), Some(Some(est)), Some(Some(cmd))) = (row.measurements.get(i), row.estimates.get(i), row.commands.get(i)) else {
                self.lost += 1;
                continue;
            };
            self.agent_row(i, h, &xi0, m, *est, cmd)?;
            if let Some(Some(stats)) = row.stats.get(i) {
                self.stats_row(i, h.t, stats)?;
            }
        }
        Ok(())
    }

    fn agent_row(
        &mut self,
        i: usize,
        h: &TickHeader,
        xi0: &DVector<f64>,
        m: &Measurement,
        est: &impl PayloadRow,
        cmd: &Command,
    ) -> std::io::Result<()> {
        let x = DVector::from_column_slice(&m.x[..self.agents[i].nx]);
        let (agent, rotor_faults) = (&mut self.agents[i], self.rotor_faults.as_ref());
        let six_dof_cells = self.six_dof.then(|| match agent.six_dof.as_mut() {
            Some(t) => t.cells(&SixDofRow {
                t: h.t,
                x: x.as_slice(),
                xi0: xi0.as_slice(),
                delta: agent.displacement.as_slice(),
                m,
                outer: est.outer_estimates(),
                inner: est.inner_estimates(),
                fault: rotor_faults.and_then(|r| r.fault_at(i, h.tick)),
            }),
            None => vec![None; columns::timeseries::SIX_DOF.len()],
        });
        let chapter3_cells = self.chapter3.then(|| match agent.chapter3.as_mut() {
            Some(t) => t.cells(&Chapter3Row {
                t: h.t,
                x: x.as_slice(),
                reference: xi0,
                uc: &cmd.u[..agent.nu],
                est: est.adaptive_estimates(),
                fault: rotor_faults.and_then(|r| r.input_fault_at(i, h.tick)),
            }),
            None => vec![None; columns::timeseries::CHAPTER3.len()],
        });
        let a = &self.agents[i];
        let u = &cmd.u[..a.nu];
        let observer = est.observer_errors(xi0, &self.s0, &a.displacement);
        let [xi_err, s_err, delta_err] = observer.unwrap_or([0.0; 3]);
        let err = Errors { form_err: form_err(&x.rows(0, a.reference_dim).into_owned(), xi0, &a.displacement), xi_err, s_err, delta_err };
        let viol = a.torque_norm_bound.map_or(u_violation(u, &a.u_min, &a.u_max), |b| norm_violation(u, &a.u_min, &a.u_max, b));
        self.ts.write_all(self.time.get(h.t))?;
        put_int(&mut self.ts, i + 1)?;
        put(&mut self.ts, Some(err.form_err))?;
        for v in [xi_err, s_err, delta_err] {
            put(&mut self.ts, observer.map(|_| v))?;
        }
        put(&mut self.ts, Some(viol))?;
        for j in 0..self.max_nx {
            put(&mut self.ts, m.x.get(j).filter(|_| j < a.nx).copied())?;
        }
        for j in 0..self.max_nu {
            put(&mut self.ts, u.get(j).copied())?;
        }
        for c in six_dof_cells.into_iter().flatten().chain(chapter3_cells.into_iter().flatten()) {
            put(&mut self.ts, c)?;
        }
        self.ts.write_all(b"\n")?;
        if let Some(surface) = a.surface.as_ref().filter(|_| h.tick.checked_rem(self.ticks_per_mpc) == Some(0)) {
            let x = x.rows(0, a.reference_dim).into_owned();
            let s = surface.s(&x, xi0, &a.displacement);
            let mut u_outer = u.to_vec();
            u_outer[0] -= a.thrust_offset;
            self.cost.add(h.t, stage_cost(&s, &self.q, &u_outer, &self.r), self.mpc_dt);
        }
        let st = &mut self.stats[i];
        if st.rows == 0 {
            st.initial = err;
        }
        st.rows += 1;
        let finite = [err.form_err, err.xi_err, err.s_err, err.delta_err, viol].iter().chain(u.iter()).all(|v| v.is_finite());
        st.non_finite_rows += u64::from(!finite);
        st.last = err;
        st.worst = st.worst.max(err);
        st.max_u_violation = st.max_u_violation.max(viol);
        Ok(())
    }

    /// The message counters and, at an MPC instant, the `mpc.csv` row of agent i's tick.
    fn stats_row(&mut self, i: usize, t: f64, stats: &TickStats) -> std::io::Result<()> {
        let st = &mut self.stats[i];
        st.msgs_sent = stats.msgs_sent;
        st.msgs_received = stats.msgs_received;
        if stats.mpc_ran != 1 {
            return Ok(());
        }
        let status = MpcStatus::from_code(stats.status);
        let name = status.map_or("unknown", MpcStatus::name);
        let (solve_us, solve_cpu_us) = (stats.solve_ns as f64 / 1000.0, stats.solve_cpu_ns as f64 / 1000.0);
        write!(self.mpc, "{t:.6},{},{name},{solve_us:.3},{solve_cpu_us:.3},{}", i + 1, stats.iterations)?;
        put(&mut self.mpc, Some(stats.cost))?;
        self.mpc.write_all(b"\n")?;
        let st = &mut self.stats[i];
        st.solves += 1;
        st.solve_us.push(solve_us);
        st.solve_cpu_us.push(solve_cpu_us);
        if !status.is_some_and(|s| s.is_solution() || s == MpcStatus::Baseline) {
            st.fallbacks += 1;
        }
        if status == Some(MpcStatus::MaxTime) {
            st.max_time += 1;
        }
        Ok(())
    }

    /// Agent i's (0-based) Chapter 3 aggregates, in a `[chapter3]` run.
    pub fn chapter3_stats(&self, i: usize) -> Option<&Chapter3Stats> {
        self.agents.get(i)?.chapter3.as_ref().map(|t| &t.stats)
    }

    /// Agent i's (0-based) 6-DOF aggregates, if it is a 6-DOF vehicle.
    pub fn six_dof_stats(&self, i: usize) -> Option<&SixDofStats> {
        self.agents.get(i)?.six_dof.as_ref().map(|t| &t.stats)
    }

    /// Writes out what is buffered.
    pub fn flush(&mut self) -> std::io::Result<()> {
        self.ts.flush()?;
        self.mpc.flush()
    }
}
