//! Scenario tables. Units are SI; every field says its default where it has one.

use serde::{Deserialize, Serialize};

use super::{GenerateSpec, ModelSpec, SolverSpec};

/// One run of the swarm: leader, followers, graph, link faults, observer and controller.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Short name used in output directory names.
    pub name: String,
    /// Seed of every random draw of the run (link-fault signals). Default 1.
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Simulated duration, s.
    pub duration: f64,
    /// The three clocks of the sampled-data simulation.
    #[serde(default)]
    pub timing: Timing,
    /// Virtual leader (6.2).
    pub leader: LeaderSpec,
    /// Followers 1..=M, in order. Filled in from `[generate]` when that table is present.
    #[serde(default)]
    pub agents: Vec<AgentSpec>,
    /// Nominal communication graph (Section 2.1.2). Filled in from `[generate]` when present.
    #[serde(default)]
    pub graph: GraphSpec,
    /// Generated swarm: topology, formation and agent template for any number of agents.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub generate: Option<GenerateSpec>,
    /// Time-varying link-fault signals (6.4) on edges of the graph.
    #[serde(default)]
    pub links: LinksSpec,
    /// Adaptive distributed observer (6.6)-(6.13): Chapter 6's law needs it, Chapter 5's has none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub observer: Option<ObserverSpec>,
    /// Local controller: LMPC (6.14) or the feasible law (6.15).
    pub controller: ControllerSpec,
    /// Faults beyond the seed's edge weights (drops, corruption, delay, crashes, …). Default none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub faults: Vec<super::FaultSpec>,
    /// Degraded operation: staleness limit and the world's missing-input policy.
    #[serde(default)]
    pub degraded: super::DegradedSpec,
    /// Chapter 5's distributed triple-layer FTMPC; its presence selects that law (spec §2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub chapter5: Option<super::Chapter5Spec>,
    /// Chapter 3's single-vehicle adaptive FT-LMPC; its presence selects that law (spec §4).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub chapter3: Option<super::Chapter3Spec>,
    /// Chapter 4's dual-rate hierarchical FTMPC; its presence selects that law (spec §3).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub chapter4: Option<super::Chapter4Spec>,
    /// What the environment does to the vehicles (gusts, mass loss). Default none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub disturbances: Vec<super::DisturbanceSpec>,
    /// Which estimators adapt. Default: all of them.
    #[serde(default, skip_serializing_if = "super::AdaptationSpec::is_default")]
    pub adaptation: super::AdaptationSpec,
}

fn default_seed() -> u64 {
    1
}

/// Clocks, s. The world integrates with RK4 at `world_dt`, agents exchange estimates every
/// `comm_dt`, the MPC runs every `mpc_dt` (δ).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Timing {
    /// World RK4 step, s. Default 0.001.
    #[serde(default = "d_world_dt")]
    pub world_dt: f64,
    /// Communication and observer tick, s. Default 0.01.
    #[serde(default = "d_comm_dt")]
    pub comm_dt: f64,
    /// MPC sampling period δ, s. Default 0.2.
    #[serde(default = "d_mpc_dt")]
    pub mpc_dt: f64,
    /// Wall-clock time a process waits for a tick's messages before declaring its peer hung, s. Default 1.0.
    #[serde(default = "d_deadline")]
    pub tick_deadline: f64,
}

fn d_world_dt() -> f64 {
    0.001
}
fn d_comm_dt() -> f64 {
    0.01
}
fn d_mpc_dt() -> f64 {
    0.2
}
fn d_deadline() -> f64 {
    1.0
}

impl Default for Timing {
    fn default() -> Self {
        Timing { world_dt: d_world_dt(), comm_dt: d_comm_dt(), mpc_dt: d_mpc_dt(), tick_deadline: d_deadline() }
    }
}

/// ξ̇₀ = S₀ξ₀ (6.2), propagated exactly with the matrix exponential.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LeaderSpec {
    /// S₀, rn × rn, row-major rows.
    pub s0: Vec<Vec<f64>>,
    /// ξ₀(0), length rn.
    pub xi0: Vec<f64>,
    /// Output map C₀ (rows × len(xi0), row-major rows): the followers track C₀ξ₀ and its
    /// derivatives C₀S₀ᵏξ₀ (Chapter 3's harmonic reference (3.39) needs more exosystem states
    /// than outputs). Default: the identity (the followers track ξ₀ itself). Chapter 3 only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub output: Option<Vec<Vec<f64>>>,
    /// A non-smooth reference (Chapter 4's Figure 4.8): rows (t, x, y, z) of a piecewise-linear
    /// path, ξ₀ = (position, velocity of the segment) on the constant-velocity exosystem S₀.
    /// Default none (ξ₀(t) = exp(S₀t)ξ₀(0)).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub waypoints: Vec<[f64; 4]>,
}

impl LeaderSpec {
    /// The dimension of the reference the followers track: C₀'s rows, or ξ₀'s.
    pub fn reference_dim(&self) -> usize {
        self.output.as_ref().map_or(self.xi0.len(), Vec::len)
    }
}

/// One follower.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AgentSpec {
    /// Dynamics.
    pub model: ModelSpec,
    /// Initial state x_i(0), length rn.
    pub x0: Vec<f64>,
    /// Desired displacement Δ_i from the leader (Assumption 6.3), length rn.
    pub displacement: Vec<f64>,
    /// Lower input bound (6.3), length of the applied input (1 for third-order, 4 for the UAV: u_F N, φ, θ, ψ rad).
    pub u_min: Vec<f64>,
    /// Upper input bound (6.3), same length as `u_min`.
    pub u_max: Vec<f64>,
}

/// Nominal weighted digraph, in one of two forms: dense, `adjacency[i][j] = a_ij > 0` means an
/// edge from follower j+1 to follower i+1; or sparse, `edges = [[j, i, a_ij], ...]` (agents from
/// 1), what `[generate]` writes (a dense 1000-agent matrix is 10⁶ numbers for every process to
/// read). `pinning[i] = b_i > 0` means follower i+1 hears the leader.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GraphSpec {
    /// 𝒜, M × M, zero diagonal, entries ≥ 0 (empty when `edges` is given).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub adjacency: Vec<Vec<f64>>,
    /// 𝒜 as `(from j, to i, a_ij)` triples, agents from 1 (empty when `adjacency` is given).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub edges: Vec<(usize, usize, f64)>,
    /// diag(ℬ), length M, entries ≥ 0.
    pub pinning: Vec<f64>,
}

/// Link-fault signals (6.4) applied in the receiving transport layer.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinksSpec {
    /// One entry per faulty edge; edges not listed keep their nominal weight (or follow `rule`).
    #[serde(default)]
    pub faults: Vec<LinkFaultSpec>,
    /// A fault applied to every edge not listed in `faults` ("every edge: 1 + 0.5 sin(t)·rand").
    /// Its `edge` field is ignored. Default none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rule: Option<LinkFaultSpec>,
}

/// ϑ(t) on one edge: a_ij^f(t) = a_ij + amplitude·sin(omega·t + phase)·rand(t) + bias.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkFaultSpec {
    /// `[from, to]`: follower numbers counted from 1, `from = 0` is the pinning edge of `to`.
    /// Required in `links.faults`; ignored in `links.rule`.
    #[serde(default)]
    pub edge: [usize; 2],
    /// Amplitude of the sinusoid, same unit as the weight. Default 0.
    #[serde(default)]
    pub amplitude: f64,
    /// Angular frequency, rad/s. Default 1.
    #[serde(default = "d_one")]
    pub omega: f64,
    /// Phase, rad. Default 0.
    #[serde(default)]
    pub phase: f64,
    /// Constant bias added to the weight. Default 0.
    #[serde(default)]
    pub bias: f64,
    /// How the seed's `rand([0, 1])` is realised. Default `held`.
    #[serde(default)]
    pub rand: RandSignal,
    /// Interval over which a random value is held or interpolated, s. Default 1.0.
    #[serde(default = "d_one")]
    pub rand_interval: f64,
}

pub(super) fn d_one() -> f64 {
    1.0
}

/// Realisations of `rand([0, 1])` in (6.78)-(6.79), (6.84)-(6.85). A value redrawn at every
/// integration step would have unbounded derivative and break Assumption 6.2.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RandSignal {
    /// A seeded uniform value in [0, 1] held for `rand_interval` seconds (piecewise constant).
    #[default]
    Held,
    /// Seeded uniform knots every `rand_interval` seconds, linearly interpolated (continuous, bounded derivative).
    Linear,
    /// rand ≡ 1: deterministic, for reproducible comparisons.
    One,
}

/// How an agent treats a neighbour's estimate between two communication ticks.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SampleHold {
    /// Zero-order hold: ξ̂_j(t) = ξ̂_j(t_k) over the tick. Leaves a steady lag of about |ξ̇₀|·comm_dt/2.
    Zoh,
    /// Model-based hold: ξ̂_j(t) = exp(Ŝ_i (t − t_k)) ξ̂_j(t_k), the receiver's own leader model
    /// (the pinned agent propagates ξ₀ with S₀, exactly). Ŝ_j and Δ̂_j are held.
    #[default]
    Model,
}

/// Observer gains and initial values. The seed gives no initial estimates: defaults are zeros with
/// c_S(0) = c_Δ(0) = 1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObserverSpec {
    /// c_ξ of (6.7), > 0.
    pub c_xi: f64,
    /// c_S(0) of (6.8), ≥ 1. Default 1.
    #[serde(default = "d_one")]
    pub c_s0: f64,
    /// c_Δ(0) of (6.11), ≥ 1. Default 1.
    #[serde(default = "d_one")]
    pub c_delta0: f64,
    /// ξ̂_i(0) for every agent, length rn. Default zeros.
    #[serde(default)]
    pub xi_hat0: Option<Vec<f64>>,
    /// Ŝ_i(0) for every agent, rn × rn rows. Default zeros.
    #[serde(default)]
    pub s_hat0: Option<Vec<Vec<f64>>>,
    /// Δ̂_i(0) for every agent, length rn. Default zeros.
    #[serde(default)]
    pub delta_hat0: Option<Vec<f64>>,
    /// RK4 sub-steps per communication tick. Default 2 (h = 5 ms at 10 ms ticks).
    #[serde(default = "d_substeps")]
    pub substeps: u32,
    /// Treatment of neighbours' values between ticks. Default `model`.
    #[serde(default)]
    pub hold: SampleHold,
}

fn d_substeps() -> u32 {
    2
}

/// Which law computes the applied input.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ControllerKind {
    /// Lyapunov-based MPC (6.14) with (6.15) as fallback.
    #[default]
    Lmpc,
    /// The feasible law (6.15) alone (the baseline).
    Fallback,
}

/// Local controller parameters (shared by all agents).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerSpec {
    /// Law in use. Default `lmpc`.
    #[serde(default)]
    pub kind: ControllerKind,
    /// Prediction horizon T, s, ≥ mpc_dt.
    pub horizon: f64,
    /// λ_{i,0..r−2} of the sliding variable (6.14b), length r − 1, > 0 (Chapter 6; Chapter 5's
    /// are `chapter5.lambda`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub lambda: Vec<f64>,
    /// Decay rate c_i of (6.14h) and (6.15c), > 0 (Chapter 6; Chapter 5's are `chapter5.c_zeta`).
    #[serde(default)]
    pub c: f64,
    /// Switching gain k_s of (6.15d), ≥ 0. Default 0 (see docs: sgn chatters under sample-and-hold).
    #[serde(default)]
    pub k_s: f64,
    /// diag(Q), length n, > 0.
    pub q: Vec<f64>,
    /// diag(R) on the applied input, length of the applied input, ≥ 0.
    pub r: Vec<f64>,
    /// Quadrature points per sampling interval for the cost integral (6.14a). Default 4.
    #[serde(default = "d_quad")]
    pub quadrature: u32,
    /// clarabel settings.
    #[serde(default)]
    pub solver: SolverSpec,
}

fn d_quad() -> u32 {
    4
}
