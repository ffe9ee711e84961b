//! Classical fixed-step Runge–Kutta 4.

use nalgebra::DVector;

/// One RK4 step of ẋ = rhs(x) over `h`.
pub fn rk4_step(x: &DVector<f64>, h: f64, mut rhs: impl FnMut(&DVector<f64>) -> DVector<f64>) -> DVector<f64> {
    let k1 = rhs(x);
    let k2 = rhs(&(x + &k1 * (h / 2.0)));
    let k3 = rhs(&(x + &k2 * (h / 2.0)));
    let k4 = rhs(&(x + &k3 * h));
    x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rk4_is_fourth_order_on_exponential() {
        let x0 = DVector::from_element(1, 1.0);
        let err = |h: f64| {
            let mut x = x0.clone();
            for _ in 0..(1.0 / h).round() as usize {
                x = rk4_step(&x, h, |x| -x);
            }
            (x[0] - (-1.0f64).exp()).abs()
        };
        let ratio = err(0.1) / err(0.05);
        assert!((ratio - 16.0).abs() < 1.5, "ratio {ratio}");
    }
}

/// Reusable stage buffers for [`rk4_in_place`].
#[derive(Debug, Clone, Default)]
pub struct Rk4Work {
    k: [Vec<f64>; 4],
    tmp: Vec<f64>,
}

/// One RK4 step over `h` on a plain slice, allocation-free after the first call.
/// `rhs(stage, x, out)` writes ẋ into `out`; `stage` is 0..4 (times 0, h/2, h/2, h).
pub fn rk4_in_place(x: &mut [f64], h: f64, work: &mut Rk4Work, mut rhs: impl FnMut(usize, &[f64], &mut [f64])) {
    let n = x.len();
    for b in work.k.iter_mut().chain(std::iter::once(&mut work.tmp)) {
        b.resize(n, 0.0);
    }
    let [k1, k2, k3, k4] = &mut work.k;
    let tmp = &mut work.tmp;
    rhs(0, x, k1);
    for i in 0..n {
        tmp[i] = x[i] + 0.5 * h * k1[i];
    }
    rhs(1, tmp, k2);
    for i in 0..n {
        tmp[i] = x[i] + 0.5 * h * k2[i];
    }
    rhs(2, tmp, k3);
    for i in 0..n {
        tmp[i] = x[i] + h * k3[i];
    }
    rhs(3, tmp, k4);
    for i in 0..n {
        x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
}
