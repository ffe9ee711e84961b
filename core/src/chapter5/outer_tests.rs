use super::*;

const M1: f64 = 2.62;

fn layer() -> OuterLayer {
    OuterLayer::table_5_3(1, M1, 2.0).expect("UAV 1")
}

fn pin(position: [f64; 3], velocity: [f64; 3], offset: [f64; 3]) -> PinState {
    PinState { weight: 1.0, position, velocity, offset }
}

#[test]
fn tables_5_2_and_5_3_are_transcribed() {
    let c: Vec<f64> = (1..=4).filter_map(OuterGains::table_5_3).map(|g| g.c_zeta).collect();
    assert_eq!(c, vec![5.0, 5.1, 5.2, 5.0]);
    let g = layer().gains;
    assert_eq!((g.lambda, g.k_mult, g.k_add, g.k_mismatch), (0.2, 0.05, [0.1; 3], [1e-4; 3]));
    assert_eq!(layer().thrust_set, (2.0, 26.8), "Ω_F1 = [2, 26.8] N (spec §2.10)");
    assert!(OuterGains::table_5_3(0).is_none());
}

#[test]
fn uav_2_uses_uav_1_with_minus_delta_21() {
    // Spec §2.3: e_ζ2 = ζ₂ − ζ₁ − Δ₂₁, Δ₂₁ = (2, 2, 0); UAV 2 at its slot relative to UAV 1 has zero error.
    let n = NeighbourState { weight: 1.0, position: [8.0, 0.0, 20.0], velocity: [0.0, 2.0, 0.0], offset: [2.0, 2.0, 0.0] };
    let e = SlidingErrors::new(0.2, &[10.0, 2.0, 20.5], &[0.1, 2.0, 0.0], &[n], None);
    assert_eq!((e.e_zeta, e.e_v, e.w), ([0.0, 0.0, 0.5], [0.1, 0.0, 0.0], 1.0));
    assert!((e.s[0] - 0.1).abs() < 1e-15 && (e.s[2] - 0.1).abs() < 1e-15);
    // UAV 1 from the seed's initial state: ζ̃₁(0) = (2, 2, 1) (spec §2.10).
    let e = SlidingErrors::new(
        0.2,
        &[10.0, 2.0, 21.0],
        &[0.0, 2.0, 0.0],
        &[],
        Some(&pin([10.0, 0.0, 20.0], [0.0, 2.0, 0.0], [-2.0, 0.0, 0.0])),
    );
    assert_eq!(e.e_zeta, [2.0, 2.0, 1.0]);
}

#[test]
fn with_true_estimates_the_feasible_law_gives_s_dot_minus_c_s() {
    // The reduced model (5.7): v̇ = −g + m⁻¹ r(ηᵈ)(ϑ_cl u_F + ϑ_F0). With ϑ̂_ζ = m/ϑ_cl and
    // ϑ̂⁰_ζ = m⁻¹ r ϑ_F0 (taken along u_ζ), w v̇ = −c s − λ e_v + b f₀, so ṡ = −c s for a pinned UAV.
    let l = layer();
    let (cl, bias) = (0.9, 2.0);
    let f0 = [0.1, -0.2, 0.05];
    let err = SlidingErrors::new(0.2, &[1.0, -0.5, 0.3], &[0.2, 0.1, -0.4], &[], Some(&pin([0.0; 3], [0.0; 3], [0.0; 3])));
    // ϑ⁰_ζ depends on the thrust direction: iterate the fixed point r = u_ζ/‖u_ζ‖.
    let mut est = OuterEstimate { mult: M1 / cl, add: [0.0, 0.0, bias / M1], mismatch: [0.0; 3] };
    let mut u = [0.0; 3];
    for _ in 0..50 {
        u = l.feasible_thrust_vector(&est, &err, &[0.0; 3], &f0);
        let n = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
        est.add = u.map(|x| x / n * bias / M1);
    }
    let n = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
    for k in 0..3 {
        let g = if k == 2 { 9.81 } else { 0.0 };
        let v_dot = -g + u[k] / n * (cl * n + bias) / M1;
        let want = -5.0 * err.s[k] - 0.2 * err.e_v[k] + f0[k];
        assert!((v_dot - want).abs() < 1e-10, "axis {k}: {v_dot} vs {want}");
    }
}

#[test]
fn the_inversion_recovers_the_thrust_vector_when_unsaturated() {
    let l = layer();
    for (u, psi) in [([1.0, -2.0, 25.0], 0.0), ([-3.0, 1.5, 24.0], 0.05)] {
        let c = l.command(&u, psi);
        assert!(!c.saturated, "{c:?}");
        let r = thrust_axis(&c.attitude);
        for k in 0..3 {
            assert!((c.thrust * r[k] - u[k]).abs() < 1e-12, "{c:?} axis {k}");
        }
    }
}

#[test]
fn the_inversion_saturates_norm_tilt_and_yaw() {
    let l = layer();
    let c = l.command(&[0.0, 0.0, 40.0], 0.0);
    assert_eq!((c.thrust, c.attitude, c.saturated), (26.8, [0.0; 3], true));
    let c = l.command(&[20.0, 0.0, 10.0], 0.3);
    assert_eq!((c.attitude[1], c.attitude[2], c.saturated), (0.5, 0.1, true));
    let c = l.command(&[0.0; 3], 0.0);
    assert_eq!((c.thrust, c.attitude), (2.0, [0.0; 3]));
}

#[test]
fn a_sinking_uav_raises_the_multiplicative_estimate_and_lowers_the_additive_one() {
    // Spec §0 item 1: after the seed's fault the hover thrust falls short, s_z < 0, so (5.22a)
    // raises ϑ̂_ζ and (5.22b) lowers ϑ̂⁰_ζ,z (it does not rise towards +0.76).
    let l = layer();
    let est = OuterEstimate::nominal(M1);
    let err = SlidingErrors::new(0.2, &[0.0, 0.0, -0.1], &[0.0, 0.0, -0.2], &[], Some(&pin([0.0; 3], [0.0; 3], [0.0; 3])));
    let cmd = l.command(&l.feasible_thrust_vector(&est, &err, &[0.0; 3], &[0.0; 3]), 0.0);
    let rates = l.estimate_rates(&est, &err, &cmd);
    // Scale: k_ζ·|s_z|·u_F/ϑ̂_ζ = 0.05·0.22·u_F/2.62.
    assert!((rates.mult - 0.05 * 0.22 * cmd.thrust / M1).abs() < 1e-12, "{rates:?}");
    assert!((rates.add[2] + 0.1 * 0.22).abs() < 1e-15 && (rates.mismatch[2] + 1e-4 * 0.22).abs() < 1e-18);
    let next = l.advance(&est, &rates, 0.1);
    assert!(next.mult > M1 && next.add[2] < 0.0);
    let frozen = OuterLayer { adapt: false, ..l };
    assert_eq!(frozen.advance(&est, &rates, 0.1), est);
    let huge = OuterEstimate { mult: 1e3, add: [1e3, -1e3, 0.0], mismatch: [-1e3; 3] };
    let boxed = l.advance(&est, &huge, 1.0);
    assert_eq!((boxed.mult, boxed.add, boxed.mismatch), (2.0 * M1, [5.0, -5.0, 0.0], [-5.0; 3]));
}
