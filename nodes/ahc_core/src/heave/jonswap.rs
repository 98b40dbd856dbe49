//! A seeded JONSWAP irregular sea (DNV-RP-C205 3.5.5), synthesised as a sum of
//! harmonics with amplitudes sqrt(2 S(w_i) dw) and uniform random phases;
//! each frequency is drawn inside its band so the record does not repeat.

use super::{Harmonics, HeaveParams, HeaveSample, Ramp};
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

/// The synthesised sea, ramped in from rest.
#[derive(Debug, Clone)]
pub struct IrregularSea {
    harmonics: Harmonics,
    ramp: Ramp,
}

impl IrregularSea {
    pub fn new(p: &HeaveParams) -> Self {
        let n = p.components as usize;
        let wp = 2.0 * PI / p.tp;
        // 0.4 wp .. 4 wp holds all but ~1e-3 of the energy.
        let (w_lo, w_hi) = (0.4 * wp, 4.0 * wp);
        let dw = (w_hi - w_lo) / n as f64;
        let mut rng = ChaCha8Rng::seed_from_u64(p.seed as u64);
        let components: Vec<(f64, f64, f64)> = (0..n)
            .map(|i| {
                let w = w_lo + dw * (i as f64 + rng.gen::<f64>());
                ((2.0 * jonswap_spectrum(w, p.hs, p.tp, p.gamma) * dw).sqrt(), w, 2.0 * PI * rng.gen::<f64>())
            })
            .collect();
        IrregularSea { harmonics: Harmonics::new(components), ramp: Ramp { duration: p.ramp_periods * p.tp } }
    }

    /// Variance of the synthesised record, m^2 (m0 of the discrete spectrum).
    pub fn variance(&self) -> f64 {
        self.harmonics.variance()
    }

    pub fn sample(&mut self, t: f64) -> HeaveSample {
        let (z, rate, accel) = self.harmonics.sample(t);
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
}
