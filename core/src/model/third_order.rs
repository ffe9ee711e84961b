//! The three third-order systems of the numerical example (6.75): n = 1, r = 3, state
//! (x₁, x₂, x₃), and the applied input enters directly (v = u, G = 1), so only f differs.

use nalgebra::DVector;

use super::{chain_into, Dynamics, StrictFeedback};

/// (6.75a): ẋ₃ = x₁x₂ + x₃ − x₁³ + u.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ThirdOrderA;

/// (6.75b): ẋ₃ = x₁ sin(x₂) + cos²(x₃) + u.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ThirdOrderB;

/// (6.75c) with the typo corrected (ẋ₁ = x₂, ẋ₂ = x₃ of agent 3 itself):
/// ẋ₃ = −½(x₁ + x₂ − 1)²(x₃ − 1) + u.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ThirdOrderC;

impl StrictFeedback for ThirdOrderA {
    fn r(&self) -> usize {
        3
    }

    fn f(&self, x: &[f64]) -> DVector<f64> {
        DVector::from_element(1, x[0] * x[1] + x[2] - x[0].powi(3))
    }
}

impl StrictFeedback for ThirdOrderB {
    fn r(&self) -> usize {
        3
    }

    fn f(&self, x: &[f64]) -> DVector<f64> {
        DVector::from_element(1, x[0] * x[1].sin() + x[2].cos().powi(2))
    }
}

impl StrictFeedback for ThirdOrderC {
    fn r(&self) -> usize {
        3
    }

    fn f(&self, x: &[f64]) -> DVector<f64> {
        let a = x[0] + x[1] - 1.0;
        DVector::from_element(1, -0.5 * a * a * (x[2] - 1.0))
    }
}

/// The plant side is the same for all three: a scalar chain of three integrators with f on top.
macro_rules! scalar_third_order_plant {
    ($($model:ty),*) => {$(
        impl Dynamics for $model {
            fn n(&self) -> usize {
                1
            }

            fn nx(&self) -> usize {
                3
            }

            fn nu(&self) -> usize {
                1
            }

            fn rhs_virtual_into(&self, x: &[f64], v: &[f64], out: &mut [f64]) {
                let top = chain_into(1, 3, x, out);
                let f = self.f(x);
                top[0] = f[0] + v[0];
            }
        }
    )*};
}

scalar_third_order_plant!(ThirdOrderA, ThirdOrderB, ThirdOrderC);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn third_order_c_uses_its_own_state() {
        let dx = ThirdOrderC.rhs_virtual(&[0.5, 2.0, 3.0], &[0.0]);
        assert_eq!((dx[0], dx[1]), (2.0, 3.0));
        assert!((dx[2] - (-0.5 * 1.5f64.powi(2) * 2.0)).abs() < 1e-12);
    }

    #[test]
    fn the_plant_rhs_matches_the_strict_feedback_form() {
        let (x, v) = ([0.3, -1.2, 0.7], [0.4]);
        let models: [&dyn StrictFeedback; 3] = [&ThirdOrderA, &ThirdOrderB, &ThirdOrderC];
        for m in models {
            let mut out = [0.0; 3];
            m.rhs_virtual_into(&x, &v, &mut out);
            assert_eq!(out.as_slice(), m.rhs_virtual(&x, &v).as_slice());
        }
    }
}
