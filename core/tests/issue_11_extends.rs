//! Issue 11: the scenarios of `configs/faults/` hold only what differs from `configs/ch6.toml`
//! (`extends`), and each resolves to exactly the scenario its full-length predecessor did.
//!
//! `fixtures/faults/*.resolved.json` were written from the full-length files by the code before
//! `extends` existed (commit "fixtures: resolved JSON of configs/faults before extends"). Set
//! `SWARM_BLESS_FIXTURES=1` to rewrite them, only with a reason in the commit message.

use std::path::{Path, PathBuf};

use swarm_core::Scenario;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn fault_files() -> Vec<PathBuf> {
    let dir = repo().join("configs/faults");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("configs/faults")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 6, "{files:?}");
    files
}

fn fixture(file: &Path) -> PathBuf {
    let stem = file.file_stem().expect("stem").to_string_lossy().into_owned();
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/faults").join(format!("{stem}.resolved.json"))
}

fn resolve(file: &Path) -> Scenario {
    Scenario::from_file(file, &[]).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn fault_scenarios_resolve_as_before_extends() {
    let bless = std::env::var_os("SWARM_BLESS_FIXTURES").is_some();
    for file in fault_files() {
        let json = resolve(&file).to_json();
        let path = fixture(&file);
        if bless {
            std::fs::create_dir_all(path.parent().expect("parent")).expect("fixture dir");
            std::fs::write(&path, &json).expect("write fixture");
        }
        let expected = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert_eq!(json, expected, "{} no longer resolves to {}", file.display(), path.display());
        let typed = Scenario::from_json_str(&expected).expect("fixture parses");
        assert_eq!(resolve(&file), typed, "{}", file.display());
    }
}
