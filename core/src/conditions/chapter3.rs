//! Chapter 3's tightened input set (3.4): u̲_c = Θ̄⁻¹(u̲ − ϑ̄⁰) and ū_c = Θ̄⁻¹(ū − ϑ̄⁰), so that every
//! fault of Assumption 3.2 (ϑ ∈ [1/ϑ̄, ϑ̄], |ϑ⁰| ≤ ϑ̄⁰) keeps the actual input u = Θ⁻¹u_c + ϑ⁰
//! inside Ω_u. With magnitudes Ω_u = [−u̲, ū] and Ω_uc = [−u̲_c, ū_c], each bound gives one equation
//! ϑ̄·(bound of u_c) + ϑ̄⁰ = (bound of u). The seed never prints (ϑ̄, ϑ̄⁰): they are recovered here as
//! the one pair that fits every bound of every channel (least squares, with its residual: 0 when
//! the sets are exactly (3.4) of one pair).

use super::Condition;

/// (ϑ̄, ϑ̄⁰, largest residual) fitting ϑ̄·a + ϑ̄⁰ = b over the (u_c bound a, u bound b) magnitude
/// pairs; None when the pairs do not determine both (every a equal).
pub fn implied_bounds(pairs: &[(f64, f64)]) -> Option<(f64, f64, f64)> {
    let n = pairs.len() as f64;
    let (sa, sb) = pairs.iter().fold((0.0, 0.0), |(sa, sb), (a, b)| (sa + a, sb + b));
    let (ma, mb) = (sa / n, sb / n);
    let (sab, saa) = pairs.iter().fold((0.0, 0.0), |(sab, saa), (a, b)| (sab + (a - ma) * (b - mb), saa + (a - ma) * (a - ma)));
    if saa <= 1e-12 || saa.is_nan() {
        return None;
    }
    let bar = sab / saa;
    let bar0 = mb - bar * ma;
    let residual = pairs.iter().map(|(a, b)| (bar * a + bar0 - b).abs()).fold(0.0, f64::max);
    Some((bar, bar0, residual))
}

/// The bounds implied by the input sets (magnitude pairs as for [`implied_bounds`]), and per
/// channel whether the scenario's fault (ϑ, ϑ⁰) lies inside them (Assumption 3.2).
pub fn conditions(pairs: &[(f64, f64)], faults: &[(f64, f64)]) -> Vec<Condition> {
    let Some((bar, bar0, residual)) = implied_bounds(pairs) else { return Vec::new() };
    let mut out = vec![
        Condition::at_least(
            "tightening_3_4_bar",
            "(3.4)",
            format!("ϑ̄ implied by Ω_u and Ω_uc (fit residual {residual:.2e}), ≥ 1"),
            bar,
            1.0,
        ),
        Condition::at_least("tightening_3_4_bar0", "(3.4)", "ϑ̄⁰ implied by Ω_u and Ω_uc, ≥ 0", bar0, 0.0),
    ];
    for (c, (theta, theta0)) in faults.iter().enumerate() {
        let ch = c + 1;
        let inside = (theta - 1.0 / bar).min(bar - theta);
        out.push(Condition::at_least(
            format!("assumption_3_2_theta[{ch}]"),
            "Assumption 3.2",
            "ϑ ∈ [1/ϑ̄, ϑ̄] (distance inside)",
            inside,
            0.0,
        ));
        out.push(Condition::at_most(format!("assumption_3_2_theta0[{ch}]"), "Assumption 3.2", "|ϑ⁰| ≤ ϑ̄⁰", theta0.abs(), bar0));
    }
    out
}

/// A Chapter 3 scenario's (3.4): per channel the Ω_uc it gives (must be non-empty and contain 0),
/// the (ϑ̄, ϑ̄⁰) recovered from Ω_u and that Ω_uc (the seed prints only the two sets: (3.33)–(3.34),
/// (3.37)–(3.38)), and Assumption 3.2 for the scenario's input faults.
pub fn of_scenario(s: &crate::Scenario) -> Vec<Condition> {
    let (Some(c3), Some(a)) = (&s.chapter3, s.agents.first()) else { return Vec::new() };
    let set = crate::chapter3::TightenedSet::new(&a.u_min, &a.u_max, &c3.theta_bar, &c3.offset_bar);
    let mut out = Vec::new();
    let mut pairs = Vec::new();
    for (c, (lo, hi)) in set.lo.iter().zip(&set.hi).enumerate() {
        let ch = c + 1;
        out.push(Condition::at_most(
            format!("tightening_3_4_uc_min[{ch}]"),
            "(3.4)",
            format!("lower end of Ω_uc = [{lo:.4}, {hi:.4}] ≤ 0"),
            *lo,
            0.0,
        ));
        out.push(Condition::at_least(
            format!("tightening_3_4_uc_max[{ch}]"),
            "(3.4)",
            format!("upper end of Ω_uc = [{lo:.4}, {hi:.4}] ≥ 0"),
            *hi,
            0.0,
        ));
        pairs.push((-lo, -a.u_min[c]));
        pairs.push((*hi, a.u_max[c]));
    }
    let faults: Vec<(f64, f64)> = s
        .faults
        .iter()
        .filter_map(|f| match &f.fault {
            crate::scenario::FaultKind::Input { theta, offset, reading } => Some(crate::scenario::InputFault::new(theta, offset, *reading)),
            _ => None,
        })
        .flat_map(|f| f.theta.into_iter().zip(f.offset.into_iter().chain(std::iter::repeat(0.0))).collect::<Vec<_>>())
        .collect();
    out.extend(conditions(&pairs, &faults));
    out
}
