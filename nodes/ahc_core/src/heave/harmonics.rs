//! A sum of harmonics a_i sin(w_i t + phi_i) with its first two derivatives.
//! Consecutive samples at a fixed spacing rotate each harmonic's phasor
//! instead of calling sin/cos, with an exact resynchronisation every
//! few thousand samples to bound round-off drift.

#[derive(Debug, Clone)]
pub struct Harmonics {
    amplitude: Vec<f64>,
    omega: Vec<f64>,
    phase: Vec<f64>,
    /// (cos, sin) of every harmonic at `last_t`, and their rotation over `step`.
    phasors: Vec<(f64, f64)>,
    rotation: Vec<(f64, f64)>,
    last_t: f64,
    step: f64,
    steps_since_exact: u32,
}

const RESYNC_STEPS: u32 = 4096;

impl Harmonics {
    /// Harmonics from (amplitude, angular frequency rad/s, phase rad).
    pub fn new(components: impl IntoIterator<Item = (f64, f64, f64)>) -> Self {
        let (mut amplitude, mut omega, mut phase) = (Vec::new(), Vec::new(), Vec::new());
        for (a, w, p) in components {
            amplitude.push(a);
            omega.push(w);
            phase.push(p);
        }
        let n = amplitude.len();
        Harmonics {
            amplitude,
            omega,
            phase,
            phasors: vec![(1.0, 0.0); n],
            rotation: vec![(1.0, 0.0); n],
            last_t: f64::NAN,
            step: f64::NAN,
            steps_since_exact: 0,
        }
    }

    /// Variance of the sum, sum a_i^2 / 2.
    pub fn variance(&self) -> f64 {
        self.amplitude.iter().map(|a| 0.5 * a * a).sum()
    }

    /// (value, rate, acceleration) at time t.
    pub fn sample(&mut self, t: f64) -> (f64, f64, f64) {
        if self.omega.is_empty() {
            return (0.0, 0.0, 0.0);
        }
        let dt = t - self.last_t;
        let sequential = (dt - self.step).abs() <= 1e-12 * dt.abs().max(1.0) && self.steps_since_exact < RESYNC_STEPS;
        if sequential {
            for (p, r) in self.phasors.iter_mut().zip(&self.rotation) {
                *p = (p.0 * r.0 - p.1 * r.1, p.0 * r.1 + p.1 * r.0);
            }
            self.steps_since_exact += 1;
        } else {
            let valid_step = dt.is_finite() && dt > 0.0;
            for i in 0..self.omega.len() {
                let (s, c) = (self.omega[i] * t + self.phase[i]).sin_cos();
                self.phasors[i] = (c, s);
                if valid_step {
                    let (rs, rc) = (self.omega[i] * dt).sin_cos();
                    self.rotation[i] = (rc, rs);
                }
            }
            self.step = if valid_step { dt } else { f64::NAN };
            self.steps_since_exact = 0;
        }
        self.last_t = t;
        let (mut z, mut rate, mut accel) = (0.0, 0.0, 0.0);
        for ((a, w), (c, s)) in self.amplitude.iter().zip(&self.omega).zip(&self.phasors) {
            z += a * s;
            rate += a * w * c;
            accel -= a * w * w * s;
        }
        (z, rate, accel)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sequential_sampling_matches_exact_sampling() {
        let parts = [(1.0, 0.7, 0.3), (0.4, 2.1, 1.0), (0.1, 5.3, -2.0)];
        let mut stepped = Harmonics::new(parts);
        let dt = 1e-3;
        let mut last = (0.0, 0.0, 0.0);
        for k in 0..20_000 {
            last = stepped.sample(k as f64 * dt);
        }
        let exact = Harmonics::new(parts).sample(19_999.0 * dt);
        assert!((last.0 - exact.0).abs() < 1e-11 && (last.2 - exact.2).abs() < 1e-9, "{last:?} vs {exact:?}");
        let t = 19.999f64;
        let direct: f64 = parts.iter().map(|(a, w, p)| a * (w * t + p).sin()).sum();
        assert!((exact.0 - direct).abs() < 1e-12);
    }
}
