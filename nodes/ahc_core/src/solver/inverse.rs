//! The general solver for the small iteration matrix W = shift I - J of
//! implicit methods: its inverse, by Gauss-Jordan elimination with partial
//! pivoting.
//!
//! ROS3 solves with W three times per step, each right-hand side depending
//! on the previous solution, so triangular substitutions run one dependent
//! multiply-add after another; with the explicit inverse each solve is a
//! matrix-vector product with independent rows, faster than an LU here and
//! far faster than nalgebra's generic `LU` at this size. The solutions agree
//! with LU ones to round-off (tested below on badly scaled matrices).

use super::ShiftedSolve;
use nalgebra::SMatrix;

#[derive(Debug, Clone, Copy)]
pub struct Inverse<const N: usize> {
    /// Row-major inverse.
    inv: [[f64; N]; N],
}

impl<const N: usize> ShiftedSolve<N> for Inverse<N> {
    /// The inverse of `shift I - m`; `None` when that is singular to working precision.
    fn factor(m: &SMatrix<f64, N, N>, shift: f64) -> Option<Self> {
        // [A | I] -> [I | A^-1], A = shift I - m.
        let mut a = [[0.0; N]; N];
        let mut inv = [[0.0; N]; N];
        for i in 0..N {
            for j in 0..N {
                a[i][j] = -m[(i, j)];
            }
            a[i][i] += shift;
            inv[i][i] = 1.0;
        }
        for k in 0..N {
            let mut pivot = k;
            for i in k + 1..N {
                if a[i][k].abs() > a[pivot][k].abs() {
                    pivot = i;
                }
            }
            if a[pivot][k] == 0.0 || !a[pivot][k].is_finite() {
                return None;
            }
            if pivot != k {
                a.swap(k, pivot);
                inv.swap(k, pivot);
            }
            let p = 1.0 / a[k][k];
            for j in 0..N {
                a[k][j] *= p;
                inv[k][j] *= p;
            }
            for i in 0..N {
                let l = a[i][k];
                if i != k && l != 0.0 {
                    for j in 0..N {
                        a[i][j] -= l * a[k][j];
                        inv[i][j] -= l * inv[k][j];
                    }
                }
            }
        }
        Some(Inverse { inv })
    }

    /// W^-1 b.
    fn solve(&self, b: &[f64; N]) -> [f64; N] {
        std::array::from_fn(|i| {
            let row = &self.inv[i];
            let mut s = 0.0;
            for j in 0..N {
                s += row[j] * b[j];
            }
            s
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SVector;
    use rand::{Rng, SeedableRng};

    #[test]
    fn solves_badly_scaled_sparse_and_dense_systems_like_lu() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        for case in 0..400 {
            // Entries spanning 1e-6 .. 1e7, as the plant's iteration matrix has;
            // every other case with half of them zero.
            let sparse = case % 2 == 1;
            let m = SMatrix::<f64, 6, 6>::from_fn(|i, j| {
                if sparse && i != j && rng.gen_bool(0.5) {
                    0.0
                } else {
                    rng.gen_range(-1.0..1.0) * 10f64.powf(rng.gen_range(-6.0..7.0))
                }
            });
            let b = SVector::<f64, 6>::from_fn(|_, _| rng.gen_range(-1.0..1.0));
            let ours = SVector::from(Inverse::factor(&(-m), 0.0).unwrap().solve(&b.into()));
            let reference = m.lu().solve(&b).unwrap();
            let residual = (m * ours - b).norm();
            assert!(residual <= 1e-8 * (m.norm() * ours.norm()).max(1.0), "residual {residual:e}");
            assert!((ours - reference).norm() <= 1e-6 * reference.norm().max(1e-12), "{ours} vs {reference}");
        }
    }

    #[test]
    fn shifted_is_shift_minus_the_matrix() {
        let m = SMatrix::<f64, 2, 2>::new(1.0, 2.0, 3.0, 4.0);
        let x = Inverse::factor(&m, 10.0).unwrap().solve(&[1.0, 1.0]);
        let w = SMatrix::<f64, 2, 2>::identity() * 10.0 - m;
        let r = w * SVector::from(x) - SVector::from([1.0, 1.0]);
        assert!(r.norm() < 1e-14);
    }

    #[test]
    fn detects_singular_matrices() {
        let mut m = SMatrix::<f64, 3, 3>::identity();
        m[(2, 2)] = 0.0;
        assert!(Inverse::factor(&m, 1.0).is_none());
    }
}
