//! Everything that happens before a process is started: validation and the output directory.

use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

use swarm_core::model::{Dynamics, PlantModel};
use swarm_core::scenario::{ScenarioError, ScenarioSource};
use swarm_core::Scenario;
use swarm_msgs::check_capacity;

use crate::children::Launcher;
use crate::cli::RunArgs;
use crate::limits::Preflight;
use crate::out_dir::OutDir;
use crate::CoordError;

/// A validated run, ready to start.
#[derive(Debug, Clone)]
pub struct Prepared {
    pub scenario: Scenario,
    pub out_dir: PathBuf,
    /// The claimed (locked) output directory.
    pub out: OutDir,
    pub scenario_path: PathBuf,
    pub prefix: String,
    pub launcher: Launcher,
    /// What the pre-flight found (multi-process runs; None in-process).
    pub preflight: Option<Preflight>,
    /// How the processes talk.
    pub transport: crate::cli::TransportKind,
    /// Where they run (`--hosts`; checked by `validate`).
    pub hosts: Option<crate::hosts::Hosts>,
}

/// Parses and validates the scenario (core validation + wire capacities + --agents), checks the
/// binaries and the prefix, and for a multi-process run what it needs of the machine (memory,
/// start-up time: the agent count alone before the O(M²) graph is generated, then the whole
/// scenario). Touches nothing on disk.
pub fn validate(cli: &RunArgs) -> Result<(Scenario, String, Launcher, Option<Preflight>), CoordError> {
    let graph = cli.graph.clone().ok_or_else(|| CoordError::BadInput("--graph FILE is required".into()))?;
    let agents = cli.agents.ok_or_else(|| CoordError::BadInput("--agents N is required".into()))?;
    // The file and every file it `extends`, merged; errors name the files.
    let bad = |e: ScenarioError| CoordError::BadInput(e.to_string());
    let source = ScenarioSource::read(&graph).map_err(bad)?;
    let mut overrides = cli.overrides().map_err(CoordError::BadInput)?;
    // A generated graph takes --agents as its size (before any --set, which may still change it).
    if source.is_generated() {
        overrides.insert(0, ("generate.agents".into(), agents.to_string()));
    }
    let parsed = source.parse(&overrides).map_err(bad)?;
    if agents != parsed.declared_agents() {
        return Err(CoordError::BadInput(format!(
            "--agents {agents} does not match the explicit graph of {}, which has {} agents (graph.pinning and [[agents]]); only a generated graph ([generate]) takes any number",
            graph.display(),
            parsed.declared_agents()
        )));
    }
    if !cli.in_process {
        crate::memory::check_agent_count(agents)?;
    }
    if (cli.transport == crate::cli::TransportKind::Zenoh || cli.hosts.is_some()) && !cfg!(feature = "zenoh") {
        let flag = if cli.hosts.is_some() { "--hosts" } else { "--transport zenoh" };
        return Err(CoordError::BadInput(format!("{flag}: {}", swarm_transport::NO_ZENOH)));
    }
    if let Some(path) = &cli.hosts {
        crate::hosts::Hosts::read(path, agents)?;
    }
    let scenario = parsed.resolve().map_err(|e| bad(source.in_file(e)))?;
    check_wire_capacity(&scenario)?;
    let preflight = if cli.in_process { None } else { Some(crate::limits::preflight(&scenario)?) };
    // The default has a random part: nobody can claim the next run's names in advance.
    let prefix = cli.prefix.clone().unwrap_or_else(|| format!("sw{}x{}_", std::process::id(), swarm_msgs::ownership::random_tag()));
    if prefix.len() > 32 || !prefix.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-') {
        return Err(CoordError::BadInput(format!("--prefix `{prefix}`: use at most 32 characters [A-Za-z0-9_-]")));
    }
    swarm_msgs::run_config(&prefix, Path::new(swarm_msgs::ownership::SHM_DIR))
        .map_err(|e| CoordError::BadInput(format!("--prefix `{prefix}`: {e}")))?;
    let exe = std::env::current_exe().map_err(|e| CoordError::BadInput(format!("cannot locate the executable: {e}")))?;
    let launcher = Launcher::SelfExe(exe);
    Ok((scenario, prefix, launcher, preflight))
}

/// Checks the fixed capacities of the wire types (MAX_X, MAX_U, MAX_H) for every agent.
pub fn check_wire_capacity(scenario: &Scenario) -> Result<(), CoordError> {
    let steps = (scenario.controller.horizon / scenario.timing.mpc_dt).round() as usize;
    for (i, a) in scenario.agents.iter().enumerate() {
        let model = PlantModel::new(a.model);
        check_capacity(i + 1, model.nx().max(a.x0.len()), model.nu().max(a.u_min.len()), steps)
            .map_err(|e| CoordError::BadInput(e.to_string()))?;
    }
    check_capacity(1, scenario.leader.xi0.len(), 0, steps).map_err(|e| {
        CoordError::BadInput(format!(
            "invalid scenario field `leader.xi0`: {} (the wire carries at most {} states)",
            e.value,
            swarm_msgs::MAX_X
        ))
    })?;
    Ok(())
}

/// Validates, then creates the output directory and writes `scenario.resolved.toml` (and its
/// JSON twin for the child processes).
pub fn prepare(cli: &RunArgs) -> Result<Prepared, CoordError> {
    let (scenario, prefix, launcher, preflight) = validate(cli)?;
    write_inputs(cli, scenario, prefix, launcher, preflight)
}

/// Creates the output directory of a validated run and writes the resolved scenario into it.
pub fn write_inputs(
    cli: &RunArgs,
    scenario: Scenario,
    prefix: String,
    launcher: Launcher,
    preflight: Option<Preflight>,
) -> Result<Prepared, CoordError> {
    let out_dir = match &cli.out {
        Some(d) => d.clone(),
        None => Path::new("runs").join(format!("{}-{}", scenario.name, utc_stamp(SystemTime::now()))),
    };
    check_creatable(&out_dir)?;
    crate::limits::check_disk(&scenario, &out_dir)?;
    let out = OutDir::claim(&out_dir, cli.force)?;
    let toml_path = out_dir.join("scenario.resolved.toml");
    std::fs::write(&toml_path, scenario.to_toml()).map_err(|e| CoordError::io(&toml_path, e))?;
    // The children read the same scenario as JSON (parsed ~10x faster than TOML; see
    // `Scenario::from_json_str`).
    let scenario_path = out_dir.join("scenario.resolved.json");
    std::fs::write(&scenario_path, scenario.to_json()).map_err(|e| CoordError::io(&scenario_path, e))?;
    let scenario_path = scenario_path.canonicalize().map_err(|e| CoordError::io(&scenario_path, e))?;
    let hosts = cli.hosts.as_deref().map(|h| crate::hosts::Hosts::read(h, scenario.n_agents())).transpose()?;
    let transport = if hosts.is_some() { crate::cli::TransportKind::Zenoh } else { cli.transport };
    Ok(Prepared { scenario, out_dir, out, scenario_path, prefix, launcher, preflight, transport, hosts })
}

/// Checks, writing nothing, that `dir` is an existing directory we may write into or can be
/// created: its nearest existing ancestor must be a directory we may write into. A bad `--out`
/// is bad input (exit 2), found before any file is written or process started.
pub fn check_creatable(dir: &Path) -> Result<(), CoordError> {
    let bad = |why: String| CoordError::BadInput(format!("--out {}: {why}", dir.display()));
    let mut probe = dir;
    loop {
        match std::fs::metadata(probe) {
            Ok(m) if m.is_dir() => {
                return if writable(probe) { Ok(()) } else { Err(bad(format!("{} is not writable", probe.display()))) };
            }
            Ok(_) => return Err(bad(format!("{} exists and is not a directory", probe.display()))),
            Err(e) if matches!(e.kind(), std::io::ErrorKind::NotFound | std::io::ErrorKind::NotADirectory) => {}
            Err(e) => return Err(bad(format!("cannot inspect {}: {e}", probe.display()))),
        }
        if probe == Path::new(".") {
            return Err(bad("the working directory is gone".into()));
        }
        probe = match probe.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
    }
}

/// Whether this process may create entries in the directory `dir` (write and search access).
#[allow(unsafe_code)]
fn writable(dir: &Path) -> bool {
    use std::os::unix::ffi::OsStrExt;
    let Ok(c) = std::ffi::CString::new(dir.as_os_str().as_bytes()) else { return false };
    // SAFETY: access only reads the valid, NUL-terminated path we pass.
    unsafe { libc::access(c.as_ptr(), libc::W_OK | libc::X_OK) == 0 }
}

/// `20250101T120000Z` (UTC, no dependency on a date crate).
pub fn utc_stamp(t: SystemTime) -> String {
    let secs = t.duration_since(UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0) as i64;
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    // Civil-from-days (H. Hinnant).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}{m:02}{d:02}T{:02}{:02}{:02}Z", rem / 3600, rem % 3600 / 60, rem % 60)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn utc_stamps() {
        assert_eq!(utc_stamp(UNIX_EPOCH), "19700101T000000Z");
        assert_eq!(utc_stamp(UNIX_EPOCH + Duration::from_secs(1_709_210_096)), "20240229T123456Z");
    }
}
