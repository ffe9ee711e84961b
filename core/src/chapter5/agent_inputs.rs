//! What a Chapter 5 agent is given at t_k besides its own state: its in-neighbours' messages
//! (brought forward exactly when stale) and, when pinned, the leader's exosystem over the horizon.

use nalgebra::{DMatrix, DVector};

use crate::chapter5::lmpc::LeaderPlan;
use crate::chapter5::outer::PinState;

/// In-neighbour j's message Mⱼ\[k\] as the receiver holds it (the smaller payload of §2.5).
#[derive(Debug, Clone, PartialEq)]
pub struct ReceivedPlan {
    /// ζⱼ(t_k), m.
    pub position: [f64; 3],
    /// vⱼ(t_k), m/s.
    pub velocity: [f64; 3],
    /// aⱼᵃ\[n\], n = 0..N_p−1, m/s², each constant over one period δ (5.19c).
    pub accel: Vec<[f64; 3]>,
}

impl ReceivedPlan {
    /// The same assumed trajectory seen `periods` periods δ later: the state propagated exactly
    /// (constant acceleration per period, last held) and the accelerations shifted (5.21).
    pub fn propagated(&self, periods: u64, delta: f64) -> ReceivedPlan {
        let at = |n: usize| self.accel.get(n).or(self.accel.last()).copied().unwrap_or([0.0; 3]);
        let (mut z, mut v) = (self.position, self.velocity);
        for n in 0..periods as usize {
            let a = at(n);
            z = std::array::from_fn(|c| z[c] + delta * v[c] + 0.5 * delta * delta * a[c]);
            v = std::array::from_fn(|c| v[c] + delta * a[c]);
        }
        let accel = (0..self.accel.len()).map(|n| at(n + periods as usize)).collect();
        ReceivedPlan { position: z, velocity: v, accel }
    }

    pub(super) fn is_finite(&self) -> bool {
        self.position.iter().chain(&self.velocity).chain(self.accel.iter().flatten()).all(|v| v.is_finite())
    }
}

/// An in-edge j → i: sender, nominal a_ij and Δ_ij = Δᵢ₀ − Δⱼ₀.
#[derive(Debug, Clone, Copy)]
pub(super) struct InEdge {
    pub(super) from: usize,
    pub(super) weight: f64,
    pub(super) offset: [f64; 3],
}

/// What a pinned UAV knows of the leader: Δᵢ₀, S₀ and exp(S₀nδ) for n = 0..N_p.
#[derive(Debug, Clone)]
pub(crate) struct Pinning {
    pub(super) offset: [f64; 3],
    pub(super) s0: DMatrix<f64>,
    pub(super) propagators: Vec<DMatrix<f64>>,
}

impl Pinning {
    /// Δᵢ₀ = `offset` and the exosystem S₀ = `s0`, evaluated at the nodes nδ, n = 0..=`horizon`.
    pub(crate) fn new(offset: [f64; 3], s0: DMatrix<f64>, delta: f64, horizon: usize) -> Pinning {
        let propagators = (0..=horizon).map(|n| crate::observer::expm_scaled(&s0, n as f64 * delta)).collect();
        Pinning { offset, s0, propagators }
    }

    /// The leader over the horizon from ξ₀(t_k): (ζ₀, v₀)(t_k + nδ) = exp(S₀nδ)ξ₀, f₀ = (S₀ξ₀)₃..₆.
    pub(crate) fn plan(&self, weight: f64, xi0: &[f64]) -> Option<LeaderPlan> {
        if weight <= 0.0 || xi0.len() != self.s0.nrows() || xi0.len() != 6 {
            return None;
        }
        let xi = DVector::from_column_slice(xi0);
        let nodes: Vec<DVector<f64>> = self.propagators.iter().map(|e| e * &xi).collect();
        let position: Vec<[f64; 3]> = nodes.iter().map(|n| first3(n.as_slice(), 0)).collect();
        let velocity: Vec<[f64; 3]> = nodes.iter().map(|n| first3(n.as_slice(), 3)).collect();
        let accel = first3((&self.s0 * &xi).as_slice(), 3);
        let pin = PinState { weight, position: position[0], velocity: velocity[0], offset: self.offset };
        Some(LeaderPlan { pin, position, velocity, accel })
    }
}

/// Entries `from..from + 3` of `v` (NaN where missing, so a short vector never passes as finite).
pub(crate) fn first3(v: &[f64], from: usize) -> [f64; 3] {
    std::array::from_fn(|c| v.get(from + c).copied().unwrap_or(f64::NAN))
}
