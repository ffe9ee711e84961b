//! The size rules of the house style, checked on every Rust file of the workspace: no non-test
//! file over 400 lines, no function over 80 lines (from its `fn` line to its closing brace, as
//! rustfmt lays it out), and every scenario of `configs/faults/` under 30 lines (it holds only what
//! differs from the scenario it extends).

use std::path::{Path, PathBuf};

const MAX_FILE_LINES: usize = 400;
const MAX_FN_LINES: usize = 80;

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("read dir").flatten() {
        let path = entry.path();
        let name = entry.file_name().to_string_lossy().into_owned();
        if path.is_dir() && !name.starts_with('.') && name != "target" && name != "runs" {
            rust_files(&path, out);
        } else if name.ends_with(".rs") {
            out.push(path);
        }
    }
}

fn is_test_file(rel: &str) -> bool {
    rel.starts_with("tests/") || rel.contains("/tests/") || rel.ends_with("/tests.rs") || rel.ends_with("_tests.rs")
}

/// (line, length, signature) of every function longer than the limit.
fn long_functions(text: &str) -> Vec<(usize, usize, String)> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        let body = line.trim_start();
        let indent = &line[..line.len() - body.len()];
        let sig = ["fn ", "pub fn ", "pub(crate) fn ", "pub(super) fn ", "const fn ", "pub const fn "];
        if !sig.iter().any(|s| body.starts_with(s)) || body.ends_with(';') || body.ends_with('}') {
            continue;
        }
        let close = format!("{indent}}}");
        if let Some(end) = lines[i..].iter().position(|l| *l == close) {
            if end + 1 > MAX_FN_LINES {
                out.push((i + 1, end + 1, body.chars().take(60).collect()));
            }
        }
    }
    out
}

#[test]
fn files_and_functions_stay_small() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    rust_files(root, &mut files);
    assert!(files.len() > 50, "found only {} Rust files under {}", files.len(), root.display());
    let mut problems = Vec::new();
    for path in &files {
        let rel = path.strip_prefix(root).expect("inside the root").to_string_lossy().replace('\\', "/");
        let text = std::fs::read_to_string(path).expect("read");
        let n = text.lines().count();
        if !is_test_file(&rel) && n > MAX_FILE_LINES {
            problems.push(format!("{rel}: {n} lines (limit {MAX_FILE_LINES})"));
        }
        for (line, len, sig) in long_functions(&text) {
            problems.push(format!("{rel}:{line}: function of {len} lines (limit {MAX_FN_LINES}): {sig}"));
        }
    }
    assert!(problems.is_empty(), "house rules broken:\n{}", problems.join("\n"));
}

#[test]
fn the_long_function_check_finds_one() {
    let long = format!("fn f() {{\n{}}}\n", "    x();\n".repeat(MAX_FN_LINES));
    assert_eq!(long_functions(&long).len(), 1);
    let short = format!("    pub fn g() {{\n{}    }}\n", "        y();\n".repeat(MAX_FN_LINES - 2));
    assert!(long_functions(&short).is_empty());
}

#[test]
fn fault_scenarios_hold_only_what_differs() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/faults");
    for entry in std::fs::read_dir(&dir).expect("configs/faults").flatten() {
        let text = std::fs::read_to_string(entry.path()).expect("read");
        let n = text.lines().count();
        assert!(n < 30, "{}: {n} lines", entry.path().display());
        assert!(text.contains("extends = "), "{} does not extend a scenario", entry.path().display());
    }
}
