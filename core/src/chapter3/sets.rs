//! The tightened input set (3.4): with −u̲ ≤ u ≤ ū (3.2), ϑᵢ ∈ [1/ϑ̄ᵢ, ϑ̄ᵢ] and |ϑ⁰ᵢ| ≤ ϑ̄⁰ᵢ
//! (Assumption 3.2), every command in −u̲_c ≤ u_c ≤ ū_c with u̲_c = Θ̄⁻¹(u̲ − ϑ̄⁰) and
//! ū_c = Θ̄⁻¹(ū − ϑ̄⁰) gives an input u = Θ⁻¹u_c + ϑ⁰ inside (3.2).

/// Ω_uc of (3.4) as a box [lo, hi] per channel.
#[derive(Debug, Clone, PartialEq)]
pub struct TightenedSet {
    /// −u̲_c, per channel.
    pub lo: Vec<f64>,
    /// ū_c, per channel.
    pub hi: Vec<f64>,
}

impl TightenedSet {
    /// (3.4) for Ω_u = [u_min, u_max] (u_min = −u̲) and the bounds ϑ̄ (`theta_bar`), ϑ̄⁰ (`offset_bar`).
    pub fn new(u_min: &[f64], u_max: &[f64], theta_bar: &[f64], offset_bar: &[f64]) -> TightenedSet {
        let n = u_min.len().min(u_max.len()).min(theta_bar.len()).min(offset_bar.len());
        let lo = (0..n).map(|c| -(-u_min[c] - offset_bar[c]) / theta_bar[c]).collect();
        let hi = (0..n).map(|c| (u_max[c] - offset_bar[c]) / theta_bar[c]).collect();
        TightenedSet { lo, hi }
    }

    /// The largest input (3.2) a command of this set can produce under Assumption 3.2's worst
    /// fault: per channel [ϑ̄·lo − ϑ̄⁰, ϑ̄·hi + ϑ̄⁰].
    pub fn worst_inputs(&self, theta_bar: &[f64], offset_bar: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let lo = self.lo.iter().zip(theta_bar.iter().zip(offset_bar)).map(|(l, (t, o))| t * l - o).collect();
        let hi = self.hi.iter().zip(theta_bar.iter().zip(offset_bar)).map(|(h, (t, o))| t * h + o).collect();
        (lo, hi)
    }

    /// `u` clipped into the box (the χ(v)·v of (3.19)–(3.20)).
    pub fn clip(&self, u: &[f64]) -> Vec<f64> {
        u.iter().zip(self.lo.iter().zip(&self.hi)).map(|(v, (l, h))| v.clamp(*l, *h)).collect()
    }
}
