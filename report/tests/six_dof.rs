//! The Chapter 5 figures (the seed's 5.3–5.7) of a real 6-DOF run, and none of them for a Chapter 6 run.
//! The runs are made in-process (`swarm_lockstep::threads::run_into`, the rows of `coordinator
//! --in-process`); the test writes `scenario.resolved.toml` itself, the report reads no summary.

use std::path::{Path, PathBuf};

use swarm_core::Scenario;

/// The stems the 6-DOF figures are written under.
const SIX_DOF_STEMS: [&str; 5] = ["six_dof_paths", "pos_err", "attitude", "thrust", "estimates_6dof"];

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("workspace root").to_path_buf()
}

/// A run of `configs/{config}` with the overrides in a fresh directory under the temp dir.
fn run_dir(name: &str, config: &str, overrides: &[(&str, &str)]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("report-six-dof-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create run dir");
    let owned: Vec<(String, String)> = overrides.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
    let scenario = Scenario::from_file(&workspace_root().join("configs").join(config), &owned).expect("scenario");
    swarm_lockstep::threads::run_into(&scenario, &dir, 1).expect("in-process run");
    std::fs::write(dir.join("scenario.resolved.toml"), scenario.to_toml()).expect("write scenario");
    dir
}

fn stems(paths: &report::ReportPaths) -> Vec<String> {
    paths.figures.iter().map(|f| f.stem.clone()).collect()
}

#[test]
fn chapter5_run_draws_figures_5_3_to_5_7() {
    let dir = run_dir("ch5", "ch5.toml", &[("duration", "3")]);
    let header = std::fs::read_to_string(dir.join("timeseries.csv")).expect("timeseries");
    assert!(header.lines().next().is_some_and(|h| h.contains("pos_err")), "no 6-DOF columns");
    let paths = report::render(&dir, &report::Options::default()).expect("render");
    let stems = stems(&paths);
    for stem in SIX_DOF_STEMS {
        assert!(stems.iter().any(|s| s == stem), "{stem} missing from {stems:?}");
        for ext in ["png", "svg"] {
            let file = paths.dir.join(format!("{stem}.{ext}"));
            let len = std::fs::metadata(&file).map(|m| m.len()).unwrap_or(0);
            assert!(len > 1000, "{} is {len} bytes", file.display());
        }
    }
    let thrust = std::fs::read_to_string(paths.dir.join("thrust.svg")).expect("thrust.svg");
    assert!(thrust.contains("7.2"), "thrust.svg lacks the rotor bound F̄/4 = 7.2 N");
    let html = std::fs::read_to_string(&paths.html).expect("report.html");
    assert!(html.contains("UAV 1 attitude"), "report.html lacks the attitude figure");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn chapter6_run_draws_none_of_them() {
    let dir = run_dir("ch6", "ch6-numerical.toml", &[("duration", "0.5")]);
    let paths = report::render(&dir, &report::Options::default()).expect("render");
    let stems = stems(&paths);
    assert_eq!(stems, ["links", "outputs", "form_err", "estimation", "inputs", "mpc"]);
    for stem in SIX_DOF_STEMS {
        assert!(!paths.dir.join(format!("{stem}.png")).exists(), "{stem}.png drawn for a Chapter 6 run");
    }
    std::fs::remove_dir_all(&dir).ok();
}
