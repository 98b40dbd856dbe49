//! The thesis' heave: a sine of amplitude z_w and frequency f (eq 6.1/6.2),
//! ramped in over one period (Appendix A "Heave Motion").

use super::{Harmonics, HeaveSample, Ramp};
use std::f64::consts::PI;

#[derive(Debug, Clone)]
pub struct RampedSine {
    wave: Harmonics,
    ramp: Ramp,
}

impl RampedSine {
    pub fn new(amplitude: f64, frequency_hz: f64, ramp_periods: f64) -> Self {
        RampedSine {
            wave: Harmonics::new([(amplitude, 2.0 * PI * frequency_hz, 0.0)]),
            ramp: Ramp { duration: ramp_periods / frequency_hz },
        }
    }

    pub fn sample(&mut self, t: f64) -> HeaveSample {
        let (z, rate, accel) = self.wave.sample(t);
        self.ramp.apply(t, z, rate, accel)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn is_the_appendix_wave_after_the_ramp() {
        let mut w = RampedSine::new(1.0, 0.1, 1.0);
        let s = w.sample(12.5);
        assert!((s.z - (2.0 * PI * 0.1 * 12.5).sin()).abs() < 1e-12);
        assert!((s.rate - 2.0 * PI * 0.1 * (2.0 * PI * 0.1 * 12.5).cos()).abs() < 1e-12);
        assert_eq!(w.sample(0.0), HeaveSample::default(), "starts at rest");
    }

    #[test]
    fn rate_and_acceleration_are_derivatives_during_the_ramp() {
        let mut w = RampedSine::new(1.0, 0.1, 1.0);
        let h = 1e-5;
        for t in [1.3, 4.9, 9.7] {
            let rate = (w.sample(t + h).z - w.sample(t - h).z) / (2.0 * h);
            let accel = (w.sample(t + h).rate - w.sample(t - h).rate) / (2.0 * h);
            assert!((rate - w.sample(t).rate).abs() < 1e-8, "t {t}");
            assert!((accel - w.sample(t).accel).abs() < 1e-8, "t {t}");
        }
    }
}
