//! Chapter 3's Example 2 (3.36): the planar kinematics of a UAV, ẋ = R(ψ)u, with state
//! x = (ζ_x, ζ_y, ψ) and input u = (v_x, v_y, ω_ψ) in the body frame. In the form (6.1) it has
//! r = 1, n = 3, f = 0 and G(x) = R(ψ) = [[cψ, −sψ, 0], [sψ, cψ, 0], [0, 0, 1]]; the virtual input
//! is the applied one (v = u), so the input sets are boxes on u.

use nalgebra::{DMatrix, DVector};

use super::{Dynamics, StrictFeedback};

/// (3.36): ẋ = R(ψ)u.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PlanarKinematic;

/// R(ψ) of (3.36).
pub fn rotation(psi: f64) -> DMatrix<f64> {
    let (s, c) = psi.sin_cos();
    DMatrix::from_row_slice(3, 3, &[c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0])
}

impl Dynamics for PlanarKinematic {
    fn n(&self) -> usize {
        3
    }

    fn nx(&self) -> usize {
        3
    }

    fn nu(&self) -> usize {
        3
    }

    fn rhs_virtual_into(&self, x: &[f64], v: &[f64], out: &mut [f64]) {
        let (s, c) = x[2].sin_cos();
        out[0] = c * v[0] - s * v[1];
        out[1] = s * v[0] + c * v[1];
        out[2] = v[2];
    }
}

impl StrictFeedback for PlanarKinematic {
    fn r(&self) -> usize {
        1
    }

    fn f(&self, _x: &[f64]) -> DVector<f64> {
        DVector::zeros(3)
    }

    fn g(&self, x: &[f64]) -> DMatrix<f64> {
        rotation(x[2])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_plant_side_and_the_form_6_1_agree() {
        let m = PlanarKinematic;
        let (x, u) = ([1.0, -2.0, 0.7], [0.3, -1.1, 0.4]);
        let mut a = [0.0; 3];
        m.rhs_virtual_into(&x, &u, &mut a);
        let b = m.rhs_virtual(&x, &u);
        for c in 0..3 {
            assert!((a[c] - b[c]).abs() < 1e-15);
        }
        // R(ψ) is a rotation: RᵀR = I.
        let r = rotation(0.7);
        assert!((r.transpose() * &r - DMatrix::<f64>::identity(3, 3)).norm() < 1e-14);
    }
}
