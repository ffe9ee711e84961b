//! What a 6-DOF quadrotor's row adds to `timeseries.csv` (Chapter 5, the columns
//! `swarm_record::columns::timeseries::SIX_DOF`): the leader-relative position error, what the
//! rotors delivered, every adaptive estimate next to its true post-fault value, and the
//! aggregates of `summary.json` (rotor saturation, the peak error after each actuator fault and
//! when it returns within [`RETURN_BAND`]).
//!
//! True values (spec §2.4, §2.7 with its correction (a)), for the fault ϑ in force at t_k
//! (`RotorFault::vehicle_level`; healthy: ϑ_cl = ϑ_cr = 1, no bias):
//! ϑ_ζ = m/ϑ_cl, ϑ⁰_ζ = m⁻¹ r(η) ϑ_F0, ϑ_ω = (Jxx/ϑ_cl, Jyy/ϑ_cl, Jzz/ϑ_cr), ϑ⁰_ω = J⁻¹ ϑ_τ0;
//! under `[[disturbances]]` m is the vehicle's mass at t_k and ϑ⁰_ζ gains the external force
//! d(t_k)/m (both act on v̇ as the additive parameter does).

use swarm_core::environment::Environment;
use swarm_core::model::sixdof::thrust_axis;
use swarm_core::rotor::{Mixer, RotorFault};
use swarm_core::scenario::ModelSpec;
use swarm_core::Scenario;
use swarm_msgs::{Measurement, ONBOARD_RATE_ADD, ONBOARD_RATE_MULT, ONBOARD_ROTORS, ONBOARD_SAT_TIME, ONBOARD_THRUST, ONBOARD_TORQUE};

/// ‖ζᵢ − ζ₀ − Δᵢ₀‖ band that counts as recovered after an actuator fault, m.
pub const RETURN_BAND: f64 = 0.1;

/// Saturation is counted from this time on in `rotor_saturation_after_2s` (the bound).
const SETTLED: f64 = 2.0;

/// One actuator fault's effect on an agent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FaultResponse {
    /// Start of the fault window, s.
    pub t_fault: f64,
    /// Largest pos_err from the fault's start on, m.
    pub peak_pos_err: f64,
    /// When pos_err last entered the band [0, RETURN_BAND] after the peak, s (None: it never did).
    pub returned_at: Option<f64>,
}

/// A 6-DOF agent's aggregates.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SixDofStats {
    /// Time any rotor spent at its clip over the run, s.
    pub rotor_saturation_s: f64,
    /// The same from t = 2 s on.
    pub rotor_saturation_after_2s: f64,
    /// Smallest total thrust delivered after t = 0, N.
    pub thrust_min: f64,
    /// Largest total thrust delivered, N.
    pub thrust_max: f64,
    /// One per actuator fault on this agent, in the order they began.
    pub faults: Vec<FaultResponse>,
}

/// One row's inputs to a 6-DOF vehicle's cells.
#[derive(Debug, Clone, Copy)]
pub(super) struct SixDofRow<'a> {
    /// t_k, s.
    pub t: f64,
    /// The state (ζ, v, η, ω).
    pub x: &'a [f64],
    /// The leader (ζ₀, v₀).
    pub xi0: &'a [f64],
    /// Δᵢ.
    pub delta: &'a [f64],
    /// The world's measurement (its onboard telemetry).
    pub m: &'a Measurement,
    /// The agent's outer estimates (ϑ̂_ζ, ϑ̂⁰_ζ, ϑ̂ᵃ_ζ), where its payload carries them.
    pub outer: Option<[f64; 7]>,
    /// The agent's rotation estimates (Θ̂_η, ϑ̂⁰_η), where its payload carries them (else the
    /// onboard loop's ϑ̂_ω, ϑ̂⁰_ω from the world's telemetry).
    pub inner: Option<[f64; 6]>,
    /// The rotor fault the world flies it with over [t_k, t_{k+1}).
    pub fault: Option<&'a RotorFault>,
}

/// What the rows know about one 6-DOF vehicle: its parameters and whether a fault was in force.
#[derive(Debug, Clone)]
pub(super) struct SixDofTruth {
    mass: f64,
    inertia: [f64; 3],
    mixer: Option<Mixer>,
    /// The vehicle's environment (mass loss, gusts) and its index in it.
    environment: Environment,
    index: usize,
    /// Whether an actuator fault was in force at the last row (a new one starts a response).
    faulty: bool,
    /// The cumulative saturation time at t = 2 s.
    saturated_at_settled: f64,
    pub stats: SixDofStats,
}

impl SixDofTruth {
    /// Agent `i`'s (0-based) truth, None when it is not a 6-DOF vehicle.
    pub fn new(scenario: &Scenario, i: usize) -> Option<SixDofTruth> {
        let ModelSpec::Quadrotor6Dof { mass, inertia, arm, kappa, .. } = scenario.agents[i].model else { return None };
        Some(SixDofTruth {
            mass: mass.unwrap_or(f64::NAN),
            inertia: inertia.unwrap_or([f64::NAN; 3]),
            mixer: Mixer::new(arm, kappa).ok(),
            environment: Environment::from_scenario(scenario),
            index: i,
            faulty: false,
            saturated_at_settled: 0.0,
            stats: SixDofStats { thrust_min: f64::INFINITY, thrust_max: f64::NEG_INFINITY, ..SixDofStats::default() },
        })
    }

    /// The columns of `SIX_DOF` for one row; the fault is the world's own schedule
    /// (`RotorActuators::fault_at`), so the true values are those of the fault it flies.
    /// Updates the aggregates.
    pub fn cells(&mut self, row: &SixDofRow<'_>) -> Vec<Option<f64>> {
        let SixDofRow { t, x, xi0, delta, m, outer, inner, fault } = *row;
        let pos_err = (0..3).map(|c| (x[c] - xi0[c] - delta[c]).powi(2)).sum::<f64>().sqrt();
        let ob = &m.onboard;
        let (cl, cr, bias) = self.vehicle_level(fault);
        if fault.is_some() && !self.faulty {
            self.stats.faults.push(FaultResponse { t_fault: t, peak_pos_err: 0.0, returned_at: None });
        }
        self.faulty = fault.is_some();
        let r = thrust_axis(&x[6..9]);
        let env = self.environment.at(self.index, t);
        let mass = self.mass * env.mass_factor;
        let j = self.inertia;
        let mut cells = vec![Some(pos_err), Some(ob[ONBOARD_THRUST])];
        cells.extend(ob[ONBOARD_ROTORS].iter().map(|v| Some(*v)));
        cells.push(Some(ob[ONBOARD_SAT_TIME]));
        cells.extend(ob[ONBOARD_TORQUE].iter().map(|v| Some(*v)));
        let outer = outer.map_or([None; 7], |o| o.map(Some));
        cells.push(outer[0]);
        cells.push(Some(mass / cl));
        cells.extend_from_slice(&outer[1..4]);
        // Only a disturbed vehicle adds its force (−0.0 + 0.0 would change the printed cells).
        let disturbed = self.environment.acts_on(self.index);
        cells.extend((0..3).map(|c| Some(if disturbed { r[c] * bias[0] + env.force[c] } else { r[c] * bias[0] } / mass)));
        cells.extend_from_slice(&outer[4..7]);
        let (rate_mult, rate_add) = match inner {
            Some(e) => ([e[0], e[1], e[2]], [e[3], e[4], e[5]]),
            None => (std::array::from_fn(|c| ob[ONBOARD_RATE_MULT][c]), std::array::from_fn(|c| ob[ONBOARD_RATE_ADD][c])),
        };
        cells.extend(rate_mult.map(Some));
        cells.extend([j[0] / cl, j[1] / cl, j[2] / cr].map(Some));
        cells.extend(rate_add.map(Some));
        cells.extend((0..3).map(|c| Some(bias[1 + c] / j[c])));
        self.aggregate(t, pos_err, ob[ONBOARD_THRUST], ob[ONBOARD_SAT_TIME]);
        cells
    }

    /// `saturated`: the cumulative saturation time at t.
    fn aggregate(&mut self, t: f64, pos_err: f64, thrust: f64, saturated: f64) {
        let st = &mut self.stats;
        if t <= SETTLED + 1e-9 {
            self.saturated_at_settled = saturated;
        }
        st.rotor_saturation_s = saturated;
        st.rotor_saturation_after_2s = saturated - self.saturated_at_settled;
        if t > 0.0 {
            st.thrust_min = st.thrust_min.min(thrust);
            st.thrust_max = st.thrust_max.max(thrust);
        }
        for f in st.faults.iter_mut() {
            if pos_err > f.peak_pos_err || pos_err.is_nan() {
                f.peak_pos_err = pos_err;
            }
            match (pos_err <= RETURN_BAND, f.returned_at) {
                (true, None) => f.returned_at = Some(t),
                (false, Some(_)) => f.returned_at = None,
                _ => {}
            }
        }
    }

    /// (ϑ_cl, ϑ_cr, ϑ_τ0) of `fault` (a common LOE; a per-rotor one reports rotor 1's).
    fn vehicle_level(&self, fault: Option<&RotorFault>) -> (f64, f64, [f64; 4]) {
        let (Some(f), Some(mixer)) = (fault, self.mixer) else { return (1.0, 1.0, [0.0; 4]) };
        match f.vehicle_level(&mixer) {
            Some(v) => (v.thrust_effectiveness, v.torque_effectiveness, v.bias),
            None => (f.thrust_effectiveness[0], f.torque_effectiveness[0], [f.bias.iter().sum(), 0.0, 0.0, 0.0]),
        }
    }
}
