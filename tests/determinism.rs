//! Two runs with the same seed give byte-identical time series; another seed differs.

#[path = "support.rs"]
mod support;

use std::time::Duration;

use support::*;

fn timeseries_of(seed: &str) -> Vec<u8> {
    let (out, prefix) = unique("det");
    let out_s = out.to_string_lossy().into_owned();
    let cmd = coordinator(&[
        "--agents",
        "5",
        "--graph",
        "configs/ch6.toml",
        "--duration",
        "3",
        "--seed",
        seed,
        "--quiet",
        "--out",
        &out_s,
        "--prefix",
        &prefix,
    ]);
    let output = run(cmd, Duration::from_secs(120));
    assert!(output.status.success(), "coordinator failed: {:?}\n{}", output.status, text(&output.stderr));
    assert!(leftovers(&prefix).is_empty(), "leftovers: {:?}", leftovers(&prefix));
    std::fs::read(out.join("timeseries.csv")).expect("timeseries.csv")
}

#[test]
fn same_seed_same_bytes_other_seed_differs() {
    let a = timeseries_of("7");
    let b = timeseries_of("7");
    assert!(a.len() > 1000);
    assert!(a == b, "two runs with seed 7 differ");
    let c = timeseries_of("8");
    assert!(a != c, "seeds 7 and 8 give the same time series");
}
