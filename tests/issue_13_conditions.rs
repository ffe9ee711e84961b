//! Issue 13, `coordinator conditions --graph FILE`: the seed's sufficient conditions for a
//! scenario, printed with their margins before anything runs, and the same in summary.json.

#[path = "support.rs"]
mod support;

use std::time::Duration;

use support::*;

fn conditions(args: &[&str]) -> (Option<i32>, serde_json::Value, String) {
    let mut all = vec!["conditions"];
    all.extend_from_slice(args);
    all.push("--json");
    let out = run(coordinator(&all), Duration::from_secs(60));
    let json = serde_json::from_slice(&out.stdout).unwrap_or(serde_json::Value::Null);
    (out.status.code(), json, text(&out.stderr))
}

fn named<'a>(all: &'a serde_json::Value, name: &str) -> &'a serde_json::Value {
    all.as_array().expect("a list").iter().find(|c| c["name"] == name).unwrap_or_else(|| panic!("no condition {name} in {all}"))
}

#[test]
fn ch5_reproduces_rule_5_49_c_eta_20_and_c_omega_35_at_c_5() {
    let (code, all, err) = conditions(&["--graph", "configs/ch5.toml"]);
    assert_eq!(code, Some(0), "{err}");
    for i in 1..=4 {
        let eta = named(&all, &format!("rule_5_49_c_eta[{i}]"));
        assert!((eta["bound"].as_f64().expect("bound") - 20.0).abs() < 1e-9, "{eta}");
        let omega = named(&all, &format!("rule_5_49_c_omega[{i}]"));
        assert!((omega["bound"].as_f64().expect("bound") - 35.0).abs() < 0.01, "{omega}");
        assert_eq!(omega["holds"], true);
    }
    assert_eq!(named(&all, "lemma_2_5_nominal")["holds"], true);
    // A gain below the rule fails, with its margin.
    let (_, low, _) = conditions(&["--graph", "configs/ch5.toml", "--set", "chapter5.c_omega=[30.0, 35.1, 35.0, 36.0]"]);
    let omega1 = named(&low, "rule_5_49_c_omega[1]");
    assert_eq!(omega1["holds"], false);
    assert!((omega1["margin"].as_f64().expect("margin") + 4.99).abs() < 0.01, "{omega1}");
}

#[test]
fn ch3_numerical_reproduces_bar_theta_1_25_and_the_seeds_tightened_set() {
    let (code, all, err) = conditions(&["--graph", "configs/ch3-numerical.toml"]);
    assert_eq!(code, Some(0), "{err}");
    assert!((named(&all, "tightening_3_4_bar")["value"].as_f64().expect("value") - 1.25).abs() < 1e-12);
    assert!((named(&all, "tightening_3_4_uc_min[1]")["value"].as_f64().expect("value") + 1.0).abs() < 1e-12);
    assert!((named(&all, "tightening_3_4_uc_max[1]")["value"].as_f64().expect("value") - 2.0).abs() < 1e-12);
    assert_eq!(named(&all, "assumption_3_2_theta0[1]")["holds"], true);
}

#[test]
fn ch4_reproduces_c_zeta_min_6_8_from_c2() {
    let (code, all, err) = conditions(&["--graph", "configs/ch4.toml"]);
    assert_eq!(code, Some(0), "{err}");
    let min = named(&all, "c2_c_zeta_min");
    let bound = min["bound"].as_f64().expect("bound");
    assert!((6.7..6.9).contains(&bound), "{min}");
    assert_eq!(min["holds"], true);
    assert_eq!(named(&all, "c1")["holds"], true);
    // Below the bound (C2) fails.
    let (_, low, _) = conditions(&["--graph", "configs/ch4.toml", "--set", "chapter4.c_zeta=6.5", "--set", "chapter4.c_eta=6.5"]);
    assert_eq!(named(&low, "c2")["holds"], false);
}

#[test]
fn a_bad_scenario_is_refused_naming_the_field() {
    let (code, _, err) = conditions(&["--graph", "configs/ch5.toml", "--set", "chapter5.c_eta=[20.0, -1.0, 20.0, 21.0]"]);
    assert_eq!(code, Some(2));
    assert!(err.contains("chapter5.c_eta[1]"), "{err}");
}

#[test]
fn the_run_summary_carries_the_same_conditions() {
    let (out, _) = unique("cond");
    let out_s = out.to_string_lossy().into_owned();
    let res = run(
        coordinator(&["--agents", "5", "--graph", "configs/ch6.toml", "--duration", "0.2", "--in-process", "--quiet", "--out", &out_s]),
        Duration::from_secs(60),
    );
    assert_eq!(res.status.code(), Some(0), "{}", text(&res.stderr));
    let summary: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("summary.json")).expect("summary")).expect("json");
    let (_, printed, _) = conditions(&["--graph", "configs/ch6.toml"]);
    assert_eq!(summary["conditions"], printed);
    assert_eq!(named(&printed, "lemma_2_5_faulted")["holds"], true);
    let _ = std::fs::remove_dir_all(out);
}
