//! Time integration of the plant.
//!
//! The winch is stiff: the tanh direction switches of friction and efficiency
//! (eq 6.8, 6.10, 8.4) act like a damper of ~1.8e4 N m s/rad on ~0.01 kg m^2
//! near zero speed (eigenvalue ~ -2e6 1/s), the wire damper on the payload
//! reaches ~ -2e3 1/s and the orifices near zero pressure drop several
//! thousand 1/s, while the dynamics of interest are below 150 Hz. An explicit
//! method would need ~1 us steps; the L-stable Rosenbrock method here takes
//! one step per control period and subdivides only where its error estimate
//! asks for it.

mod inverse;
#[cfg(test)]
pub(crate) mod rk4;
mod rosenbrock;

pub use inverse::Inverse;
pub use rosenbrock::{Rosenbrock, StepStats, Tolerance, STAGE_OFFSET};

use nalgebra::{SMatrix, SVector};

/// f, df/dx and (for a non-autonomous system) df/dt at one point.
#[derive(Debug, Clone, PartialEq)]
pub struct Linearization<const N: usize> {
    pub f: SVector<f64, N>,
    pub jacobian: SMatrix<f64, N, N>,
    /// `None` when f does not depend on t directly.
    pub dfdt: Option<SVector<f64, N>>,
}

impl<const N: usize> Default for Linearization<N> {
    fn default() -> Self {
        Linearization { f: SVector::zeros(), jacobian: SMatrix::zeros(), dfdt: None }
    }
}

/// Solves with the iteration matrix W = shift I - J of an implicit step.
pub trait ShiftedSolve<const N: usize>: Sized {
    /// Prepares W; `None` when it is singular.
    fn factor(jacobian: &SMatrix<f64, N, N>, shift: f64) -> Option<Self>;
    /// W^-1 b.
    fn solve(&self, b: &[f64; N]) -> [f64; N];
}

/// An ODE system dx/dt = f(t, x) of fixed size N.
///
/// `linearize` writes f with its derivatives (they share most of the work)
/// into a buffer the solver keeps. `Factor` solves with the iteration
/// matrix: [`Inverse`] in general, or a solver that knows the Jacobian's sparsity.
pub trait System<const N: usize> {
    type Factor: ShiftedSolve<N>;
    fn rhs(&self, t: f64, x: &SVector<f64, N>) -> SVector<f64, N>;
    fn linearize(&self, t: f64, x: &SVector<f64, N>, out: &mut Linearization<N>);
}
