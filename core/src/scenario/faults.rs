//! `[[faults]]`: the typed fault plan of a run (issue 3). Link faults are applied by the receiving
//! transport layer, process faults by the coordinator, actuator faults by the world's actuator
//! stage; the observer and MPC never read this.

use serde::{Deserialize, Serialize};

use super::RandSignal;

/// One fault: what it hits, when, and how.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FaultSpec {
    /// `{ edge = [from, to] }` (from = 0: pinning edge), `{ agent = i }` or `{ all_edges = true }`.
    pub target: FaultTarget,
    /// `[start, end]` in simulated seconds; default the whole run. Process faults use `start`.
    #[serde(default)]
    pub window: Option<[f64; 2]>,
    /// The fault itself.
    pub fault: FaultKind,
}

/// What a fault hits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum FaultTarget {
    /// The edge `[from, to]`; from = 0 is the pinning edge of `to`.
    Edge([usize; 2]),
    /// Agent i: every edge into or out of it, or its process.
    Agent(usize),
    /// Every edge when `true`.
    AllEdges(bool),
}

/// Kinds of faults.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind", deny_unknown_fields)]
pub enum FaultKind {
    /// The seed's weight fault (6.4): ϑ(t) = amplitude·sin(omega·t + phase)·rand(t) + bias.
    /// Sign-preserving (Assumption 6.2) unless `allow_sign_flip`, which warns.
    Weight {
        /// Amplitude of the sinusoid, same unit as the weight. Default 0.
        #[serde(default)]
        amplitude: f64,
        /// Angular frequency, rad/s. Default 1.
        #[serde(default = "d_one")]
        omega: f64,
        /// Phase, rad. Default 0.
        #[serde(default)]
        phase: f64,
        /// Constant bias added to the weight. Default 0.
        #[serde(default)]
        bias: f64,
        /// How the seed's `rand([0, 1])` is realised. Default `held`.
        #[serde(default)]
        rand: RandSignal,
        /// Interval over which a random value is held or interpolated, s. Default 1.
        #[serde(default = "d_one")]
        rand_interval: f64,
        /// Accept a weight that may change sign (breaks Assumption 6.2). Default false.
        #[serde(default)]
        allow_sign_flip: bool,
    },
    /// Bernoulli loss: each message lost with probability `p`.
    Drop {
        /// Loss probability of each message, in [0, 1].
        p: f64,
    },
    /// Gilbert–Elliott bursty loss: good/bad states with per-tick switching probabilities and
    /// a loss probability in each state.
    BurstDrop {
        /// Per-tick probability of switching from the good to the bad state.
        p_good_to_bad: f64,
        /// Per-tick probability of switching from the bad to the good state.
        p_bad_to_good: f64,
        /// Loss probability in the good state. Default 0.
        #[serde(default)]
        loss_good: f64,
        /// Loss probability in the bad state. Default 1.
        #[serde(default = "d_one")]
        loss_bad: f64,
    },
    /// Bit flips in the received bytes, each message with probability `p`; `bits` flips per hit.
    Corrupt {
        /// Probability that a message is hit.
        p: f64,
        /// Bits flipped per hit. Default 1.
        #[serde(default = "d_bits")]
        bits: u32,
    },
    /// Delivery `ticks` late, plus a seeded extra 0..=`jitter` ticks (reordering when > 0).
    Delay {
        /// Fixed delay, ticks.
        ticks: u32,
        /// Largest extra delay, ticks. Default 0.
        #[serde(default)]
        jitter: u32,
    },
    /// The link repeats its last delivered message.
    Stuck,
    /// Edges cut.
    Partition,
    /// SIGKILL the agent at the window's start.
    Crash,
    /// The agent stops answering at the window's start (SIGSTOP).
    Hang,
    /// Respawn a crashed agent at the window's start.
    Restart,
    /// A rotor fault (2.8)–(2.10) of a vehicle with rotors (`quadrotor_6dof`) over the window
    /// (default the whole run; an end at or past `duration` lasts to the end): rotor j delivers
    /// (1 − ρ_j)·f^c_j + b_j (ρ = `loss`, b = `bias`), its drag moment losing the same share.
    Actuator {
        /// Loss of effectiveness ρ_j ∈ [0, 1) of each rotor (0.1 = 10 %). Default 0.
        #[serde(default)]
        loss: [f64; 4],
        /// Thrust bias b_j of each rotor, N. Default 0.
        #[serde(default)]
        bias: [f64; 4],
    },
    /// Chapter 3's actuator fault (3.3) of a vehicle without rotors over the window (default
    /// the whole run): it receives u = Θ⁻¹u_c + ϑ⁰, Θ = diag(`theta`), ϑ⁰ = `offset` (one entry
    /// per input channel), `theta` read per `reading`.
    Input {
        /// Θ's diagonal (Chapter 3's inverse efficiency under the default reading), > 0.
        theta: Vec<f64>,
        /// ϑ⁰, the additive part, per channel. Default zeros.
        #[serde(default)]
        offset: Vec<f64>,
        /// How `theta` is read. Default `literal` (spec §4.3, D3.10).
        #[serde(default, skip_serializing_if = "super::FaultReading::is_default")]
        reading: super::FaultReading,
    },
}

fn d_one() -> f64 {
    1.0
}
fn d_bits() -> u32 {
    1
}

impl FaultKind {
    /// Faults that act on links (the rest act on processes).
    pub fn is_link_fault(&self) -> bool {
        !matches!(self, FaultKind::Crash | FaultKind::Hang | FaultKind::Restart | FaultKind::Actuator { .. } | FaultKind::Input { .. })
    }

    /// The rotors' state under an actuator fault (`None` for any other kind): effectiveness
    /// 1 − loss on thrust and drag moment, the bias per rotor.
    pub fn rotor_fault(&self) -> Option<crate::rotor::RotorFault> {
        let FaultKind::Actuator { loss, bias } = self else { return None };
        let effectiveness = loss.map(|l| 1.0 - l);
        Some(crate::rotor::RotorFault { thrust_effectiveness: effectiveness, torque_effectiveness: effectiveness, bias: *bias })
    }

    /// The input fault of a `kind = "input"` entry (`None` for any other kind).
    pub fn input_fault(&self) -> Option<super::InputFault> {
        let FaultKind::Input { theta, offset, reading } = self else { return None };
        let offset = if offset.is_empty() { vec![0.0; theta.len()] } else { offset.clone() };
        Some(super::InputFault::new(theta, &offset, *reading))
    }

    /// snake_case name, as the `kind` of the TOML table.
    pub fn name(&self) -> &'static str {
        match self {
            FaultKind::Weight { .. } => "weight",
            FaultKind::Drop { .. } => "drop",
            FaultKind::BurstDrop { .. } => "burst_drop",
            FaultKind::Corrupt { .. } => "corrupt",
            FaultKind::Delay { .. } => "delay",
            FaultKind::Stuck => "stuck",
            FaultKind::Partition => "partition",
            FaultKind::Crash => "crash",
            FaultKind::Hang => "hang",
            FaultKind::Restart => "restart",
            FaultKind::Actuator { .. } => "actuator",
            FaultKind::Input { .. } => "input",
        }
    }
}

/// How the system degrades (issue 3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DegradedSpec {
    /// A neighbour's last good sample is used until it is this many ticks old, then the edge is
    /// left out of the consensus terms until fresh data returns. Default 20 (0.2 s at 10 ms).
    #[serde(default = "d_stale")]
    pub staleness_ticks: u64,
    /// What the world applies when an agent misses the tick deadline. Default `last`.
    #[serde(default)]
    pub missing_input: MissingInput,
}

fn d_stale() -> u64 {
    20
}

impl Default for DegradedSpec {
    fn default() -> Self {
        DegradedSpec { staleness_ticks: d_stale(), missing_input: MissingInput::default() }
    }
}

/// The world's input for an agent that did not answer in time.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MissingInput {
    /// Hold the agent's last input.
    #[default]
    Last,
    /// Apply the hover input (zero deviation: u = 0 clipped to the bounds).
    Hover,
}
