//! The world step: every follower's plant, the leader, the input each vehicle flies with, and
//! the world tick as it goes on the wire (header + measurements, sealed). The world process and
//! the in-process scheduler both drive this; neither has a plant or a leader of its own.
//!
//! Per tick k: [`WorldStep::tick`] gives `TickHeader{k, t_k, ξ₀(t_k)}` and every x_i(t_k); then
//! each agent is integrated over [t_k, t_{k+1}) with its command ([`WorldStep::apply`]), its last
//! input held where the lockstep does not wait for it ([`WorldStep::keep`], (6.16): the input is
//! held over δ), or `[degraded].missing_input` where its command is missing
//! ([`WorldStep::hold`], counted).

use swarm_core::leader::{LeaderModel, LinearLeader};
use swarm_core::model::Dynamics;
use swarm_core::plant::Plant;
use swarm_core::scenario::MissingInput;
use swarm_core::Scenario;
use swarm_msgs::{pack, Measurement, TickHeader, MAX_U};

use crate::actuator::{ActuatorStage, Ideal};

/// The world's message counters that ride in each tick header (the process run's; zero in
/// process).
#[derive(Debug, Clone, Copy, Default)]
pub struct WireCounters {
    /// Wall time of the previous tick, ns.
    pub wall_ns_prev: u64,
    /// Messages the world sent before this tick.
    pub sent: u64,
    /// Messages the world received.
    pub received: u64,
}

/// Plant, leader and applied inputs of every follower, behind the actuator stage `A`, with the
/// leader model `L`.
pub struct WorldStep<A: ActuatorStage = Ideal, L: LeaderModel = LinearLeader> {
    plant: Plant,
    actuators: A,
    /// The tick being integrated (the actuator stage may depend on it).
    tick: u64,
    leader: L,
    u_prev: Vec<[f64; MAX_U]>,
    /// What an agent without a command gets (`[degraded].missing_input`).
    missing: Vec<[f64; MAX_U]>,
    policy: MissingInput,
    comm_dt: f64,
    /// Inputs applied with the missing-input policy, summed over agents.
    pub held_inputs: u64,
}

impl WorldStep {
    /// Every follower at its `x0`, every input zero, the leader at ξ₀(0), healthy actuators.
    pub fn new(s: &Scenario) -> Self {
        WorldStep::with_actuators(s, Ideal)
    }
}

impl<A: ActuatorStage> WorldStep<A> {
    /// [`WorldStep::new`] with the actuator stage `actuators`.
    pub fn with_actuators(s: &Scenario, actuators: A) -> Self {
        WorldStep::with_leader(s, actuators, LinearLeader::new(&s.leader, s.timing.comm_dt))
    }
}

impl<A: ActuatorStage, L: LeaderModel> WorldStep<A, L> {
    /// [`WorldStep::with_actuators`] with the leader model `leader` (ticks of `timing.comm_dt`).
    pub fn with_leader(s: &Scenario, actuators: A, leader: L) -> Self {
        let hover = |a: &swarm_core::scenario::AgentSpec| {
            let u: Vec<f64> = a.u_min.iter().zip(&a.u_max).map(|(l, h)| 0.0f64.clamp(*l, *h)).collect();
            pack(&u)
        };
        WorldStep {
            plant: Plant::new(s),
            actuators,
            tick: 0,
            leader,
            u_prev: vec![[0.0; MAX_U]; s.n_agents()],
            missing: s.agents.iter().map(hover).collect(),
            policy: s.degraded.missing_input,
            comm_dt: s.timing.comm_dt,
            held_inputs: 0,
        }
    }

    /// Number of followers.
    pub fn n_agents(&self) -> usize {
        self.plant.states.len()
    }

    /// World tick k as it goes on the wire, sealed: header (time, ξ₀(t_k), the counters) and
    /// every agent's measurement (x_i(t_k), its input over the last tick). `shutdown` marks the
    /// header after the last tick.
    pub fn tick(&mut self, k: u64, shutdown: bool, counters: WireCounters) -> (TickHeader, Vec<Measurement>) {
        self.tick = k;
        let xi0 = self.leader.state_at_tick(k);
        let mut header = TickHeader {
            tick: k,
            t: k as f64 * self.comm_dt,
            wall_ns_prev: counters.wall_ns_prev,
            world_sent: counters.sent,
            world_received: counters.received,
            shutdown: u32::from(shutdown),
            n_agents: self.n_agents() as u32,
            nx: xi0.len() as u32,
            xi0: pack(xi0.as_slice()),
            seq: k,
            held_inputs: self.held_inputs,
            ..TickHeader::default()
        };
        let mut payload: Vec<Measurement> = self
            .plant
            .states
            .iter()
            .zip(&self.u_prev)
            .map(|(x, u)| Measurement { x: pack(x.as_slice()), u_prev: *u, checksum: 0 })
            .collect();
        header.seal(&mut payload);
        (header, payload)
    }

    /// Integrates agent `i` (0-based) over one tick with its command `u`, as the actuator stage
    /// delivers it.
    pub fn apply(&mut self, i: usize, u: &[f64; MAX_U]) {
        let nu = self.plant.models[i].nu();
        let mut applied = [0.0; MAX_U];
        self.actuators.actuate(i, self.tick, &u[..nu], &mut applied[..nu]);
        self.plant.advance_agent(i, &applied[..nu]);
        self.u_prev[i] = *u;
    }

    /// Integrates agent `i` with its last input: between sync ticks the lockstep does not wait
    /// for a command that cannot change.
    pub fn keep(&mut self, i: usize) {
        let u = self.u_prev[i];
        self.apply(i, &u);
    }

    /// Agent `i` has no command for this tick: counts it, and (when `advance`) integrates it
    /// with `[degraded].missing_input`.
    pub fn hold(&mut self, i: usize, advance: bool) {
        self.held_inputs += 1;
        if !advance {
            return;
        }
        let u = match self.policy {
            MissingInput::Last => self.u_prev[i],
            MissingInput::Hover => self.missing[i],
        };
        self.apply(i, &u);
    }

    /// States that went non-finite and were frozen.
    pub fn non_finite_states(&self) -> u64 {
        self.plant.non_finite_states
    }
}
