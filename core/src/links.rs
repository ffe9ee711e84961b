//! Link-fault signals (6.4): a_ij^f(t) = a_ij + ϑ_ij(t), b_i^f(t) = b_i + ϑ_i(t), with
//! ϑ(t) = amplitude·sin(omega·t + phase)·rand(t) + bias, as in (6.78)-(6.79) and (6.84)-(6.85).
//!
//! `rand(t)` is a seeded signal in [0, 1] (see [`RandSignal`]); each edge draws from its own
//! ChaCha stream keyed by (seed, from, to), so adding a fault elsewhere never changes this one.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::graph::{Edge, Graph};
use crate::scenario::{LinkFaultSpec, RandSignal, Scenario};

/// The random factor of one edge, drawn lazily and in order, so any query order gives the same values.
#[derive(Debug, Clone)]
struct RandStream {
    rng: ChaCha8Rng,
    knots: Vec<f64>,
}

impl RandStream {
    fn new(seed: u64, edge: Edge) -> Self {
        let key = seed ^ (edge.from as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ (edge.to as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F);
        RandStream { rng: ChaCha8Rng::seed_from_u64(key), knots: Vec::new() }
    }

    fn knot(&mut self, m: usize) -> f64 {
        while self.knots.len() <= m {
            let v: f64 = self.rng.random_range(0.0..=1.0);
            self.knots.push(v);
        }
        self.knots[m]
    }
}

/// One faulty edge.
#[derive(Debug, Clone)]
struct FaultSignal {
    spec: LinkFaultSpec,
    stream: RandStream,
}

impl FaultSignal {
    fn rand_at(&mut self, t: f64) -> f64 {
        let x = (t / self.spec.rand_interval).max(0.0);
        let m = x.floor() as usize;
        match self.spec.rand {
            RandSignal::One => 1.0,
            RandSignal::Held => self.stream.knot(m),
            RandSignal::Linear => {
                let (a, b) = (self.stream.knot(m), self.stream.knot(m + 1));
                a + (b - a) * (x - m as f64)
            }
        }
    }

    fn theta(&mut self, t: f64) -> f64 {
        let s = &self.spec;
        let (amp, omega, phase, bias) = (s.amplitude, s.omega, s.phase, s.bias);
        amp * (omega * t + phase).sin() * self.rand_at(t) + bias
    }
}

/// Faulty weights of every edge of the graph over time.
#[derive(Debug, Clone)]
pub struct LinkSchedule {
    edges: Vec<Edge>,
    nominal: Vec<f64>,
    faults: Vec<Option<FaultSignal>>,
    /// `[[faults]]` of kind `weight`: (edge index, signal, first and last time).
    windowed: Vec<(usize, FaultSignal, f64, f64)>,
}

impl LinkSchedule {
    /// The nominal weights and weight faults of every edge of a validated scenario.
    pub fn new(scenario: &Scenario) -> Self {
        let graph = Graph::from_spec(&scenario.graph);
        let edges = graph.edges();
        let nominal = edges.iter().map(|e| graph.weight(*e)).collect();
        let faults = edges
            .iter()
            .map(|e| {
                let explicit = scenario.links.faults.iter().find(|f| f.edge == [e.from, e.to]);
                explicit.or(scenario.links.rule.as_ref()).map(|f| FaultSignal {
                    spec: LinkFaultSpec { edge: [e.from, e.to], ..f.clone() },
                    stream: RandStream::new(scenario.seed, *e),
                })
            })
            .collect();
        let mut windowed = Vec::new();
        for f in &scenario.faults {
            let crate::scenario::FaultKind::Weight { amplitude, omega, phase, bias, rand, rand_interval, .. } = f.fault else { continue };
            let (a, b) = f.window.map_or((0.0, f64::INFINITY), |w| (w[0], w[1]));
            for (k, e) in edges.iter().enumerate().filter(|(_, e)| crate::faults::covers(&f.target, **e)) {
                let spec = LinkFaultSpec { edge: [e.from, e.to], amplitude, omega, phase, bias, rand, rand_interval };
                let stream = RandStream::new(scenario.seed ^ 0x5745_4947_4854, *e);
                windowed.push((k, FaultSignal { spec, stream }, a, b));
            }
        }
        LinkSchedule { edges, nominal, faults, windowed }
    }

    /// Edge order of [`LinkSchedule::weights_at`].
    pub fn edges(&self) -> &[Edge] {
        &self.edges
    }

    /// a^f / b^f of every edge at time t.
    pub fn weights_at(&mut self, t: f64) -> Vec<f64> {
        let mut w: Vec<f64> =
            self.nominal.iter().zip(self.faults.iter_mut()).map(|(w, f)| w + f.as_mut().map_or(0.0, |f| f.theta(t))).collect();
        for (k, f, a, b) in self.windowed.iter_mut() {
            if t >= *a - 1e-12 && t <= *b + 1e-12 {
                w[*k] += f.theta(t);
            }
        }
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(rand: RandSignal) -> LinkFaultSpec {
        LinkFaultSpec { edge: [1, 2], amplitude: 0.5, omega: 1.0, phase: 0.0, bias: 0.0, rand, rand_interval: 0.5 }
    }

    fn signal(rand: RandSignal, seed: u64) -> FaultSignal {
        FaultSignal { spec: spec(rand), stream: RandStream::new(seed, Edge { from: 1, to: 2 }) }
    }

    #[test]
    fn same_seed_same_signal_in_any_query_order() {
        let mut a = signal(RandSignal::Linear, 7);
        let mut b = signal(RandSignal::Linear, 7);
        let fwd: Vec<f64> = (0..100).map(|k| a.theta(k as f64 * 0.1)).collect();
        let bwd: Vec<f64> = (0..100).rev().map(|k| b.theta(k as f64 * 0.1)).collect();
        let bwd: Vec<f64> = bwd.into_iter().rev().collect();
        assert_eq!(fwd, bwd);
        let mut c = signal(RandSignal::Linear, 8);
        assert_ne!(fwd[15], c.theta(1.5));
    }

    #[test]
    fn rand_one_is_the_plain_sinusoid_and_all_stay_bounded() {
        let mut one = signal(RandSignal::One, 1);
        assert!((one.theta(1.0) - 0.5 * 1.0f64.sin()).abs() < 1e-15);
        for r in [RandSignal::Held, RandSignal::Linear] {
            let mut s = signal(r, 3);
            for k in 0..1000 {
                let v = s.theta(k as f64 * 0.013);
                assert!(v.abs() <= 0.5 + 1e-12);
            }
        }
    }
}
