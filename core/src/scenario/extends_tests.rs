//! `extends`: files in a scratch directory that extend `configs/ch6.toml` and each other.

use std::path::{Path, PathBuf};

use super::*;

const CH6: &str = include_str!("../../../configs/ch6.toml");

/// A fresh directory per test (tests run in parallel).
fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("swarm-extends-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::create_dir_all(path.parent().expect("parent")).expect("dirs");
    std::fs::write(&path, text).expect("write");
    path
}

const CRASH: &str = "[[faults]]\ntarget = { agent = 3 }\nwindow = [10.0, 10.0]\nfault = { kind = 'crash' }\n";

#[test]
fn the_base_is_found_relative_to_the_extending_file_recursively() {
    let dir = scratch("relative");
    write(&dir, "base/ch6.toml", CH6);
    // Two levels, each naming its base relative to its own directory (the test's working
    // directory, core/, has neither file).
    write(&dir, "mid/crash.toml", &format!("extends = '../base/ch6.toml'\nname = 'crash'\n{CRASH}"));
    let child = write(&dir, "deep/er/child.toml", "extends = '../../mid/crash.toml'\nname = 'child'\n[observer]\nc_xi = 2.0\n");
    let got = Scenario::from_file(&child, &[]).expect("resolves");
    let flat = CH6.replace("name = \"ch6\"", "name = \"child\"").replace("c_xi = 1.2", "c_xi = 2.0");
    let expected = Scenario::from_toml_str(&format!("{flat}\n{CRASH}"), &[]).expect("flat");
    assert_eq!(got, expected);
    let source = ScenarioSource::read(&child).expect("source");
    assert_eq!(source.files.len(), 3);
    assert!(source.tree.get("extends").is_none());
}

#[test]
fn arrays_of_tables_append_along_the_chain_and_overrides_apply_after() {
    let dir = scratch("append");
    write(&dir, "ch6.toml", CH6);
    write(&dir, "crash.toml", &format!("extends = 'ch6.toml'\n{CRASH}"));
    let rejoin = "extends = 'crash.toml'\n[[faults]]\ntarget = { agent = 3 }\nwindow = [15.0, 15.0]\nfault = { kind = 'restart' }\n";
    let child = write(&dir, "rejoin.toml", rejoin);
    let s = Scenario::from_file(&child, &[]).expect("resolves");
    assert_eq!(s.faults.len(), 2);
    assert_eq!(s.links.faults.len(), 3, "the base's [[links.faults]] stay");
    let o = vec![("faults.1.window".to_string(), "[16.0, 16.0]".to_string())];
    let moved = Scenario::from_file(&child, &o).expect("resolves");
    assert_eq!(moved.faults[1].window, Some([16.0, 16.0]));
    let replaced = write(&dir, "only.toml", &format!("extends = 'rejoin.toml'\nreplace = ['faults']\n{CRASH}"));
    assert_eq!(Scenario::from_file(&replaced, &[]).expect("resolves").faults.len(), 1);
}

#[test]
fn a_cycle_is_refused_naming_the_files() {
    let dir = scratch("cycle");
    let a = write(&dir, "a.toml", "extends = 'sub/b.toml'\n");
    write(&dir, "sub/b.toml", "extends = '../a.toml'\n");
    let err = Scenario::from_file(&a, &[]).expect_err("cycle");
    match &err {
        ScenarioError::ExtendsCycle { chain } => assert_eq!(chain.len(), 3, "{chain:?}"),
        other => panic!("{other:?}"),
    }
    let text = err.to_string();
    assert!(text.contains("cycle") && text.contains("a.toml") && text.contains("b.toml"), "{text}");
    let own = write(&dir, "self.toml", "extends = './self.toml'\n");
    assert!(matches!(Scenario::from_file(&own, &[]), Err(ScenarioError::ExtendsCycle { .. })));
}

#[test]
fn a_chain_deeper_than_the_limit_is_refused() {
    let dir = scratch("depth");
    write(&dir, "f0.toml", CH6);
    for i in 1..=MAX_EXTENDS_DEPTH {
        write(&dir, &format!("f{i}.toml"), &format!("extends = 'f{}.toml'\n", i - 1));
    }
    let within = dir.join(format!("f{}.toml", MAX_EXTENDS_DEPTH - 1));
    assert!(Scenario::from_file(&within, &[]).is_ok(), "{MAX_EXTENDS_DEPTH} files are allowed");
    let err = Scenario::from_file(&dir.join(format!("f{MAX_EXTENDS_DEPTH}.toml")), &[]).expect_err("too deep");
    assert!(matches!(&err, ScenarioError::ExtendsDepth { limit, .. } if *limit == MAX_EXTENDS_DEPTH), "{err}");
}

#[test]
fn a_missing_base_names_both_files() {
    let dir = scratch("missing");
    let child = write(&dir, "child.toml", "extends = '../nowhere/ch6.toml'\nname = 'x'\n");
    let err = Scenario::from_file(&child, &[]).expect_err("missing");
    assert!(matches!(err.innermost(), ScenarioError::Read { path, .. } if path.ends_with("nowhere/ch6.toml")), "{err:?}");
    let text = err.to_string();
    assert!(text.contains("child.toml") && text.contains("nowhere/ch6.toml"), "{text}");
    let err = Scenario::from_file(&dir.join("absent.toml"), &[]).expect_err("missing");
    assert!(err.to_string().contains("absent.toml"), "{err}");
}

#[test]
fn a_bad_field_in_the_child_is_named_with_the_file() {
    let dir = scratch("bad");
    write(&dir, "ch6.toml", CH6);
    let child = write(&dir, "child.toml", "extends = 'ch6.toml'\n[observer]\nc_xi = -1.0\n");
    let err = Scenario::from_file(&child, &[]).expect_err("invalid");
    assert!(matches!(err.innermost(), ScenarioError::Invalid { field, .. } if field == "observer.c_xi"), "{err:?}");
    let text = err.to_string();
    assert!(text.contains("child.toml (extends ") && text.contains("observer.c_xi"), "{text}");
    for (name, body, field) in [
        ("typo.toml", "[observer]\nc_xii = 1.0\n", "c_xii"),
        ("nan.toml", "[links.rule]\nbias = nan\n", "links.rule.bias"),
        ("syntax.toml", "[observer\n", "TOML parse error"),
    ] {
        let path = write(&dir, name, &format!("extends = 'ch6.toml'\n{body}"));
        let text = Scenario::from_file(&path, &[]).expect_err(name).to_string();
        assert!(text.contains(name) && text.contains(field), "{text}");
    }
    let bad = write(&dir, "number.toml", "extends = 3\n");
    let err = Scenario::from_file(&bad, &[]).expect_err("not a path");
    assert!(matches!(err.innermost(), ScenarioError::Invalid { field, .. } if field == "extends"), "{err:?}");
    let lone = write(&dir, "lone.toml", &format!("replace = ['observer']\n{CH6}"));
    assert!(Scenario::from_file(&lone, &[]).expect_err("nothing to replace").to_string().contains("needs `extends`"));
}

#[test]
fn text_without_a_path_cannot_extend() {
    let err = Scenario::from_toml_str("extends = '../ch6.toml'\n", &[]).expect_err("no directory");
    assert!(matches!(&err, ScenarioError::Invalid { field, .. } if field == "extends"), "{err:?}");
}
