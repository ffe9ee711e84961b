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
