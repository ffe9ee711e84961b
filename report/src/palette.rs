//! Colours and strokes shared by every figure, the HTML tables and the animation: one colour per
//! agent (the seed's order: blue, orange, yellow, purple, green), the leader grey and dashed, and
//! one stroke per run when runs are overlaid.

use crate::plot::{Rgb, Stroke};

/// Agents 1..=7 in the seed's (MATLAB's) order; agent 8 on reuses them.
const AGENTS: [Rgb; 7] =
    [Rgb(0, 114, 189), Rgb(217, 83, 25), Rgb(237, 177, 32), Rgb(126, 47, 142), Rgb(119, 172, 48), Rgb(77, 190, 238), Rgb(162, 20, 47)];

/// The leader and the desired trajectories ξ₀ + Δ_i.
pub const LEADER: Rgb = Rgb(128, 128, 128);
/// Input bounds.
pub const BOUND: Rgb = Rgb(40, 40, 40);
/// Dropped messages.
pub const DROP: Rgb = Rgb(220, 30, 30);
/// Corrupted messages.
pub const CORRUPT: Rgb = Rgb(0, 0, 0);
/// Legend samples of a run's stroke.
pub const NEUTRAL: Rgb = Rgb(60, 60, 60);

/// Colour of agent `i` (1-based).
pub fn agent(i: usize) -> Rgb {
    AGENTS[(i.max(1) - 1) % AGENTS.len()]
}

/// Stroke of the `k`-th overlaid run (0-based): solid, dashed, dotted, long dashes, then again.
pub fn run_stroke(k: usize) -> Stroke {
    [Stroke::Solid, Stroke::Dashed, Stroke::Dotted, Stroke::LongDashed][k % 4]
}

/// Stroke of the `k`-th in-edge of one receiver in the link-weight figure.
pub fn edge_stroke(k: usize) -> Stroke {
    [Stroke::Solid, Stroke::Dashed, Stroke::Dotted, Stroke::LongDashed][k % 4]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seed_order_and_wrap() {
        assert_eq!(agent(1).hex(), "#0072bd");
        assert_eq!(agent(3).hex(), "#edb120");
        assert_eq!(agent(8), agent(1));
        assert_eq!(run_stroke(0), Stroke::Solid);
        assert_eq!(run_stroke(1), Stroke::Dashed);
    }
}
