//! Issue 12, `configs/ch6-6dof.toml` on the real processes: Section 6.5.2's five UAVs as 6-DOF
//! quadrotors, Chapter 6's observer and LMPC as the outer layer in the agents, Chapter 5's angle
//! and rate layers on board at 2 ms, the seed's time-varying link faults.

#[path = "support.rs"]
mod support;

use std::time::Duration;

use support::*;

#[test]
fn chapter_6_over_the_onboard_layers_holds_the_formation_within_5_cm_after_20_s() {
    let (out, prefix) = unique("c66");
    let out_s = out.to_string_lossy().into_owned();
    let args = ["--agents", "5", "--graph", "configs/ch6-6dof.toml", "--quiet", "--out", &out_s, "--prefix", &prefix];
    let output = run(coordinator(&args), Duration::from_secs(300));
    assert_eq!(output.status.code(), Some(0), "coordinator {args:?}: {}", text(&output.stderr));
    assert!(leftovers(&prefix).is_empty(), "leftovers: {:?}", leftovers(&prefix));
    let rows = timeseries(&out);
    assert_eq!(rows.len(), 5 * 3001);
    for (agent, r) in &rows {
        let t = r["t"];
        assert!(r.values().all(|v| v.is_finite()), "UAV {agent}: a non-finite cell at t = {t}");
        // The position part of form_err, ‖ζᵢ − ζ₀ − Δᵢ₀‖.
        if t >= 20.0 {
            assert!(r["pos_err"] <= 0.05, "UAV {agent}: pos_err {} at t = {t}", r["pos_err"]);
        }
        // (5.2) with this file's F̄ = 32 N, and the commanded setpoint inside (6.82) about m·g.
        assert!((0.0..=32.0 + 1e-9).contains(&r["thrust"]), "UAV {agent}: thrust {} at t = {t}", r["thrust"]);
        assert!(r["u_violation"] <= 1e-9, "UAV {agent}: command outside its bounds at t = {t}");
    }
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).expect("summary.json")).expect("summary json");
    // Every estimate message got through the integrity filter (a dimension mismatch would be
    // counted as malformed and leave the followers isolated).
    for link in summary["faults"]["links"].as_array().expect("links") {
        assert_eq!(link["malformed_rejected"], 0, "{link}");
        assert_eq!(link["delivered"], 3001, "{link}");
    }
    let _ = std::fs::remove_dir_all(out);
}
