//! `extends = "../ch6.toml"`: a scenario file that starts from another, resolved relative to
//! the extending file's directory, recursively. The chain is merged by the rules of
//! [`super::merge`] before any `--set`, the non-finite check, typing and validation.

use std::path::{Path, PathBuf};

use super::merge::{merge_tables, take_replace};
use super::ScenarioError;

/// How many files a chain may hold (the file itself and its bases): far more than any
/// composition needs, and a clear error instead of a deep chain nobody can follow.
pub const MAX_EXTENDS_DEPTH: usize = 8;

/// A scenario file's TOML tree with its `extends` chain merged, before `--set` and typing.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioSource {
    /// The files read: the given one first, then its base, the base's base, ...
    pub files: Vec<PathBuf>,
    /// The merged tree, without `extends` and `replace`.
    pub tree: toml::Value,
}

/// One file of a chain as read: its own table and what it asks of its base.
struct Layer {
    path: PathBuf,
    table: toml::Table,
    replace: Vec<String>,
}

impl ScenarioSource {
    /// Reads `path` and every file it extends, and merges them.
    pub fn read(path: &Path) -> Result<ScenarioSource, ScenarioError> {
        let layers = read_chain(path)?;
        let files: Vec<PathBuf> = layers.iter().map(|l| l.path.clone()).collect();
        let mut layers = layers.into_iter().rev();
        let mut tree = layers.next().map(|l| l.table).unwrap_or_default();
        for layer in layers {
            merge_tables(&mut tree, layer.table, &layer.replace);
        }
        Ok(ScenarioSource { files, tree: toml::Value::Table(tree) })
    }

    /// Whether the merged scenario generates its graph (`[generate]`), so takes `--agents` as
    /// its size.
    pub fn is_generated(&self) -> bool {
        self.tree.get("generate").is_some()
    }

    /// Applies the overrides to the merged tree, rejects non-finite numbers and types it
    /// (the first half of [`super::Scenario::from_file`]); errors name the file.
    pub fn parse(&self, overrides: &[(String, String)]) -> Result<super::Scenario, ScenarioError> {
        super::Scenario::parse_tree(self.tree.clone(), overrides).map_err(|e| self.in_file(e))
    }

    /// Names this source's files in an error about the merged scenario.
    pub fn in_file(&self, error: ScenarioError) -> ScenarioError {
        match self.files.split_first() {
            Some((file, bases)) => ScenarioError::InFile { file: file.clone(), bases: bases.to_vec(), source: Box::new(error) },
            None => error,
        }
    }
}

/// Reads `path` and its bases, child first; stops at a file without `extends`.
fn read_chain(path: &Path) -> Result<Vec<Layer>, ScenarioError> {
    let mut layers: Vec<Layer> = Vec::new();
    let mut seen: Vec<PathBuf> = Vec::new();
    let mut next = Some(path.to_path_buf());
    while let Some(file) = next.take() {
        let in_child = |e: ScenarioError| match layers.last() {
            Some(child) => ScenarioError::InFile { file: child.path.clone(), bases: Vec::new(), source: Box::new(e) },
            None => e,
        };
        // Canonical paths find a cycle however the files name each other (`./a.toml`, `../x/a.toml`).
        let canonical = file.canonicalize().map_err(|e| in_child(ScenarioError::read(&file, &e)))?;
        let mut chain: Vec<PathBuf> = layers.iter().map(|l| l.path.clone()).collect();
        chain.push(file.clone());
        if seen.contains(&canonical) {
            return Err(ScenarioError::ExtendsCycle { chain });
        }
        if chain.len() > MAX_EXTENDS_DEPTH {
            return Err(ScenarioError::ExtendsDepth { chain, limit: MAX_EXTENDS_DEPTH });
        }
        seen.push(canonical);
        let layer = read_layer(&file).map_err(in_child)?;
        next = layer.1;
        layers.push(layer.0);
    }
    if let Some(root) = layers.last().filter(|l| !l.replace.is_empty()) {
        let e = ScenarioError::invalid("replace", &root.replace, "needs `extends`: there is no base to replace in");
        return Err(ScenarioError::InFile { file: root.path.clone(), bases: Vec::new(), source: Box::new(e) });
    }
    Ok(layers)
}

/// Reads one file: its table without `extends` and `replace`, and the base it names.
fn read_layer(file: &Path) -> Result<(Layer, Option<PathBuf>), ScenarioError> {
    let here = |e: ScenarioError| ScenarioError::InFile { file: file.to_path_buf(), bases: Vec::new(), source: Box::new(e) };
    let text = std::fs::read_to_string(file).map_err(|e| ScenarioError::read(file, &e))?;
    let mut table: toml::Table = toml::from_str(&text).map_err(|e| here(ScenarioError::Parse(e.to_string())))?;
    let base = match table.remove("extends") {
        None => None,
        Some(toml::Value::String(rel)) => Some(file.parent().unwrap_or(Path::new("")).join(rel)),
        Some(other) => return Err(here(ScenarioError::invalid("extends", other, "must be a path (a string), relative to this file"))),
    };
    let replace = take_replace(&mut table).map_err(here)?;
    Ok((Layer { path: file.to_path_buf(), table, replace }, base))
}

/// `a.toml → b.toml → a.toml`, for the chain errors.
pub(crate) fn show_chain(chain: &[PathBuf]) -> String {
    chain.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(" → ")
}

/// `drop.toml` or `drop.toml (extends ../ch6.toml)`, for errors about a merged scenario.
pub(crate) fn show_file(file: &Path, bases: &[PathBuf]) -> String {
    if bases.is_empty() {
        file.display().to_string()
    } else {
        format!("{} (extends {})", file.display(), show_chain(bases))
    }
}
