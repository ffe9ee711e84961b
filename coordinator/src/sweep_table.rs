//! The table `coordinator sweep` prints: each limit beside the seed's (Chapter 4, Section 4.5:
//! 17 %, 3.2 N, 1.6 N·m), with the reading of "loss of effectiveness" it uses.

use crate::sweep::{Dimension, SweepReport};

/// The seed's tolerable-fault figures (Section 4.5, the dual-rate controller of Chapter 4).
fn seed_figure(dim: Dimension) -> &'static str {
    match dim {
        Dimension::Loe => "17 %",
        Dimension::Thrust => "3.2 N",
        Dimension::Torque => "1.6 N·m",
    }
}

/// One line per limit.
pub fn table(r: &SweepReport) -> String {
    let mut out = format!(
        "{}: agent {}'s fault (loss {:?}, bias {:?} N); fails when its error over the last {} s exceeds {} m, or a value is non-finite\n",
        r.scenario, r.agent, r.base_loss, r.base_bias, r.criterion.window, r.criterion.threshold
    );
    out.push_str("dimension  adaptation  from (scenario)  tracks up to      fails from       as m/ϑ rise   seed (Ch. 4)  probes\n");
    for l in &r.limits {
        let f = |v: Option<f64>| v.map_or("—".to_string(), |x| format!("{x:.4}"));
        let rise = match (l.dimension, l.tracked_up_to) {
            // "Loss of effectiveness" read as the rise of the multiplicative parameter m/ϑ.
            (Dimension::Loe, Some(x)) if x < 1.0 => format!("{:.1} %", 100.0 * (1.0 / (1.0 - x) - 1.0)),
            _ => "".into(),
        };
        out.push_str(&format!(
            "{:<9}  {:<10}  {:<15}  {:<15}  {:<15}  {:<12}  {:<12}  {}\n",
            format!("{:?}", l.dimension).to_lowercase(),
            l.adaptation,
            format!("{:.4} {}", l.start, l.dimension.unit()),
            format!("{} {}", f(l.tracked_up_to), l.dimension.unit()),
            format!("{} {}", f(l.failed_from), l.dimension.unit()),
            rise,
            seed_figure(l.dimension),
            l.probes.len()
        ));
    }
    out.push_str(&format!("wall time {:.1} s\n", r.wall_s));
    out
}
