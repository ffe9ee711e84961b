//! Issue 13, Chapter 4 (Section 4.5) on the real processes: one 6-DOF quadrotor (Table 4.1)
//! pinned to the spiral reference, the outer LMPC (4.14) every 0.1 s and the inner adaptive
//! rotation law (4.22)–(4.23) every 0.02 s in the agent, the seed's rotor fault at 15 s. Each
//! test runs the coordinator and reads `timeseries.csv` and `summary.json`.

#[path = "support.rs"]
mod support;

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::Duration;

use support::*;

type Rows = Vec<(usize, HashMap<String, f64>)>;

/// m g of Table 4.1, N.
const HOVER: f64 = 2.618 * 9.81;

/// A 30 s run of `graph` with `extra` arguments; (rows, out dir).
fn ch4(tag: &str, graph: &str, extra: &[&str]) -> (Rows, PathBuf) {
    let (out, prefix) = unique(tag);
    let out_s = out.to_string_lossy().into_owned();
    let mut args = vec!["--agents", "1", "--graph", graph, "--quiet", "--out", &out_s, "--prefix", &prefix];
    args.extend_from_slice(extra);
    let output = run(coordinator(&args), Duration::from_secs(300));
    assert_eq!(output.status.code(), Some(0), "coordinator {args:?}: {}", text(&output.stderr));
    assert!(leftovers(&prefix).is_empty(), "leftovers: {:?}", leftovers(&prefix));
    (timeseries(&out), out)
}

fn column(rows: &Rows, col: &str) -> Vec<(f64, f64)> {
    rows.iter().map(|(_, r)| (r["t"], r[col])).collect()
}

fn mean_over(s: &[(f64, f64)], from: f64, to: f64) -> f64 {
    let v: Vec<f64> = s.iter().filter(|(t, _)| (from - 1e-9..=to + 1e-9).contains(t)).map(|(_, v)| *v).collect();
    v.iter().sum::<f64>() / v.len() as f64
}

fn at(s: &[(f64, f64)], t: f64) -> f64 {
    s.iter().find(|(ti, _)| (ti - t).abs() < 1e-6).map(|(_, v)| *v).expect("a row at that time")
}

/// Every cell of `timeseries.csv` is a finite number or empty.
fn all_finite(out: &Path) {
    let text = std::fs::read_to_string(out.join("timeseries.csv")).expect("timeseries.csv");
    for line in text.lines().skip(1) {
        assert!(line.split(',').all(|c| c.is_empty() || c.parse::<f64>().is_ok_and(f64::is_finite)), "{line}");
    }
}

/// The command bounds |u_F − m g| ≤ 2 and ‖u_τ‖ ≤ 2 at every tick, and the rows' u_violation 0.
fn within_command_bounds(rows: &Rows) {
    for (_, r) in rows {
        let tau = (r["u1"].powi(2) + r["u2"].powi(2) + r["u3"].powi(2)).sqrt();
        assert!((r["u0"] - HOVER).abs() <= 2.0 + 1e-9 && tau <= 2.0 + 1e-9, "t = {}: u_F = {}, ‖u_τ‖ = {tau}", r["t"], r["u0"]);
        // The radial scaling lands on ‖u_τ‖ = 2 to rounding (4.4e-16 seen).
        assert!(r["u_violation"] <= 1e-12, "t = {}: u_violation {}", r["t"], r["u_violation"]);
    }
}

#[test]
fn the_processes_track_the_spiral_inside_the_command_bounds_and_adaptation_beats_frozen_estimates_twice_over() {
    let (adaptive, a) = ch4("c4", "configs/ch4.toml", &[]);
    let (frozen, f) = ch4("c4f", "configs/ch4.toml", &["--set", "adaptation.enabled=false"]);
    for (rows, out) in [(&adaptive, &a), (&frozen, &f)] {
        assert_eq!(rows.len(), 1501);
        all_finite(out);
        within_command_bounds(rows);
        // The error converges before the fault: 1 m at t = 0 to centimetres by 10 s.
        let e = column(rows, "pos_err");
        assert!(
            mean_over(&e, 9.0, 10.0) < 0.05 && mean_over(&e, 14.0, 15.0) < 0.02,
            "{} {}",
            mean_over(&e, 9.0, 10.0),
            mean_over(&e, 14.0, 15.0)
        );
    }
    let (ea, ef) = (column(&adaptive, "pos_err"), column(&frozen, "pos_err"));
    let (late_a, late_f) = (mean_over(&ea, 20.0, 30.0), mean_over(&ef, 20.0, 30.0));
    assert!(late_f >= 2.0 * late_a, "mean pos_err over [20, 30] s: frozen {late_f} vs adaptive {late_a}");
    // Adaptive: the error after the fault comes back down (the last 5 s below the first 5).
    assert!(mean_over(&ea, 25.0, 30.0) < mean_over(&ea, 15.0, 20.0), "adaptive error does not recover");
    // The estimates move the right way (spec §0 item 1): ϑ̂_ζ up towards m/0.9, ϑ̂⁰_η,φ down
    // towards J⁻¹ϑ_τφ0 < 0.
    let (mult, add_phi) = (column(&adaptive, "theta_zeta"), column(&adaptive, "theta0_omega_x"));
    assert!(at(&mult, 30.0) > at(&mult, 15.0), "ϑ̂_ζ: {} → {}", at(&mult, 15.0), at(&mult, 30.0));
    assert!(at(&add_phi, 30.0) < at(&add_phi, 15.0), "ϑ̂⁰_η,φ: {} → {}", at(&add_phi, 15.0), at(&add_phi, 30.0));
    for out in [a, f] {
        let _ = std::fs::remove_dir_all(&out);
    }
}

#[test]
fn the_variants_track_their_reference_inside_the_command_bounds_on_the_processes() {
    // (graph, mean pos_err over [25, 30] s must stay below, m).
    for (graph, late_max) in [("configs/ch4/gust.toml", 0.05), ("configs/ch4/mass-loss.toml", 0.05), ("configs/ch4/far-start.toml", 0.1)] {
        let (rows, out) = ch4("c4v", graph, &[]);
        assert_eq!(rows.len(), 1501, "{graph}");
        all_finite(&out);
        within_command_bounds(&rows);
        let e = column(&rows, "pos_err");
        let late = mean_over(&e, 25.0, 30.0);
        assert!(late < late_max && late < 0.2 * mean_over(&e, 0.0, 1.0), "{graph}: mean pos_err over [25, 30] s = {late}");
        let _ = std::fs::remove_dir_all(&out);
    }
}

#[test]
fn a_decreasing_mass_is_absorbed_by_the_adaptive_estimates_and_not_by_frozen_ones() {
    let (adaptive, a) = ch4("c4m", "configs/ch4/mass-loss.toml", &["--in-process"]);
    let (frozen, f) = ch4("c4mf", "configs/ch4/mass-loss.toml", &["--in-process", "--set", "adaptation.enabled=false"]);
    let (ea, ef) = (column(&adaptive, "pos_err"), column(&frozen, "pos_err"));
    let (late_a, late_f) = (mean_over(&ea, 20.0, 30.0), mean_over(&ef, 20.0, 30.0));
    assert!(late_f >= 2.0 * late_a, "mean pos_err over [20, 30] s: frozen {late_f} vs adaptive {late_a}");
    // The rows' truth follows the mass (m(30) = 0.95 m), and ϑ̂_ζ moves down towards it.
    let (truth, mult) = (column(&adaptive, "theta_zeta_true"), column(&adaptive, "theta_zeta"));
    assert!((at(&truth, 30.0) - 0.95 * 2.618).abs() < 1e-9 && at(&mult, 30.0) < 2.618, "{} {}", at(&truth, 30.0), at(&mult, 30.0));
    for out in [a, f] {
        let _ = std::fs::remove_dir_all(&out);
    }
}

#[test]
fn the_corner_path_settles_at_the_base_point_after_its_last_corner() {
    let (rows, out) = ch4("c4c", "configs/ch4/corners.toml", &["--in-process"]);
    assert_eq!(rows.len(), 2001);
    all_finite(&out);
    within_command_bounds(&rows);
    let e = column(&rows, "pos_err");
    // Each corner kicks the error up, and it comes back down within the segment.
    for corner in [7.5, 15.0, 22.5, 30.0] {
        let (kick, settled) = (mean_over(&e, corner, corner + 2.0), mean_over(&e, corner + 6.0, corner + 7.5));
        assert!(settled < 0.5 * kick, "corner at {corner} s: {kick} → {settled}");
    }
    assert!(mean_over(&e, 39.0, 40.0) < 0.05, "{}", mean_over(&e, 39.0, 40.0));
    let _ = std::fs::remove_dir_all(&out);
}
