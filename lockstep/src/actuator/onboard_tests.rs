//! The onboard loop in the world step on the real scenario `configs/ch5.toml`: the 6-DOF plant,
//! Table 5.3's gains, the rotors with the seed's fault from tick 150 on UAV 1.

use std::path::Path;

use swarm_core::model::PlantModel;
use swarm_core::rotor::ARM_LENGTH;
use swarm_core::Scenario;
use swarm_msgs::{pack, Measurement, ONBOARD_RATE_ADD, ONBOARD_RATE_MULT, ONBOARD_ROTORS, ONBOARD_THRUST, ONBOARD_TORQUE};

use crate::actuator::RotorActuators;
use crate::{WireCounters, WorldStep};

/// UAV 1 level and at rest at (10, 2, 21).
const AT_REST: &str = "[10.0, 2.0, 21.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]";

fn ch5(overrides: &[(&str, &str)]) -> (Scenario, WorldStep<RotorActuators>) {
    let overrides: Vec<(String, String)> = overrides.iter().map(|(p, v)| (p.to_string(), v.to_string())).collect();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs/ch5.toml");
    let s = Scenario::from_file(&path, &overrides).expect("ch5 is valid");
    let w = WorldStep::from_scenario(&s).expect("valid rotors and loops");
    (s, w)
}

fn mass(s: &Scenario, i: usize) -> f64 {
    let PlantModel::SixDof(m) = PlantModel::new(s.agents[i].model) else { panic!("a 6-DOF plant") };
    m.mass
}

/// Flies ticks `ticks` with UAV 1's setpoint `setpoint(k)` (the others hover); returns UAV 1's
/// measurement at the end of each tick.
fn fly(
    w: &mut WorldStep<RotorActuators>,
    s: &Scenario,
    ticks: std::ops::Range<u64>,
    setpoint: impl Fn(u64) -> [f64; 4],
) -> Vec<Measurement> {
    let mut out = Vec::new();
    for k in ticks {
        w.tick(k, false, WireCounters::default());
        w.apply(0, &pack(&setpoint(k)));
        for i in 1..w.n_agents() {
            w.apply(i, &pack(&[mass(s, i) * 9.81, 0.0, 0.0, 0.0]));
        }
        out.push(w.tick(k + 1, false, WireCounters::default()).1[0]);
    }
    out
}

#[test]
fn a_level_hover_setpoint_keeps_a_vehicle_at_rest_still() {
    let (s, mut w) = ch5(&[("agents.0.x0", AT_REST)]);
    let hover = [mass(&s, 0) * 9.81, 0.0, 0.0, 0.0];
    let end = fly(&mut w, &s, 0..20, |_| hover);
    let x = &end.last().expect("20 ticks").x;
    let drift = ((x[0] - 10.0).powi(2) + (x[1] - 2.0).powi(2) + (x[2] - 21.0).powi(2)).sqrt();
    assert!(drift < 0.01, "drift {drift} m after 2 s: {x:?}");
    // The telemetry: the hover wrench delivered, four equal rotors, nominal estimates.
    let m = end.last().expect("20 ticks").onboard;
    assert!((m[ONBOARD_THRUST] - hover[0]).abs() < 1e-9 && m[ONBOARD_TORQUE].iter().all(|t| t.abs() < 1e-9), "{m:?}");
    assert!(m[ONBOARD_ROTORS].iter().all(|f| (f - hover[0] / 4.0).abs() < 1e-9), "{m:?}");
    assert!(m[ONBOARD_RATE_ADD].iter().all(|a| a.abs() < 1e-9) && (m[ONBOARD_RATE_MULT.start] - 0.043).abs() < 1e-9);
}

#[test]
fn a_tilted_setpoint_is_reached_within_half_a_second_at_2_ms() {
    let (s, mut w) = ch5(&[]);
    assert_eq!(w.onboard().vehicle(0).map(|l| (l.steps_per_sample, l.samples_per_tick)), Some((1, 50)));
    let end = fly(&mut w, &s, 0..5, |_| [mass(&s, 0) * 9.81, 0.05, 0.0, 0.0]);
    let phi = end[4].x[6];
    assert!((phi - 0.05).abs() < 2e-3, "φ(0.5 s) = {phi}");
    assert!(end[4].x[7].abs() < 1e-3 && end[4].x[8].abs() < 1e-3, "θ, ψ stay level: {:?}", &end[4].x[6..9]);
}

#[test]
fn under_the_seed_fault_the_additive_estimate_falls_and_the_rotors_carry_the_bias() {
    let (s, mut w) = ch5(&[]);
    let m = mass(&s, 0);
    let hover = [m * 9.81, 0.0, 0.0, 0.0];
    let before = fly(&mut w, &s, 0..150, |_| hover);
    let healthy = before.last().expect("150 ticks").onboard;
    assert!(healthy[ONBOARD_RATE_ADD].iter().all(|a| a.abs() < 1e-9), "no fault before tick 150: {healthy:?}");
    let after = fly(&mut w, &s, 150..180, |_| hover);
    let t = after.last().expect("30 ticks").onboard;
    assert!(t[ONBOARD_RATE_ADD.start] < 0.0, "ϑ̂⁰_ω,φ = {}", t[ONBOARD_RATE_ADD.start]);
    // F_j = 0.9·f^c_j + b_j with b = (1, 0, 0, 1) N and Σ f^c_j = u_F: the delivered total is
    // 0.9·m·g + 2 N (no rotor clipped at hover), the sum of the rotor telemetry.
    let rotors = &t[ONBOARD_ROTORS];
    assert!((rotors.iter().sum::<f64>() - t[ONBOARD_THRUST]).abs() < 1e-9, "{t:?}");
    assert!((t[ONBOARD_THRUST] - (0.9 * m * 9.81 + 2.0)).abs() < 1e-9, "F = {}", t[ONBOARD_THRUST]);
    // The commanded rotor thrusts f^c = (F − b)/0.9 ask a positive roll torque l(−f₁ + f₂ + f₃ − f₄)
    // that the +1 N on rotors 1 and 4 cancels: the delivered roll torque is near 0, the
    // commanded one near 2l/0.9 (the rate layer pushes against the bias).
    let fc: Vec<f64> = rotors.iter().zip([1.0, 0.0, 0.0, 1.0]).map(|(f, b)| (f - b) / 0.9).collect();
    let roll_cmd = ARM_LENGTH * (-fc[0] + fc[1] + fc[2] - fc[3]);
    assert!((roll_cmd - 2.0 * ARM_LENGTH / 0.9).abs() < 0.05, "commanded τ_φ = {roll_cmd}");
    assert!(t[ONBOARD_TORQUE.start].abs() < 0.05 && (rotors[0] - rotors[3]).abs() < 0.05, "{t:?}");
    let sat = w.saturation(0).expect("actuated");
    assert!(sat.seconds.is_finite() && sat.seconds <= 18.0 && sat.peak.is_finite(), "{sat:?}");
}

#[test]
fn at_a_20_ms_inner_period_setpoint_steps_stay_finite_and_inside_the_box() {
    let (s, mut w) = ch5(&[("chapter5.inner_period", "0.02")]);
    let inner = *w.onboard().vehicle(0).expect("UAV 1 has a loop");
    assert_eq!((inner.steps_per_sample, inner.samples_per_tick, inner.rate.adapt), (10, 5, true));
    let p = inner.rate.projection;
    assert!(p.mult_upper[0] < 2.0 * 0.043, "the box is lowered for 20 ms: {p:?}");
    let u_f = mass(&s, 0) * 9.81;
    let end = fly(&mut w, &s, 0..50, |k| [u_f, if k % 2 == 0 { 0.1 } else { -0.1 }, 0.0, 0.0]);
    for (k, m) in end.iter().enumerate() {
        assert!(m.x.iter().chain(&m.onboard).all(|v| v.is_finite()), "tick {k}: {m:?}");
        let (mult, add) = (&m.onboard[ONBOARD_RATE_MULT], &m.onboard[ONBOARD_RATE_ADD]);
        let inside = (0..3).all(|j| (p.mult_lower[j]..=p.mult_upper[j]).contains(&mult[j]) && add[j].abs() <= p.add_bound[j]);
        assert!(inside, "tick {k}: {mult:?} {add:?} outside {p:?}");
        assert!(m.x[6..9].iter().all(|a| a.abs() < 0.5), "tick {k}: attitude {:?}", &m.x[6..9]);
    }
    assert_eq!(w.non_finite_states(), 0);
}

#[test]
fn without_adaptation_the_estimates_stay_nominal_and_chapter_6_has_no_loop() {
    let (s, mut w) = ch5(&[("adaptation.enabled", "false")]);
    let end = fly(&mut w, &s, 150..160, |_| [mass(&s, 0) * 9.81, 0.0, 0.0, 0.0]);
    let t = end.last().expect("10 ticks").onboard;
    assert_eq!((t[ONBOARD_RATE_MULT.start], t[ONBOARD_RATE_ADD.start]), (0.043, 0.0));
    let ch6 = Scenario::from_toml_str(include_str!("../../../configs/ch6.toml"), &[]).expect("ch6");
    let mut w = WorldStep::from_scenario(&ch6).expect("no rotors");
    assert!((0..w.n_agents()).all(|i| w.onboard().vehicle(i).is_none()));
    let (_, measured) = w.tick(0, false, WireCounters::default());
    assert!(measured.iter().all(|m| m.onboard == [0.0; swarm_msgs::MAX_ONBOARD]));
}
