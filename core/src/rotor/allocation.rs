//! Onboard allocation of a wrench command to rotors whose range is [0, f̄] \[D\]: the seed's
//! torque law (5.28) is unsaturated and in the first seconds asks for tens of N·m, far beyond
//! what four rotors give (spec §0 item 4); a plain clip then cuts thrust and torque at random.
//! Like common flight stacks (attitude priority), the allocation keeps roll and pitch whole
//! (scaled down only when their spread alone exceeds the range), moves the collective thrust
//! as little as it must to fit them, and gives up yaw first: the largest α ∈ [0, 1] on τ_ψ that
//! still fits. The physical clip of the world still acts after it (a faulty rotor can leave the
//! range).

use super::Mixer;

/// The largest s ∈ [0, 1] with 0 ≤ base + s·dir ≤ top for every rotor (0 if even s = 0 fails).
fn largest_scale(base: &[f64; 4], dir: &[f64; 4], top: f64) -> f64 {
    let mut s: f64 = 1.0;
    for (b, d) in base.iter().zip(dir) {
        if *d > 0.0 {
            s = s.min((top - b) / d);
        } else if *d < 0.0 {
            s = s.min(-b / d);
        }
    }
    s.max(0.0)
}

/// The wrench (F, τ_φ, τ_θ, τ_ψ) whose rotor thrusts fit [0, `rotor_max`] for the command `w`,
/// as the module says. A command that fits is returned unchanged.
pub fn allocate(mixer: &Mixer, rotor_max: f64, w: &[f64; 4]) -> [f64; 4] {
    // A hair inside the range: the world's mixer round trip must not read the edge as a clip.
    let rotor_max = rotor_max * (1.0 - 1e-12);
    let fits = |r: &[f64; 4]| r.iter().all(|v| *v >= 0.0 && *v <= rotor_max);
    if fits(&mixer.rotor_thrusts(w)) {
        return *w;
    }
    let mut rp = mixer.rotor_thrusts(&[0.0, w[1], w[2], 0.0]);
    let (lo, hi) = rp.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(*v), h.max(*v)));
    let shrink = if hi - lo > rotor_max { rotor_max / (hi - lo) } else { 1.0 };
    rp = rp.map(|v| v * shrink);
    let (lo, hi) = (lo * shrink, hi * shrink);
    // Each rotor's share of the collective, moved into [−min rp, f̄ − max rp].
    let share = (w[0] / 4.0).max(-lo).min(rotor_max - hi);
    let base: [f64; 4] = rp.map(|v| share + v);
    let yaw = mixer.rotor_thrusts(&[0.0, 0.0, 0.0, w[3]]);
    let alpha = largest_scale(&base, &yaw, rotor_max);
    [4.0 * share, shrink * w[1], shrink * w[2], alpha * w[3]]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mixer() -> Mixer {
        Mixer::new(0.30486, 0.02).expect("valid")
    }

    fn in_range(w: &[f64; 4]) -> bool {
        mixer().rotor_thrusts(w).iter().all(|f| *f >= -1e-12 && *f <= 7.2 + 1e-12)
    }

    #[test]
    fn a_command_that_fits_is_unchanged() {
        let w = [26.0, 0.1, -0.1, 0.01];
        assert!(in_range(&w));
        assert_eq!(allocate(&mixer(), 7.2, &w), w);
    }

    #[test]
    fn roll_and_pitch_are_kept_the_collective_moved_and_yaw_given_up_first() {
        let m = mixer();
        // Roll fits at this thrust, yaw does not: yaw scaled to the edge, the rest whole.
        let w = [26.0, 0.2, 0.0, 0.5];
        let a = allocate(&m, 7.2, &w);
        assert_eq!((a[0], a[1], a[2]), (26.0, 0.2, 0.0));
        assert!(a[3] > 0.0 && a[3] < 0.5 && in_range(&a), "{a:?}");
        assert!(!in_range(&[a[0], a[1], a[2], a[3] * 1.01]), "the largest yaw that fits");
        // Full thrust with a roll torque: the collective gives way to the roll, yaw goes.
        let a = allocate(&m, 7.2, &[28.8, 1.0, 0.0, 1.0]);
        let spread = 1.0 / 0.30486 / 2.0; // rotor thrust difference the roll needs, per side
        assert!((a[0] - (28.8 - 2.0 * spread)).abs() < 1e-9 && a[1] == 1.0 && a[3] == 0.0 && in_range(&a), "{a:?}");
        // A roll beyond what the rotors can span is scaled to exactly the span 2·l·f̄ (two rotors
        // at 0, two at f̄), which leaves the collective at 2 f̄.
        let a = allocate(&m, 7.2, &[26.0, 7.0, 0.0, 3.0]);
        assert!(a[3] == 0.0 && in_range(&a), "{a:?}");
        assert!((a[1] - 2.0 * 0.30486 * 7.2).abs() < 1e-9 && (a[0] - 14.4).abs() < 1e-9, "roll at the span: {a:?}");
    }
}
