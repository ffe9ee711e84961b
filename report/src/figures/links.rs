//! Link weights a_ij^f(t), b_i^f(t) over time (Figures 6.2/6.8), one line per edge, coloured by
//! the receiving agent; drops and corruptions marked when the run recorded them.

use super::{figure, runs_title, TIME};
use crate::analysis::Analysed;
use crate::links::EdgeTrace;
use crate::palette;
use crate::plot::{Figure, LegendEntry, Mark, Panel, Series};

/// One panel per run (edges of one receiver differ by stroke).
pub fn weights(runs: &[Analysed]) -> Figure {
    let first = &runs[0].run.links;
    let mut legend: Vec<LegendEntry> = first
        .edges
        .iter()
        .map(|e| LegendEntry {
            label: edge_label(e),
            color: palette::agent(e.edge.to),
            mark: Mark::Line(palette::edge_stroke(in_edge_rank(first, e))),
        })
        .collect();
    let any = |f: fn(&EdgeTrace) -> bool| runs.iter().any(|r| r.run.links.edges.iter().any(f));
    if any(|e| !e.drops.is_empty()) {
        legend.push(LegendEntry { label: "dropped".into(), color: palette::DROP, mark: Mark::Dots(3) });
    }
    if any(|e| !e.corruptions.is_empty()) {
        legend.push(LegendEntry { label: "corrupted".into(), color: palette::CORRUPT, mark: Mark::Dots(3) });
    }
    let panels = runs.iter().map(|r| edges_panel(r, runs.len() > 1)).collect();
    figure(
        "links",
        format!("Communication link weights under faults — {}", runs_title(runs)),
        "Faulty weights a_ij^f(t) (edge j → i) and pinning gains b_i^f(t) (leader → i), coloured by the receiving agent.",
        legend,
        panels,
        1,
    )
}

fn edges_panel(a: &Analysed, named: bool) -> Panel {
    let links = &a.run.links;
    let source = if links.recorded { "recorded" } else { "from the scenario" };
    let title = if named { format!("{}: link weights ({source})", a.run.label) } else { format!("Link weights ({source})") };
    let mut p = Panel::new(title, TIME, "weight");
    for e in &links.edges {
        p.series.push(Series::from_columns(palette::agent(e.edge.to), palette::edge_stroke(in_edge_rank(links, e)), 2, &e.t, &e.weight));
    }
    for e in &links.edges {
        p.series.push(events(e, &e.drops, palette::DROP));
        p.series.push(events(e, &e.corruptions, palette::CORRUPT));
    }
    p.series.retain(|s| !s.points.is_empty());
    p
}

/// Dots on the weight curve at the given event times.
fn events(e: &EdgeTrace, times: &[f64], color: crate::plot::Rgb) -> Series {
    let points = times.iter().map(|&t| (t, e.weight[crate::links::nearest_index(&e.t, t)])).collect();
    Series { color, mark: Mark::Dots(3), width: 1, points }
}

/// Position of this edge among the in-edges of its receiver (0 for the first).
fn in_edge_rank(links: &crate::links::LinkTrace, e: &EdgeTrace) -> usize {
    links.edges.iter().filter(|o| o.edge.to == e.edge.to).position(|o| o.edge == e.edge).unwrap_or(0)
}

fn edge_label(e: &EdgeTrace) -> String {
    match e.edge.from {
        0 => format!("{}: leader → {}", e.symbol(), e.edge.to),
        j => format!("{}: {} → {}", e.symbol(), j, e.edge.to),
    }
}
