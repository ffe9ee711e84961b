//! One generic check on the parsed TOML tree: every float anywhere must be finite.
//!
//! TOML accepts `nan` and `inf` literals (and `--set x=nan`). A non-finite number that no typed
//! check looks at (a link signal's `phase`, a weight fault's `bias`) used to pass validation and
//! reach the child processes as JSON `null`, where every one of them failed. Walking the tree
//! before typing catches all of them, present and future, by their path.

use super::ScenarioError;

/// Rejects the first non-finite float in `tree`, naming its path (`links.rule.bias`,
/// `agents[2].x0[1]`).
pub fn reject_non_finite(tree: &toml::Value) -> Result<(), ScenarioError> {
    match first_non_finite(tree, String::new()) {
        Some((path, v)) => Err(ScenarioError::invalid(if path.is_empty() { "(root)".into() } else { path }, v, "must be a finite number")),
        None => Ok(()),
    }
}

/// The path and value of the first non-finite float, depth first in document order.
fn first_non_finite(node: &toml::Value, path: String) -> Option<(String, f64)> {
    match node {
        toml::Value::Float(v) if !v.is_finite() => Some((path, *v)),
        toml::Value::Table(t) => t.iter().find_map(|(k, v)| {
            let child = if path.is_empty() { k.clone() } else { format!("{path}.{k}") };
            first_non_finite(v, child)
        }),
        // Arrays of floats are the bulk of a scenario (the adjacency matrix): look before formatting.
        toml::Value::Array(a) => {
            a.iter().enumerate().filter(|(_, v)| has_non_finite(v)).find_map(|(i, v)| first_non_finite(v, format!("{path}[{i}]")))
        }
        _ => None,
    }
}

fn has_non_finite(node: &toml::Value) -> bool {
    match node {
        toml::Value::Float(v) => !v.is_finite(),
        toml::Value::Table(t) => t.values().any(has_non_finite),
        toml::Value::Array(a) => a.iter().any(has_non_finite),
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field(text: &str) -> Option<(String, String)> {
        let tree: toml::Value = toml::from_str(text).expect("toml");
        match reject_non_finite(&tree) {
            Err(ScenarioError::Invalid { field, value, .. }) => Some((field, value)),
            Err(other) => panic!("{other:?}"),
            Ok(()) => None,
        }
    }

    #[test]
    fn finite_trees_pass() {
        assert_eq!(field("a = 1.0\nb = [1.0, 2, -3e300]\n[t]\nc = { d = 0.0, e = 'nan' }\n[[u]]\nf = 1e-300\n"), None);
    }

    #[test]
    fn nan_and_inf_are_named_by_path() {
        assert_eq!(field("[links.rule]\nbias = nan\n"), Some(("links.rule.bias".into(), "NaN".into())));
        assert_eq!(field("[links]\nrule = { phase = -inf }\n"), Some(("links.rule.phase".into(), "-inf".into())));
        assert_eq!(
            field("[[faults]]\nfault = { kind = 'weight' }\n[[faults]]\nfault = { kind = 'weight', amplitude = +inf }\n"),
            Some(("faults[1].fault.amplitude".into(), "inf".into()))
        );
        assert_eq!(field("[leader]\ns0 = [[0.0, 1.0], [nan, 0.0]]\n"), Some(("leader.s0[1][0]".into(), "NaN".into())));
        assert_eq!(field("x = nan\ny = inf\n"), Some(("x".into(), "NaN".into())));
    }
}
