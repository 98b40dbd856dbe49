//! ROS3: the three-stage, third-order, L-stable Rosenbrock method with an
//! embedded second-order error estimate (Sandu et al. 1997; coefficients as
//! in KPP's `Ros3`). Two function evaluations, one Jacobian and one LU
//! factorisation per step.

use super::{Linearization, ShiftedSolve, System};
use crate::error::StepError;
use nalgebra::SVector;

const GAMMA: f64 = 0.435_866_521_508_459;
const A21: f64 = 1.0;
const C21: f64 = -1.015_617_108_387_770_2;
const C31: f64 = 4.075_995_645_253_77;
const C32: f64 = 9.207_679_429_833_079;
const M: [f64; 3] = [1.0, 6.169_794_704_382_824_6, -0.427_722_565_432_185_73];
const E: [f64; 3] = [0.5, -2.907_955_871_680_547, 0.223_540_698_978_115_7];
const ALPHA2: f64 = 0.435_866_521_508_459;
/// Where within a step ROS3 evaluates f besides its start, as a fraction of the step.
pub const STAGE_OFFSET: f64 = ALPHA2;
const GAMMA_SUM: [f64; 3] = [0.435_866_521_508_459, 0.242_919_964_548_168_04, 2.185_138_002_766_405_8];

/// Per-component error tolerance: |err_i| <= abs_i + rel * |x_i|.
#[derive(Debug, Clone, Copy)]
pub struct Tolerance<const N: usize> {
    pub abs: SVector<f64, N>,
    pub rel: f64,
}

/// Work counters, for benchmarks and accuracy studies.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StepStats {
    pub accepted: u64,
    pub rejected: u64,
}

/// Adaptive ROS3 integrator. Its step never crosses the end of the interval
/// it is asked to advance over (the control period, where inputs change).
#[derive(Debug, Clone)]
pub struct Rosenbrock<const N: usize> {
    pub tolerance: Tolerance<N>,
    /// Largest step; also the first step tried in each interval.
    pub max_step: f64,
    pub min_step: f64,
    pub stats: StepStats,
    /// Step size that succeeded last, tried first in the next interval.
    next_step: f64,
    /// The linearisation of the current step, and the point it was made at
    /// when that is still the state to step from.
    lin: Linearization<N>,
    primed: Option<(f64, SVector<f64, N>)>,
}

impl<const N: usize> Rosenbrock<N> {
    pub fn new(tolerance: Tolerance<N>, max_step: f64) -> Self {
        Rosenbrock {
            tolerance,
            max_step,
            min_step: 1e-9,
            stats: StepStats::default(),
            next_step: max_step,
            lin: Linearization::default(),
            primed: None,
        }
    }

    /// Lets the caller linearise at (t, x) for its own use (`fill` writes the
    /// buffer); the next step from there reuses it.
    pub fn prime_with<R>(&mut self, t: f64, x: SVector<f64, N>, fill: impl FnOnce(&mut Linearization<N>) -> R) -> R {
        let r = fill(&mut self.lin);
        self.primed = Some((t, x));
        r
    }

    /// Advances `x` from `t` to `t + dt`, subdividing as the error estimate requires.
    pub fn advance(
        &mut self,
        system: &impl System<N>,
        t: f64,
        x: &mut SVector<f64, N>,
        dt: f64,
    ) -> Result<(), StepError> {
        let end = t + dt;
        let mut now = t;
        let mut h = self.next_step.min(self.max_step);
        while now < end {
            let remaining = end - now;
            // Take the rest in one step if it is close to h, to avoid slivers.
            let last = remaining <= h * 1.01;
            let step = if last { remaining } else { h };
            if self.primed != Some((now, *x)) {
                system.linearize(now, x, &mut self.lin);
                self.primed = Some((now, *x));
            }
            let (x_new, err) = step_ros3(system, now, x, step, &self.tolerance, &self.lin)?;
            if err <= 1.0 {
                self.primed = None;
                *x = x_new;
                now = if last { end } else { now + step };
                self.stats.accepted += 1;
                // Grow at most 5x; the usual 0.9 safety, order-3 exponent. At the
                // largest step with err <= 0.9^3 there is nothing to compute.
                h = if step >= 0.999 * self.max_step && err <= 0.729 {
                    self.max_step
                } else {
                    (step * (0.9 / err.max(1e-12).cbrt()).clamp(0.2, 5.0)).min(self.max_step)
                };
                if last {
                    self.next_step = h.max(step);
                }
            } else {
                self.stats.rejected += 1;
                h = step * (0.9 / err.cbrt()).clamp(0.1, 0.5);
                if h < self.min_step {
                    return Err(StepError::StepTooSmall { t: now, min_step: self.min_step });
                }
            }
        }
        Ok(())
    }
}

/// One ROS3 step of size h from the linearisation `lin` at (t, x): the new
/// state and the scaled error norm (<= 1 is acceptable).
pub fn step_ros3<const N: usize, S: System<N>>(
    system: &S,
    t: f64,
    x: &SVector<f64, N>,
    h: f64,
    tol: &Tolerance<N>,
    lin: &Linearization<N>,
) -> Result<(SVector<f64, N>, f64), StepError> {
    let Linearization { f: f0, jacobian, dfdt } = lin;
    // W = 1/(h gamma) I - J, factorised once for all stages. The stage
    // arithmetic runs on plain arrays: nalgebra's iterator-based vector ops
    // cost more than the model itself at this size.
    let w = S::Factor::factor(jacobian, 1.0 / (h * GAMMA)).ok_or(StepError::Singular { t })?;
    let ft: [f64; N] = dfdt.map(Into::into).unwrap_or([0.0; N]);
    let f0: [f64; N] = (*f0).into();
    let x0: [f64; N] = (*x).into();
    let stage = |rhs: [f64; N], g: f64| w.solve(&std::array::from_fn(|i| rhs[i] + ft[i] * h * g));
    let k1 = stage(f0, GAMMA_SUM[0]);
    let f2: [f64; N] = system.rhs(t + ALPHA2 * h, &SVector::from(std::array::from_fn(|i| x0[i] + A21 * k1[i]))).into();
    let k2 = stage(std::array::from_fn(|i| f2[i] + k1[i] * (C21 / h)), GAMMA_SUM[1]);
    // Stage 3 evaluates f at the same point as stage 2 (A31 = A21, A32 = 0).
    let k3 = stage(std::array::from_fn(|i| f2[i] + k1[i] * (C31 / h) + k2[i] * (C32 / h)), GAMMA_SUM[2]);
    let x_new: [f64; N] = std::array::from_fn(|i| x0[i] + k1[i] * M[0] + k2[i] * M[1] + k3[i] * M[2]);
    let mut sum = 0.0;
    for i in 0..N {
        let err = k1[i] * E[0] + k2[i] * E[1] + k3[i] * E[2];
        let scale = tol.abs[i] + tol.rel * x0[i].abs().max(x_new[i].abs());
        sum += (err / scale).powi(2);
    }
    let norm = (sum / N as f64).sqrt();
    if !norm.is_finite() {
        return Err(StepError::NonFinite { t, state: "Rosenbrock stage" });
    }
    Ok((SVector::from(x_new), norm))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solver::Inverse;
    use nalgebra::{Matrix2, SMatrix, Vector2};

    /// Linear test system x' = A x with a known solution.
    struct Linear(Matrix2<f64>);
    impl System<2> for Linear {
        type Factor = Inverse<2>;
        fn rhs(&self, _t: f64, x: &Vector2<f64>) -> Vector2<f64> {
            self.0 * x
        }
        fn linearize(&self, t: f64, x: &Vector2<f64>, out: &mut Linearization<2>) {
            *out = Linearization { f: self.rhs(t, x), jacobian: self.0, dfdt: None };
        }
    }

    /// x' = -k (x - cos t): stiff relaxation onto a moving target (non-autonomous).
    struct Prothero(f64);
    impl System<1> for Prothero {
        type Factor = Inverse<1>;
        fn rhs(&self, t: f64, x: &SVector<f64, 1>) -> SVector<f64, 1> {
            SVector::<f64, 1>::new(-self.0 * (x[0] - t.cos()) - t.sin())
        }
        fn linearize(&self, t: f64, x: &SVector<f64, 1>, out: &mut Linearization<1>) {
            *out = Linearization {
                f: self.rhs(t, x),
                jacobian: SMatrix::<f64, 1, 1>::new(-self.0),
                dfdt: Some(SVector::<f64, 1>::new(-self.0 * t.sin() - t.cos())),
            };
        }
    }

    fn linearized<const N: usize>(sys: &impl System<N>, t: f64, x: &SVector<f64, N>) -> Linearization<N> {
        let mut lin = Linearization::default();
        sys.linearize(t, x, &mut lin);
        lin
    }

    fn tol2() -> Tolerance<2> {
        Tolerance { abs: Vector2::new(1e-12, 1e-12), rel: 0.0 }
    }

    #[test]
    fn third_order_convergence_on_an_oscillator() {
        // Damped oscillator 10 Hz, zeta 0.1: error should fall ~8x per halving.
        let w = 2.0 * std::f64::consts::PI * 10.0;
        let sys = Linear(Matrix2::new(0.0, 1.0, -w * w, -2.0 * 0.1 * w));
        let exact = |t: f64| {
            let wd = w * (1.0f64 - 0.01).sqrt();
            let s = 0.1 * w;
            (-s * t).exp() * ((wd * t).cos() + s / wd * (wd * t).sin())
        };
        let error_with = |h: f64| {
            let mut x = Vector2::new(1.0, 0.0);
            let n = (0.2 / h).round() as usize;
            for i in 0..n {
                x = step_ros3(&sys, i as f64 * h, &x, h, &tol2(), &linearized(&sys, i as f64 * h, &x)).unwrap().0;
            }
            (x[0] - exact(0.2)).abs()
        };
        let (e1, e2) = (error_with(1e-3), error_with(5e-4));
        let order = (e1 / e2).log2();
        assert!((2.7..3.4).contains(&order), "observed order {order:.2} (errors {e1:e}, {e2:e})");
    }

    #[test]
    fn l_stable_on_very_stiff_decay() {
        // lambda h = -1e6: the stiff component must be damped, not amplified.
        let sys = Linear(Matrix2::new(-1e6, 0.0, 0.0, -1.0));
        let x0 = Vector2::new(1.0, 1.0);
        let (x, _) = step_ros3(&sys, 0.0, &x0, 1.0, &tol2(), &linearized(&sys, 0.0, &x0)).unwrap();
        assert!(x[0].abs() < 1e-5, "stiff component {}", x[0]);
        assert!((x[1] - (-1.0f64).exp()).abs() < 0.05, "smooth component {}", x[1]);
    }

    #[test]
    fn non_autonomous_stiff_problem_tracks_the_exact_solution() {
        // Exact solution x = cos t for x(0) = 1.
        let sys = Prothero(1e5);
        let tol = Tolerance { abs: SVector::<f64, 1>::new(1e-8), rel: 1e-8 };
        let mut ros = Rosenbrock::new(tol, 0.01);
        let mut x = SVector::<f64, 1>::new(1.0);
        for i in 0..200 {
            ros.advance(&sys, i as f64 * 0.01, &mut x, 0.01).unwrap();
        }
        assert!((x[0] - 2.0f64.cos()).abs() < 1e-6, "x(2) = {} vs {}", x[0], 2.0f64.cos());
    }

    #[test]
    fn adaptive_steps_meet_the_tolerance_and_subdivide() {
        let w = 2.0 * std::f64::consts::PI * 50.0;
        let sys = Linear(Matrix2::new(0.0, 1.0, -w * w, -2.0 * 0.05 * w));
        let tol = Tolerance { abs: Vector2::new(1e-7, 1e-7 * w), rel: 0.0 };
        let mut ros = Rosenbrock::new(tol, 0.01);
        let mut x = Vector2::new(1.0, 0.0);
        ros.advance(&sys, 0.0, &mut x, 0.1).unwrap();
        let s = 0.05 * w;
        let wd = w * (1.0f64 - 0.0025).sqrt();
        let exact = (-s * 0.1).exp() * ((wd * 0.1).cos() + s / wd * (wd * 0.1).sin());
        assert!((x[0] - exact).abs() < 2e-5, "x = {} exact {}", x[0], exact);
        assert!(ros.stats.accepted > 10, "should have subdivided: {:?}", ros.stats);
    }
}
