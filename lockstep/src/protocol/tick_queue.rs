//! The finaliser's store of samples by tick: a deque kept sorted by tick. Samples arrive almost
//! always in tick order and leave from the front, so an insert is a push at the back and a
//! removal a pop at the front; a B-tree per agent and kind cost the coordinator an allocation
//! and a node walk per sample (a sixth of its time at 100 agents).

use std::collections::VecDeque;

/// Values by tick, sorted, each tick at most once.
#[derive(Debug, Clone)]
pub struct TickQueue<V> {
    items: VecDeque<(u64, V)>,
}

impl<V> Default for TickQueue<V> {
    fn default() -> Self {
        TickQueue { items: VecDeque::new() }
    }
}

impl<V> TickQueue<V> {
    fn find(&self, k: u64) -> Result<usize, usize> {
        match self.items.front() {
            Some(&(t, _)) if t == k => Ok(0),
            _ => self.items.binary_search_by_key(&k, |&(t, _)| t),
        }
    }

    /// Stores `v` at tick k, replacing what was there.
    pub fn insert(&mut self, k: u64, v: V) {
        if self.items.back().is_none_or(|&(t, _)| t < k) {
            return self.items.push_back((k, v));
        }
        match self.find(k) {
            Ok(i) => self.items[i].1 = v,
            Err(i) => self.items.insert(i, (k, v)),
        }
    }

    /// The value at tick k.
    pub fn get(&self, k: u64) -> Option<&V> {
        self.find(k).ok().map(|i| &self.items[i].1)
    }

    /// Whether tick k has a value.
    pub fn contains(&self, k: u64) -> bool {
        self.find(k).is_ok()
    }

    /// Whether some tick ≥ k has a value.
    pub fn has_from(&self, k: u64) -> bool {
        self.items.back().is_some_and(|&(t, _)| t >= k)
    }

    /// Takes the value at tick k out.
    pub fn remove(&mut self, k: u64) -> Option<V> {
        let i = self.find(k).ok()?;
        self.items.remove(i).map(|(_, v)| v)
    }

    /// Drops every value of a tick ≤ k; returns the last one dropped.
    pub fn pop_through(&mut self, k: u64) -> Option<V> {
        let mut last = None;
        while self.items.front().is_some_and(|&(t, _)| t <= k) {
            last = self.items.pop_front().map(|(_, v)| v);
        }
        last
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn it_keeps_ticks_sorted_whatever_the_arrival_order_and_replaces_a_repeated_tick() {
        let mut q = TickQueue::default();
        for (k, v) in [(3, 'c'), (1, 'a'), (5, 'e'), (4, 'd'), (1, 'A')] {
            q.insert(k, v);
        }
        assert_eq!(q.items.iter().map(|&(k, v)| (k, v)).collect::<Vec<_>>(), [(1, 'A'), (3, 'c'), (4, 'd'), (5, 'e')]);
        assert_eq!((q.get(4), q.get(2)), (Some(&'d'), None));
        assert!(q.contains(5) && !q.contains(6) && q.has_from(5) && !q.has_from(6));
        assert_eq!(q.remove(3), Some('c'));
        assert_eq!(q.remove(3), None);
        assert_eq!(q.pop_through(4), Some('d'));
        assert_eq!(q.pop_through(4), None);
        assert_eq!(q.items.len(), 1);
    }
}
