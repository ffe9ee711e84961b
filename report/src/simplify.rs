//! Polyline simplification in pixel space (Ramer–Douglas–Peucker): a 3000-sample curve drawn
//! 1100 px wide keeps only the vertices that move it by more than a fraction of a pixel, which
//! makes the SVGs (and the HTML that inlines them) several times smaller without a visible change.

/// Indices of the points to keep so that no dropped point lies farther than `tolerance` from
/// the kept polyline. The first and last points are always kept.
pub fn keep_indices(points: &[(f64, f64)], tolerance: f64) -> Vec<usize> {
    let n = points.len();
    if n <= 2 {
        return (0..n).collect();
    }
    let mut keep = vec![false; n];
    keep[0] = true;
    keep[n - 1] = true;
    let mut stack = vec![(0usize, n - 1)];
    while let Some((a, b)) = stack.pop() {
        if b <= a + 1 {
            continue;
        }
        let (far, dist) = farthest(points, a, b);
        if dist > tolerance {
            keep[far] = true;
            stack.push((a, far));
            stack.push((far, b));
        }
    }
    (0..n).filter(|&k| keep[k]).collect()
}

/// The point strictly between a and b farthest from the segment a–b, and its distance.
fn farthest(p: &[(f64, f64)], a: usize, b: usize) -> (usize, f64) {
    let (ax, ay) = p[a];
    let (dx, dy) = (p[b].0 - ax, p[b].1 - ay);
    let len2 = dx * dx + dy * dy;
    let mut best = (a + 1, -1.0);
    for (k, &(x, y)) in p.iter().enumerate().take(b).skip(a + 1) {
        let d = if len2 == 0.0 {
            ((x - ax).powi(2) + (y - ay).powi(2)).sqrt()
        } else {
            let s = (((x - ax) * dx + (y - ay) * dy) / len2).clamp(0.0, 1.0);
            ((x - ax - s * dx).powi(2) + (y - ay - s * dy).powi(2)).sqrt()
        };
        if d > best.1 {
            best = (k, d);
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn straight_line_keeps_its_ends_and_a_corner_survives() {
        let line: Vec<(f64, f64)> = (0..100).map(|k| (k as f64, 2.0 * k as f64)).collect();
        assert_eq!(keep_indices(&line, 0.5), vec![0, 99]);
        let mut corner = line.clone();
        corner[50].1 += 10.0;
        assert_eq!(keep_indices(&corner, 0.5), vec![0, 49, 50, 51, 99]);
    }

    #[test]
    fn an_overshoot_beyond_the_segment_end_is_kept() {
        // Retracing inside the segment draws the same pixels; going past its end does not.
        let path = [(0.0, 0.0), (20.0, 0.0), (10.0, 0.0)];
        assert_eq!(keep_indices(&path, 0.5), vec![0, 1, 2]);
    }
}
