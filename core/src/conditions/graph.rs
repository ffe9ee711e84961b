//! Lemma 2.5: all eigenvalues of L_B = L + B have positive real parts iff the leader has a
//! directed path to every follower. Chapter 6's observer and Chapter 5's errors need it; with
//! the link faults (6.4) it must hold at every faulty weight. A weight a(1 + A·sin·rand) with
//! rand ∈ [0, 1] stays within [a(1 − A), a(1 + A)], so the spectrum is checked at the nominal
//! weights and with every faulted edge at its lowest weight.

use super::Condition;
use crate::graph::Graph;
use crate::scenario::Scenario;

/// min Re λ(L + B) > 0 at the nominal weights, and at the faulted edges' lowest weights.
pub fn lemma_2_5(scenario: &Scenario) -> Vec<Condition> {
    let nominal = Graph::from_spec(&scenario.graph);
    let mut out = vec![positive_spectrum("lemma_2_5_nominal", "at the nominal weights", &nominal)];
    if !scenario.links.faults.is_empty() {
        let mut low = nominal.clone();
        for f in &scenario.links.faults {
            let (from, to) = (f.edge[0], f.edge[1]);
            let scale = (1.0 - f.amplitude.abs()).max(0.0);
            let e = crate::graph::Edge { from, to };
            low.set_weight(e, low.weight(e) * scale);
        }
        out.push(positive_spectrum("lemma_2_5_faulted", "with every faulted edge at its lowest weight a(1 − A)", &low));
    }
    out
}

fn positive_spectrum(name: &str, when: &str, g: &Graph) -> Condition {
    let min_re = g.spectrum().map_or(f64::NAN, |ev| ev.iter().map(|e| e.0).fold(f64::INFINITY, f64::min));
    let mut c = Condition::at_least(name, "Lemma 2.5", format!("min Re λ(L + B) > 0 {when}"), min_re, 0.0);
    // Strict: a zero eigenvalue fails.
    c.holds = min_re > 0.0;
    c
}
