//! How a scenario that `extends` another is laid over it (README, "Scenario composition").
//!
//! - Tables merge key by key, recursively; the child's value wins.
//! - A table whose `kind` differs from the base's (`topology = { kind = "ring" }` over
//!   `{ kind = "tree", arity = 4 }`) is a different variant and replaces the base's whole, so
//!   fields of the old variant are not left behind.
//! - An array of tables (`[[faults]]`, `[[links.faults]]`, `[[agents]]`) is appended to the
//!   base's array of tables.
//! - Everything else (scalars, plain arrays such as `graph.adjacency`, an empty array) replaces.
//! - The paths listed in the child's `replace = ["faults", "graph"]` replace the base's value
//!   whatever it is: a variant's own faults instead of the base's, a whole table.

use super::ScenarioError;

/// Lays `child` over `base` by the rules above; `replace` holds dotted paths (from the root)
/// whose child value replaces the base's outright.
pub fn merge_tables(base: &mut toml::Table, child: toml::Table, replace: &[String]) {
    merge_at(base, child, replace, "");
}

fn merge_at(base: &mut toml::Table, child: toml::Table, replace: &[String], prefix: &str) {
    for (key, value) in child {
        let path = if prefix.is_empty() { key.clone() } else { format!("{prefix}.{key}") };
        if replace.contains(&path) {
            base.insert(key, value);
            continue;
        }
        match (base.get_mut(&key), value) {
            (Some(toml::Value::Table(b)), toml::Value::Table(c)) if !changes_kind(b, &c) => merge_at(b, c, replace, &path),
            (Some(toml::Value::Array(b)), toml::Value::Array(c)) if is_table_array(&c) && b.iter().all(|v| v.is_table()) => b.extend(c),
            (_, value) => {
                base.insert(key, value);
            }
        }
    }
}

fn changes_kind(base: &toml::Table, child: &toml::Table) -> bool {
    matches!((base.get("kind"), child.get("kind")), (Some(b), Some(c)) if b != c)
}

fn is_table_array(a: &[toml::Value]) -> bool {
    !a.is_empty() && a.iter().all(|v| v.is_table())
}

/// Takes the `replace` list out of a scenario file's table, checking that every path is a
/// dotted path the file itself sets (a typo would otherwise silently merge).
pub fn take_replace(table: &mut toml::Table) -> Result<Vec<String>, ScenarioError> {
    let Some(value) = table.remove("replace") else { return Ok(Vec::new()) };
    let paths = match &value {
        toml::Value::Array(a) => a.iter().map(|v| v.as_str().map(str::to_string)).collect::<Option<Vec<_>>>(),
        _ => None,
    };
    let paths = paths.ok_or_else(|| ScenarioError::invalid("replace", &value, "must be a list of dotted paths (strings)"))?;
    for (i, path) in paths.iter().enumerate() {
        if !sets(table, path) {
            return Err(ScenarioError::invalid(format!("replace[{i}]"), path, "names a path this file does not set"));
        }
    }
    Ok(paths)
}

fn sets(table: &toml::Table, path: &str) -> bool {
    let mut node = table;
    let mut parts = path.split('.').peekable();
    while let Some(part) = parts.next() {
        match (node.get(part), parts.peek()) {
            (Some(_), None) => return true,
            (Some(toml::Value::Table(t)), Some(_)) => node = t,
            _ => return false,
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    fn merged(base: &str, child: &str) -> toml::Table {
        let mut b: toml::Table = toml::from_str(base).expect("base");
        let mut c: toml::Table = toml::from_str(child).expect("child");
        let replace = take_replace(&mut c).expect("replace");
        merge_tables(&mut b, c, &replace);
        b
    }

    fn table(text: &str) -> toml::Table {
        toml::from_str(text).expect("expected")
    }

    #[test]
    fn tables_merge_key_by_key_and_the_child_wins() {
        let m = merged("[observer]\nc_xi = 1.2\nsubsteps = 2\n[controller.solver]\ntol = 1e-8\n", "[observer]\nc_xi = 3.0\nhold = 'zoh'\n");
        assert_eq!(m, table("[observer]\nc_xi = 3.0\nsubsteps = 2\nhold = 'zoh'\n[controller.solver]\ntol = 1e-8\n"));
    }

    #[test]
    fn scalars_and_plain_arrays_replace() {
        let m = merged(
            "name = 'a'\nseed = 1\n[graph]\npinning = [1.0, 0.0]\nadjacency = [[0.0], [1.0]]\n",
            "name = 'b'\n[graph]\npinning = [2.0]\n",
        );
        assert_eq!(m, table("name = 'b'\nseed = 1\n[graph]\npinning = [2.0]\nadjacency = [[0.0], [1.0]]\n"));
    }

    #[test]
    fn arrays_of_tables_append() {
        let base = "[[faults]]\nfault = { kind = 'crash' }\n[[links.faults]]\nedge = [0, 1]\n";
        let m = merged(base, "[[faults]]\nfault = { kind = 'hang' }\n[[links.faults]]\nedge = [1, 2]\n");
        let expected = "[[faults]]\nfault = { kind = 'crash' }\n[[faults]]\nfault = { kind = 'hang' }\n[[links.faults]]\nedge = [0, 1]\n[[links.faults]]\nedge = [1, 2]\n";
        assert_eq!(m, table(expected));
        // Onto a base without any: the child's are the whole list.
        assert_eq!(merged("seed = 1\n", "[[faults]]\np = 1\n"), table("seed = 1\n[[faults]]\np = 1\n"));
    }

    #[test]
    fn an_empty_array_clears_and_replace_replaces() {
        assert_eq!(merged("[[faults]]\np = 1\n", "faults = []\n"), table("faults = []\n"));
        let m = merged("[[faults]]\np = 1\n[graph]\na = 1\nb = 2\n", "replace = ['faults', 'graph']\n[[faults]]\np = 2\n[graph]\na = 3\n");
        assert_eq!(m, table("[[faults]]\np = 2\n[graph]\na = 3\n"));
    }

    #[test]
    fn a_changed_kind_replaces_the_table() {
        let base = "[generate]\nagents = 4\ntopology = { kind = 'tree', arity = 4 }\n";
        let m = merged(base, "[generate]\ntopology = { kind = 'ring' }\n");
        assert_eq!(m, table("[generate]\nagents = 4\ntopology = { kind = 'ring' }\n"));
        let same = merged(base, "[generate]\ntopology = { kind = 'tree', arity = 2 }\n");
        assert_eq!(same, table("[generate]\nagents = 4\ntopology = { kind = 'tree', arity = 2 }\n"));
    }

    #[test]
    fn replace_paths_must_be_set_by_the_file() {
        let mut c = table("replace = ['fault']\n[[faults]]\np = 1\n");
        match take_replace(&mut c) {
            Err(ScenarioError::Invalid { field, .. }) => assert_eq!(field, "replace[0]"),
            other => panic!("{other:?}"),
        }
        let mut c = table("replace = 'faults'\n");
        assert!(matches!(take_replace(&mut c), Err(ScenarioError::Invalid { field, .. }) if field == "replace"));
    }
}
