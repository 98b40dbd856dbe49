//! A seeded JONSWAP irregular sea (DNV-RP-C205 3.5.5), synthesised as a sum of
//! harmonics with amplitudes sqrt(2 S(w_i) dw) and uniform random phases;
//! each frequency is drawn inside its band so the record does not repeat.

use super::{HeaveParams, HeaveSample, Ramp};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

/// S_J(w), m^2 s/rad: (1 - 0.287 ln g) S_PM(w) g^exp(-(w - wp)^2 / (2 s^2 wp^2)),
/// S_PM = 5/16 Hs^2 wp^4 w^-5 exp(-5/4 (w/wp)^-4), s = 0.07 below wp, 0.09 above.
pub fn jonswap_spectrum(w: f64, hs: f64, tp: f64, gamma: f64) -> f64 {
    if w <= 0.0 {
        return 0.0;
    }
    let wp = 2.0 * PI / tp;
    let pm = 5.0 / 16.0 * hs * hs * wp.powi(4) * w.powi(-5) * (-1.25 * (w / wp).powi(-4)).exp();
    let sigma = if w <= wp { 0.07 } else { 0.09 };
    let peak = gamma.powf((-(w - wp).powi(2) / (2.0 * sigma * sigma * wp * wp)).exp());
    (1.0 - 0.287 * gamma.ln()) * pm * peak
}

/// The synthesised sea. Consecutive samples at a fixed spacing rotate each
/// harmonic's phasor instead of calling sin/cos for every harmonic.
#[derive(Debug, Clone)]
pub struct IrregularSea {
    amplitude: Vec<f64>,
    omega: Vec<f64>,
    phase: Vec<f64>,
    ramp: Ramp,
    /// Phasors (cos, sin) of every harmonic at `last_t`, and their rotation over `step`.
    phasors: Vec<(f64, f64)>,
    rotation: Vec<(f64, f64)>,
    last_t: f64,
    step: f64,
    steps_since_exact: u32,
}

/// Recompute the phasors exactly this often, bounding round-off drift.
const RESYNC_STEPS: u32 = 4096;

impl IrregularSea {
    pub fn new(p: &HeaveParams) -> Self {
        let n = p.components as usize;
        let wp = 2.0 * PI / p.tp;
        // 0.4 wp .. 4 wp holds all but ~1e-3 of the energy.
        let (w_lo, w_hi) = (0.4 * wp, 4.0 * wp);
        let dw = (w_hi - w_lo) / n as f64;
        let mut rng = ChaCha8Rng::seed_from_u64(p.seed as u64);
        let mut amplitude = Vec::with_capacity(n);
        let mut omega = Vec::with_capacity(n);
        let mut phase = Vec::with_capacity(n);
        for i in 0..n {
            let w = w_lo + dw * (i as f64 + rng.gen::<f64>());
            amplitude.push((2.0 * jonswap_spectrum(w, p.hs, p.tp, p.gamma) * dw).sqrt());
            omega.push(w);
            phase.push(2.0 * PI * rng.gen::<f64>());
        }
        IrregularSea {
            amplitude,
            omega,
            phase,
            ramp: Ramp { duration: p.ramp_periods * p.tp },
            phasors: vec![(1.0, 0.0); n],
            rotation: vec![(1.0, 0.0); n],
            last_t: f64::NAN,
            step: f64::NAN,
            steps_since_exact: 0,
        }
    }

    /// Variance of the synthesised record, m^2 (m0 of the discrete spectrum).
    pub fn variance(&self) -> f64 {
        self.amplitude.iter().map(|a| 0.5 * a * a).sum()
    }

    pub fn sample(&mut self, t: f64) -> HeaveSample {
        let dt = t - self.last_t;
        let sequential = (dt - self.step).abs() <= 1e-12 * dt.abs().max(1.0) && self.steps_since_exact < RESYNC_STEPS;
        if sequential {
            for (p, r) in self.phasors.iter_mut().zip(&self.rotation) {
                *p = (p.0 * r.0 - p.1 * r.1, p.0 * r.1 + p.1 * r.0);
            }
            self.steps_since_exact += 1;
        } else {
            for i in 0..self.omega.len() {
                let (s, c) = (self.omega[i] * t + self.phase[i]).sin_cos();
                self.phasors[i] = (c, s);
                if dt.is_finite() && dt > 0.0 {
                    let (rs, rc) = (self.omega[i] * dt).sin_cos();
                    self.rotation[i] = (rc, rs);
                }
            }
            self.step = if dt.is_finite() && dt > 0.0 { dt } else { f64::NAN };
            self.steps_since_exact = 0;
        }
        self.last_t = t;
        let (mut z, mut rate, mut accel) = (0.0, 0.0, 0.0);
        for ((a, w), (c, s)) in self.amplitude.iter().zip(&self.omega).zip(&self.phasors) {
            z += a * s;
            rate += a * w * c;
            accel -= a * w * w * s;
        }
        self.ramp.apply(t, z, rate, accel)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::heave::HeaveKind;

    fn sea(seed: i64) -> IrregularSea {
        IrregularSea::new(&HeaveParams {
            kind: HeaveKind::Jonswap,
            hs: 4.0,
            tp: 9.0,
            seed,
            components: 200,
            ..HeaveParams::default()
        })
    }

    #[test]
    fn spectrum_holds_the_significant_wave_height() {
        // m0 = integral of S: Hs = 4 sqrt(m0), to within 2 % (truncated tails).
        let (hs, tp) = (4.0, 9.0);
        let n = 200_000;
        let dw = 10.0 / n as f64;
        let m0: f64 = (1..n).map(|i| jonswap_spectrum(i as f64 * dw, hs, tp, 3.3) * dw).sum();
        assert!((4.0 * m0.sqrt() / hs - 1.0).abs() < 0.01, "Hs from spectrum {}", 4.0 * m0.sqrt());
        let s = sea(7);
        assert!((4.0 * s.variance().sqrt() / hs - 1.0).abs() < 0.02, "Hs of synthesis {}", 4.0 * s.variance().sqrt());
    }

    #[test]
    fn record_has_the_variance_it_was_built_for_and_depends_on_the_seed() {
        let mut s = sea(3);
        let dt = 0.05;
        let samples: Vec<f64> = (0..40_000).map(|k| s.sample(9.0 + k as f64 * dt).z).collect();
        let var = samples.iter().map(|z| z * z).sum::<f64>() / samples.len() as f64;
        assert!((var / s.variance() - 1.0).abs() < 0.1, "sample variance {var} vs {}", s.variance());
        let mut other = sea(4);
        assert_ne!(other.sample(20.0).z, sea(3).sample(20.0).z);
    }

    #[test]
    fn sequential_sampling_matches_exact_sampling() {
        let mut stepped = sea(5);
        let dt = 1e-3;
        let mut last = HeaveSample::default();
        for k in 0..20_000 {
            last = stepped.sample(k as f64 * dt);
        }
        let exact = sea(5).sample(19_999.0 * dt);
        assert!((last.z - exact.z).abs() < 1e-10 && (last.accel - exact.accel).abs() < 1e-9, "{last:?} vs {exact:?}");
    }
}
