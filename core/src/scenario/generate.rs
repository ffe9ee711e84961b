//! Expansion of `[generate]` into explicit `agents` and `graph` (issue 4). Deterministic: the
//! random tree draws from the scenario's seed on its own stream.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::{AgentSpec, FormationSpec, GenerateSpec, GraphSpec, Scenario, ScenarioError, TopologySpec};
use crate::model::{Dynamics, PlantModel};

/// Stream key of the topology generator, distinct from every link-fault stream.
const TOPOLOGY_STREAM: u64 = 0x746f_706f_6c6f_6779;

/// Edges (from, to), 1-based, of a generated topology on m agents.
pub fn topology_edges(t: &TopologySpec, m: usize, seed: u64) -> Vec<(usize, usize)> {
    match *t {
        TopologySpec::Chain => (2..=m).map(|i| (i - 1, i)).collect(),
        TopologySpec::Tree { arity } => (2..=m).map(|i| ((i - 2) / arity.max(1) + 1, i)).collect(),
        TopologySpec::Ring => {
            let mut e: Vec<(usize, usize)> = (2..=m).map(|i| (i - 1, i)).collect();
            if m > 1 {
                e.push((m, 1));
            }
            e
        }
        TopologySpec::RandomTree { max_in_degree, extra_edges } => random_tree(m, max_in_degree, extra_edges, seed),
    }
}

fn random_tree(m: usize, max_in: usize, extra: usize, seed: u64) -> Vec<(usize, usize)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ TOPOLOGY_STREAM);
    let mut edges: Vec<(usize, usize)> = (2..=m).map(|i| (rng.random_range(1..i), i)).collect();
    let mut in_deg = vec![1usize; m + 1];
    let (mut added, mut tries) = (0, 0);
    while added < extra && tries < 50 * (extra + 1) && m > 2 {
        tries += 1;
        let i = rng.random_range(3..=m);
        let j = rng.random_range(1..i);
        if in_deg[i] >= max_in || edges.contains(&(j, i)) {
            continue;
        }
        edges.push((j, i));
        in_deg[i] += 1;
        added += 1;
    }
    edges.sort_by_key(|&(j, i)| (i, j));
    edges
}

/// Position offsets (length `n`, zero-padded beyond the formation's plane) of a formation.
pub fn formation_offsets(f: &FormationSpec, m: usize, n: usize) -> Vec<Vec<f64>> {
    let pos2: Vec<(f64, f64)> = match *f {
        FormationSpec::Line { spacing } => (0..m).map(|i| ((i as f64 - (m as f64 - 1.0) / 2.0) * spacing, 0.0)).collect(),
        FormationSpec::Grid { spacing } => {
            let cols = (m as f64).sqrt().ceil() as usize;
            let rows = m.div_ceil(cols);
            (0..m)
                .map(|i| {
                    let (r, c) = (i / cols, i % cols);
                    ((c as f64 - (cols as f64 - 1.0) / 2.0) * spacing, ((rows as f64 - 1.0) / 2.0 - r as f64) * spacing)
                })
                .collect()
        }
        FormationSpec::Circle { spacing } => {
            let radius = if m > 1 { spacing / (2.0 * (std::f64::consts::PI / m as f64).sin()) } else { 0.0 };
            (0..m)
                .map(|i| {
                    let a = 2.0 * std::f64::consts::PI * i as f64 / m as f64;
                    (radius * a.cos(), radius * a.sin())
                })
                .collect()
        }
        FormationSpec::Wedge { spacing } => (0..m)
            .map(|i| {
                let rank = i.div_ceil(2) as f64;
                let side = if i % 2 == 1 { 1.0 } else { -1.0 };
                (-rank * spacing, if i == 0 { 0.0 } else { side * rank * spacing })
            })
            .collect(),
    };
    pos2.into_iter()
        .map(|(x, y)| {
            let mut v = vec![0.0; n];
            v[0] = x;
            if n > 1 {
                v[1] = y;
            }
            v
        })
        .collect()
}

fn check(g: &GenerateSpec) -> Result<(), ScenarioError> {
    let bad = |f: &str, v: &dyn std::fmt::Debug, why: &str| Err(ScenarioError::invalid(format!("generate.{f}"), v, why));
    if g.agents == 0 {
        return bad("agents", &g.agents, "must be ≥ 1");
    }
    match g.topology {
        TopologySpec::Tree { arity: 0 } => return bad("topology.arity", &0, "must be ≥ 1"),
        TopologySpec::RandomTree { max_in_degree: 0, .. } => return bad("topology.max_in_degree", &0, "must be ≥ 1"),
        // At most M·(max_in_degree − 1) extra edges fit; the generator tries 50 times per edge asked
        // for, so a larger count only spins (and 50·(extra + 1) overflowed for huge counts).
        TopologySpec::RandomTree { max_in_degree, extra_edges } if extra_edges > g.agents.saturating_mul(max_in_degree) => {
            return bad(
                "topology.extra_edges",
                &extra_edges,
                &format!("at most agents × max_in_degree = {} edges fit", g.agents.saturating_mul(max_in_degree)),
            );
        }
        _ => {}
    }
    let spacing = match g.formation {
        FormationSpec::Line { spacing }
        | FormationSpec::Grid { spacing }
        | FormationSpec::Circle { spacing }
        | FormationSpec::Wedge { spacing } => spacing,
    };
    if !(spacing.is_finite() && spacing > 0.0) {
        return bad("formation.spacing", &spacing, "must be a finite number > 0");
    }
    for (f, w) in [("weight", g.weight), ("pinning_weight", g.pinning_weight)] {
        if !(w.is_finite() && w > 0.0) {
            return bad(f, &w, "must be a finite number > 0");
        }
    }
    Ok(())
}

impl Scenario {
    /// Whether agents and graph come from `[generate]`.
    pub fn is_generated(&self) -> bool {
        self.generate.is_some()
    }

    /// Replaces `agents` and `graph` by the generated ones (idempotent).
    pub(crate) fn expand_generated(&mut self) -> Result<(), ScenarioError> {
        let Some(g) = self.generate.clone() else { return Ok(()) };
        check(&g)?;
        let m = g.agents;
        let model = PlantModel::new(g.agent.model);
        let (n, nx) = (model.n(), model.nx());
        if self.leader.xi0.len() != nx {
            return Err(ScenarioError::invalid(
                "generate.agent.model",
                g.agent.model,
                format!("has state dimension {nx} but leader.xi0 has {}", self.leader.xi0.len()),
            ));
        }
        let offset = if g.agent.initial_offset.is_empty() { vec![0.0; n] } else { g.agent.initial_offset.clone() };
        if offset.len() != n {
            return Err(ScenarioError::invalid("generate.agent.initial_offset", &offset, format!("must have length {n}")));
        }
        self.agents = formation_offsets(&g.formation, m, n)
            .into_iter()
            .map(|p| {
                let mut displacement = vec![0.0; nx];
                displacement[..n].copy_from_slice(&p);
                let x0 = (0..nx).map(|c| if c < n { self.leader.xi0[c] + p[c] + offset[c] } else { 0.0 }).collect();
                AgentSpec { model: g.agent.model, x0, displacement, u_min: g.agent.u_min.clone(), u_max: g.agent.u_max.clone() }
            })
            .collect();
        let mut edges: Vec<(usize, usize, f64)> =
            topology_edges(&g.topology, m, self.seed).into_iter().map(|(j, i)| (j, i, g.weight)).collect();
        // Receiver, then sender: the order of `Graph::edges`, whatever the generator's.
        edges.sort_by_key(|e| (e.1, e.0));
        edges.dedup_by_key(|e| (e.0, e.1));
        let mut pinning = vec![0.0; m];
        pinning[0] = g.pinning_weight;
        self.graph = GraphSpec { adjacency: Vec::new(), edges, pinning };
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trees_have_one_parent_and_bounded_in_degree() {
        assert_eq!(topology_edges(&TopologySpec::Tree { arity: 2 }, 5, 0), vec![(1, 2), (1, 3), (2, 4), (2, 5)]);
        let e = topology_edges(&TopologySpec::RandomTree { max_in_degree: 2, extra_edges: 30 }, 50, 3);
        for i in 2..=50 {
            let d = e.iter().filter(|(_, to)| *to == i).count();
            assert!((1..=2).contains(&d), "agent {i} in-degree {d}");
        }
        assert!(e.iter().all(|(j, i)| j < i));
        assert_eq!(e, topology_edges(&TopologySpec::RandomTree { max_in_degree: 2, extra_edges: 30 }, 50, 3));
    }

    #[test]
    fn formations_are_spaced() {
        let g = formation_offsets(&FormationSpec::Grid { spacing: 2.0 }, 9, 3);
        assert_eq!(g[4], vec![0.0, 0.0, 0.0]);
        assert_eq!(g[0], vec![-2.0, 2.0, 0.0]);
        let c = formation_offsets(&FormationSpec::Circle { spacing: 1.0 }, 6, 3);
        let d = ((c[0][0] - c[1][0]).powi(2) + (c[0][1] - c[1][1]).powi(2)).sqrt();
        assert!((d - 1.0).abs() < 1e-12);
    }
}
