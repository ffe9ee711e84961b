//! The outer translation layer's LMPC (5.19) (spec §2.4), one instant t_k, as a pure function.
//!
//! Decision variables are the thrust vectors u_ζ,n = r(ηᵈ_n)u_F,n ∈ ℝ³ (N), n = 0..N_p−1, each held
//! over one period δ, with ψᵈ = 0 fixed (the spec's exact convex reformulation \[R\]). Then:
//!
//! ```text
//! own model (5.19b)  v̇ᵖ = −g e₃ + u_ζ/ϑ̂_ζ(t_k) + ϑ̂⁰_ζ(t_k)      (linear: exact prediction)
//! neighbours (5.19c) ζⱼᵃ, vⱼᵃ from ζⱼ(t_k), vⱼ(t_k) and N_p constant accelerations aⱼᵃ[n] (§2.5)
//! s_ζᵖ (5.19a)       λ(Σ a_ij(ζᵖ − ζⱼᵃ − Δ_ij) + b(ζᵖ − ζ₀ − Δᵢ₀)) + Σ a_ij(vᵖ − vⱼᵃ) + b(vᵖ − v₀)
//! cost (5.19a)       δ Σ_{n=1..N_p} ‖s_ζᵖ(t_k+nδ)‖²_Q + δ Σ_{n<N_p} R_F(u_z − F*)² + R_φ(u_y/F*)² + R_θ(u_x/F*)²
//! input set (5.19f)  ‖u‖ ≤ F̄ − ϑ̄_F0, u_z ≥ ϑ̄_F0, ‖(u_x, u_y)‖ ≤ tan(α)·u_z
//! Lyapunov (5.19g)   sᵀ(λe_v + w v̇ᵖ(t_k) − Σ a_ij v̇ⱼᵃ(t_k) + ϑ̂ᵃ_ζ − b f₀) ≤ max(−c_ζ‖s‖², same at u_sat)
//! ```
//!
//! Readings adopted \[D\]: the cost integral is a right-endpoint sum over the grid nodes (node 0 does
//! not depend on the inputs); R_F(u_F − F*)² and ‖ηᵈ‖²_{Rη} are taken through their small-angle
//! images u_z − F*, φᵈ ≈ −u_y/F*, θᵈ ≈ u_x/F* with F* = m gᶻ (the spec's option); Ω_F's lower bound
//! is the inner row u_z ≥ ϑ̄_F0 and Ω_η's box the inner tilt cone (both as §2.4 reads them). The row
//! (5.19g) is kept hard but relaxed, as Chapter 6 does for (6.14h), to "no slower than the feasible
//! law (5.14) pushed into the set" (u_sat) when u_sat cannot reach −c_ζ‖s‖², so the program is
//! always feasible (notes §1.5); it is normalised by ‖∂/∂u₀‖. Where (5.14) is unsaturated the row
//! is exactly V̇ᵖ ≤ V̇ under (5.14) = −c_ζ‖s‖² (5.18). When the solver does not return a solution,
//! u_sat is applied and held over the horizon as the plan (status reported). A fresh clarabel
//! solver is built per call (no persistent state: the caller owns the shift (5.21)).

#[path = "lmpc_qp.rs"]
mod qp;

use super::outer::{NeighbourState, OuterEstimate, OuterLayer, PinState, SlidingErrors};
pub use crate::chapter6::mpc::MpcStatus;

/// The weights, horizon and solver settings of (5.19).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LmpcSettings {
    /// N_p, periods in the horizon T = N_p·δ.
    pub horizon: usize,
    /// δ, s.
    pub delta: f64,
    /// Qᵢ (diagonal) on s_ζ.
    pub q: [f64; 3],
    /// R_Fi on (u_F − F*)², 1/N².
    pub r_thrust: f64,
    /// R_ηi's (φ, θ) entries (ψᵈ = 0 is fixed, so its entry has no effect).
    pub r_attitude: [f64; 2],
    /// clarabel's iteration limit.
    pub max_iter: u32,
    /// clarabel's gap and feasibility tolerance.
    pub tol: f64,
}

impl LmpcSettings {
    /// Table 5.3 weights (Q = diag(2,2,5), R_F = 0.1, R_η = diag(10,10,10)), N_p = 4, δ = 0.1 s (§6).
    pub fn table_5_3() -> LmpcSettings {
        LmpcSettings { horizon: 4, delta: 0.1, q: [2.0, 2.0, 5.0], r_thrust: 0.1, r_attitude: [10.0, 10.0], max_iter: 50, tol: 1e-8 }
    }
}

/// In-neighbour j's assumed trajectory as UAV i receives it at t_k (the smaller payload of §2.5).
#[derive(Debug, Clone, PartialEq)]
pub struct NeighbourPlan {
    /// a_ij, its received state ζⱼ(t_k), vⱼ(t_k) (5.19e), and Δ_ij.
    pub state: NeighbourState,
    /// aⱼᵃ\[n\] = −g + ϑ̂_ζj⁻¹ r(ηⱼᵈᵃ\[n\]) u_Fjᵃ\[n\] + ϑ̂⁰_ζj, n = 0..N_p−1, m/s² (5.19c).
    pub accel: Vec<[f64; 3]>,
}

/// The leader as a pinned UAV evaluates it over the horizon.
#[derive(Debug, Clone, PartialEq)]
pub struct LeaderPlan {
    /// bᵢ, ζ₀(t_k), v₀(t_k) and Δᵢ₀.
    pub pin: PinState,
    /// ζ₀ at the nodes t_k + nδ, n = 0..N_p (n = 0 is `pin.position`), m.
    pub position: Vec<[f64; 3]>,
    /// v₀ at the nodes, m/s.
    pub velocity: Vec<[f64; 3]>,
    /// f₀(t_k) = v̇₀(t_k), m/s².
    pub accel: [f64; 3],
}

/// Everything UAV i knows at t_k.
#[derive(Debug, Clone, PartialEq)]
pub struct LmpcInput<'a> {
    /// ζᵢ(t_k), m.
    pub position: [f64; 3],
    /// vᵢ(t_k), m/s.
    pub velocity: [f64; 3],
    /// ϑ̂_ζ, ϑ̂⁰_ζ, ϑ̂ᵃ_ζ at t_k.
    pub estimate: OuterEstimate,
    /// mᵢ, kg (for F* = m gᶻ).
    pub mass: f64,
    /// In-neighbours' assumed trajectories.
    pub neighbours: &'a [NeighbourPlan],
    /// The leader, if pinned.
    pub leader: Option<&'a LeaderPlan>,
}

/// The result of one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct LmpcOutcome {
    /// How the instant ended (a non-solution status means u_sat was applied).
    pub status: MpcStatus,
    /// u_ζ applied over [t_k, t_{k+1}) (5.20), N; invert with [`OuterLayer::command`] at ψᵈ = 0.
    pub thrust_vector: [f64; 3],
    /// The plan u_ζ,0..u_ζ,N_p−1, N.
    pub plan: Vec<[f64; 3]>,
    /// The predicted cost (5.19a) of the plan.
    pub cost: f64,
    /// Solver iterations.
    pub iterations: u32,
    /// The assumed inputs (5.21) for t_{k+1}: the plan shifted one period, its last input held.
    pub assumed: Vec<[f64; 3]>,
}

/// (5.21): drop the first input, repeat the last.
pub fn shift_plan(plan: &[[f64; 3]]) -> Vec<[f64; 3]> {
    let mut out: Vec<[f64; 3]> = plan.iter().skip(1).copied().collect();
    if let Some(last) = plan.last() {
        out.push(*last);
    }
    out
}

/// Remark 5.2: the assumed inputs at k = 0, u_Fᵃ = F* = m gᶻ with ηᵈᵃ = 0, i.e. u_ζ = (0, 0, m gᶻ).
pub fn initial_assumed(mass: f64, gravity: f64, horizon: usize) -> Vec<[f64; 3]> {
    vec![[0.0, 0.0, mass * gravity]; horizon]
}

/// (5.19c) for the receiver: the constant accelerations of assumed inputs under the sender's
/// estimates at t_k, aᵃ\[n\] = −g e₃ + u_ζᵃ\[n\]/ϑ̂_ζ + ϑ̂⁰_ζ.
pub fn assumed_accelerations(inputs: &[[f64; 3]], est: &OuterEstimate, gravity: f64) -> Vec<[f64; 3]> {
    inputs.iter().map(|u| accel(u, est, gravity)).collect()
}

/// v̇ = −g e₃ + u/ϑ̂_ζ + ϑ̂⁰_ζ (5.19b).
fn accel(u: &[f64; 3], est: &OuterEstimate, gravity: f64) -> [f64; 3] {
    std::array::from_fn(|k| u[k] / est.mult + est.add[k] - if k == 2 { gravity } else { 0.0 })
}

/// `u` pushed into the input set: u_z ≥ lo, the tilt cone, then ‖u‖ ≤ hi (radial; keeps the tilt).
/// In the set whenever hi·cos α ≥ lo (26.8·cos 0.5 = 23.5 ≥ 2 for UAV 1).
pub fn saturate(layer: &OuterLayer, u: &[f64; 3]) -> [f64; 3] {
    let (lo, hi) = layer.thrust_set;
    let z = u[2].max(lo);
    let (xy, cap) = (u[0].hypot(u[1]), layer.tilt_max.tan() * z);
    let f = if xy > cap { cap / xy } else { 1.0 };
    let mut out = [u[0] * f, u[1] * f, z];
    let norm = out.iter().map(|v| v * v).sum::<f64>().sqrt();
    if norm > hi {
        out = out.map(|v| v * hi / norm);
    }
    out
}

/// The Lyapunov row of (5.19g) in u₀: V̇ᵖ(t_k) = a·u₀ + offset, with −c_ζ‖s‖².
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LyapunovTerms {
    /// ∂V̇/∂u₀ = (w/ϑ̂_ζ)·s.
    pub a: [f64; 3],
    /// sᵀ(λe_v + w(−g e₃ + ϑ̂⁰_ζ) − Σ a_ij v̇ⱼᵃ + ϑ̂ᵃ_ζ − b f₀).
    pub offset: f64,
    /// −c_ζ‖s‖².
    pub target: f64,
}

impl LyapunovTerms {
    /// V̇ᵖ(t_k) = sᵀṡ under thrust vector `u`.
    pub fn vdot(&self, u: &[f64; 3]) -> f64 {
        self.a.iter().zip(u).map(|(a, u)| a * u).sum::<f64>() + self.offset
    }
}

/// The pieces (5.14) and (5.19g) share at t_k.
struct Instant {
    err: SlidingErrors,
    assumed_accel: [f64; 3],
    leader_term: [f64; 3],
}

fn instant(layer: &OuterLayer, x: &LmpcInput<'_>) -> Instant {
    let states: Vec<NeighbourState> = x.neighbours.iter().map(|n| n.state).collect();
    let err = SlidingErrors::new(layer.gains.lambda, &x.position, &x.velocity, &states, x.leader.map(|l| &l.pin));
    let assumed_accel = std::array::from_fn(|k| x.neighbours.iter().map(|n| n.state.weight * n.accel.first().map_or(0.0, |a| a[k])).sum());
    let leader_term = x.leader.map_or([0.0; 3], |l| l.accel.map(|a| l.pin.weight * a));
    Instant { err, assumed_accel, leader_term }
}

/// (5.19g)'s terms at t_k for UAV i.
pub fn lyapunov_terms(layer: &OuterLayer, x: &LmpcInput<'_>) -> LyapunovTerms {
    lyapunov_of(layer, x, &instant(layer, x))
}

fn lyapunov_of(layer: &OuterLayer, x: &LmpcInput<'_>, i: &Instant) -> LyapunovTerms {
    let (e, est, lambda) = (&i.err, &x.estimate, layer.gains.lambda);
    let drift = accel(&[0.0; 3], est, layer.gravity);
    let a = e.s.map(|s| e.w / est.mult * s);
    let offset =
        (0..3).map(|k| e.s[k] * (lambda * e.e_v[k] + e.w * drift[k] - i.assumed_accel[k] + est.mismatch[k] - i.leader_term[k])).sum();
    let target = -layer.gains.c_zeta * e.s.iter().map(|s| s * s).sum::<f64>();
    LyapunovTerms { a, offset, target }
}

/// The feasible law (5.14) as a thrust vector, unsaturated, at t_k.
pub fn feasible_law(layer: &OuterLayer, x: &LmpcInput<'_>) -> [f64; 3] {
    let i = instant(layer, x);
    layer.feasible_thrust_vector(&x.estimate, &i.err, &i.assumed_accel, &i.leader_term)
}

/// Solves (5.19) at t_k; falls back to the saturated (5.14) when no solution is returned.
pub fn solve(layer: &OuterLayer, settings: &LmpcSettings, x: &LmpcInput<'_>) -> LmpcOutcome {
    let i = instant(layer, x);
    let u_sat = saturate(layer, &layer.feasible_thrust_vector(&x.estimate, &i.err, &i.assumed_accel, &i.leader_term));
    let lyap = lyapunov_of(layer, x, &i);
    let program = qp::Condensed::build(layer, settings, x);
    let (status, solution, iterations) = program.solve(layer, settings, &lyap, &u_sat);
    let plan: Vec<[f64; 3]> = match solution {
        Some(v) if status == MpcStatus::AlmostSolved => v.iter().map(|u| saturate(layer, u)).collect(),
        Some(v) => v,
        None => vec![u_sat; settings.horizon.max(1)],
    };
    LmpcOutcome { status, thrust_vector: plan[0], cost: program.cost_of(&plan), iterations, assumed: shift_plan(&plan), plan }
}

/// The saturated feasible law (5.14) alone (the `fallback` controller): held over the horizon as
/// the plan, with its predicted cost (5.19a); status `Baseline`, no solve.
pub fn fallback(layer: &OuterLayer, settings: &LmpcSettings, x: &LmpcInput<'_>) -> LmpcOutcome {
    let u_sat = saturate(layer, &feasible_law(layer, x));
    let plan = vec![u_sat; settings.horizon.max(1)];
    let cost = qp::Condensed::build(layer, settings, x).cost_of(&plan);
    LmpcOutcome { status: MpcStatus::Baseline, thrust_vector: u_sat, cost, iterations: 0, assumed: shift_plan(&plan), plan }
}

#[cfg(test)]
#[path = "lmpc_tests.rs"]
mod tests;
