//! A run directory read into memory: the resolved scenario, per-agent traces from
//! `timeseries.csv`, MPC records from `mpc.csv`, link weights and the optional `summary.json`.

use std::path::{Path, PathBuf};

use swarm_core::Scenario;
use swarm_record::columns::{links, mpc, timeseries};
use swarm_record::summary::{self, RunEnd};

use crate::error::ReportError;
use crate::links::LinkTrace;
use crate::table::CsvTable;

/// One agent's rows of `timeseries.csv`, sorted by time.
#[derive(Debug, Clone, Default)]
pub struct AgentTrace {
    pub t: Vec<f64>,
    pub form_err: Vec<f64>,
    pub xi_err: Vec<f64>,
    pub s_err: Vec<f64>,
    pub delta_err: Vec<f64>,
    pub u_violation: Vec<f64>,
    /// State components, `x[c][k]` is component c at row k.
    pub x: Vec<Vec<f64>>,
    /// Applied input components, `u[c][k]`.
    pub u: Vec<Vec<f64>>,
    /// The 6-DOF columns, `six_dof[c][k]` for column `timeseries::SIX_DOF[c]`; empty when the
    /// run's `timeseries.csv` has none (a Chapter 6 run).
    pub six_dof: Vec<Vec<f64>>,
    /// Chapter 3's columns, `chapter3[c][k]` for `timeseries::CHAPTER3[c]`; empty without them.
    pub chapter3: Vec<Vec<f64>>,
}

impl AgentTrace {
    /// Chapter 3's column `name` (one of `timeseries::CHAPTER3`), None without those columns.
    pub fn ch3(&self, name: &str) -> Option<&[f64]> {
        let c = timeseries::CHAPTER3.iter().position(|n| *n == name)?;
        self.chapter3.get(c).map(Vec::as_slice)
    }

    /// The 6-DOF column `name` (one of `timeseries::SIX_DOF`), None without the 6-DOF columns.
    pub fn six(&self, name: &str) -> Option<&[f64]> {
        let c = timeseries::SIX_DOF.iter().position(|n| *n == name)?;
        self.six_dof.get(c).map(Vec::as_slice)
    }
}

/// One agent's rows of `mpc.csv`.
#[derive(Debug, Clone, Default)]
pub struct MpcTrace {
    pub t: Vec<f64>,
    pub status: Vec<String>,
    /// Wall-clock solve time, µs (NaN when the run did not record it).
    pub solve_us: Vec<f64>,
    pub iterations: Vec<f64>,
    pub cost: Vec<f64>,
}

/// Everything the figures and tables need from one run directory.
#[derive(Debug, Clone)]
pub struct Run {
    pub dir: PathBuf,
    /// Short name of the run in legends and tables (the directory name).
    pub label: String,
    pub scenario: Scenario,
    /// Agent i is `agents[i - 1]`.
    pub agents: Vec<AgentTrace>,
    pub mpc: Vec<MpcTrace>,
    pub links: LinkTrace,
    pub summary: Option<serde_json::Value>,
    /// How the run ended, as `summary.json` records it (None without one).
    pub end: Option<RunEnd>,
}

impl Run {
    /// Reads `dir`. `timeseries.csv` and the scenario are required; `mpc.csv`, `links.csv` and
    /// `summary.json` are optional (link weights are then recomputed from the scenario).
    pub fn load(dir: &Path) -> Result<Run, ReportError> {
        let summary = read_summary(dir)?;
        let end =
            summary.as_ref().map(read_end).transpose().map_err(|source| ReportError::Json { path: dir.join(summary::FILE), source })?;
        let scenario = read_scenario(dir, summary.as_ref())?;
        let agents = read_timeseries(&dir.join(timeseries::FILE), &scenario)?;
        let mpc_path = dir.join(mpc::FILE);
        let mpc =
            if mpc_path.exists() { read_mpc(&mpc_path, scenario.n_agents())? } else { vec![MpcTrace::default(); scenario.n_agents()] };
        let links_path = dir.join(links::FILE);
        let links = if links_path.exists() { LinkTrace::read(&links_path)? } else { LinkTrace::from_scenario(&scenario, &agents[0].t) };
        let label = dir.file_name().map_or_else(|| dir.display().to_string(), |n| n.to_string_lossy().into_owned());
        Ok(Run { dir: dir.to_path_buf(), label, scenario, agents, mpc, links, summary, end })
    }

    pub fn n_agents(&self) -> usize {
        self.agents.len()
    }

    /// Whether every agent has Chapter 3's columns (a Chapter 3 run).
    pub fn has_chapter3(&self) -> bool {
        self.agents.iter().all(|a| !a.chapter3.is_empty())
    }

    /// Whether every agent has the 6-DOF columns.
    pub fn has_six_dof(&self) -> bool {
        self.agents.iter().all(|a| !a.six_dof.is_empty())
    }

    /// Why the run is partial, or None when it completed: a run without `summary.json`, or
    /// whose summary says `complete = false`, is partial (summaries written before the
    /// `complete` key existed count as complete).
    pub fn partial(&self) -> Option<String> {
        match &self.end {
            None => Some("no summary.json: the run did not finish".into()),
            Some(end) if !end.complete => Some(end.incomplete_reason.clone().unwrap_or_else(|| "the run did not complete".into())),
            Some(_) => None,
        }
    }

    /// Simulated time the traces cover (the scenario's duration for a complete run).
    pub fn simulated(&self) -> f64 {
        match self.partial() {
            None => self.scenario.duration,
            Some(_) => self.agents.iter().filter_map(|a| a.t.last().copied()).fold(0.0, f64::max),
        }
    }
}

fn read_text(path: &Path) -> Result<String, ReportError> {
    std::fs::read_to_string(path).map_err(|e| ReportError::read(path, e))
}

fn read_summary(dir: &Path) -> Result<Option<serde_json::Value>, ReportError> {
    let path = dir.join(summary::FILE);
    if !path.exists() {
        return Ok(None);
    }
    let text = read_text(&path)?;
    serde_json::from_str(&text).map(Some).map_err(|source| ReportError::Json { path, source })
}

/// The record's end of a summary; every key has a default, so any summary that is JSON reads.
fn read_end(summary: &serde_json::Value) -> Result<RunEnd, serde_json::Error> {
    serde_json::from_value(summary.clone())
}

/// `scenario.resolved.toml`, else the scenario embedded in `summary.json` (a TOML string or a table).
fn read_scenario(dir: &Path, summary: Option<&serde_json::Value>) -> Result<Scenario, ReportError> {
    let path = dir.join("scenario.resolved.toml");
    if path.exists() {
        return Scenario::from_file(&path, &[]).map_err(|source| ReportError::Scenario { path, source });
    }
    let embedded = summary.and_then(|s| {
        ["scenario_resolved", "resolved_scenario", "scenario"]
            .iter()
            .find_map(|k| s.get(*k).filter(|v| v.is_object() || v.as_str().is_some_and(|t| t.contains('\n'))))
    });
    let json_path = dir.join(summary::FILE);
    match embedded {
        Some(serde_json::Value::String(text)) => {
            Scenario::from_toml_str(text, &[]).map_err(|source| ReportError::Scenario { path: json_path, source })
        }
        Some(value @ serde_json::Value::Object(_)) => {
            serde_json::from_value(value.clone()).map_err(|source| ReportError::Json { path: json_path, source })
        }
        _ => Err(ReportError::read(path, std::io::Error::new(std::io::ErrorKind::NotFound, "no resolved scenario in the run directory"))),
    }
}

fn read_timeseries(path: &Path, s: &Scenario) -> Result<Vec<AgentTrace>, ReportError> {
    let table = CsvTable::read(path)?;
    use timeseries::{AGENT, DELTA_ERR, FORM_ERR, S_ERR, T, U_VIOLATION, XI_ERR};
    let agent = table.indices(AGENT)?;
    let t = table.numbers(T)?;
    let column = |name: &str| table.numbers(name);
    let (form, xi, se, de, uv) = (column(FORM_ERR)?, column(XI_ERR)?, column(S_ERR)?, column(DELTA_ERR)?, column(U_VIOLATION)?);
    let nx = count_columns(&table, timeseries::x);
    let nu = count_columns(&table, timeseries::u);
    let xs = (0..nx).map(|c| column(&timeseries::x(c))).collect::<Result<Vec<_>, _>>()?;
    let us = (0..nu).map(|c| column(&timeseries::u(c))).collect::<Result<Vec<_>, _>>()?;
    let six = if table.has(timeseries::SIX_DOF[0]) {
        timeseries::SIX_DOF.iter().map(|name| column(name)).collect::<Result<Vec<_>, _>>()?
    } else {
        Vec::new()
    };
    let ch3 = if table.has(timeseries::CHAPTER3[0]) {
        timeseries::CHAPTER3.iter().map(|name| column(name)).collect::<Result<Vec<_>, _>>()?
    } else {
        Vec::new()
    };
    let m = s.n_agents();
    let empty = AgentTrace {
        x: vec![Vec::new(); nx],
        u: vec![Vec::new(); nu],
        six_dof: vec![Vec::new(); six.len()],
        chapter3: vec![Vec::new(); ch3.len()],
        ..AgentTrace::default()
    };
    let mut traces = vec![empty; m];
    for (row, &i) in agent.iter().enumerate() {
        let Some(tr) = (i >= 1).then(|| traces.get_mut(i - 1)).flatten() else {
            return Err(ReportError::Inconsistent {
                path: path.to_path_buf(),
                reason: format!("agent {i} on line {} but the scenario has {m} agents", row + 2),
            });
        };
        tr.t.push(t[row]);
        tr.form_err.push(form[row]);
        tr.xi_err.push(xi[row]);
        tr.s_err.push(se[row]);
        tr.delta_err.push(de[row]);
        tr.u_violation.push(uv[row]);
        xs.iter().zip(tr.x.iter_mut()).for_each(|(col, dst)| dst.push(col[row]));
        us.iter().zip(tr.u.iter_mut()).for_each(|(col, dst)| dst.push(col[row]));
        six.iter().zip(tr.six_dof.iter_mut()).for_each(|(col, dst)| dst.push(col[row]));
        ch3.iter().zip(tr.chapter3.iter_mut()).for_each(|(col, dst)| dst.push(col[row]));
    }
    if let Some(i) = traces.iter().position(|tr| tr.t.is_empty()) {
        return Err(ReportError::Inconsistent { path: path.to_path_buf(), reason: format!("no rows for agent {}", i + 1) });
    }
    Ok(traces)
}

/// Number of consecutive columns `name(0)`, `name(1)`, ... (the swarm's largest nx or nu).
fn count_columns(table: &CsvTable, name: fn(usize) -> String) -> usize {
    (0..).take_while(|&c| table.has(&name(c))).count()
}

fn read_mpc(path: &Path, m: usize) -> Result<Vec<MpcTrace>, ReportError> {
    let table = CsvTable::read(path)?;
    let agent = table.indices(mpc::AGENT)?;
    let t = table.numbers(mpc::T)?;
    let status = table.strings(mpc::STATUS)?;
    let optional = |name: &str| if table.has(name) { table.numbers(name) } else { Ok(vec![f64::NAN; table.len()]) };
    let (solve_us, iterations, cost) = (optional(mpc::SOLVE_US)?, optional(mpc::ITERATIONS)?, optional(mpc::COST)?);
    let mut traces = vec![MpcTrace::default(); m];
    for (row, &i) in agent.iter().enumerate() {
        let Some(tr) = (i >= 1).then(|| traces.get_mut(i - 1)).flatten() else {
            return Err(ReportError::Inconsistent {
                path: path.to_path_buf(),
                reason: format!("agent {i} on line {} but the scenario has {m} agents", row + 2),
            });
        };
        tr.t.push(t[row]);
        tr.status.push(status[row].clone());
        tr.solve_us.push(solve_us[row]);
        tr.iterations.push(iterations[row]);
        tr.cost.push(cost[row]);
    }
    Ok(traces)
}
