//! Bounds on what a scenario may cost to run, checked before anything is expanded or started.
//!
//! A scenario can be valid mathematically and still unable to run: a link signal redrawn every
//! 1e-300 s needs more knots than there are bytes, a world step of 1 ns makes every tick take
//! seconds (and the run "hang"), a tick deadline of 1e300 s overflows `Duration`. Each bound names
//! the field and the figure. They are generous for real use (the shipped scenarios use ≤ 1 % of
//! each); the README's scenario table lists them. Machine-dependent limits (memory of the whole
//! run against the free memory) are the coordinator's pre-flight.

use super::{FaultKind, RandSignal, Scenario, ScenarioError};
use crate::graph::Graph;

/// Followers a scenario may have: every process holds the dense M × M graph (8·M² bytes per
/// copy), so beyond this even the validation would need gigabytes.
pub const MAX_AGENTS: usize = 10_000;
/// Largest `timing.tick_deadline`, s (an hour: `Duration` overflows near 1.8e19 s).
pub const MAX_TICK_DEADLINE: f64 = 3600.0;
/// Largest number of communication ticks of a run (10⁹ = 116 days at 10 ms; tick arithmetic stays far from u64 overflow).
pub const MAX_TICKS: u64 = 1_000_000_000;
/// Largest number of communication ticks per MPC period (the lookahead, and with it every
/// subscriber's buffer, grows with it).
pub const MAX_TICKS_PER_MPC: u64 = 10_000;
/// Largest number of world RK4 steps per communication tick, summed over the agents (ch6: 50;
/// 200 agents of swarm.toml: 2 000). About 0.1 s of one core per tick.
pub const MAX_WORLD_STEPS_PER_TICK: u64 = 1_000_000;
/// Largest `observer.substeps` (RK4 steps per tick of every agent's observer; default 2).
pub const MAX_OBSERVER_SUBSTEPS: u32 = 1_000;
/// Largest number of prediction points per MPC solve, horizon steps × `controller.quadrature`
/// (ch6: 16).
pub const MAX_QUADRATURE_POINTS: u64 = 10_000;
/// Largest memory of the precomputed random link signals (`rand_interval`), bytes: 1 GiB.
pub const MAX_LINK_SIGNAL_BYTES: f64 = (1u64 << 30) as f64;

type Check = Result<(), ScenarioError>;

/// The agent count alone, before an O(M²) graph is generated or read.
pub(crate) fn check_agent_count(m: usize) -> Check {
    if m > MAX_AGENTS {
        return Err(ScenarioError::invalid(
            "agents",
            m,
            format!(
                "at most {MAX_AGENTS} agents: every process holds the dense {m} × {m} graph ({:.1} GB per copy)",
                8.0 * (m as f64).powi(2) / 1e9
            ),
        ));
    }
    Ok(())
}

/// One precomputed random signal: where it is configured, its interval and its knots.
struct SignalCost {
    field: String,
    rand_interval: f64,
    knots: f64,
    edges: usize,
}

/// Shortest wait for an agent at a sync tick (s): below it a busy machine's ordinary tick
/// would count as a hang.
pub const MIN_TICK_DEADLINE: f64 = 0.1;

impl Scenario {
    /// Checks the work and memory bounds above; the first exceeded one is returned.
    pub(crate) fn validate_costs(&self) -> Check {
        let t = &self.timing;
        if t.tick_deadline > MAX_TICK_DEADLINE {
            return Err(ScenarioError::invalid("timing.tick_deadline", t.tick_deadline, format!("must be ≤ {MAX_TICK_DEADLINE} s")));
        }
        // A shorter wait declares an agent hung while it may still be solving (1e-300 s did).
        let solve = self.controller.solver.time_limit.unwrap_or(0.0).max(MIN_TICK_DEADLINE);
        if t.tick_deadline < solve {
            return Err(ScenarioError::invalid(
                "timing.tick_deadline",
                t.tick_deadline,
                format!(
                    "must be ≥ {solve} s ({MIN_TICK_DEADLINE} s, and controller.solver.time_limit if set: the world waits at least as long as a tick's solve may take)"
                ),
            ));
        }
        let ticks = self.duration / t.comm_dt;
        if ticks > MAX_TICKS as f64 {
            return Err(ScenarioError::invalid(
                "duration",
                self.duration,
                format!("is {ticks:.3e} communication ticks of {} s; at most {MAX_TICKS:.0e}", t.comm_dt),
            ));
        }
        let per_mpc = t.mpc_dt / t.comm_dt;
        if per_mpc > MAX_TICKS_PER_MPC as f64 {
            return Err(ScenarioError::invalid(
                "timing.mpc_dt",
                t.mpc_dt,
                format!("is {per_mpc:.3e} communication ticks of {} s; at most {MAX_TICKS_PER_MPC}", t.comm_dt),
            ));
        }
        self.validate_integration_work()?;
        self.validate_link_signals()
    }

    /// RK4 steps per communication tick of the world, the observer and the MPC prediction.
    fn validate_integration_work(&self) -> Check {
        let t = &self.timing;
        let m = self.n_agents() as f64;
        let world = (t.comm_dt / t.world_dt).round() * m;
        if world > MAX_WORLD_STEPS_PER_TICK as f64 {
            return Err(ScenarioError::invalid(
                "timing.world_dt",
                t.world_dt,
                format!(
                    "the world would take {:.3e} RK4 steps per tick of {} s for each of {m} agents = {world:.3e} per tick; at most {MAX_WORLD_STEPS_PER_TICK:.0e} (world_dt ≥ {:.3e} s)",
                    t.comm_dt / t.world_dt,
                    t.comm_dt,
                    t.comm_dt * m / MAX_WORLD_STEPS_PER_TICK as f64
                ),
            ));
        }
        let substeps = self.observer.as_ref().map_or(0, |o| o.substeps);
        if substeps > MAX_OBSERVER_SUBSTEPS {
            return Err(ScenarioError::invalid(
                "observer.substeps",
                substeps,
                format!("every agent would take {substeps} observer RK4 steps per tick; at most {MAX_OBSERVER_SUBSTEPS}"),
            ));
        }
        let points = (self.controller.horizon / t.mpc_dt).round() * f64::from(self.controller.quadrature);
        if points > MAX_QUADRATURE_POINTS as f64 {
            return Err(ScenarioError::invalid(
                "controller.quadrature",
                self.controller.quadrature,
                format!("horizon steps × quadrature = {points:.3e} prediction points per MPC solve; at most {MAX_QUADRATURE_POINTS}"),
            ));
        }
        Ok(())
    }

    /// Rejects random link signals whose knots would not fit [`MAX_LINK_SIGNAL_BYTES`].
    fn validate_link_signals(&self) -> Check {
        let signals = self.link_signals();
        let total: f64 = signals.iter().map(SignalCost::bytes).sum();
        if total <= MAX_LINK_SIGNAL_BYTES {
            return Ok(());
        }
        let worst = signals.iter().max_by(|a, b| a.bytes().total_cmp(&b.bytes()));
        let Some(w) = worst else { return Ok(()) };
        Err(ScenarioError::invalid(
            format!("{}.rand_interval", w.field),
            w.rand_interval,
            format!(
                "the random link signals would need {:.3e} bytes ({:.3e} knots on each of its {} edge(s): duration / rand_interval); at most {:.3e} (1 GiB)",
                total, w.knots, w.edges, MAX_LINK_SIGNAL_BYTES
            ),
        ))
    }

    /// Bytes the coordinator's link schedule holds at most for the random signals' knots (each
    /// edge's knots up to the end of its signal, one `f64` each, twice for a `Vec`'s growth).
    pub fn link_signal_bytes(&self) -> f64 {
        self.link_signals().iter().map(SignalCost::bytes).sum()
    }

    fn link_signals(&self) -> Vec<SignalCost> {
        let edges = Graph::from_spec(&self.graph).edges();
        let knots = |end: f64, ri: f64, rand: RandSignal| match rand {
            RandSignal::One => 0.0,
            _ => (end.min(self.duration) / ri).floor() + 2.0,
        };
        let mut out = Vec::new();
        for (k, f) in self.links.faults.iter().enumerate() {
            out.push(SignalCost {
                field: format!("links.faults[{k}]"),
                rand_interval: f.rand_interval,
                knots: knots(self.duration, f.rand_interval, f.rand),
                edges: 1,
            });
        }
        if let Some(r) = &self.links.rule {
            let listed = edges.iter().filter(|e| self.links.faults.iter().any(|f| f.edge == [e.from, e.to])).count();
            out.push(SignalCost {
                field: "links.rule".into(),
                rand_interval: r.rand_interval,
                knots: knots(self.duration, r.rand_interval, r.rand),
                edges: edges.len() - listed,
            });
        }
        for (k, f) in self.faults.iter().enumerate() {
            let FaultKind::Weight { rand, rand_interval, .. } = f.fault else { continue };
            let end = f.window.map_or(self.duration, |w| w[1]);
            out.push(SignalCost {
                field: format!("faults[{k}].fault"),
                rand_interval,
                knots: knots(end, rand_interval, rand),
                edges: edges.iter().filter(|e| crate::faults::covers(&f.target, **e)).count(),
            });
        }
        out
    }
}

impl SignalCost {
    fn bytes(&self) -> f64 {
        16.0 * self.knots * self.edges as f64
    }
}
