//! The world's plant: every follower integrated with RK4 at `world_dt`, inputs held over a tick.
//! A vehicle with `[[disturbances]]` gets the environment's force and mass at the start of each
//! world step (held over the step).

use nalgebra::DVector;

use crate::environment::Environment;
use crate::integrate::{rk4_in_place, Rk4Work};
use crate::model::{Dynamics, PlantModel};
use crate::scenario::Scenario;

/// All followers' true states.
#[derive(Debug, Clone)]
pub struct Plant {
    /// Dynamics of each follower (agent i at index i − 1).
    pub models: Vec<PlantModel>,
    /// True state x_i of each follower (agent i at index i − 1).
    pub states: Vec<DVector<f64>>,
    world_dt: f64,
    steps_per_tick: u64,
    /// States that went non-finite and were frozen (checkpoint counter).
    pub non_finite_states: u64,
    work: Rk4Work,
    environment: Environment,
    /// t_k of the tick being integrated, s, and each vehicle's time integrated into it.
    tick_start: f64,
    elapsed: Vec<f64>,
}

impl Plant {
    /// Every follower at its `x0`, integrated at the scenario's `world_dt`.
    pub fn new(scenario: &Scenario) -> Self {
        Plant {
            models: scenario.agents.iter().map(|a| PlantModel::new(a.model)).collect(),
            states: scenario.agents.iter().map(|a| DVector::from_column_slice(&a.x0)).collect(),
            world_dt: scenario.timing.world_dt,
            steps_per_tick: scenario.world_steps_per_tick().max(1),
            non_finite_states: 0,
            work: Rk4Work::default(),
            environment: Environment::from_scenario(scenario),
            tick_start: 0.0,
            elapsed: vec![0.0; scenario.n_agents()],
        }
    }

    /// The next integrations start at t_k = `t` (the world calls this every tick).
    pub fn begin_tick(&mut self, t: f64) {
        self.tick_start = t;
        self.elapsed.iter_mut().for_each(|e| *e = 0.0);
    }

    /// Integrates agent `i` (0-based) over one communication tick with applied input `u` held.
    pub fn advance_agent(&mut self, i: usize, u: &[f64]) {
        self.advance_agent_steps(i, self.steps_per_tick, u);
    }

    /// Integrates agent `i` over `steps` world steps with applied input `u` held (an onboard
    /// loop samples several times within a tick); a non-finite result is counted and dropped.
    pub fn advance_agent_steps(&mut self, i: usize, steps: u64, u: &[f64]) {
        let model = self.models[i];
        // The applied input is held over the steps, so its virtual input is computed once.
        let v = model.to_virtual(u);
        let mut x = self.states[i].clone();
        if self.environment.acts_on(i) {
            self.advance_disturbed(i, steps, v.as_slice(), &mut x);
        } else {
            for _ in 0..steps {
                rk4_in_place(x.as_mut_slice(), self.world_dt, &mut self.work, |_, z, out| model.rhs_virtual_into(z, v.as_slice(), out));
            }
        }
        if x.iter().all(|v| v.is_finite()) {
            self.states[i] = x;
        } else {
            self.non_finite_states += 1;
        }
    }

    /// A 6-DOF vehicle under its environment: each world step with the mass m(t) and the
    /// external force d(t) (earth frame, on v̇) of its start.
    fn advance_disturbed(&mut self, i: usize, steps: u64, v: &[f64], x: &mut DVector<f64>) {
        for _ in 0..steps {
            let c = self.environment.at(i, self.tick_start + self.elapsed[i]);
            let model = match self.models[i] {
                PlantModel::SixDof(mut m) => {
                    m.mass *= c.mass_factor;
                    PlantModel::SixDof(m)
                }
                other => other,
            };
            let mass = match model {
                PlantModel::SixDof(m) => m.mass,
                PlantModel::Follower(_) => f64::INFINITY,
            };
            rk4_in_place(x.as_mut_slice(), self.world_dt, &mut self.work, |_, z, out| {
                model.rhs_virtual_into(z, v, out);
                for k in 0..3 {
                    out[3 + k] += c.force[k] / mass;
                }
            });
            self.elapsed[i] += self.world_dt;
        }
    }
}
