//! One probe of `coordinator sweep`: the scenario with one fault magnitude, run in one process,
//! judged by the stated criterion.

use std::path::{Path, PathBuf};

use swarm_core::rotor::Mixer;
use swarm_core::scenario::{FaultKind, FaultTarget, ModelSpec, Scenario};

use swarm_record::Outcome;

use crate::cli::RunArgs;

/// Which magnitude a sweep raises, on top of the rest of the scenario's actuator fault.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Dimension {
    /// Loss of effectiveness ρ of every rotor (the fault's bias kept): 0.10 = 10 %.
    Loe,
    /// A total thrust jump, N, spread evenly over the four rotors (the fault's loss kept).
    Thrust,
    /// A roll-torque jump, N·m: the fault's biases plus M⁻¹(0, Δτ, 0, 0), no net thrust, pitch or
    /// yaw added, so the bias's roll torque is τ (the fault's loss kept).
    Torque,
}

impl Dimension {
    /// The top of the bracket and the bisection tolerance (the bottom is the scenario's own
    /// magnitude, [`BaseFault::magnitude`]).
    pub fn bracket(&self) -> (f64, f64) {
        match self {
            Dimension::Loe => (0.9, 0.0025),
            Dimension::Thrust => (12.0, 0.02),
            Dimension::Torque => (6.0, 0.01),
        }
    }

    /// Unit of the magnitude.
    pub fn unit(&self) -> &'static str {
        match self {
            Dimension::Loe => "",
            Dimension::Thrust => "N",
            Dimension::Torque => "N·m",
        }
    }
}

/// The actuator fault a sweep varies: its index in `[[faults]]`, target agent, loss, bias and
/// the vehicle's mixer.
#[derive(Debug, Clone, Copy)]
pub struct BaseFault {
    /// Index in `[[faults]]`.
    pub index: usize,
    /// The faulted agent, from 1.
    pub agent: usize,
    /// ρ per rotor.
    pub loss: [f64; 4],
    /// b per rotor, N.
    pub bias: [f64; 4],
    mixer: Mixer,
}

impl BaseFault {
    /// The `index`-th `[[faults]]` entry of a validated scenario, which must be an actuator
    /// fault on an agent with rotors.
    pub fn of(s: &Scenario, index: usize) -> Result<BaseFault, String> {
        let f = s.faults.get(index).ok_or_else(|| format!("--fault {index}: the scenario has {} [[faults]]", s.faults.len()))?;
        let (FaultTarget::Agent(agent), FaultKind::Actuator { loss, bias }) = (f.target, &f.fault) else {
            return Err(format!(
                "--fault {index}: faults[{index}] is not an actuator fault on an agent (kind = \"actuator\", target = {{ agent = i }})"
            ));
        };
        let ModelSpec::Quadrotor6Dof { arm, kappa, .. } = s.agents[agent - 1].model else {
            return Err(format!("--fault {index}: agent {agent} has no rotors"));
        };
        let mixer = Mixer::new(arm, kappa).map_err(|e| e.to_string())?;
        Ok(BaseFault { index, agent, loss: *loss, bias: *bias, mixer })
    }

    /// The (loss, bias) with `dim` set to `x`.
    pub fn with(&self, dim: Dimension, x: f64) -> ([f64; 4], [f64; 4]) {
        match dim {
            Dimension::Loe => ([x; 4], self.bias),
            Dimension::Thrust => (self.loss, [x / 4.0; 4]),
            Dimension::Torque => {
                let extra = self.mixer.rotor_thrusts(&[0.0, x - self.magnitude(Dimension::Torque), 0.0, 0.0]);
                (self.loss, std::array::from_fn(|j| self.bias[j] + extra[j]))
            }
        }
    }

    /// The scenario's own magnitude of `dim`, where a sweep starts: the mean loss, the total bias,
    /// or the roll torque of the bias (not below 0).
    pub fn magnitude(&self, dim: Dimension) -> f64 {
        match dim {
            Dimension::Loe => self.loss.iter().sum::<f64>() / 4.0,
            Dimension::Thrust => self.bias.iter().sum(),
            Dimension::Torque => self.mixer.wrench(&self.bias)[1].max(0.0),
        }
    }

    /// The `--set` overrides that put (loss, bias) into the scenario.
    pub fn overrides(&self, dim: Dimension, x: f64) -> Vec<String> {
        let (loss, bias) = self.with(dim, x);
        let list = |v: [f64; 4]| format!("[{}]", v.map(|x| format!("{x:?}")).join(", "));
        vec![format!("faults.{}.fault.loss={}", self.index, list(loss)), format!("faults.{}.fault.bias={}", self.index, list(bias))]
    }
}

/// The stated failure criterion.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct Criterion {
    /// Fail when the faulted agent's error exceeds this over the final window, m.
    pub threshold: f64,
    /// The final window, s.
    pub window: f64,
}

/// What one probe measured.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Probe {
    /// The magnitude.
    pub magnitude: f64,
    /// Largest error of the faulted agent over the final window (NaN: non-finite or none).
    pub error: f64,
    /// Whether it tracked (finite, completed, error ≤ threshold).
    pub tracked: bool,
    /// Why a run ended early, when it did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub run_error: Option<String>,
}

/// Runs the scenario `graph` with `set` and the fault overrides in one process into `dir`, reads
/// the faulted agent's `pos_err` (or `form_err`) over the final window, and removes `dir`.
pub fn probe(graph: &Path, agents: usize, set: &[String], dir: PathBuf, crit: &Criterion, agent: usize, magnitude: f64) -> Probe {
    let args = RunArgs {
        agents: Some(agents),
        graph: Some(graph.to_path_buf()),
        report: false,
        set: set.to_vec(),
        seed: None,
        duration: None,
        out: Some(dir.clone()),
        quiet: true,
        force: false,
        prefix: None,
        in_process: true,
        threads: Some(1),
        transport: crate::cli::TransportKind::Shm,
        hosts: None,
    };
    let run_error = match crate::inprocess::run(&args) {
        Ok(o) if matches!(o.summary.end.outcome(), Outcome::Completed | Outcome::Degraded) => None,
        Ok(o) => Some(o.summary.end.incomplete_reason.unwrap_or_else(|| "the run failed".into())),
        Err(e) => Some(e.to_string()),
    };
    let error = if run_error.is_none() { final_error(&dir, agent, crit.window).unwrap_or(f64::NAN) } else { f64::NAN };
    // The probe's own directory: created by this run, removed by it.
    let _ = std::fs::remove_dir_all(&dir);
    Probe { magnitude, error, tracked: error.is_finite() && error <= crit.threshold, run_error }
}

/// The largest `pos_err` (6-DOF) or `form_err` of `agent` for t ≥ end − window; None when a
/// cell is missing or non-finite.
fn final_error(dir: &Path, agent: usize, window: f64) -> Option<f64> {
    let mut reader = csv::Reader::from_path(dir.join(swarm_record::columns::timeseries::FILE)).ok()?;
    let headers = reader.headers().ok()?.clone();
    let col = |name: &str| headers.iter().position(|h| h == name);
    let (t_col, a_col) = (col("t")?, col("agent")?);
    let e_col = col("pos_err").or_else(|| col("form_err"))?;
    let rows: Vec<(f64, f64)> = reader
        .records()
        .filter_map(Result::ok)
        .filter(|r| r.get(a_col).and_then(|a| a.parse::<usize>().ok()) == Some(agent))
        .map(|r| {
            (r.get(t_col).and_then(|v| v.parse().ok()).unwrap_or(f64::NAN), r.get(e_col).and_then(|v| v.parse().ok()).unwrap_or(f64::NAN))
        })
        .collect();
    let end = rows.iter().map(|r| r.0).fold(f64::NEG_INFINITY, f64::max);
    let tail: Vec<f64> = rows.iter().filter(|r| r.0 >= end - window - 1e-9).map(|r| r.1).collect();
    (!tail.is_empty() && tail.iter().all(|e| e.is_finite())).then(|| tail.iter().copied().fold(0.0, f64::max))
}
