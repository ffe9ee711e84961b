//! Chapter 3's figures (the seed's 3.2–3.5, 3.8–3.10) of a real single-vehicle run, in-process
//! (`swarm_lockstep::threads::run_into`), and none of them for another chapter's run.

use std::path::{Path, PathBuf};

use swarm_core::Scenario;

const STEMS: [&str; 3] = ["tracking_3", "inputs_3", "estimates_3"];

fn run_dir(name: &str, config: &str) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("workspace root").to_path_buf();
    let dir = std::env::temp_dir().join(format!("report-ch3-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create run dir");
    let scenario = Scenario::from_file(&root.join("configs").join(config), &[("duration".into(), "12".into())]).expect("scenario");
    swarm_lockstep::threads::run_into(&scenario, &dir, 1).expect("in-process run");
    std::fs::write(dir.join("scenario.resolved.toml"), scenario.to_toml()).expect("write scenario");
    dir
}

#[test]
fn a_chapter_3_run_draws_its_tracking_inputs_and_estimates_and_a_chapter_6_run_does_not() {
    let dir = run_dir("ch3", "ch3-numerical.toml");
    let paths = report::render(&dir, &report::Options::default()).expect("render");
    let stems: Vec<String> = paths.figures.iter().map(|f| f.stem.clone()).collect();
    for stem in STEMS {
        assert!(stems.iter().any(|s| s == stem), "{stem} missing from {stems:?}");
        let len = std::fs::metadata(paths.dir.join(format!("{stem}.png"))).map(|m| m.len()).unwrap_or(0);
        assert!(len > 1000, "{stem}.png is {len} bytes");
    }
    // Ω_uc = [−1, 2] of (3.34) is drawn on the command's panel.
    let inputs = std::fs::read_to_string(paths.dir.join("inputs_3.svg")).expect("inputs_3.svg");
    assert!(inputs.contains("Ω_uc"), "inputs_3.svg lacks the tightened set");
    std::fs::remove_dir_all(&dir).ok();
    let dir = run_dir("ch6", "ch6-numerical.toml");
    let paths = report::render(&dir, &report::Options::default()).expect("render");
    assert!(paths.figures.iter().all(|f| !STEMS.contains(&f.stem.as_str())));
    std::fs::remove_dir_all(&dir).ok();
}
