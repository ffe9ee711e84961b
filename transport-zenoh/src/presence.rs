//! Which ports of the run are open, from the liveliness tokens every port declares: a token
//! appears when its port opens and disappears when the port is dropped or its process (or
//! host) is gone, so no dead peer's port is ever counted and nothing needs cleaning up.

use std::collections::HashSet;
use std::sync::{Arc, Mutex, PoisonError};

use zenoh::sample::{Sample, SampleKind};

/// The open ports of the run, as this process has heard of them.
#[derive(Debug, Default)]
pub struct Presence {
    tokens: Mutex<HashSet<String>>,
}

impl Presence {
    /// A new, empty registry behind an `Arc` (the liveliness callback holds the other end).
    pub fn shared() -> Arc<Self> {
        Arc::new(Presence::default())
    }

    /// Takes in one liveliness change.
    pub fn on_sample(&self, sample: &Sample) {
        let key = sample.key_expr().as_str().to_owned();
        let mut tokens = self.tokens.lock().unwrap_or_else(PoisonError::into_inner);
        match sample.kind() {
            SampleKind::Put => tokens.insert(key),
            SampleKind::Delete => tokens.remove(&key),
        };
    }

    /// Open ports whose token is `prefix/{one chunk}`.
    pub fn count(&self, prefix: &str) -> usize {
        let tokens = self.tokens.lock().unwrap_or_else(PoisonError::into_inner);
        tokens.iter().filter(|t| t.strip_prefix(prefix).and_then(|r| r.strip_prefix('/')).is_some_and(|id| !id.contains('/'))).count()
    }
}
