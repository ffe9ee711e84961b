//! Data of the HTML top-view animation: positions (first two output components) of the leader,
//! the agents and their desired places, and the colour value (weight or health) of every edge,
//! downsampled to a fixed number of frames per second of simulated time.

use std::fmt::Write as _;

use crate::analysis::Analysed;
use crate::links::nearest_index;
use crate::palette;

/// Sample indices of the trace for `fps` frames per simulated second (always including the last).
pub fn frame_indices(times: &[f64], fps: f64) -> Vec<usize> {
    let (Some(&t0), Some(&t1)) = (times.first(), times.last()) else {
        return Vec::new();
    };
    let step = 1.0 / fps.max(0.1);
    let n = ((t1 - t0) / step).floor() as usize;
    let mut out: Vec<usize> = (0..=n).map(|f| nearest_index(times, t0 + f as f64 * step)).collect();
    if out.last() != Some(&(times.len() - 1)) {
        out.push(times.len() - 1);
    }
    out.dedup();
    out
}

/// Components drawn as (x, y): the first two positions of a 3-D output, else x₁ and x₂.
fn plane_axes(a: &Analysed) -> ([usize; 2], [String; 2]) {
    if a.is_uav() {
        ([0, 1], ["ζx [m]".into(), "ζy [m]".into()])
    } else {
        ([0, 1], ["x₁".into(), "x₂".into()])
    }
}

fn push_numbers(out: &mut String, values: impl Iterator<Item = f64>) {
    out.push('[');
    for (k, v) in values.enumerate() {
        if k > 0 {
            out.push(',');
        }
        if v.is_finite() {
            let _ = write!(out, "{}", (v * 1000.0).round() / 1000.0);
        } else {
            out.push_str("null");
        }
    }
    out.push(']');
}

/// The animation data as a JSON object literal.
pub fn animation_json(a: &Analysed, fps: f64) -> String {
    let times = &a.leader.t;
    let frames = frame_indices(times, fps);
    let ([cx, cy], [lx, ly]) = plane_axes(a);
    let mut out = String::with_capacity(64 * 1024);
    let _ = write!(out, "{{\"fps\":{fps},\"axes\":[{:?},{:?}],\"t\":", lx, ly);
    push_numbers(&mut out, frames.iter().map(|&k| times[k]));
    let pair = |out: &mut String, xs: &[f64], ys: &[f64]| {
        out.push_str("{\"x\":");
        push_numbers(out, frames.iter().map(|&k| xs.get(k).copied().unwrap_or(f64::NAN)));
        out.push_str(",\"y\":");
        push_numbers(out, frames.iter().map(|&k| ys.get(k).copied().unwrap_or(f64::NAN)));
        out.push('}');
    };
    out.push_str(",\"leader\":");
    pair(&mut out, &a.leader.xi0[cx], &a.leader.xi0[cy]);
    out.push_str(",\"agents\":[");
    for (idx, tr) in a.run.agents.iter().enumerate() {
        let s = &a.run.scenario;
        let _ =
            write!(out, "{}{{\"id\":{},\"color\":\"{}\",\"pos\":", if idx > 0 { "," } else { "" }, idx + 1, palette::agent(idx + 1).hex());
        pair(&mut out, &tr.x[cx], &tr.x[cy]);
        out.push_str(",\"desired\":");
        pair(&mut out, &a.leader.desired(s, idx + 1, cx), &a.leader.desired(s, idx + 1, cy));
        out.push('}');
    }
    out.push(']');
    edges_json(a, &frames, &mut out);
    out.push('}');
    out
}

/// `"edges":[{from,to,v:[..],drops:[frame..],corrupt:[frame..]}], "edgeValue": "weight"|"health"`.
fn edges_json(a: &Analysed, frames: &[usize], out: &mut String) {
    let links = &a.run.links;
    let times = &a.leader.t;
    let frame_of = |t: f64| frames.partition_point(|&k| times[k] < t - 1e-9).min(frames.len().saturating_sub(1));
    let _ = write!(out, ",\"edgeValue\":\"{}\",\"edges\":[", if links.has_health() { "health" } else { "weight" });
    for (e, trace) in links.edges.iter().enumerate() {
        let _ = write!(out, "{}{{\"from\":{},\"to\":{},\"v\":", if e > 0 { "," } else { "" }, trace.edge.from, trace.edge.to);
        push_numbers(out, frames.iter().map(|&k| links.colour_values_at(times[k])[e]));
        out.push_str(",\"drops\":");
        push_numbers(out, trace.drops.iter().map(|&t| frame_of(t) as f64));
        out.push_str(",\"corrupt\":");
        push_numbers(out, trace.corruptions.iter().map(|&t| frame_of(t) as f64));
        out.push('}');
    }
    out.push(']');
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_at_the_requested_rate() {
        let times: Vec<f64> = (0..=300).map(|k| k as f64 * 0.01).collect();
        let f = frame_indices(&times, 20.0);
        assert_eq!(f.len(), 61);
        assert_eq!((f[0], f[1], f[60]), (0, 5, 300));
        assert!(frame_indices(&[], 20.0).is_empty());
    }

    #[test]
    fn numbers_are_rounded_and_nan_is_null() {
        let mut s = String::new();
        push_numbers(&mut s, [1.23456, f64::NAN, -2.0].into_iter());
        assert_eq!(s, "[1.235,null,-2]");
    }
}
