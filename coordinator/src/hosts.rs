//! `--hosts FILE`: where the processes of a run go (issue 14). The coordinator keeps the Zenoh
//! router and every process not placed elsewhere; each `[[host]]` runs a launcher
//! (`coordinator launcher --listen ENDPOINT --name NAME`) that starts, signals and reaps its
//! share of the processes. Every process of such a run talks over Zenoh.
//!
//! ```toml
//! router = "tcp/10.77.0.1:7447"    # where the coordinator's router listens; every host must reach it
//! [[host]]
//! name = "b"
//! launcher = "tcp/10.77.0.2:7450"  # the endpoint its launcher listens on
//! agents = [3, 4, 5]
//! world = false                    # the world too (at most one host)
//! ```

use std::path::Path;

use serde::Deserialize;

use crate::CoordError;

/// A placement file.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Hosts {
    /// The router's listening endpoint (`tcp/ADDRESS:PORT`).
    pub router: String,
    /// The other hosts.
    #[serde(default, rename = "host")]
    pub hosts: Vec<Host>,
}

/// One host beside the coordinator's.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Host {
    /// The launcher's name (`--name` of `coordinator launcher`).
    pub name: String,
    /// The launcher's listening endpoint.
    pub launcher: String,
    /// Agent ids run there.
    #[serde(default)]
    pub agents: Vec<usize>,
    /// Whether the world runs there.
    #[serde(default)]
    pub world: bool,
}

fn endpoint(field: &str, v: &str) -> Result<(), CoordError> {
    let ok = v
        .strip_prefix("tcp/")
        .and_then(|a| a.rsplit_once(':'))
        .is_some_and(|(h, p)| !h.is_empty() && p.parse::<u16>().is_ok_and(|p| p > 0));
    if ok {
        Ok(())
    } else {
        Err(CoordError::BadInput(format!("{field} = {v:?}: expected tcp/ADDRESS:PORT with a port from 1")))
    }
}

impl Hosts {
    /// Reads and checks `path` against a run of `m` agents.
    pub fn read(path: &Path, m: usize) -> Result<Self, CoordError> {
        let text = std::fs::read_to_string(path).map_err(|e| CoordError::BadInput(format!("--hosts {}: {e}", path.display())))?;
        let hosts: Hosts = toml::from_str(&text).map_err(|e| CoordError::BadInput(format!("--hosts {}: {e}", path.display())))?;
        hosts.check(m).map_err(|e| CoordError::BadInput(format!("--hosts {}: {e}", path.display())))?;
        Ok(hosts)
    }

    /// Every field's value, before any process starts.
    pub fn check(&self, m: usize) -> Result<(), CoordError> {
        endpoint("router", &self.router)?;
        let mut seen = vec![None::<&str>; m + 1];
        let mut names = std::collections::HashSet::new();
        for (n, h) in self.hosts.iter().enumerate() {
            if h.name.is_empty() || !h.name.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_') || !names.insert(&h.name) {
                return Err(CoordError::BadInput(format!("host.{n}.name = {:?}: use a unique name of [A-Za-z0-9_-]", h.name)));
            }
            endpoint(&format!("host.{n}.launcher"), &h.launcher)?;
            for &a in &h.agents {
                let slot = seen
                    .get_mut(a)
                    .filter(|_| a >= 1)
                    .ok_or_else(|| CoordError::BadInput(format!("host.{n}.agents: agent {a} is not one of 1..={m}")))?;
                if let Some(other) = slot.replace(&h.name) {
                    return Err(CoordError::BadInput(format!("host.{n}.agents: agent {a} is placed on both {other:?} and {:?}", h.name)));
                }
            }
        }
        if self.hosts.iter().filter(|h| h.world).count() > 1 {
            return Err(CoordError::BadInput("host.*.world: the world can run on one host only".into()));
        }
        Ok(())
    }

    /// The host of agent `i` (`None`: the coordinator's).
    pub fn agent_host(&self, i: usize) -> Option<&Host> {
        self.hosts.iter().find(|h| h.agents.contains(&i))
    }

    /// The host of the world (`None`: the coordinator's).
    pub fn world_host(&self) -> Option<&Host> {
        self.hosts.iter().find(|h| h.world)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(t: &str) -> Hosts {
        toml::from_str(t).expect("toml")
    }

    #[test]
    fn a_bad_placement_names_the_field_and_the_value() {
        let ok = parse("router = \"tcp/10.0.0.1:7447\"\n[[host]]\nname = \"b\"\nlauncher = \"tcp/10.0.0.2:7450\"\nagents = [3, 4]\n");
        assert!(ok.check(5).is_ok());
        assert_eq!(ok.agent_host(3).map(|h| h.name.as_str()), Some("b"));
        assert!(ok.agent_host(1).is_none() && ok.world_host().is_none());
        let msg = |h: Hosts, m| h.check(m).expect_err("refused").to_string();
        assert!(msg(ok.clone(), 3).contains("agent 4 is not one of 1..=3"));
        let mut twice = ok.clone();
        twice.hosts.push(Host { name: "c".into(), launcher: "tcp/10.0.0.3:7450".into(), agents: vec![4], world: false });
        assert!(msg(twice, 5).contains("agent 4 is placed on both \"b\" and \"c\""));
        let mut bad = ok.clone();
        bad.router = "udp/1.2.3.4:1".into();
        assert!(msg(bad, 5).contains("router = \"udp/1.2.3.4:1\""));
        let mut port = ok;
        port.hosts[0].launcher = "tcp/10.0.0.2".into();
        assert!(msg(port, 5).contains("host.0.launcher"));
    }
}
