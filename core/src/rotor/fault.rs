//! Rotor faults (2.8)–(2.10), (5.3) (lines 725–753, 2093) at the rotor, where they happen.
//!
//! Each rotor j delivers F_j = ϑ_cl,j·f^c_j + b_j for its commanded thrust f^c_j (2.9), with drag
//! moment M_j = κ·(ϑ_cr,j/ϑ_cl,j)·F_j, and the mixer (2.6) turns (F_j, M_j) into the wrench the
//! vehicle receives. The seed's loss of effectiveness (LOE) ϑ_cl, ϑ_cr ∈ (0, 1] is common to
//! the four rotors and its PWM bias per rotor; then the vehicle-level form is exactly (2.10):
//! F = ϑ_cl u_F + ϑ_F0, τ_φ,θ = ϑ_cl u_τφ,θ + ϑ_τφ0,θ0, τ_ψ = ϑ_cr u_τψ + ϑ_τψ0 (spec §1.3).
//! A different LOE per rotor is the extension the spec allows ("offer it only as an extension"):
//! it is representable here, but has no diagonal vehicle-level form ([`RotorFault::vehicle_level`]
//! is `None`).
//!
//! The order is command → fault → clip: the clip is the rotor's physical range, so it bounds
//! what the faulty rotor delivers (actual F ∈ [0, F̄], spec §7 item 1), and a bias cannot push a
//! rotor past it. The seed does not say which comes first; this is the reading adopted.

use thiserror::Error;

use super::{Mixer, RotorClip, Saturation, PITCH_SIGNS, ROLL_SIGNS, YAW_SIGNS};

/// A rotor fault that cannot be applied.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum RotorFaultError {
    /// A thrust effectiveness ϑ_cl,j outside (0, 1].
    #[error("rotor {rotor} thrust effectiveness = {value}: must be in (0, 1]")]
    ThrustEffectiveness {
        /// The rotor, 1-based.
        rotor: usize,
        /// The bad value.
        value: f64,
    },
    /// A torque effectiveness ϑ_cr,j outside (0, 1].
    #[error("rotor {rotor} torque effectiveness = {value}: must be in (0, 1]")]
    TorqueEffectiveness {
        /// The rotor, 1-based.
        rotor: usize,
        /// The bad value.
        value: f64,
    },
    /// A non-finite thrust bias b_j.
    #[error("rotor {rotor} thrust bias = {value} N: must be finite")]
    Bias {
        /// The rotor, 1-based.
        rotor: usize,
        /// The bad value.
        value: f64,
    },
}

/// The state of the four rotors of one vehicle: effectiveness and bias per rotor (2.9).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotorFault {
    /// Thrust effectiveness ϑ_cl,j ∈ (0, 1] of each rotor (1 = healthy; 0.9 = a 10 % loss).
    pub thrust_effectiveness: [f64; 4],
    /// Drag-moment effectiveness ϑ_cr,j ∈ (0, 1] of each rotor (1 = healthy).
    pub torque_effectiveness: [f64; 4],
    /// Additive thrust bias b_j = c_lᶠ·ϑ_wj0 of each rotor after the LOE, N (0 = healthy).
    pub bias: [f64; 4],
}

/// The vehicle-level fault (2.10) of a common LOE: Θ_τ = diag(ϑ_cl, ϑ_cl, ϑ_cl, ϑ_cr) and
/// ϑ_τ0 = (ϑ_F0, ϑ_τφ0, ϑ_τθ0, ϑ_τψ0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VehicleFault {
    /// ϑ_cl, the common thrust effectiveness.
    pub thrust_effectiveness: f64,
    /// ϑ_cr, the common drag-moment effectiveness.
    pub torque_effectiveness: f64,
    /// ϑ_τ0 = (ϑ_F0 N, ϑ_τφ0 N·m, ϑ_τθ0 N·m, ϑ_τψ0 N·m).
    pub bias: [f64; 4],
}

impl RotorFault {
    /// Four healthy rotors.
    pub const HEALTHY: RotorFault = RotorFault { thrust_effectiveness: [1.0; 4], torque_effectiveness: [1.0; 4], bias: [0.0; 4] };

    /// The seed's form (2.9): LOE `thrust_effectiveness` (ϑ_cl) and `torque_effectiveness` (ϑ_cr)
    /// common to all rotors, thrust bias `bias` per rotor (N).
    pub fn common(thrust_effectiveness: f64, torque_effectiveness: f64, bias: [f64; 4]) -> RotorFault {
        RotorFault { thrust_effectiveness: [thrust_effectiveness; 4], torque_effectiveness: [torque_effectiveness; 4], bias }
    }

    /// The seed's fault of Chapters 4 and 5 from t = 15 s (lines 1979, 2613), read as in spec §1.3
    /// (a reconstruction): +1 N on rotors 1 and 4 ("T₁ and T₄", D5.31) and a 10 % loss "in forces and torques"
    /// on all four rotors, ϑ_cl = ϑ_cr = 0.9.
    pub fn seed_15s() -> RotorFault {
        RotorFault::common(0.9, 0.9, [1.0, 0.0, 0.0, 1.0])
    }

    /// Checks every rotor's effectiveness is in (0, 1] and every bias finite.
    pub fn validate(&self) -> Result<(), RotorFaultError> {
        let in_range = |v: f64| v > 0.0 && v <= 1.0;
        for j in 0..4 {
            let rotor = j + 1;
            if !in_range(self.thrust_effectiveness[j]) {
                return Err(RotorFaultError::ThrustEffectiveness { rotor, value: self.thrust_effectiveness[j] });
            }
            if !in_range(self.torque_effectiveness[j]) {
                return Err(RotorFaultError::TorqueEffectiveness { rotor, value: self.torque_effectiveness[j] });
            }
            if !self.bias[j].is_finite() {
                return Err(RotorFaultError::Bias { rotor, value: self.bias[j] });
            }
        }
        Ok(())
    }

    /// F_j = ϑ_cl,j·f^c_j + b_j (2.9): what each rotor would deliver before its physical clip.
    pub fn rotor_thrusts(&self, commanded: &[f64; 4]) -> [f64; 4] {
        std::array::from_fn(|j| self.thrust_effectiveness[j] * commanded[j] + self.bias[j])
    }

    /// M_j = κ·(ϑ_cr,j/ϑ_cl,j)·F_j (spec §1.3's world recipe) for delivered thrusts F_j.
    pub fn rotor_moments(&self, mixer: &Mixer, delivered: &[f64; 4]) -> [f64; 4] {
        std::array::from_fn(|j| mixer.kappa() * self.torque_effectiveness[j] / self.thrust_effectiveness[j] * delivered[j])
    }

    /// The vehicle-level form (2.10) when the LOE is common to the four rotors, else `None`:
    /// ϑ_F0 = Σ b_j, ϑ_τφ0 = l Σ s^φ_j b_j, ϑ_τθ0 = l Σ s^θ_j b_j, ϑ_τψ0 = κ (ϑ_cr/ϑ_cl) Σ s^ψ_j b_j.
    pub fn vehicle_level(&self, mixer: &Mixer) -> Option<VehicleFault> {
        let (cl, cr) = (self.thrust_effectiveness[0], self.torque_effectiveness[0]);
        if self.thrust_effectiveness.iter().any(|v| *v != cl) || self.torque_effectiveness.iter().any(|v| *v != cr) {
            return None;
        }
        let dot = |s: &[f64; 4]| s.iter().zip(&self.bias).map(|(s, b)| s * b).sum::<f64>();
        let bias = [
            self.bias.iter().sum(),
            mixer.arm() * dot(&ROLL_SIGNS),
            mixer.arm() * dot(&PITCH_SIGNS),
            mixer.kappa() * cr / cl * dot(&YAW_SIGNS),
        ];
        Some(VehicleFault { thrust_effectiveness: cl, torque_effectiveness: cr, bias })
    }
}

/// The wrench a vehicle receives for the commanded wrench (u_F, u_τφ, u_τθ, u_τψ): rotor
/// commands f^c = M_nom⁻¹ u, the fault (2.9) if any, the physical clip, then the mixer (2.6).
/// Returns the delivered wrench (F, τ_φ, τ_θ, τ_ψ) and what the clip cut.
pub fn deliver(mixer: &Mixer, clip: &RotorClip, fault: Option<&RotorFault>, commanded: &[f64; 4]) -> ([f64; 4], Saturation) {
    let (delivered, saturation) = deliver_thrusts(mixer, clip, fault, commanded);
    (wrench_of_delivered(mixer, fault, &delivered), saturation)
}

/// The first half of [`deliver`]: the rotor thrusts F_j (N) the rotors deliver for the commanded
/// wrench (after the fault and the clip), and what the clip cut.
pub fn deliver_thrusts(mixer: &Mixer, clip: &RotorClip, fault: Option<&RotorFault>, commanded: &[f64; 4]) -> ([f64; 4], Saturation) {
    let fault = fault.unwrap_or(&RotorFault::HEALTHY);
    clip.clip(&fault.rotor_thrusts(&mixer.rotor_thrusts(commanded)))
}

/// The second half of [`deliver`]: the wrench (2.6) of the delivered rotor thrusts, with the
/// fault's drag moments.
pub fn wrench_of_delivered(mixer: &Mixer, fault: Option<&RotorFault>, delivered: &[f64; 4]) -> [f64; 4] {
    let fault = fault.unwrap_or(&RotorFault::HEALTHY);
    mixer.wrench_of(delivered, &fault.rotor_moments(mixer, delivered))
}

#[cfg(test)]
mod tests {
    use super::super::{ARM_LENGTH, THRUST_BOUND};
    use super::*;

    const L: f64 = ARM_LENGTH;

    fn parts(kappa: f64) -> (Mixer, RotorClip) {
        (Mixer::new(L, kappa).expect("valid mixer"), RotorClip::from_thrust_bound(THRUST_BOUND).expect("valid clip"))
    }

    fn close(a: &[f64; 4], b: &[f64; 4], tol: f64) -> bool {
        a.iter().zip(b).all(|(a, b)| (a - b).abs() <= tol)
    }

    #[test]
    fn the_seed_fault_is_plus_two_newtons_and_minus_two_l_in_roll_for_any_kappa() {
        for kappa in [0.01, 0.05] {
            let (mixer, _) = parts(kappa);
            let v = RotorFault::seed_15s().vehicle_level(&mixer).expect("common LOE");
            assert_eq!((v.thrust_effectiveness, v.torque_effectiveness), (0.9, 0.9));
            // Spec §1.3: ϑ_F0 = +2 N, ϑ_τφ0 = −2l = −0.60972 N·m, ϑ_τθ0 = ϑ_τψ0 = 0.
            assert!(close(&v.bias, &[2.0, -0.60972, 0.0, 0.0], 1e-15), "{v:?}");
        }
    }

    #[test]
    fn the_seed_fault_at_uav_1_hover_matches_the_hand_computation() {
        let (mixer, clip) = parts(0.02);
        let hover = [2.62 * 9.81, 0.0, 0.0, 0.0];
        let (w, sat) = deliver(&mixer, &clip, Some(&RotorFault::seed_15s()), &hover);
        // f^c_j = 6.42555; F_1 = F_4 = 0.9·6.42555 + 1 = 6.782995, F_2 = F_3 = 5.782995.
        // F = 0.9·25.7022 + 2 = 25.13198; τ_φ = l(−2) = −0.60972; τ_θ = τ_ψ = 0: (2.10) exactly.
        assert!(close(&w, &[25.13198, -0.60972, 0.0, 0.0], 1e-12), "{w:?}");
        assert!(!sat.any());
        let (w, _) = deliver(&mixer, &clip, None, &hover);
        assert!(close(&w, &hover, 1e-12), "{w:?}");
    }

    #[test]
    fn a_common_loe_scales_every_torque_as_2_10_says() {
        let (mixer, clip) = parts(0.02);
        let u = [24.0, 0.3, -0.2, 0.05];
        let fault = RotorFault::common(0.8, 0.7, [0.5, -0.2, 0.0, 0.3]);
        let v = fault.vehicle_level(&mixer).expect("common LOE");
        let expected = [0.8 * u[0] + v.bias[0], 0.8 * u[1] + v.bias[1], 0.8 * u[2] + v.bias[2], 0.7 * u[3] + v.bias[3]];
        let (w, sat) = deliver(&mixer, &clip, Some(&fault), &u);
        assert!(!sat.any() && close(&w, &expected, 1e-12), "{w:?} vs {expected:?}");
    }

    #[test]
    fn a_loss_on_rotors_1_and_4_only_is_the_per_rotor_extension() {
        let (mixer, clip) = parts(0.02);
        let fault = RotorFault {
            thrust_effectiveness: [0.9, 1.0, 1.0, 0.9],
            torque_effectiveness: [0.9, 1.0, 1.0, 0.9],
            bias: [1.0, 0.0, 0.0, 1.0],
        };
        assert!(fault.vehicle_level(&mixer).is_none());
        let (w, _) = deliver(&mixer, &clip, Some(&fault), &[25.7022, 0.0, 0.0, 0.0]);
        // F_1 = F_4 = 6.782995, F_2 = F_3 = 6.42555: F = 26.41709, τ_φ = 2l(6.42555 − 6.782995).
        let roll = 2.0 * L * (6.42555 - 6.782995);
        assert!(close(&w, &[26.41709, roll, 0.0, 0.0], 1e-12), "{w:?}");
    }

    #[test]
    fn the_clip_bounds_what_the_faulty_rotor_delivers() {
        let (mixer, clip) = parts(0.02);
        // f^c_j = 7.2 = F̄/4: F_1 = F_4 = 0.9·7.2 + 1 = 7.48 → 7.2 (cut 0.28), F_2 = F_3 = 6.48.
        let (w, sat) = deliver(&mixer, &clip, Some(&RotorFault::seed_15s()), &[28.8, 0.0, 0.0, 0.0]);
        assert!(close(&w, &[27.36, -1.44 * L, 0.0, 0.0], 1e-12), "{w:?}");
        assert_eq!(sat.saturated(), [true, false, false, true]);
        assert!((sat.worst() - 0.28).abs() < 1e-12);
    }

    #[test]
    fn a_bad_fault_names_the_rotor_and_the_value() {
        assert_eq!(RotorFault::seed_15s().validate(), Ok(()));
        let mut f = RotorFault::HEALTHY;
        f.thrust_effectiveness[2] = 0.0;
        assert_eq!(f.validate(), Err(RotorFaultError::ThrustEffectiveness { rotor: 3, value: 0.0 }));
        let mut f = RotorFault::HEALTHY;
        f.torque_effectiveness[0] = 1.5;
        assert_eq!(f.validate().map_err(|e| e.to_string()), Err("rotor 1 torque effectiveness = 1.5: must be in (0, 1]".into()));
        let mut f = RotorFault::HEALTHY;
        f.bias[3] = f64::NAN;
        assert!(matches!(f.validate(), Err(RotorFaultError::Bias { rotor: 4, .. })));
    }
}
