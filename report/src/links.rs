//! Link weights a_ij^f(t), b_i^f(t) of every edge over time: from `links.csv` when the run wrote
//! one (with its drop/corruption/health columns when present), else recomputed from the scenario.

use std::collections::BTreeMap;
use std::path::Path;

use swarm_core::graph::Edge;
use swarm_core::links::LinkSchedule;
use swarm_core::Scenario;
use swarm_record::columns::links;

use crate::error::ReportError;
use crate::table::CsvTable;

/// One edge over time.
#[derive(Debug, Clone, PartialEq)]
pub struct EdgeTrace {
    pub edge: Edge,
    pub t: Vec<f64>,
    pub weight: Vec<f64>,
    /// Link health in [0, 1] per sample, when `links.csv` has a `health` column.
    pub health: Option<Vec<f64>>,
    /// Times at which a message on this edge was dropped.
    pub drops: Vec<f64>,
    /// Times at which a message on this edge was corrupted.
    pub corruptions: Vec<f64>,
}

/// Every edge of the graph, in the order of [`swarm_core::graph::Graph::edges`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LinkTrace {
    pub edges: Vec<EdgeTrace>,
    /// True when the weights come from the run's own `links.csv`.
    pub recorded: bool,
}

impl LinkTrace {
    /// The faulty weights the scenario prescribes at the given times (deterministic from the seed).
    pub fn from_scenario(s: &Scenario, times: &[f64]) -> LinkTrace {
        let mut schedule = LinkSchedule::new(s);
        let edges = schedule.edges().to_vec();
        let mut out: Vec<EdgeTrace> = edges.iter().map(|e| EdgeTrace::empty(*e)).collect();
        for &t in times {
            for (trace, w) in out.iter_mut().zip(schedule.weights_at(t)) {
                trace.t.push(t);
                trace.weight.push(w);
            }
        }
        LinkTrace { edges: out, recorded: false }
    }

    /// `links.csv`: `t,from,to,weight` plus, when present, the `health`, `dropped` and
    /// `corrupted` columns (a non-zero count means it happened on that tick).
    pub fn read(path: &Path) -> Result<LinkTrace, ReportError> {
        let table = CsvTable::read(path)?;
        let (t, from, to, weight) =
            (table.numbers(links::T)?, table.indices(links::FROM)?, table.indices(links::TO)?, table.numbers(links::WEIGHT)?);
        let optional = |name: &str| if table.has(name) { table.numbers(name).map(Some) } else { Ok(None) };
        let (health, drops, corrupt) = (optional(links::HEALTH)?, optional(links::DROPPED)?, optional(links::CORRUPTED)?);
        let mut by_edge: BTreeMap<Edge, EdgeTrace> = BTreeMap::new();
        for row in 0..table.len() {
            let edge = Edge { from: from[row], to: to[row] };
            let tr = by_edge.entry(edge).or_insert_with(|| EdgeTrace::empty(edge));
            tr.t.push(t[row]);
            tr.weight.push(weight[row]);
            if let Some(h) = &health {
                tr.health.get_or_insert_with(Vec::new).push(h[row]);
            }
            if drops.as_ref().is_some_and(|d| d[row] != 0.0 && !d[row].is_nan()) {
                tr.drops.push(t[row]);
            }
            if corrupt.as_ref().is_some_and(|c| c[row] != 0.0 && !c[row].is_nan()) {
                tr.corruptions.push(t[row]);
            }
        }
        let mut edges: Vec<EdgeTrace> = by_edge.into_values().collect();
        edges.sort_by_key(|e| (e.edge.to, e.edge.from));
        Ok(LinkTrace { edges, recorded: true })
    }

    /// Weight (or health, when recorded) of every edge at the sample nearest to `t`.
    pub fn colour_values_at(&self, t: f64) -> Vec<f64> {
        self.edges
            .iter()
            .map(|e| {
                let k = nearest_index(&e.t, t);
                match &e.health {
                    Some(h) => h.get(k).copied().unwrap_or(f64::NAN),
                    None => e.weight.get(k).copied().unwrap_or(f64::NAN),
                }
            })
            .collect()
    }

    pub fn has_health(&self) -> bool {
        self.edges.iter().any(|e| e.health.is_some())
    }
}

impl EdgeTrace {
    fn empty(edge: Edge) -> Self {
        EdgeTrace { edge, t: Vec::new(), weight: Vec::new(), health: None, drops: Vec::new(), corruptions: Vec::new() }
    }

    /// `b_1` for a pinning edge, `a_21` for 1 → 2 (the seed's a_ij: receiver i, sender j).
    pub fn symbol(&self) -> String {
        match self.edge.from {
            0 => format!("b{}", self.edge.to),
            j => format!("a{}{}", self.edge.to, j),
        }
    }
}

/// Index of the sample of sorted `times` nearest to `t` (0 for an empty slice).
pub fn nearest_index(times: &[f64], t: f64) -> usize {
    let k = times.partition_point(|&x| x < t);
    if k == 0 {
        return 0;
    }
    if k >= times.len() {
        return times.len().saturating_sub(1);
    }
    if (times[k] - t).abs() < (t - times[k - 1]).abs() {
        k
    } else {
        k - 1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_sample() {
        let t = [0.0, 0.1, 0.2, 0.3];
        assert_eq!(nearest_index(&t, -1.0), 0);
        assert_eq!(nearest_index(&t, 0.14), 1);
        assert_eq!(nearest_index(&t, 0.16), 2);
        assert_eq!(nearest_index(&t, 9.0), 3);
    }

    #[test]
    fn reads_long_format_with_flags() {
        let dir = std::env::temp_dir().join(format!("report-links-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let path = dir.join("links.csv");
        let text =
            "t,from,to,weight,health,dropped,corrupted\n0,0,1,1.0,1.0,0,0\n0,1,2,0.9,0.5,1,0\n0.01,0,1,1.1,1.0,0,1\n0.01,1,2,0.8,0.4,0,0\n";
        std::fs::write(&path, text).expect("write");
        let links = LinkTrace::read(&path).expect("read");
        assert_eq!(links.edges.len(), 2);
        assert_eq!(links.edges[0].symbol(), "b1");
        assert_eq!(links.edges[1].symbol(), "a21");
        assert_eq!(links.edges[1].drops, vec![0.0]);
        assert_eq!(links.edges[0].corruptions, vec![0.01]);
        assert_eq!(links.colour_values_at(0.01), vec![1.0, 0.4]);
        std::fs::remove_dir_all(&dir).ok();
    }
}
