//! Issue 13, Chapter 3 (Sections 3.5.1 and 3.5.2) on the real processes: one vehicle pinned to its
//! reference, the adaptive FT-LMPC (3.17) with the feasible law (3.18) as fallback, the input fault
//! applied by the world (10 s and 15 s). Each test runs the coordinator (world + one agent +
//! coordinator) and reads `timeseries.csv` and `summary.json`; the figures are in
//! docs/chapter3.md.

#[path = "support.rs"]
mod support;

use std::collections::HashMap;
use std::time::Duration;

use support::*;

/// `timeseries.csv` rows and `summary.json` of a 30 s run of `config` with `--set`s `sets`.
struct Run {
    rows: Vec<HashMap<String, f64>>,
    /// The raw cells of `timeseries.csv` (for the finiteness check).
    raw: String,
    summary: serde_json::Value,
}

impl Run {
    fn new(config: &str, tag: &str, sets: &[&str]) -> Run {
        let (out, prefix) = unique(tag);
        let out_s = out.to_string_lossy().into_owned();
        let mut args = vec!["--agents", "1", "--graph", config, "--quiet", "--out", &out_s, "--prefix", &prefix];
        for s in sets {
            args.extend(["--set", s]);
        }
        let output = run(coordinator(&args), Duration::from_secs(300));
        assert_eq!(output.status.code(), Some(0), "coordinator {args:?}: {}", text(&output.stderr));
        assert!(leftovers(&prefix).is_empty(), "leftovers: {:?}", leftovers(&prefix));
        let summary = serde_json::from_slice(&std::fs::read(out.join("summary.json")).expect("summary.json")).expect("summary json");
        let raw = std::fs::read_to_string(out.join("timeseries.csv")).expect("timeseries.csv");
        let rows = timeseries(&out).into_iter().map(|(_, r)| r).collect();
        let _ = std::fs::remove_dir_all(&out);
        Run { rows, raw, summary }
    }

    /// `per_agent[0].chapter3.<field>`.
    fn c3(&self, field: &str) -> f64 {
        self.summary["per_agent"][0]["chapter3"][field].as_f64().unwrap_or_else(|| panic!("chapter3.{field}"))
    }

    /// Mean of column `col` over t ∈ [a, b].
    fn mean(&self, col: &str, a: f64, b: f64) -> f64 {
        let v: Vec<f64> = self.rows.iter().filter(|r| r["t"] >= a - 1e-9 && r["t"] <= b + 1e-9).map(|r| r[col]).collect();
        v.iter().sum::<f64>() / v.len() as f64
    }

    fn at(&self, col: &str, t: f64) -> f64 {
        self.rows.iter().find(|r| (r["t"] - t).abs() < 1e-6).map(|r| r[col]).expect("a row at that time")
    }

    /// Every cell of every row parses as a finite number or is empty, and there are 3001 rows.
    fn assert_finite(&self) {
        let mut lines = self.raw.lines();
        let width = lines.next().expect("header").split(',').count();
        let mut n = 0;
        for l in lines {
            let cells: Vec<&str> = l.split(',').collect();
            assert_eq!(cells.len(), width, "{l}");
            for c in cells.iter().filter(|c| !c.is_empty()) {
                assert!(c.parse::<f64>().is_ok_and(f64::is_finite), "non-finite cell {c} in {l}");
            }
            n += 1;
        }
        assert_eq!(n, 3001);
        assert!(self.summary["max_u_violation"].as_f64().is_some_and(f64::is_finite), "summary max_u_violation");
    }

    /// u_c ∈ Ω_uc (3.4) and u ∈ Ω_u (3.2) at every tick.
    fn assert_inside_both_sets(&self) {
        assert_eq!(self.c3("max_uc_violation"), 0.0);
        assert_eq!(self.c3("max_ua_violation"), 0.0);
        assert!(self.rows.iter().all(|r| r["uc_violation"] == 0.0 && r["ua_violation"] == 0.0));
    }

    fn j_settled(&self) -> f64 {
        self.summary["cost"]["J_settled"].as_f64().expect("J_settled")
    }
}

const NUMERICAL: &str = "configs/ch3-numerical.toml";
const KINEMATIC: &str = "configs/ch3-kinematic.toml";

#[test]
fn example_1_tracks_within_its_sets_and_adaptation_halves_the_post_fault_error() {
    let a = Run::new(NUMERICAL, "c3n", &[]);
    a.assert_finite();
    a.assert_inside_both_sets();
    // Converging before the fault (0.5 at t = 0), a temporary decline at 10 s, then recovery.
    assert!(a.at("track_err", 10.0) < 0.01, "e(10) = {}", a.at("track_err", 10.0));
    assert!(a.c3("track_err_peak_after_fault") < 0.3);
    assert!(a.c3("track_err_final") < 0.02, "e(30) = {}", a.c3("track_err_final"));
    // The true fault is in the rows from 10 s on: u = u_c/0.9 − 1.
    let r = a.rows.iter().find(|r| (r["t"] - 20.0).abs() < 1e-6).expect("t = 20");
    assert!((r["ua0"] - (r["u0"] / 0.9 - 1.0)).abs() < 1e-12 && r["theta_true0"] == 0.9 && r["offset_true0"] == -1.0);
    // The non-adaptive MPC: bounded but at least twice the error over the last 10 s.
    let b = Run::new(NUMERICAL, "c3nn", &["adaptation.enabled=false"]);
    b.assert_finite();
    b.assert_inside_both_sets();
    let ratio = b.c3("track_err_mean_last_10s") / a.c3("track_err_mean_last_10s");
    assert!(ratio >= 2.0, "non-adaptive / adaptive mean |e| over [20, 30] s = {ratio}");
    assert!((a.mean("track_err", 20.0, 30.0) - a.c3("track_err_mean_last_10s")).abs() < 1e-12);
}

#[test]
fn example_1_s_lmpc_costs_no_more_than_the_auxiliary_law_which_keeps_to_its_sets_too() {
    let lmpc = Run::new(NUMERICAL, "c3nl", &[]);
    let aux = Run::new(NUMERICAL, "c3na", &["controller.kind=fallback"]);
    aux.assert_finite();
    assert!(lmpc.j_settled() <= aux.j_settled(), "J(t ≥ 5 s): LMPC {} > auxiliary {}", lmpc.j_settled(), aux.j_settled());
    // The seed's Figure 3.4 point does not reproduce here: at 5 Hz with the projection the plain
    // auxiliary law (3.10) stays inside both sets (spec §0 item 10).
    assert_eq!((aux.c3("max_uc_violation"), aux.c3("max_ua_violation")), (0.0, 0.0));
}

#[test]
fn example_2_tracks_within_its_sets_where_the_auxiliary_law_leaves_omega_uc() {
    let a = Run::new(KINEMATIC, "c3k", &[]);
    a.assert_finite();
    a.assert_inside_both_sets();
    // Initial error (2, 0, π/2): within 0.05 by 10 s, a decline at the 15 s fault, back by 30 s.
    assert!(a.c3("track_err_initial") > 2.5);
    assert!(a.at("track_err", 10.0) < 0.05, "e(10) = {}", a.at("track_err", 10.0));
    assert!(a.c3("track_err_final") < 0.06, "e(30) = {}", a.c3("track_err_final"));
    let aux = Run::new(KINEMATIC, "c3ka", &["controller.kind=fallback"]);
    aux.assert_finite();
    // The ψ channel asks c·π/2 = 3.14 > 3 at t = 0: the auxiliary law leaves Ω_uc (not Ω_u).
    assert!(aux.c3("max_uc_violation") > 0.1, "{}", aux.c3("max_uc_violation"));
    assert_eq!(aux.c3("max_ua_violation"), 0.0);
    assert!(a.j_settled() <= aux.j_settled(), "J(t ≥ 5 s): LMPC {} > auxiliary {}", a.j_settled(), aux.j_settled());
    // Without adaptation: worse after the fault (the ratio is reported in docs/chapter3.md).
    let b = Run::new(KINEMATIC, "c3kn", &["adaptation.enabled=false"]);
    b.assert_finite();
    b.assert_inside_both_sets();
    let ratio = b.c3("track_err_mean_last_10s") / a.c3("track_err_mean_last_10s");
    assert!(ratio > 1.5, "non-adaptive / adaptive mean |e| over [20, 30] s = {ratio}");
}
