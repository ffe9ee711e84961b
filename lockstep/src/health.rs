//! Link and agent health of issue 3: the receiving agents' per-edge counters turned into
//! `links.csv` (one row per edge per tick) and the per-edge totals of `summary.json`.
//!
//! Agents report cumulative counters per process life; a restarted agent starts from zero, so
//! totals are summed from per-tick increments (a counter that went down restarted).

use std::collections::HashMap;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use swarm_core::graph::Graph;
use swarm_core::Scenario;
use swarm_msgs::EdgeHealth;
use swarm_record::summary::LinkTotals;

use crate::rows::{put, put_int, TimeText};

/// Totals of one edge over the run.
#[derive(Debug, Clone, Default)]
pub struct EdgeTotals {
    /// Sender j (0 = the leader).
    pub from: usize,
    /// Receiver i.
    pub to: usize,
    /// Counters summed over the run.
    pub sum: EdgeHealth,
    last: EdgeHealth,
}

fn delta(now: u64, before: u64) -> u64 {
    if now >= before {
        now - before
    } else {
        now
    }
}

/// Field-wise increment from `b` to `a`.
fn increment(a: &EdgeHealth, b: &EdgeHealth) -> EdgeHealth {
    EdgeHealth {
        from: a.from,
        to: a.to,
        sent: delta(a.sent, b.sent),
        delivered: delta(a.delivered, b.delivered),
        dropped: delta(a.dropped, b.dropped),
        corrupt_injected: delta(a.corrupt_injected, b.corrupt_injected),
        corrupt_rejected: delta(a.corrupt_rejected, b.corrupt_rejected),
        duplicate: delta(a.duplicate, b.duplicate),
        stale_seq: delta(a.stale_seq, b.stale_seq),
        non_finite: delta(a.non_finite, b.non_finite),
        malformed: delta(a.malformed, b.malformed),
        delayed: delta(a.delayed, b.delayed),
        stale_used: delta(a.stale_used, b.stale_used),
        left_out: delta(a.left_out, b.left_out),
    }
}

fn add(s: &mut EdgeHealth, d: &EdgeHealth) {
    s.sent += d.sent;
    s.delivered += d.delivered;
    s.dropped += d.dropped;
    s.corrupt_injected += d.corrupt_injected;
    s.corrupt_rejected += d.corrupt_rejected;
    s.duplicate += d.duplicate;
    s.stale_seq += d.stale_seq;
    s.non_finite += d.non_finite;
    s.malformed += d.malformed;
    s.delayed += d.delayed;
    s.stale_used += d.stale_used;
    s.left_out += d.left_out;
}

/// `links.csv` and the per-edge, per-agent health aggregates.
pub struct HealthLog {
    edges: Vec<EdgeTotals>,
    csv: BufWriter<File>,
    /// Ticks each agent was isolated from the leader (summed over its lives).
    pub isolated_ticks: Vec<u64>,
    last_isolated: Vec<u64>,
    /// Ticks each agent had no row because it was absent (crashed, hung, not yet rejoined).
    pub absent_ticks: Vec<u64>,
    /// Position of edge (from, to) in `edges` (and in a weight vector).
    index: HashMap<(usize, usize), usize>,
    time: TimeText,
}

impl HealthLog {
    /// `links.csv` in `out_dir`, with its header.
    pub fn create(scenario: &Scenario, out_dir: &Path) -> std::io::Result<Self> {
        let edges: Vec<EdgeTotals> = Graph::from_spec(&scenario.graph)
            .edges()
            .iter()
            .map(|e| EdgeTotals { from: e.from, to: e.to, ..EdgeTotals::default() })
            .collect();
        let index = edges.iter().enumerate().map(|(n, e)| ((e.from, e.to), n)).collect();
        let mut csv = BufWriter::new(File::create(out_dir.join(swarm_record::columns::links::FILE))?);
        writeln!(csv, "{}", swarm_record::columns::links::header())?;
        let m = scenario.n_agents();
        Ok(HealthLog {
            edges,
            csv,
            isolated_ticks: vec![0; m],
            last_isolated: vec![0; m],
            absent_ticks: vec![0; m],
            index,
            time: TimeText::default(),
        })
    }

    /// One agent's report after tick k: `weights` are that tick's edge weights.
    pub fn add(&mut self, t: f64, agent: usize, isolated_ticks: u64, report: &[EdgeHealth], weights: &[f64]) -> std::io::Result<()> {
        let i = agent - 1;
        self.isolated_ticks[i] += delta(isolated_ticks, self.last_isolated[i]);
        self.last_isolated[i] = isolated_ticks;
        for h in report {
            let Some(&pos) = self.index.get(&(h.from as usize, h.to as usize)) else { continue };
            let e = &mut self.edges[pos];
            let d = increment(h, &e.last);
            e.last = *h;
            add(&mut e.sum, &d);
            let health: &[u8] = if d.left_out > 0 {
                b",0\n"
            } else if d.stale_used > 0 {
                b",0.5\n"
            } else {
                b",1\n"
            };
            let w = weights.get(pos).copied().unwrap_or(f64::NAN);
            self.csv.write_all(self.time.get(t))?;
            put_int(&mut self.csv, e.from)?;
            put_int(&mut self.csv, e.to)?;
            put(&mut self.csv, Some(w))?;
            let rejected = d.corrupt_rejected + d.duplicate + d.stale_seq + d.non_finite + d.malformed;
            for n in [d.delivered, d.dropped, d.corrupt_injected, rejected, d.stale_used, d.left_out] {
                put_int(&mut self.csv, n)?;
            }
            self.csv.write_all(health)?;
        }
        Ok(())
    }

    /// An agent restarted: its counters begin again from zero.
    pub fn restarted(&mut self, agent: usize) {
        self.last_isolated[agent - 1] = 0;
        for e in self.edges.iter_mut().filter(|e| e.to == agent) {
            e.last = EdgeHealth::default();
        }
    }

    /// Writes out what is buffered.
    pub fn flush(&mut self) -> std::io::Result<()> {
        self.csv.flush()
    }

    /// Rejected samples over every edge.
    pub fn rejected(&self) -> u64 {
        self.edges.iter().map(|e| e.sum.rejected()).sum()
    }

    /// `summary.json` → `faults.links`: per-edge totals.
    pub fn edge_totals(&self, comm_dt: f64) -> Vec<LinkTotals> {
        let totals = |e: &EdgeTotals| {
            let s = &e.sum;
            LinkTotals {
                from: e.from,
                to: e.to,
                sent: s.sent,
                delivered: s.delivered,
                dropped: s.dropped,
                corrupt_injected: s.corrupt_injected,
                corrupt_rejected: s.corrupt_rejected,
                duplicate_rejected: s.duplicate,
                stale_seq_rejected: s.stale_seq,
                non_finite_rejected: s.non_finite,
                malformed_rejected: s.malformed,
                delayed: s.delayed,
                stale_used: s.stale_used,
                left_out_ticks: s.left_out,
                left_out_time: s.left_out as f64 * comm_dt,
            }
        };
        self.edges.iter().map(totals).collect()
    }
}
