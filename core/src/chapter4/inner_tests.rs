use super::*;

const J: [f64; 3] = [0.043467, 0.043467, 0.063267];

fn law() -> InnerLaw {
    InnerLaw {
        gains: InnerGains::section_4_5_2(),
        inertia: J,
        torque_bound: 2.0,
        mult_box: (J.map(|j| 0.5 * j), J.map(|j| 2.0 * j)),
        add_bound: 30.0,
    }
}

#[test]
fn the_sampled_inner_loop_is_stable_with_theta_j_and_unstable_with_the_literal_identity() {
    // Spec §3.6: |λ| = 0.905 with Θ̂_η(0) = J, 18.1 with diag(1, 1, 1), at δ = 0.02 s.
    let g = InnerGains::section_4_5_2();
    let with_j = sampled_spectral_radius(&g, J[0], J[0], 0.02);
    let with_identity = sampled_spectral_radius(&g, J[0], 1.0, 0.02);
    assert!((with_j - 0.905).abs() < 1e-3, "{with_j}");
    assert!((with_identity - 18.1).abs() < 0.1, "{with_identity}");
    // The continuous poles −λ_η/ε = −5 and −c_η/ε = −35 sampled: e^{−35δ} < 0.905 < e^{−5δ} is not
    // required, but the radius must fall towards e^{−5δ} as δ shrinks.
    let fine = sampled_spectral_radius(&g, J[0], J[0], 0.001);
    assert!((fine - (-5.0f64 * 0.001).exp()).abs() < 2e-3, "{fine}");
}

#[test]
fn the_torque_is_scaled_radially_into_the_bound_and_cancels_the_plant_when_unsaturated() {
    let l = law();
    let est = InnerEstimate { mult: J, add: [0.0; 3] };
    let r = AttitudeReference { eta: [0.3, -0.3, 0.0], ..AttitudeReference::default() };
    let cmd = l.torque(&est, &[0.0; 3], &[0.0; 3], &r);
    let norm = cmd.torque.iter().map(|u| u * u).sum::<f64>().sqrt();
    assert!(cmd.saturated && (norm - 2.0).abs() < 1e-12, "{norm}");
    // Direction kept: same signs and ratio as the raw law.
    assert!(cmd.torque[0] > 0.0 && cmd.torque[1] < 0.0 && (cmd.torque[0] + cmd.torque[1]).abs() < 1e-12);
    // Small error: unsaturated, u = J·(−(c/ε²)λe_η) exactly.
    let r = AttitudeReference { eta: [0.001, 0.0, 0.0], ..AttitudeReference::default() };
    let cmd = l.torque(&est, &[0.0; 3], &[0.0; 3], &r);
    assert!(!cmd.saturated && (cmd.torque[0] - J[0] * 7.0 / 0.04 * 0.001).abs() < 1e-12, "{:?}", cmd.torque);
}

/// One roll axis, ė_η = ω, J ω̇ = ϑ u + ϑ_τ0 (the seed's fault: ϑ = 0.9, ϑ_τφ0 = −2l), the law
/// held over δ = 0.02 s and the plant integrated at 1 ms.
fn roll_loop(adapt: bool, seconds: f64) -> (f64, InnerEstimate) {
    let l = law();
    let mut est = InnerEstimate { mult: J, add: [0.0; 3] };
    let (mut phi, mut p) = (0.0, 0.0);
    let r = AttitudeReference { eta: [0.0; 3], ..AttitudeReference::default() };
    let mut worst_late: f64 = 0.0;
    let steps = (seconds / 0.02) as usize;
    for k in 0..steps {
        let cmd = l.torque(&est, &[phi, 0.0, 0.0], &[p, 0.0, 0.0], &r);
        if adapt {
            est = l.advance(&est, &l.rates(&est, &cmd), 0.02);
        }
        for _ in 0..20 {
            let accel = (0.9 * cmd.torque[0] - 2.0 * 0.30486) / J[0];
            phi += 0.001 * p + 0.5e-6 * accel;
            p += 0.001 * accel;
        }
        if k as f64 * 0.02 > seconds - 5.0 {
            worst_late = worst_late.max(phi.abs());
        }
    }
    (worst_late, est)
}

#[test]
fn adaptation_removes_the_roll_offset_of_the_seed_fault_and_its_estimates_move_the_right_way() {
    let (frozen, _) = roll_loop(false, 120.0);
    let (adaptive, est) = roll_loop(true, 120.0);
    let (adaptive_30, _) = roll_loop(true, 30.0);
    // Frozen: the bias leaves a steady roll offset (≈ 0.09 rad: ε²ϑ_τφ0/(0.9·J·c λ)).
    assert!(frozen > 0.05, "frozen {frozen}");
    // Adaptive: the offset shrinks, slowly (ε k⁰_η = 1 on a small š_η).
    assert!(adaptive < 0.5 * frozen && adaptive < adaptive_30, "adaptive {adaptive} (30 s: {adaptive_30}) vs frozen {frozen}");
    // ϑ̂⁰_η,φ falls towards J⁻¹ϑ_τφ0/… (negative), Θ̂ stays in its box.
    assert!(est.add[0] < 0.0, "{:?}", est);
    assert!(est.mult[0] >= 0.5 * J[0] && est.mult[0] <= 2.0 * J[0]);
}

#[test]
fn the_reference_derivatives_are_backward_differences_of_the_outer_samples() {
    let mut h = ReferenceHistory::default();
    let a = h.push([0.1, 0.0, 0.0], 0.1);
    assert_eq!((a.rate, a.accel), ([0.0; 3], [0.0; 3]));
    let b = h.push([0.2, 0.0, 0.0], 0.1);
    assert!((b.rate[0] - 1.0).abs() < 1e-12 && b.accel == [0.0; 3]);
    let c = h.push([0.4, 0.0, 0.0], 0.1);
    assert!((c.rate[0] - 2.0).abs() < 1e-12 && (c.accel[0] - 10.0).abs() < 1e-9, "{c:?}");
}
