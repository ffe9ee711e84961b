//! `--set path=value`: dotted paths into the TOML tree; integers index arrays
//! (`agents.2.x0=[1, 0, 0]`, `controller.kind=fallback`, `seed=7`).

use super::ScenarioError;

/// Parses `value` as a TOML value (falling back to a bare string) and stores it at `path`.
pub fn apply_override(tree: &mut toml::Value, path: &str, value: &str) -> Result<(), ScenarioError> {
    let bad = |why: String| ScenarioError::Override(format!("{path}={value}"), why);
    let parsed: toml::Value = match toml::from_str::<toml::Table>(&format!("v = {value}")) {
        Ok(mut t) => t.remove("v").unwrap_or_else(|| toml::Value::String(value.to_string())),
        Err(_) => toml::Value::String(value.to_string()),
    };
    let parts: Vec<&str> = path.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(bad("empty path segment".into()));
    }
    let mut node = tree;
    for (depth, part) in parts.iter().enumerate() {
        let last = depth + 1 == parts.len();
        node = match node {
            toml::Value::Table(t) => {
                if last {
                    t.insert(part.to_string(), parsed);
                    return Ok(());
                }
                t.entry(part.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()))
            }
            toml::Value::Array(a) => {
                let i: usize = part.parse().map_err(|_| bad(format!("`{part}` indexes an array and must be a number")))?;
                let len = a.len();
                let slot = a.get_mut(i).ok_or_else(|| bad(format!("index {i} is out of range (length {len})")))?;
                if last {
                    *slot = parsed;
                    return Ok(());
                }
                slot
            }
            _ => return Err(bad(format!("`{}` is not a table or array", parts[..depth].join(".")))),
        };
    }
    Ok(())
}
