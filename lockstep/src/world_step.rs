//! The world step: every follower's plant, the leader, the input each vehicle flies with, and
//! the world tick as it goes on the wire (header + measurements, sealed). The world process and
//! the in-process scheduler both drive this; neither has a plant or a leader of its own.
//!
//! Per tick k: [`WorldStep::tick`] gives `TickHeader{k, t_k, ξ₀(t_k)}` and every x_i(t_k); then
//! each agent is integrated over [t_k, t_{k+1}) with its command ([`WorldStep::apply`]), its last
//! input held where the lockstep does not wait for it ([`WorldStep::keep`], (6.16): the input is
//! held over δ), or `[degraded].missing_input` where its command is missing
//! ([`WorldStep::hold`], counted). A vehicle with an onboard loop (Chapter 5) takes its command as
//! the loop's setpoint: the loop and the actuator stage are sampled every h_in within the tick,
//! each sample's delivered wrench held over its h_in/world_dt world steps.

use swarm_core::leader::{LeaderModel, LinearLeader};
use swarm_core::model::Dynamics;
use swarm_core::plant::Plant;
use swarm_core::scenario::MissingInput;
use swarm_core::Scenario;
use swarm_msgs::{pack, Measurement, TickHeader, MAX_U};

use crate::actuator::{ActuatorStage, Ideal, OnboardLoops, RotorActuators, RotorStageError, SaturationTotal};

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
    /// The onboard loops ahead of the actuator stage (none outside Chapter 5).
    onboard: OnboardLoops,
    actuators: A,
    /// The tick being integrated (the actuator stage may depend on it).
    tick: u64,
    leader: L,
    u_prev: Vec<[f64; MAX_U]>,
    /// The wrench the rotors last delivered to a vehicle without an onboard loop (Chapter 4),
    /// for its telemetry; None for a vehicle without rotors or with a loop.
    delivered: Vec<Option<[f64; 4]>>,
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

impl WorldStep<RotorActuators> {
    /// The world of a validated scenario with the actuator stage its models and `[[faults]]`
    /// ask for ([`RotorActuators::from_scenario`]: 6-DOF quadrotors fly through their rotors and
    /// actuator faults, every other vehicle receives its command) and, with `[chapter5]`, each
    /// 6-DOF quadrotor's onboard loop ([`OnboardLoops::from_scenario`]). Every scheduler builds
    /// its world with this one function, so they fly the same inputs.
    pub fn from_scenario(s: &Scenario) -> Result<Self, RotorStageError> {
        let mut world = WorldStep::with_actuators(s, RotorActuators::from_scenario(s)?);
        world.onboard = OnboardLoops::from_scenario(s)?;
        Ok(world)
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
        // Zero is hover for every model of the form (6.1) (the UAV's u_F is the deviation from
        // m·g); a 6-DOF quadrotor's command (a wrench, or the onboard loop's setpoint) holds
        // F = m·g level.
        let hover = |a: &swarm_core::scenario::AgentSpec| {
            let level = match swarm_core::model::PlantModel::new(a.model) {
                swarm_core::model::PlantModel::SixDof(m) => m.hover_thrust(),
                swarm_core::model::PlantModel::Follower(_) => 0.0,
            };
            let u: Vec<f64> =
                a.u_min.iter().zip(&a.u_max).enumerate().map(|(c, (l, h))| if c == 0 { level } else { 0.0 }.clamp(*l, *h)).collect();
            pack(&u)
        };
        WorldStep {
            plant: Plant::new(s),
            onboard: OnboardLoops::none(),
            actuators,
            tick: 0,
            leader,
            u_prev: vec![[0.0; MAX_U]; s.n_agents()],
            delivered: vec![None; s.n_agents()],
            missing: s.agents.iter().map(hover).collect(),
            policy: s.degraded.missing_input,
            comm_dt: s.timing.comm_dt,
            held_inputs: 0,
        }
    }

    /// The actuator stage (its logs, its faults).
    pub fn actuators(&self) -> &A {
        &self.actuators
    }

    /// Vehicle i's onboard telemetry at t_k: its loop's, with the rotors' saturation so far.
    /// A vehicle flown directly through its rotors reports its rotors, its delivered wrench and
    /// their saturation the same way.
    fn telemetry(&self, i: usize) -> [f64; swarm_msgs::MAX_ONBOARD] {
        let mut t = self.onboard.telemetry(i);
        if let (Some(w), Some(rotors)) = (self.delivered[i], self.actuators.rotor_thrusts(i)) {
            t[swarm_msgs::ONBOARD_ROTORS].copy_from_slice(&rotors);
            t[swarm_msgs::ONBOARD_THRUST] = w[0];
            t[swarm_msgs::ONBOARD_TORQUE].copy_from_slice(&w[1..]);
        }
        let rotors_flown = self.onboard.vehicle(i).is_some() || self.delivered[i].is_some();
        if let Some(sat) = self.saturation(i).filter(|_| rotors_flown) {
            t[swarm_msgs::ONBOARD_SAT_TIME] = sat.seconds;
            t[swarm_msgs::ONBOARD_SAT_PEAK] = sat.peak;
        }
        t
    }

    /// Vehicle `i`'s rotor clipping so far: time with some rotor clipped (s) and the deepest cut
    /// (N); `None` before its first actuation or without rotors. An actuation lasts one inner
    /// sample of its onboard loop, else one tick.
    pub fn saturation(&self, i: usize) -> Option<SaturationTotal> {
        let period = self.onboard.vehicle(i).map_or(self.comm_dt, |l| l.period);
        self.actuators.saturation_total(i, period)
    }

    /// The onboard loops (their estimates, their schedule).
    pub fn onboard(&self) -> &OnboardLoops {
        &self.onboard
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
        self.plant.begin_tick(k as f64 * self.comm_dt);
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
            .enumerate()
            .map(|(i, (x, u))| Measurement { x: pack(x.as_slice()), u_prev: *u, onboard: self.telemetry(i), checksum: 0 })
            .collect();
        header.seal(&mut payload);
        (header, payload)
    }

    /// Integrates agent `i` (0-based) over one tick with its command `u`, as the actuator stage
    /// delivers it.
    pub fn apply(&mut self, i: usize, u: &[f64; MAX_U]) {
        if self.onboard.vehicle(i).is_some() {
            self.fly_onboard(i, u);
        } else {
            let nu = self.plant.models[i].nu();
            let mut applied = [0.0; MAX_U];
            self.actuators.actuate(i, self.tick, &u[..nu], &mut applied[..nu]);
            self.plant.advance_agent(i, &applied[..nu]);
            if nu == 4 && self.actuators.rotor_thrusts(i).is_some() {
                self.delivered[i] = Some([applied[0], applied[1], applied[2], applied[3]]);
            }
        }
        self.u_prev[i] = *u;
    }

    /// Vehicle `i` over one tick with its onboard loop: the setpoint `u` held, every inner
    /// sample the loop's wrench command from the true state, through the actuator stage, held
    /// over the sample's world steps.
    fn fly_onboard(&mut self, i: usize, u: &[f64; MAX_U]) {
        let Some(inner) = self.onboard.vehicle_mut(i) else { return };
        let setpoint = [u[0], u[1], u[2], u[3]];
        for _ in 0..inner.samples_per_tick {
            let command = inner.sample(&setpoint, self.plant.states[i].as_slice());
            let mut applied = [0.0; 4];
            self.actuators.actuate(i, self.tick, &command, &mut applied);
            inner.record(&applied, self.actuators.rotor_thrusts(i));
            self.plant.advance_agent_steps(i, inner.steps_per_sample, &applied);
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    const HOVER: &str = include_str!("../../core/tests/fixtures/six_dof_hover.toml");

    /// The fixture's two 6-DOF quadrotors (the world's validation only: Chapter 6's law refuses
    /// them), UAV 1 with the seed's rotor fault from t = 15 s (tick 150 at comm_dt = 0.1 s).
    fn world(overrides: &[(&str, &str)]) -> WorldStep<RotorActuators> {
        let overrides: Vec<(String, String)> = overrides.iter().map(|(p, v)| (p.to_string(), v.to_string())).collect();
        let s = Scenario::parse_toml(HOVER, &overrides).and_then(Scenario::resolve_world).expect("a valid world");
        WorldStep::from_scenario(&s).expect("valid rotors")
    }

    /// Each agent's state at tick k + 1 after flying the hover wrench (F = m·g, τ = 0) from k.
    fn hover_tick<A: ActuatorStage>(w: &mut WorldStep<A>, k: u64) -> Vec<Vec<f64>> {
        w.tick(k, false, WireCounters::default());
        for (i, mass) in [2.62, 2.65].into_iter().enumerate() {
            w.apply(i, &pack(&[mass * 9.81, 0.0, 0.0, 0.0]));
        }
        let (_, measured) = w.tick(k + 1, false, WireCounters::default());
        measured.iter().map(|m| m.x[..12].to_vec()).collect()
    }

    #[test]
    fn the_scenario_s_actuator_fault_changes_the_delivered_wrench_at_its_tick() {
        let mut w = world(&[]);
        assert!(w.actuators().fault_at(0, 149).is_none() && w.actuators().fault_at(0, 150).is_some());
        for k in 0..149 {
            hover_tick(&mut w, k);
        }
        // Healthy through tick 149: attitude and rates stay at zero (the rotors round M_nom·M_nom⁻¹).
        let before = hover_tick(&mut w, 149);
        assert!(before[0][6..].iter().all(|v| v.abs() < 1e-9), "{:?}", before[0]);
        // Tick 150, UAV 1: τ_φ = −2l = −0.60972 N·m (spec §1.3), so p(t₁₅₁) = −0.60972/0.043·0.1 s
        // (q = r = 0 keep ω × Jω = 0); the thrust 0.9·m·g + 2 N = 25.132 N < m·g lets it sink
        // at about (25.132/2.62 − 9.81) m/s² (less as it rolls).
        let after = hover_tick(&mut w, 150);
        let p = -0.60972 / 0.043 * 0.1;
        assert!((after[0][9] - p).abs() < 1e-9, "p = {} vs {p}", after[0][9]);
        let sink = (25.13198 / 2.62 - 9.81) * 0.1;
        assert!((after[0][5] - before[0][5] - sink).abs() < 1e-3, "v_z {} → {} vs {sink}", before[0][5], after[0][5]);
        // UAV 2 is healthy.
        assert!(after[1][6..].iter().all(|v| v.abs() < 1e-9), "{:?}", after[1]);
        assert_eq!(w.actuators().saturation(0).map(|l| l.ticks), Some(151));
    }

    #[test]
    fn a_6dof_vehicle_without_a_command_gets_the_hover_policy_s_level_thrust() {
        let mut w = world(&[("degraded.missing_input", "\"hover\"")]);
        w.tick(0, false, WireCounters::default());
        w.hold(0, true);
        w.apply(1, &pack(&[2.65 * 9.81, 0.0, 0.0, 0.0]));
        let (_, measured) = w.tick(1, false, WireCounters::default());
        // Both hover: F = m·g level keeps v_z at 0 (a zero command would free-fall at −g·0.1 s).
        for m in &measured[..2] {
            assert!(m.x[5].abs() < 1e-9, "v_z = {}", m.x[5]);
        }
        assert_eq!(w.held_inputs, 1);
    }

    #[test]
    fn a_window_that_ends_heals_the_rotors_and_no_fault_flies_healthy() {
        let w = world(&[("faults.0.window", "[15.0, 16.0]")]);
        assert!(w.actuators().fault_at(0, 159).is_some() && w.actuators().fault_at(0, 160).is_none());
        let mut w = world(&[("faults.0.target.agent", "2")]);
        assert!(w.actuators().fault_at(0, 150).is_none() && w.actuators().fault_at(1, 150).is_some());
        // A vehicle's healthy rotors deliver its command, to rounding (M_nom·M_nom⁻¹).
        let typed = Scenario::parse_toml(HOVER, &[]).and_then(Scenario::resolve_world).expect("a valid world");
        let mut healthy = WorldStep::with_actuators(&typed, Ideal);
        for k in 0..150 {
            hover_tick(&mut w, k);
            hover_tick(&mut healthy, k);
        }
        let (a, b) = (hover_tick(&mut w, 150), hover_tick(&mut healthy, 150));
        assert!(a[0].iter().zip(&b[0]).all(|(x, y)| (x - y).abs() < 1e-9), "{:?} vs {:?}", a[0], b[0]);
        assert!((a[1][9] + 0.60972 / 0.046 * 0.1).abs() < 1e-9, "UAV 2 faulty: p = {}", a[1][9]);
    }
}
