//! What an agent does with its in-neighbours' estimates: caches the newest good sample of each,
//! advances its observer on them (stale ones brought forward, old ones left out), and seeds a
//! restarted agent from them.

use nalgebra::{DMatrix, DVector};

use super::{AgentCore, CachedSample, NeighbourSample, ObserveReport, PinSample};
use crate::model::Dynamics;
use crate::observer::{LeaderLink, NeighbourEstimate};

impl AgentCore {
    /// Offers a validated sample from in-neighbour `from`, valid at `tick`; older ones are ignored.
    /// Returns false when the sender is not an in-neighbour or the dimensions are wrong.
    pub fn offer(&mut self, from: usize, tick: u64, sample: &NeighbourSample<'_>, isolated: bool) -> bool {
        let nx = self.model.nx();
        let Some(pos) = self.in_neighbours.iter().position(|&j| j == from) else { return false };
        if sample.xi.len() != nx || sample.s.len() != nx * nx || sample.delta.len() != nx {
            return false;
        }
        if self.cache[pos].as_ref().is_some_and(|c| c.tick >= tick) {
            return true;
        }
        self.cache[pos] = Some(CachedSample {
            tick,
            xi: DVector::from_column_slice(sample.xi),
            s: sample.s.to_vec(),
            delta: sample.delta.to_vec(),
            isolated,
        });
        true
    }

    /// Advances the estimates from t_k to t_{k+1} with the samples `neighbours`, all valid at t_k
    /// (the lockstep case). Samples from agents that are not in-neighbours are ignored.
    pub fn observe(&mut self, neighbours: &[NeighbourSample<'_>], pin: Option<PinSample<'_>>) {
        let tick = self.tick;
        let mut weights = Vec::with_capacity(neighbours.len());
        for nb in neighbours {
            if self.offer(nb.from, tick, nb, false) {
                weights.push((nb.from, nb.weight));
            }
        }
        self.observe_cached(&weights, pin);
    }

    /// Advances the estimates from t_k to t_{k+1} with each in-neighbour's last good sample, as
    /// long as it is at most `degraded.staleness_ticks` old (an older one, or none, leaves the edge
    /// out of the consensus terms). A sample a ticks old is brought to t_k with the receiver's own
    /// leader model, like the model hold between ticks. `weights` are this tick's faulty weights of
    /// the in-edges, by sender.
    pub fn observe_cached(&mut self, weights: &[(usize, f64)], pin: Option<PinSample<'_>>) -> ObserveReport {
        let nx = self.model.nx();
        let mut report = ObserveReport::default();
        let mut used: Vec<(f64, DVector<f64>, usize)> = Vec::new();
        let mut any_connected = false;
        for (pos, &j) in self.in_neighbours.iter().enumerate() {
            let Some(w) = weights.iter().find(|(f, _)| *f == j).map(|(_, w)| *w) else {
                report.left_out.push(j);
                continue;
            };
            let Some(c) = self.cache[pos].as_ref().filter(|c| self.tick.saturating_sub(c.tick) <= self.staleness_ticks) else {
                report.left_out.push(j);
                continue;
            };
            let age = self.tick.saturating_sub(c.tick);
            let xi = if age == 0 {
                c.xi.clone()
            } else {
                report.stale_used.push(j);
                crate::observer::expm_scaled(&self.observer.state.s, age as f64 * self.comm_dt) * &c.xi
            };
            any_connected |= !c.isolated;
            used.push((w, xi, pos));
        }
        let est: Vec<NeighbourEstimate<'_>> = used
            .iter()
            .filter_map(|(w, xi, pos)| {
                let c = self.cache[*pos].as_ref()?;
                Some(NeighbourEstimate {
                    weight: *w,
                    xi: xi.as_slice(),
                    s: &c.s,
                    delta: &c.delta,
                    delta_ij: self.delta_ij[*pos].as_slice(),
                })
            })
            .collect();
        let link = match (&self.pinned, pin) {
            (Some((s0, di)), Some(p)) if p.xi0.len() == nx => Some(LeaderLink { weight: p.weight, xi0: p.xi0, s0, delta_i: di.as_slice() }),
            _ => None,
        };
        report.isolated = link.is_none() && !any_connected;
        let before = self.observer.state.clone();
        self.observer.advance(self.comm_dt, &est, link);
        let st = &self.observer.state;
        let finite =
            st.xi.iter().chain(st.s.iter()).chain(st.delta.iter()).all(|v| v.is_finite()) && st.c_s.is_finite() && st.c_delta.is_finite();
        if !finite {
            self.observer.state = before;
            self.non_finite_estimates += 1;
        }
        self.isolated = report.isolated;
        report
    }

    /// A restarted agent's estimates, seeded from its in-neighbours' cached samples (weighted by
    /// the nominal edge weights): ξ̂ = mean ξ̂_j, Ŝ = mean Ŝ_j, Δ̂ = mean (Δ̂_j + Δ_ij). Without any
    /// sample it keeps the scenario's initial values. Returns whether it seeded.
    pub fn seed_from_neighbours(&mut self) -> bool {
        let nx = self.model.nx();
        let samples: Vec<(usize, &CachedSample)> = self.cache.iter().enumerate().filter_map(|(p, c)| c.as_ref().map(|c| (p, c))).collect();
        if samples.is_empty() {
            return false;
        }
        let k = samples.len() as f64;
        let mut xi = DVector::zeros(nx);
        let mut s = DMatrix::zeros(nx, nx);
        let mut delta = DVector::zeros(nx);
        for (pos, c) in &samples {
            xi += &c.xi / k;
            s += crate::observer::matrix_from_row_major(nx, &c.s) / k;
            delta += (DVector::from_column_slice(&c.delta) + &self.delta_ij[*pos]) / k;
        }
        let st = &mut self.observer.state;
        st.xi = xi;
        st.s = s;
        st.delta = delta;
        true
    }
}
