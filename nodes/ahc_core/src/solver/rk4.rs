//! Classical fourth-order Runge-Kutta with a fixed step: an independent,
//! simple integrator that the tests use to build converged reference
//! solutions (at steps of about a microsecond).

use super::System;
use nalgebra::SVector;

pub fn advance<const N: usize>(system: &impl System<N>, t: f64, x: &mut SVector<f64, N>, dt: f64, steps: usize) {
    let h = dt / steps as f64;
    for i in 0..steps {
        let ti = t + i as f64 * h;
        let k1 = system.rhs(ti, x);
        let k2 = system.rhs(ti + 0.5 * h, &(*x + k1 * (0.5 * h)));
        let k3 = system.rhs(ti + 0.5 * h, &(*x + k2 * (0.5 * h)));
        let k4 = system.rhs(ti + h, &(*x + k3 * h));
        *x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
    }
}
