//! The rotor stage on its own: fault windows, the delivered wrench, the clip log.

use super::*;
use swarm_core::model::{Dynamics, SixDof};
use swarm_core::rotor::{ARM_LENGTH, THRUST_BOUND};

const DT: f64 = 0.1;

fn parts() -> (Mixer, RotorClip) {
    (Mixer::new(ARM_LENGTH, 0.02).expect("valid mixer"), RotorClip::from_thrust_bound(THRUST_BOUND).expect("valid clip"))
}

fn seed_stage(end: Option<f64>) -> RotorActuators {
    let (mixer, clip) = parts();
    let event = RotorFaultEvent { end, ..RotorFaultEvent::seed_chapter5() };
    RotorActuators::with_fault(mixer, clip, event, DT).expect("valid stage")
}

fn actuate(stage: &mut RotorActuators, i: usize, k: u64, u: &[f64; 4]) -> [f64; 4] {
    let mut applied = [f64::NAN; 4];
    stage.actuate(i, k, u, &mut applied);
    applied
}

fn close(a: &[f64; 4], b: &[f64; 4]) -> bool {
    a.iter().zip(b).all(|(a, b)| (a - b).abs() <= 1e-12)
}

const HOVER_1: [f64; 4] = [2.62 * 9.81, 0.0, 0.0, 0.0];
const FAULTY_HOVER_1: [f64; 4] = [25.13198, -0.60972, 0.0, 0.0];

#[test]
fn the_seed_fault_starts_at_tick_150_on_uav_1_only() {
    let mut stage = seed_stage(None);
    assert!(close(&actuate(&mut stage, 0, 149, &HOVER_1), &HOVER_1));
    // 0.9·25.7022 + 2 N and −2l N·m (spec §1.3), from t = 15 s on.
    assert!(close(&actuate(&mut stage, 0, 150, &HOVER_1), &FAULTY_HOVER_1));
    assert!(close(&actuate(&mut stage, 0, 300, &HOVER_1), &FAULTY_HOVER_1));
    assert!(close(&actuate(&mut stage, 1, 150, &HOVER_1), &HOVER_1));
    assert!(stage.fault_at(0, 150).is_some() && stage.fault_at(1, 150).is_none());
}

#[test]
fn a_window_with_an_end_heals_at_its_end() {
    let mut stage = seed_stage(Some(20.0));
    assert!(close(&actuate(&mut stage, 0, 199, &HOVER_1), &FAULTY_HOVER_1));
    assert!(close(&actuate(&mut stage, 0, 200, &HOVER_1), &HOVER_1));
    // A window edge off the tick grid starts at the next tick boundary.
    let (mixer, clip) = parts();
    let event = RotorFaultEvent { start: 15.05, ..RotorFaultEvent::seed_chapter5() };
    let stage = RotorActuators::with_fault(mixer, clip, event, DT).expect("valid stage");
    assert!(stage.fault_at(0, 150).is_none() && stage.fault_at(0, 151).is_some());
}

#[test]
fn the_faulty_wrench_gives_the_plant_the_spec_s_accelerations() {
    let mut stage = seed_stage(None);
    let uav1 = SixDof::table_5_1(1).expect("UAV 1");
    let mut dx = [0.0; 12];
    uav1.rhs_virtual_into(&[0.0; 12], &actuate(&mut stage, 0, 150, &HOVER_1), &mut dx);
    // ṗ = ϑ_τφ0/Jxx = −0.60972/0.043 = −14.18 rad/s² (spec §1.3); v̇_z = 25.13198/2.62 − 9.81.
    assert!((dx[9] + 0.60972 / 0.043).abs() < 1e-9 && (dx[9] + 14.18).abs() < 5e-3);
    assert!((dx[5] - (25.13198 / 2.62 - 9.81)).abs() < 1e-12);
}

#[test]
fn the_log_says_how_long_and_how_far_each_rotor_was_clipped() {
    let mut stage = seed_stage(None);
    assert!(stage.saturation(0).is_none());
    let full = [THRUST_BOUND, 0.0, 0.0, 0.0];
    for k in 148..152 {
        actuate(&mut stage, 0, k, &full);
    }
    let log = stage.saturation(0).expect("actuated");
    // Healthy at F̄/4 each: no cut. Faulty: rotors 1 and 4 asked 0.9·7.2 + 1 = 7.48, cut 0.28.
    assert_eq!((log.ticks, log.saturated_ticks), (4, [2, 0, 0, 2]));
    assert!((log.worst[0] - 0.28).abs() < 1e-12 && log.worst[1] == 0.0 && (log.worst[3] - 0.28).abs() < 1e-12);
    assert_eq!(log.last.saturated(), [true, false, false, true]);
    // A negative rotor command is clipped at 0 on a healthy vehicle too.
    let applied = actuate(&mut stage, 2, 0, &[1.0, 2.0, 0.0, 0.0]);
    assert_eq!(stage.saturation(2).map(|l| l.saturated_ticks), Some([1, 0, 0, 1]));
    assert!(applied[0] > 1.0);
}

#[test]
fn a_command_that_is_not_a_wrench_passes_through_and_is_counted() {
    let mut stage = seed_stage(None);
    let mut applied = [0.0; 3];
    stage.actuate(0, 200, &[1.0, 2.0, 3.0], &mut applied);
    assert_eq!((applied, stage.mismatched_inputs()), ([1.0, 2.0, 3.0], 1));
}

#[test]
fn a_scenario_without_rotors_passes_every_command_unchanged() {
    let ch6 = Scenario::from_toml_str(include_str!("../../../configs/ch6.toml"), &[]).expect("ch6");
    let mut stage = RotorActuators::from_scenario(&ch6).expect("no rotors");
    // A UAV (6.80) command (u_F, φ, θ, ψ) is no wrench: it must not be mixed.
    let u = [1.3, 0.2, -0.3, 0.0];
    assert_eq!((actuate(&mut stage, 0, 0, &u), stage.mismatched_inputs()), (u, 0));
    assert!(stage.saturation(0).is_none() && stage.fault_at(0, 0).is_none());
}

#[test]
fn a_bad_stage_is_an_error_naming_the_value() {
    let (mixer, clip) = parts();
    let ev = RotorFaultEvent::seed_chapter5();
    let bad = |e: RotorFaultEvent, dt: f64| RotorActuators::with_fault(mixer, clip, e, dt).err();
    assert_eq!(bad(ev, 0.0), Some(RotorStageError::TickPeriod(0.0)));
    assert_eq!(bad(RotorFaultEvent { end: Some(15.0), ..ev }, DT), Some(RotorStageError::Window { start: 15.0, end: Some(15.0) }));
    assert!(matches!(bad(RotorFaultEvent { start: -1.0, ..ev }, DT), Some(RotorStageError::Window { .. })));
    let mut fault = RotorFault::seed_15s();
    fault.thrust_effectiveness[1] = 0.0;
    let err = bad(RotorFaultEvent { fault, ..ev }, DT).map(|e| e.to_string());
    assert_eq!(err.as_deref(), Some("rotor fault: rotor 2 thrust effectiveness = 0: must be in (0, 1]"));
}

#[test]
fn chapter_3_s_input_fault_gives_u_c_over_theta_plus_the_offset_from_its_tick() {
    let text = include_str!("../../../configs/ch3-numerical.toml");
    let s = Scenario::from_toml_str(text, &[]).expect("ch3-numerical");
    let mut stage = RotorActuators::from_scenario(&s).expect("stage");
    let mut applied = [f64::NAN];
    // The fault starts at 10 s = tick 1000 of 10 ms.
    stage.actuate(0, 999, &[1.8], &mut applied);
    assert_eq!(applied, [1.8]);
    stage.actuate(0, 1000, &[1.8], &mut applied);
    assert!((applied[0] - (1.8 / 0.9 - 1.0)).abs() < 1e-15);
    let s = Scenario::from_toml_str(text, &[("faults.0.fault.reading".into(), "efficiency".into())]).expect("efficiency reading");
    let mut stage = RotorActuators::from_scenario(&s).expect("stage");
    stage.actuate(0, 2000, &[1.8], &mut applied);
    assert!((applied[0] - (0.9 * 1.8 - 1.0)).abs() < 1e-15);
    assert_eq!(stage.input_fault_at(0, 999), None);
}
