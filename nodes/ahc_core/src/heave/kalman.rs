//! A Kalman filter on the heave's kinematics: by default the state (z, z',
//! z'', z''') with the snap as white noise of intensity q (or three states
//! with white jerk), the heave measured with noise r. In steady state it is
//! a tracking loop that follows a polynomial motion without error, so its
//! rate and acceleration lag a wave far less than a finite difference does
//! (which lags by half its window plus its smoothing), for less noise.
//! q sets the bandwidth, about (q / (r^2 dt))^(1/(2N)) rad/s for N states:
//! higher is less lag and more noise (9 rad/s for the defaults at 100 Hz).
//!
//! Predicting `h` ahead is the model's own propagation, z + z' h + z'' h^2/2
//! + z''' h^3/6 (a Kalman predictor).

use super::HeaveSample;
use crate::params::{check, ParamError};
use serde::{Deserialize, Serialize};

/// `mru.estimator.kalman.*`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct KalmanParams {
    /// States: 3 (heave, rate, acceleration; white jerk) or 4 (and jerk;
    /// white snap), which lags less in acceleration.
    pub states: i64,
    /// Intensity of the white noise driving the last state, m^2/s^5 (jerk,
    /// 3 states) or m^2/s^7 (snap, 4 states).
    pub process_noise: f64,
    /// Standard deviation of the measured heave's noise, m (TSS1's 1 cm
    /// resolution alone is 2.9 mm).
    pub measurement_noise: f64,
}

impl Default for KalmanParams {
    fn default() -> Self {
        KalmanParams { states: 4, process_noise: 10.0, measurement_noise: 0.005 }
    }
}

impl KalmanParams {
    pub fn validate(&self) -> Result<(), ParamError> {
        if !(3..=4).contains(&self.states) {
            return Err(ParamError::invalid("mru.estimator.kalman.states", self.states, "must be 3 or 4"));
        }
        check("mru.estimator.kalman.process_noise", self.process_noise, self.process_noise > 0.0, "must be positive")?;
        check(
            "mru.estimator.kalman.measurement_noise",
            self.measurement_noise,
            self.measurement_noise > 0.0,
            "must be positive",
        )
    }
}

/// Initial standard deviation of each derivative (m/s, m/s^2, m/s^3).
const INITIAL_DERIVATIVE_SIGMA: f64 = 2.0;
const MAX: usize = 4;

#[derive(Debug, Clone, PartialEq)]
pub struct HeaveKalman {
    n: usize,
    q: f64,
    r: f64,
    x: [f64; MAX],
    p: [[f64; MAX]; MAX],
    last_t: Option<f64>,
}

fn factorial(k: usize) -> f64 {
    (1..=k).map(|i| i as f64).product()
}

impl HeaveKalman {
    pub fn new(params: &KalmanParams) -> Result<Self, ParamError> {
        params.validate()?;
        let r = params.measurement_noise * params.measurement_noise;
        Ok(HeaveKalman {
            n: params.states as usize,
            q: params.process_noise,
            r,
            x: [0.0; MAX],
            p: [[0.0; MAX]; MAX],
            last_t: None,
        })
    }

    /// Forgets the motion (after a gap in the input).
    pub fn reset(&mut self) {
        self.last_t = None;
    }

    /// Takes the heave measured at time `t` (s), in time order.
    pub fn update(&mut self, t: f64, z: f64) {
        match self.last_t {
            None => {
                self.x = [0.0; MAX];
                self.x[0] = z;
                self.p = [[0.0; MAX]; MAX];
                self.p[0][0] = self.r;
                for i in 1..self.n {
                    self.p[i][i] = INITIAL_DERIVATIVE_SIGMA * INITIAL_DERIVATIVE_SIGMA;
                }
            }
            Some(last) => {
                self.propagate((t - last).max(0.0));
                self.measure(z);
            }
        }
        self.last_t = Some(t);
    }

    /// x <- F x, P <- F P F^T + Q for the chain of integrators: F_ij =
    /// dt^(j-i) / (j-i)!, Q_ij = q dt^m / (m (N-1-i)! (N-1-j)!), m = 2N-1-i-j.
    // Index loops read as the matrix algebra they are.
    #[allow(clippy::needless_range_loop)]
    fn propagate(&mut self, dt: f64) {
        let n = self.n;
        let mut f = [[0.0; MAX]; MAX];
        for (i, row) in f.iter_mut().enumerate().take(n) {
            for (j, v) in row.iter_mut().enumerate().take(n).skip(i) {
                *v = dt.powi((j - i) as i32) / factorial(j - i);
            }
        }
        let x = self.x;
        for i in 0..n {
            self.x[i] = (0..n).map(|k| f[i][k] * x[k]).sum();
        }
        let mut fp = [[0.0; MAX]; MAX];
        for i in 0..n {
            for j in 0..n {
                fp[i][j] = (0..n).map(|k| f[i][k] * self.p[k][j]).sum();
            }
        }
        for i in 0..n {
            for j in 0..n {
                let m = 2 * n - 1 - i - j;
                let q = self.q * dt.powi(m as i32) / (m as f64 * factorial(n - 1 - i) * factorial(n - 1 - j));
                self.p[i][j] = (0..n).map(|k| fp[i][k] * f[j][k]).sum::<f64>() + q;
            }
        }
    }

    #[allow(clippy::needless_range_loop)]
    fn measure(&mut self, z: f64) {
        let n = self.n;
        let s = self.p[0][0] + self.r;
        let innovation = z - self.x[0];
        let p0 = self.p[0];
        for i in 0..n {
            let k = self.p[i][0] / s;
            self.x[i] += k * innovation;
            for j in 0..n {
                self.p[i][j] -= k * p0[j];
            }
        }
    }

    /// Heave, rate and acceleration `horizon` s after the last sample (0:
    /// now): the model propagated ahead.
    pub fn predict(&self, horizon: f64) -> HeaveSample {
        let h = horizon;
        let [z, v, a, j] = self.x;
        HeaveSample {
            z: z + v * h + a * h * h / 2.0 + j * h * h * h / 6.0,
            rate: v + a * h + j * h * h / 2.0,
            accel: a + j * h,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn follows_a_sine_and_its_rate_with_little_lag() {
        let mut f = HeaveKalman::new(&KalmanParams::default()).unwrap();
        let w = 2.0 * PI * 0.1;
        let dt = 0.01;
        let mut worst: f64 = 0.0;
        for k in 0..6000 {
            let t = k as f64 * dt;
            f.update(t, (w * t).sin());
            if t > 10.0 {
                worst = worst.max((f.predict(0.0).rate - w * (w * t).cos()).abs() / w);
            }
        }
        // Exact samples: the loop's tracking error alone, well under 0.1 %.
        assert!(worst < 1e-3, "rate error {worst} of the amplitude");
    }
}
