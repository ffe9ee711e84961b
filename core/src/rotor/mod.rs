//! The rotor mixer of (2.6)–(2.7) (lines 664–676) and the physical clip of each rotor.
//!
//! ```text
//! [F, τ_φ, τ_θ]ᵀ = [[1, 1, 1, 1], [−l, l, l, −l], [−l, −l, l, l]] · [F₁, F₂, F₃, F₄]ᵀ   (2.6a)
//! τ_ψ = −M₁ + M₂ − M₃ + M₄                                                         (2.6b)
//! F_j = c_l w_j,  M_j = c_r w_j = κ F_j,  κ := c_r / c_l  [m]                        (2.7)
//! ```
//!
//! The rows are an X frame with a lever of l on each axis: rotors 1 and 2 at +x, rotors 2 and 3
//! at +y, rotors 1 and 3 spinning one way and 2 and 4 the other. The text calls l "the distance
//! from each motor to the center" (line 670), for which the per-axis lever of an X frame would be
//! l/√2; the matrix is implemented as printed (defect D2.4). With M_j = κ F_j the full nominal
//! mixer M_nom = [[1, 1, 1, 1], [−l, l, l, −l], [−l, −l, l, l], [−κ, κ, −κ, κ]] has mutually
//! orthogonal rows, so M_nom⁻¹ = M_nomᵀ · diag(1/4, 1/(4l²), 1/(4l²), 1/(4κ²)).
//!
//! l = 0.30486 m is Table 4.1's (line 1912); Chapter 5 gives none (D5.34). c_l, c_r and κ are
//! never given (D2.5): κ has no default here and the seed's fault scenario does not depend on it.
//! The clip keeps each rotor's thrust in [0, F̄/4] (spec §0 item 4), F̄ = 28.8 N by default
//! (§6, D5.4), and reports which rotors it cut and by how much. The rotor faults (2.8)–(2.10)
//! and the whole command → fault → clip → mixer chain are in [`fault`].

pub mod allocation;
pub mod fault;

use thiserror::Error;

pub use allocation::allocate;
pub use fault::{deliver, deliver_thrusts, wrench_of_delivered, RotorFault, RotorFaultError, VehicleFault};

/// The arm length l of Table 4.1 (line 1912), m; Chapter 5 adopts it (D5.34).
pub const ARM_LENGTH: f64 = 0.30486;

/// The default thrust bound F̄ᵢ of every Chapter 5 UAV, N: not given by the seed, inferred from
/// κ₁ ≈ 11 (lines 2408, 2583; spec §2.10, D5.4), a reconstruction and a default.
pub const THRUST_BOUND: f64 = 28.8;

/// Sign of each rotor in the roll row of (2.6a) (times l).
pub const ROLL_SIGNS: [f64; 4] = [-1.0, 1.0, 1.0, -1.0];
/// Sign of each rotor in the pitch row of (2.6a) (times l).
pub const PITCH_SIGNS: [f64; 4] = [-1.0, -1.0, 1.0, 1.0];
/// Sign of each rotor's drag moment in (2.6b).
pub const YAW_SIGNS: [f64; 4] = [-1.0, 1.0, -1.0, 1.0];

/// A mixer that cannot be built.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum MixerError {
    /// The arm length l must be finite and positive.
    #[error("rotor arm length l = {0} m: must be finite and > 0")]
    Arm(f64),
    /// The drag-to-thrust ratio κ must be finite and positive (else M_nom is singular).
    #[error("rotor drag-to-thrust ratio kappa = {0} m: must be finite and > 0")]
    Kappa(f64),
    /// The rotor thrust bound F̄/4 must be finite and positive.
    #[error("rotor thrust bound = {0} N: must be finite and > 0")]
    RotorMax(f64),
}

/// The mixer (2.6)–(2.7) of one X-frame quadrotor: arm length l and κ = c_r / c_l.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mixer {
    arm: f64,
    kappa: f64,
}

impl Mixer {
    /// The mixer with arm length `arm` (l, m) and drag-to-thrust ratio `kappa` (κ, m).
    pub fn new(arm: f64, kappa: f64) -> Result<Mixer, MixerError> {
        if !(arm.is_finite() && arm > 0.0) {
            return Err(MixerError::Arm(arm));
        }
        if !(kappa.is_finite() && kappa > 0.0) {
            return Err(MixerError::Kappa(kappa));
        }
        Ok(Mixer { arm, kappa })
    }

    /// The arm length l, m.
    pub fn arm(&self) -> f64 {
        self.arm
    }

    /// The drag-to-thrust ratio κ = c_r / c_l, m.
    pub fn kappa(&self) -> f64 {
        self.kappa
    }

    /// (2.6): the wrench (F, τ_φ, τ_θ, τ_ψ) of rotor thrusts F_j and rotor drag moments M_j,
    /// however the moments came about (a fault can break M_j = κ F_j, spec §1.3).
    pub fn wrench_of(&self, thrust: &[f64; 4], moment: &[f64; 4]) -> [f64; 4] {
        let dot = |s: &[f64; 4], f: &[f64; 4]| s.iter().zip(f).map(|(s, f)| s * f).sum::<f64>();
        [thrust.iter().sum(), self.arm * dot(&ROLL_SIGNS, thrust), self.arm * dot(&PITCH_SIGNS, thrust), dot(&YAW_SIGNS, moment)]
    }

    /// M_nom · f: the wrench of rotor thrusts f with nominal moments M_j = κ F_j (2.6)–(2.7).
    pub fn wrench(&self, thrust: &[f64; 4]) -> [f64; 4] {
        self.wrench_of(thrust, &thrust.map(|f| self.kappa * f))
    }

    /// M_nom⁻¹ · w: the rotor thrusts that give the wrench w = (F, τ_φ, τ_θ, τ_ψ), unclipped.
    pub fn rotor_thrusts(&self, wrench: &[f64; 4]) -> [f64; 4] {
        let [f, roll, pitch, yaw] = *wrench;
        let (roll, pitch, yaw) = (roll / self.arm, pitch / self.arm, yaw / self.kappa);
        std::array::from_fn(|j| 0.25 * (f + ROLL_SIGNS[j] * roll + PITCH_SIGNS[j] * pitch + YAW_SIGNS[j] * yaw))
    }
}

/// What the clip cut from each rotor: `excess[j] > 0` is thrust asked above the bound,
/// `excess[j] < 0` negative thrust asked (below 0), `0` a rotor inside its range.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Saturation {
    /// Asked minus delivered thrust per rotor, N.
    pub excess: [f64; 4],
}

impl Saturation {
    /// Which rotors the clip cut.
    pub fn saturated(&self) -> [bool; 4] {
        self.excess.map(|e| e != 0.0)
    }

    /// Whether any rotor was cut.
    pub fn any(&self) -> bool {
        self.excess.iter().any(|e| *e != 0.0)
    }

    /// The largest cut, |excess|, over the four rotors, N.
    pub fn worst(&self) -> f64 {
        self.excess.iter().fold(0.0, |m, e| m.max(e.abs()))
    }
}

/// The physical limit of every rotor: thrust in [0, `max`] N (`max` = F̄/4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotorClip {
    max: f64,
}

impl RotorClip {
    /// Each rotor in [0, `rotor_max`] N.
    pub fn new(rotor_max: f64) -> Result<RotorClip, MixerError> {
        if !(rotor_max.is_finite() && rotor_max > 0.0) {
            return Err(MixerError::RotorMax(rotor_max));
        }
        Ok(RotorClip { max: rotor_max })
    }

    /// Each rotor in [0, F̄/4] for a vehicle thrust bound F̄ (N), as (5.2) is read (spec §0 item 4).
    pub fn from_thrust_bound(thrust_bound: f64) -> Result<RotorClip, MixerError> {
        RotorClip::new(thrust_bound / 4.0)
    }

    /// The bound of one rotor, N.
    pub fn rotor_max(&self) -> f64 {
        self.max
    }

    /// The thrusts the rotors deliver for the asked `thrust`, and what was cut. A non-finite
    /// thrust is reported as cut entirely (delivered 0) rather than passed on.
    pub fn clip(&self, thrust: &[f64; 4]) -> ([f64; 4], Saturation) {
        let delivered = thrust.map(|f| if f.is_finite() { f.clamp(0.0, self.max) } else { 0.0 });
        let excess = std::array::from_fn(|j| if thrust[j].is_finite() { thrust[j] - delivered[j] } else { f64::INFINITY });
        (delivered, Saturation { excess })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const KAPPA: f64 = 0.02; // a test value: the seed gives none

    fn mixer() -> Mixer {
        Mixer::new(ARM_LENGTH, KAPPA).expect("valid mixer")
    }

    fn close(a: &[f64; 4], b: &[f64; 4], tol: f64) -> bool {
        a.iter().zip(b).all(|(a, b)| (a - b).abs() <= tol)
    }

    #[test]
    fn the_mixer_matches_hand_computed_wrenches() {
        let m = mixer();
        let l = ARM_LENGTH;
        // F = 26; τ_φ = l(−6 + 7 + 8 − 5) = 4l; τ_θ = l(−6 − 7 + 8 + 5) = 0; τ_ψ = κ(−6 + 7 − 8 + 5) = −2κ.
        let w = m.wrench(&[6.0, 7.0, 8.0, 5.0]);
        assert!(close(&w, &[26.0, 4.0 * l, 0.0, -2.0 * KAPPA], 1e-12), "{w:?}");
        // F = 10; τ_φ = l(−1 + 2 + 3 − 4) = 0; τ_θ = l(−1 − 2 + 3 + 4) = 4l; τ_ψ = κ(−1 + 2 − 3 + 4) = 2κ.
        let w = m.wrench(&[1.0, 2.0, 3.0, 4.0]);
        assert!(close(&w, &[10.0, 0.0, 4.0 * l, 2.0 * KAPPA], 1e-12), "{w:?}");
    }

    #[test]
    fn separate_moments_enter_only_the_yaw_row() {
        let w = mixer().wrench_of(&[1.0; 4], &[0.1, 0.0, 0.0, 0.3]);
        assert!(close(&w, &[4.0, 0.0, 0.0, 0.2], 1e-15), "{w:?}");
    }

    #[test]
    fn hover_splits_evenly_and_a_roll_torque_splits_by_side() {
        let m = mixer();
        let f = m.rotor_thrusts(&[2.62 * 9.81, 0.0, 0.0, 0.0]);
        assert!(close(&f, &[6.42555; 4], 1e-12), "{f:?}");
        // τ_φ = 1 N·m: rotors 2 and 3 (at +y) get +1/(4l) each, rotors 1 and 4 −1/(4l).
        let d = 1.0 / (4.0 * ARM_LENGTH);
        let f = m.rotor_thrusts(&[4.0, 1.0, 0.0, 0.0]);
        assert!(close(&f, &[1.0 - d, 1.0 + d, 1.0 + d, 1.0 - d], 1e-12), "{f:?}");
    }

    #[test]
    fn the_mixer_round_trips_both_ways() {
        let m = Mixer::new(0.25, 0.013).expect("valid mixer");
        for w in [[26.0, 0.3, -0.7, 0.05], [0.0, 0.0, 0.0, 0.0], [12.0, -1.0, 2.0, -0.2]] {
            assert!(close(&m.wrench(&m.rotor_thrusts(&w)), &w, 1e-12), "{w:?}");
        }
        for f in [[6.0, 7.0, 8.0, 5.0], [0.0, 7.2, 0.0, 3.3]] {
            assert!(close(&m.rotor_thrusts(&m.wrench(&f)), &f, 1e-12), "{f:?}");
        }
    }

    #[test]
    fn a_bad_mixer_or_clip_is_an_error_naming_the_value() {
        assert_eq!(Mixer::new(0.0, KAPPA), Err(MixerError::Arm(0.0)));
        assert_eq!(Mixer::new(ARM_LENGTH, -1.0), Err(MixerError::Kappa(-1.0)));
        assert!(Mixer::new(ARM_LENGTH, f64::NAN).is_err());
        assert_eq!(RotorClip::new(0.0), Err(MixerError::RotorMax(0.0)));
        assert_eq!(MixerError::Kappa(-1.0).to_string(), "rotor drag-to-thrust ratio kappa = -1 m: must be finite and > 0");
    }

    #[test]
    fn the_clip_cuts_and_reports_each_rotor() {
        let clip = RotorClip::from_thrust_bound(THRUST_BOUND).expect("valid clip");
        assert_eq!(clip.rotor_max(), 7.2);
        let (f, sat) = clip.clip(&[-0.5, 3.0, 7.5, 7.2]);
        assert_eq!(f, [0.0, 3.0, 7.2, 7.2]);
        assert!(close(&sat.excess, &[-0.5, 0.0, 0.3, 0.0], 1e-12), "{sat:?}");
        assert_eq!(sat.saturated(), [true, false, true, false]);
        assert!(sat.any() && (sat.worst() - 0.5).abs() < 1e-15);
        let (f, sat) = clip.clip(&[6.42555; 4]);
        assert_eq!((f, sat), ([6.42555; 4], Saturation::default()));
        assert!(!sat.any() && sat.worst() == 0.0);
    }

    #[test]
    fn a_non_finite_rotor_command_delivers_nothing() {
        let (f, sat) = RotorClip::new(7.2).expect("valid clip").clip(&[f64::NAN, 1.0, f64::INFINITY, 1.0]);
        assert_eq!(f, [0.0, 1.0, 0.0, 1.0]);
        assert_eq!(sat.saturated(), [true, false, true, false]);
        assert_eq!(sat.worst(), f64::INFINITY);
    }
}
