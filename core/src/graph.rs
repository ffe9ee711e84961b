//! The communication digraph of Section 2.1.2 and its edge list.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use crate::scenario::GraphSpec;

/// A directed edge `from → to`. Agents count from 1; `from = 0` is the leader (a pinning edge).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct Edge {
    /// Sender; 0 is the leader.
    pub from: usize,
    /// Receiver, from 1.
    pub to: usize,
}

impl Edge {
    /// Whether this is a pinning edge (leader → follower).
    pub fn is_pinning(&self) -> bool {
        self.from == 0
    }
}

/// Nominal weights a_ij, b_i, stored by receiver: a generated 1000-agent graph has ~1000 edges,
/// and every process holds one (a dense M × M matrix was 8 MB per process at M = 1000).
#[derive(Debug, Clone, PartialEq)]
pub struct Graph {
    /// Per receiver i − 1: `(j, a_ij)` for every in-edge j → i with a_ij > 0, ascending in j.
    in_edges: Vec<Vec<(usize, f64)>>,
    /// b_i: weight of the pinning edge 0 → i at index i − 1 (0 = not pinned).
    pub pinning: Vec<f64>,
}

impl Graph {
    /// The graph of a scenario's `[graph]` table (its dense `adjacency` or its sparse `edges`).
    pub fn from_spec(spec: &GraphSpec) -> Self {
        let m = spec.pinning.len();
        let mut in_edges: Vec<Vec<(usize, f64)>> = vec![Vec::new(); m];
        for (i, row) in spec.adjacency.iter().enumerate().take(m) {
            in_edges[i].extend(row.iter().enumerate().filter(|(_, w)| **w > 0.0).map(|(j, w)| (j + 1, *w)));
        }
        for &(j, i, w) in &spec.edges {
            if let Some(list) = in_edges.get_mut(i.wrapping_sub(1)).filter(|_| w > 0.0) {
                list.push((j, w));
            }
        }
        for list in &mut in_edges {
            list.sort_by_key(|e| e.0);
        }
        Graph { in_edges, pinning: spec.pinning.clone() }
    }

    /// Number of followers M.
    pub fn m(&self) -> usize {
        self.pinning.len()
    }

    /// Every edge with a positive nominal weight, ordered by receiver, pinning edge first, then by sender.
    /// This order indexes the link-weight vectors on the wire.
    pub fn edges(&self) -> Vec<Edge> {
        let mut out = Vec::new();
        for (i, list) in self.in_edges.iter().enumerate() {
            if self.pinning[i] > 0.0 {
                out.push(Edge { from: 0, to: i + 1 });
            }
            out.extend(list.iter().map(|&(j, _)| Edge { from: j, to: i + 1 }));
        }
        out
    }

    /// Nominal weight of an edge (0 when absent).
    pub fn weight(&self, e: Edge) -> f64 {
        match e.from {
            0 => self.pinning[e.to - 1],
            j => {
                let list = &self.in_edges[e.to - 1];
                list.binary_search_by_key(&j, |x| x.0).map_or(0.0, |k| list[k].1)
            }
        }
    }

    /// Sets the nominal weight of an edge (0 removes it).
    pub fn set_weight(&mut self, e: Edge, w: f64) {
        if e.from == 0 {
            self.pinning[e.to - 1] = w;
            return;
        }
        let list = &mut self.in_edges[e.to - 1];
        match (list.binary_search_by_key(&e.from, |x| x.0), w > 0.0) {
            (Ok(k), true) => list[k].1 = w,
            (Ok(k), false) => {
                list.remove(k);
            }
            (Err(k), true) => list.insert(k, (e.from, w)),
            (Err(_), false) => {}
        }
    }

    /// In-neighbours of agent `i` (1-based), in ascending order.
    pub fn in_neighbours(&self, i: usize) -> Vec<usize> {
        self.in_edges[i - 1].iter().map(|e| e.0).collect()
    }

    /// Out-neighbours of agent `j` (1-based), in ascending order.
    pub fn out_neighbours(&self, j: usize) -> Vec<usize> {
        (0..self.m()).filter(|&i| self.in_edges[i].iter().any(|e| e.0 == j)).map(|i| i + 1).collect()
    }

    /// Agents with no directed path from the leader (Assumption 6.4 asks for none).
    pub fn unreachable_from_leader(&self) -> Vec<usize> {
        let m = self.m();
        let mut out: Vec<Vec<usize>> = vec![Vec::new(); m];
        for (i, list) in self.in_edges.iter().enumerate() {
            for &(j, _) in list.iter().filter(|e| (1..=m).contains(&e.0)) {
                out[j - 1].push(i);
            }
        }
        let mut seen: Vec<bool> = self.pinning.iter().map(|b| *b > 0.0).collect();
        let mut stack: Vec<usize> = (0..m).filter(|&i| seen[i]).collect();
        while let Some(j) = stack.pop() {
            for &i in &out[j] {
                if !seen[i] {
                    seen[i] = true;
                    stack.push(i);
                }
            }
        }
        (0..m).filter(|&i| !seen[i]).map(|i| i + 1).collect()
    }

    /// 𝒜 as a dense M × M matrix (a_ij at row i − 1, column j − 1).
    pub fn adjacency(&self) -> DMatrix<f64> {
        let m = self.m();
        let mut a = DMatrix::zeros(m, m);
        for (i, list) in self.in_edges.iter().enumerate() {
            for &(j, w) in list.iter().filter(|e| (1..=m).contains(&e.0)) {
                a[(i, j - 1)] = w;
            }
        }
        a
    }

    /// L + B (Section 2.1.2, Lemma 2.5) for the given weights.
    pub fn laplacian_plus_pinning(&self) -> DMatrix<f64> {
        let m = self.m();
        let mut l = -self.adjacency();
        for i in 0..m {
            l[(i, i)] = self.in_edges[i].iter().map(|e| e.1).sum::<f64>() + self.pinning[i];
        }
        l
    }
}

impl Graph {
    /// Eigenvalues of L + B (Lemma 2.5: all have positive real part iff Assumption 6.4 holds),
    /// as (re, im) pairs sorted by real part.
    /// Triangular L + B (every tree and chain numbered parents first) is read off its diagonal;
    /// anything else gets a Schur decomposition with a bounded iteration count, `None` if it does
    /// not converge (nalgebra's unbounded variant spun for minutes on 30-agent trees).
    pub fn spectrum(&self) -> Option<Vec<(f64, f64)>> {
        let l = self.laplacian_plus_pinning();
        let m = l.nrows();
        let lower = (0..m).all(|i| (i + 1..m).all(|j| l[(i, j)] == 0.0));
        let upper = (0..m).all(|i| (0..i).all(|j| l[(i, j)] == 0.0));
        let mut ev: Vec<(f64, f64)> = if lower || upper {
            (0..m).map(|i| (l[(i, i)], 0.0)).collect()
        } else {
            let schur = nalgebra::linalg::Schur::try_new(l, 1e-12, 10_000)?;
            schur.complex_eigenvalues().iter().map(|c| (c.re, c.im)).collect()
        };
        ev.sort_by(|a, b| a.0.total_cmp(&b.0));
        Some(ev)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ch6() -> Graph {
        Graph::from_spec(&GraphSpec {
            adjacency: vec![
                vec![0.0, 0.0, 0.0, 0.0, 0.0],
                vec![1.0, 0.0, 0.0, 0.0, 0.0],
                vec![1.0, 0.0, 0.0, 0.0, 0.0],
                vec![0.0, 1.0, 1.0, 0.0, 0.0],
                vec![0.0, 0.0, 1.0, 1.0, 0.0],
            ],
            edges: vec![],
            pinning: vec![1.0, 0.0, 0.0, 0.0, 0.0],
        })
    }

    #[test]
    fn edges_of_684() {
        let g = ch6();
        let e: Vec<(usize, usize)> = g.edges().iter().map(|e| (e.from, e.to)).collect();
        assert_eq!(e, vec![(0, 1), (1, 2), (1, 3), (2, 4), (3, 4), (3, 5), (4, 5)]);
        assert_eq!(g.in_neighbours(5), vec![3, 4]);
        assert!(g.unreachable_from_leader().is_empty());
    }

    #[test]
    fn spectrum_of_a_pinned_tree_is_its_in_degrees() {
        let ev = ch6().spectrum().expect("converges");
        let re: Vec<f64> = ev.iter().map(|e| (e.0 * 1e9).round() / 1e9).collect();
        assert_eq!(re, vec![1.0, 1.0, 1.0, 2.0, 2.0]);
    }

    #[test]
    fn spectrum_of_a_ring_has_positive_real_parts() {
        let mut g = ch6();
        g.set_weight(Edge { from: 5, to: 1 }, 1.0); // 5 → 1 closes a cycle: no longer triangular.
        let ev = g.spectrum().expect("converges");
        assert_eq!(ev.len(), 5);
        assert!(ev.iter().all(|e| e.0 > 0.0), "{ev:?}");
    }

    #[test]
    fn finds_unreachable_agents() {
        let mut g = ch6();
        g.set_weight(Edge { from: 1, to: 3 }, 0.0); // cut 1 → 3; 3 and (through 3 only) nobody else is lost: 5 still hears 4.
        assert_eq!(g.unreachable_from_leader(), vec![3]);
    }
}
