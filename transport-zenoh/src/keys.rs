//! Key expressions of a run: every channel and event channel under the run's own root, and the
//! liveliness tokens that say which ports are open (what `readers()`, `writers()` and
//! `listeners()` count).
//!
//! | what | key |
//! |---|---|
//! | messages of channel `c` | `swarm/{run}/data/{c}` |
//! | wake-ups of event channel `e` | `swarm/{run}/event/{e}` |
//! | an open port | `swarm/{run}/live/{role}/{c or e}/{port id}` |
//!
//! `run` is the run's iceoryx2 prefix, unique among the runs of a machine, so two runs on one
//! router (or one network) never hear each other.

/// What kind of port a liveliness token stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// The sending end of a channel.
    Writer,
    /// The receiving end of a channel.
    Reader,
    /// The sending end of an event channel.
    Notifier,
    /// The receiving end of an event channel.
    Listener,
}

impl Role {
    fn chunk(self) -> &'static str {
        match self {
            Role::Writer => "writer",
            Role::Reader => "reader",
            Role::Notifier => "notifier",
            Role::Listener => "listener",
        }
    }
}

/// The keys of one run.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Keys {
    root: String,
}

impl Keys {
    /// The keys of the run `run` (its prefix: letters, digits and `_` only).
    pub fn new(run: &str) -> Self {
        Keys { root: format!("swarm/{run}") }
    }

    /// Messages of channel `name`.
    pub fn data(&self, name: &str) -> String {
        format!("{}/data/{name}", self.root)
    }

    /// Wake-ups of event channel `name`.
    pub fn event(&self, name: &str) -> String {
        format!("{}/event/{name}", self.root)
    }

    /// Where reader `reader` reports what the network did to channel `name` ([`crate::netstats`]).
    pub fn netstats(&self, reader: &str, name: &str) -> String {
        format!("{}/netstats/{reader}/{name}", self.root)
    }

    /// Every network report of the run.
    pub fn all_netstats(&self) -> String {
        format!("{}/netstats/**", self.root)
    }

    /// Every liveliness token of the run.
    pub fn all_live(&self) -> String {
        format!("{}/live/**", self.root)
    }

    /// The token of port `id` with `role` on `name`.
    pub fn live(&self, role: Role, name: &str, id: &str) -> String {
        format!("{}/{id}", self.live_prefix(role, name))
    }

    /// What every token of `role` on `name` starts with (then one more chunk: the port id).
    pub fn live_prefix(&self, role: Role, name: &str) -> String {
        format!("{}/live/{}/{name}", self.root, role.chunk())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_of_one_channel_are_not_those_of_a_longer_name() {
        let k = Keys::new("sw1x2a");
        assert_eq!(k.data("agent/1/estimate"), "swarm/sw1x2a/data/agent/1/estimate");
        assert_eq!(k.event("world/tick"), "swarm/sw1x2a/event/world/tick");
        let t = k.live(Role::Reader, "agent/10/estimate", "p7");
        assert!(!t.starts_with(&format!("{}/", k.live_prefix(Role::Reader, "agent/1/estimate"))));
        assert!(t.starts_with(&format!("{}/", k.live_prefix(Role::Reader, "agent/10/estimate"))));
    }
}
