//! Closed-loop checks of the layers on the real 6-DOF model (5.1), integrated by RK4 at a world
//! step of at most 2 ms, each command held over its layer's period (sample-and-hold, §2.8).

use super::angle::AngleLayer;
use super::outer::{OuterEstimate, OuterLayer, PinState, SlidingErrors};
use super::rate::{RateEstimate, RateLayer, RateProjection, DEFAULT_INNER_PERIOD};
use crate::integrate::{rk4_in_place, Rk4Work};
use crate::model::sixdof::SixDof;
use crate::model::Dynamics;
use crate::rotor::{deliver, Mixer, RotorClip, RotorFault, ARM_LENGTH, THRUST_BOUND};

const WORLD_STEP: f64 = 0.002;

/// UAV 1's plant, its inner layers and (optionally) its rotors with a fault.
struct Vehicle {
    model: SixDof,
    x: [f64; 12],
    angle: AngleLayer,
    rate: RateLayer,
    est: RateEstimate,
    /// `None`: the commanded wrench is applied as is (the law alone, no rotor clip).
    rotors: Option<(Mixer, RotorClip)>,
    fault: Option<RotorFault>,
    work: Rk4Work,
}

impl Vehicle {
    fn uav1(x: [f64; 12], through_rotors: bool) -> Vehicle {
        let model = SixDof::table_5_1(1).expect("UAV 1");
        let rotors = through_rotors
            .then(|| (Mixer::new(ARM_LENGTH, 0.02).expect("valid mixer"), RotorClip::from_thrust_bound(THRUST_BOUND).expect("valid clip")));
        Vehicle {
            model,
            x,
            angle: AngleLayer::table_5_3(1).expect("UAV 1"),
            rate: RateLayer::table_5_3(1, model.inertia).expect("UAV 1"),
            est: RateEstimate::nominal(model.inertia),
            rotors,
            fault: None,
            work: Rk4Work::default(),
        }
    }

    fn part(&self, from: usize) -> [f64; 3] {
        [self.x[from], self.x[from + 1], self.x[from + 2]]
    }

    /// One inner sample of length `h_in`: the rate layer tracks `omega_d` (with derivative
    /// `omega_d_dot`), the estimates move, and the plant runs with thrust `u_f` held.
    fn rate_step(&mut self, u_f: f64, omega_d: &[f64; 3], omega_d_dot: &[f64; 3], h_in: f64) {
        let omega = self.part(9);
        let u_tau = self.rate.torque(&self.est, &omega, omega_d, omega_d_dot);
        let e_omega: [f64; 3] = std::array::from_fn(|k| omega[k] - omega_d[k]);
        self.est = self.rate.update(&self.est, &e_omega, &u_tau, h_in);
        let command = [u_f, u_tau[0], u_tau[1], u_tau[2]];
        let wrench = match &self.rotors {
            Some((mixer, clip)) => deliver(mixer, clip, self.fault.as_ref(), &command).0,
            None => command,
        };
        let n = (h_in / WORLD_STEP).round().max(1.0) as usize;
        let (model, work) = (self.model, &mut self.work);
        for _ in 0..n {
            rk4_in_place(&mut self.x, h_in / n as f64, work, |_, x, out| model.rhs_virtual_into(x, &wrench, out));
        }
    }

    /// One inner sample of the angle and rate layers towards the held attitude `eta_d` (η̇ᵈ = 0).
    fn attitude_step(&mut self, u_f: f64, eta_d: &[f64; 3], h_in: f64) {
        let (eta, omega) = (self.part(6), self.part(9));
        let omega_d = self.angle.desired_rates(&eta, eta_d, &[0.0; 3]);
        let omega_d_dot = self.angle.desired_rates_derivative(&eta, eta_d, &omega);
        self.rate_step(u_f, &omega_d, &omega_d_dot, h_in);
    }

    fn finite(&self) -> bool {
        self.x.iter().chain(&self.est.mult).chain(&self.est.add).all(|v| v.is_finite())
    }

    fn in_box(&self) -> bool {
        let p = &self.rate.projection;
        (0..3).all(|k| (p.mult_lower[k]..=p.mult_upper[k]).contains(&self.est.mult[k]) && self.est.add[k].abs() <= p.add_bound[k])
    }
}

#[test]
fn a_step_in_desired_roll_rate_is_tracked_within_the_settling_time_of_c_omega() {
    // (5.28) with true estimates gives ė_ω = −c_ω e_ω; sampled at h with the torque held and only
    // p ≠ 0 (no gyroscopic term), e_{n+1} = (1 − c_ω h) e_n ≤ e^{−c_ω h} e_n. So |e| ≤ 2 % of the
    // step after t_s = ln 50 / c_ω = 0.112 s. The additive estimate integrates ∫e ≈ −step/c_ω and
    // leaves a residual of about k⁰/c_ω² = 8e−4 of the step, decaying on the slow mode c_ω/k⁰.
    let mut v = Vehicle::uav1([0.0; 12], false);
    let (step, h) = (1.0, DEFAULT_INNER_PERIOD);
    let u_f = v.model.hover_thrust();
    let t_s = 50f64.ln() / v.rate.gains.c_omega;
    let n = (0.5 / h) as usize;
    for i in 0..n {
        v.rate_step(u_f, &[step, 0.0, 0.0], &[0.0; 3], h);
        let (t, e) = ((i + 1) as f64 * h, v.x[9] - step);
        if t >= t_s {
            assert!(e.abs() <= 0.02 * step, "t = {t}: e_p = {e}");
        }
    }
    assert!((v.x[9] - step).abs() < 2e-3, "p(0.5 s) = {}", v.x[9]);
    assert!(v.x[10].abs() < 1e-12 && v.x[11].abs() < 1e-12, "no cross-coupling into q, r");
    // e_ω starts at −step, so ϑ̂⁰_ω,φ ≈ k⁰∫e_ω ≈ −step/c_ω.
    let add = v.est.add[0] * v.rate.gains.c_omega / step;
    assert!((-1.0..-0.9).contains(&add), "c_ω ϑ̂⁰_ω,φ / step = {add}");
}

#[test]
fn from_a_tilted_attitude_the_angle_and_rate_loops_converge_to_the_desired_attitude() {
    let mut x = [0.0; 12];
    x[6..9].copy_from_slice(&[0.3, -0.2, 0.1]);
    let mut v = Vehicle::uav1(x, false);
    let (h, eta_d) = (DEFAULT_INNER_PERIOD, [0.05, 0.0, 0.0]);
    let u_f = v.model.hover_thrust();
    let err = |v: &Vehicle| AngleLayer::error(&v.part(6), &eta_d).iter().map(|e| e * e).sum::<f64>().sqrt();
    let e0 = err(&v);
    for i in 0..(1.5 / h) as usize {
        v.attitude_step(u_f, &eta_d, h);
        let t = (i + 1) as f64 * h;
        // The cascade of −c_η = −20 and −c_ω = −35: e_η ≈ e0 (35 e^{−20t} − 20 e^{−35t})/15.
        // The additive estimate integrates ∫e_ω ≈ c_η e_η(0)/c_ω and forgets it only on the slow
        // mode c_ω/k⁰ ≈ 35 s, leaving ‖e_η‖ ≈ ‖ϑ̂⁰_ω‖/(c_η c_ω) ≈ 3e−4: the floor of the bound.
        let bound = e0 * (35.0 * (-20.0 * t).exp() / 15.0) + 1e-3;
        assert!(err(&v) <= 1.2 * bound, "t = {t}: ‖e_η‖ = {} > {bound}", err(&v));
    }
    assert!(err(&v) < 1e-3 && v.part(9).iter().all(|w| w.abs() < 2e-2), "{:?}", v.x);
    assert!(v.finite() && v.in_box());
}

/// UAV 1 hovering at level attitude through its rotors with the seed's fault from t = 0, for
/// `seconds`; returns the vehicle.
fn hover_with_seed_fault(seconds: f64, adapt: bool) -> Vehicle {
    let mut v = Vehicle::uav1([0.0; 12], true);
    v.fault = Some(RotorFault::seed_15s());
    v.rate.adapt = adapt;
    let u_f = v.model.hover_thrust();
    for _ in 0..(seconds / DEFAULT_INNER_PERIOD) as usize {
        v.attitude_step(u_f, &[0.0; 3], DEFAULT_INNER_PERIOD);
    }
    v
}

#[test]
fn under_the_seed_fault_the_inner_estimates_move_the_way_the_spec_says_and_stay_bounded() {
    // The seed's fault (spec §1.3): ϑ_τφ0 = −2l, so the true ϑ⁰_ω,φ = J⁻¹ϑ_τφ0 = −14.18 rad/s²
    // and the true ϑ_ω = J/0.9. Spec §0 item 1: ϑ̂⁰_ω1,φ falls. Under a constant negative rate
    // error the feedback term makes ϑ̂_ω,φ rise too (it absorbs part of the bias: no excitation).
    let early = hover_with_seed_fault(3.0, true);
    let late = hover_with_seed_fault(10.0, true);
    let frozen = hover_with_seed_fault(10.0, false);
    assert!(early.finite() && late.finite() && late.in_box());
    assert!(early.est.add[0] < 0.0 && late.est.add[0] < early.est.add[0], "{:?} then {:?}", early.est, late.est);
    assert!(late.est.add[0] > -14.18 - 1e-9, "does not overshoot the true value: {:?}", late.est);
    assert!(late.est.mult[0] > 0.043, "{:?}", late.est);
    // Pitch and yaw see no bias (rotors 1 and 4 cancel there): their estimates barely move.
    assert!(late.est.add[1].abs() < 1e-3 && late.est.add[2].abs() < 1e-3, "{:?}", late.est);
    // Adaptation reduces the steady roll offset that the frozen layer leaves (ϑ⁰/(c_η c_ω) ≈ 0.02).
    let (roll, roll_frozen) = (late.x[6].abs(), frozen.x[6].abs());
    assert!(roll_frozen > 0.015 && roll < 0.5 * roll_frozen, "adaptive |φ| = {roll}, frozen {roll_frozen}");
}

/// UAV 1 with the seed's fault, its inner layers at 20 ms, stepping ηᵈ = ±(0.1, −0.1, 0) every
/// δ = 0.1 s for 5 s; stops at the first non-finite value. Returns the peak of each ϑ̂_ω,j and
/// whether the run stayed finite.
fn steps_at_20_ms(v: &mut Vehicle) -> ([f64; 3], bool) {
    v.fault = Some(RotorFault::seed_15s());
    let (h, u_f) = (0.02, v.model.hover_thrust() / 0.9);
    let mut peak = [0.0f64; 3];
    for k in 0..50 {
        let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
        let eta_d = [0.1 * sign, -0.1 * sign, 0.0];
        for _ in 0..5 {
            v.attitude_step(u_f, &eta_d, h);
            if !v.finite() {
                return (peak, false);
            }
            for (p, m) in peak.iter_mut().zip(&v.est.mult) {
                *p = p.max(*m);
            }
        }
    }
    (peak, true)
}

#[test]
fn at_a_20_ms_inner_period_the_projection_keeps_the_adaptive_loop_finite() {
    // Spec §0 item 3: desired-angle steps every δ = 0.1 s wind ϑ̂_ω up (under pure feedback its
    // rate is k_ω c_ω e_ω² > 0); without a bound a 20 ms inner loop went non-finite. The box of
    // `RateProjection::for_period` keeps (c_ω + c_η) h ϑ̂/ϑ ≤ 1.5 < 2 and the loop holds, with
    // the rotors and their clip and without them (the law's unsaturated torque as is).
    for through_rotors in [true, false] {
        let mut v = Vehicle::uav1([0.0; 12], through_rotors);
        v.rate.projection = RateProjection::for_period(v.model.inertia, 35.0, 20.0, 0.02);
        let (peak, finite) = steps_at_20_ms(&mut v);
        assert!(finite && v.in_box(), "rotors {through_rotors}: {:?} {:?}", v.x, v.est);
        assert!(v.part(6).iter().all(|a| a.abs() < 0.5), "attitude stays bounded: {:?}", v.part(6));
        let upper = v.rate.projection.mult_upper[0];
        assert!(peak[0] > 0.99 * upper, "the steps wind ϑ̂_ω,φ up to the box (peak {peak:?}, bound {upper})");
    }
    // Without the box the unsaturated loop is lost, as spec §0 item 3 found (the rotor clip alone
    // keeps it finite, with ϑ̂_ω,φ wound to tens of times J).
    let mut free = Vehicle::uav1([0.0; 12], false);
    free.rate.projection.mult_upper = [f64::INFINITY; 3];
    free.rate.projection.add_bound = [f64::INFINITY; 3];
    let (_, finite) = steps_at_20_ms(&mut free);
    assert!(!finite, "{:?} {:?}", free.x, free.est);
}

/// The end of [`hover_three_layers`]: the vehicle, the outer estimates at the fault and at the
/// end, and UAV 1's final distance from its slot (m).
struct HoverRun {
    v: Vehicle,
    at_fault: OuterEstimate,
    est: OuterEstimate,
    dist: f64,
}

/// UAV 1 pinned to a fixed leader at (0, 0, 10) (f₀ = 0, Δ = 0) from (0.5, −0.3, 10.2): the outer
/// layer every δ = 0.1 s with the feasible law (5.14) and (5.22) (Ω_F from `bias_bound`), the
/// inner layers at 2 ms, through the rotors with `fault` from 5 s, for 20 s.
fn hover_three_layers(fault: RotorFault, bias_bound: f64) -> HoverRun {
    let mut x = [0.0; 12];
    x[..3].copy_from_slice(&[0.5, -0.3, 10.2]);
    let mut v = Vehicle::uav1(x, true);
    let outer = OuterLayer::table_5_3(1, v.model.mass, bias_bound).expect("UAV 1");
    let mut est = OuterEstimate::nominal(v.model.mass);
    let leader = PinState { weight: 1.0, position: [0.0, 0.0, 10.0], velocity: [0.0; 3], offset: [0.0; 3] };
    let (delta, per) = (0.1, (0.1 / DEFAULT_INNER_PERIOD).round() as usize);
    let mut at_fault = est;
    for k in 0..200 {
        if k == 50 {
            v.fault = Some(fault);
            at_fault = est;
        }
        let err = SlidingErrors::new(outer.gains.lambda, &v.part(0), &v.part(3), &[], Some(&leader));
        let cmd = outer.command(&outer.feasible_thrust_vector(&est, &err, &[0.0; 3], &[0.0; 3]), 0.0);
        let rates = outer.estimate_rates(&est, &err, &cmd);
        for _ in 0..per {
            v.attitude_step(cmd.thrust, &cmd.attitude, DEFAULT_INNER_PERIOD);
        }
        est = outer.advance(&est, &rates, delta);
        assert!(v.finite() && v.in_box() && est.mult.is_finite(), "k = {k}: {:?}", v.x);
    }
    let dist = v.part(0).iter().zip(&leader.position).map(|(a, b)| (a - b).powi(2)).sum::<f64>().sqrt();
    HoverRun { v, at_fault, est, dist }
}

#[test]
fn the_three_layers_hold_a_hover_through_the_seed_fault_and_the_outer_estimate_rises() {
    let HoverRun { v, at_fault, est, dist } = hover_three_layers(RotorFault::seed_15s(), 2.0);
    assert!(dist < 0.5, "UAV 1 stays near its slot: {dist} m, {:?}", v.part(0));
    // Spec §0 item 1: ϑ̂_ζ1 rises after the fault, ϑ̂⁰_ω1,φ falls, ϑ̂⁰_ζ1,z does not rise.
    assert!(est.mult > at_fault.mult, "ϑ̂_ζ: {} at the fault, {} at 20 s", at_fault.mult, est.mult);
    assert!(est.add[2] < at_fault.add[2], "ϑ̂⁰_ζ,z does not rise (§0 item 1): {:?}", est.add);
    assert!(v.est.add[0] < 0.0, "ϑ̂⁰_ω,φ = {}", v.est.add[0]);
}

#[test]
fn a_pure_loss_of_effectiveness_raises_the_multiplicative_estimates_towards_m_over_theta() {
    // A 5 % LOE on all rotors, no bias: the true ϑ_ζ = m/0.95 = 2.758 and ϑ_ω = J/0.95. The hover
    // needs u_F = mg/0.95 = 27.05 N, inside Ω_F = [0, 28.8] (ϑ̄_F0 = 0).
    let HoverRun { v, at_fault, est, dist } = hover_three_layers(RotorFault::common(0.95, 0.95, [0.0; 4]), 0.0);
    assert!(dist < 0.5, "{dist} m, {:?}", v.part(0));
    // Scale: at least half-way to the true value within the 15 s after the fault (2.750 measured
    // on 2026-12-16), without overshooting it by more than 0.1.
    let truth = 2.62 / 0.95;
    assert!(est.mult > 0.5 * (at_fault.mult + truth) && est.mult < truth + 0.1, "ϑ̂_ζ: {} then {}", at_fault.mult, est.mult);
    // No roll bias: the roll estimates stay near their nominal values.
    assert!(v.est.add[0].abs() < 0.5 && v.est.mult[0] < 0.043 / 0.95 + 0.01, "{:?}", v.est);
}
