//! Heave over one integration interval as a quintic Hermite polynomial matched
//! to position, rate and acceleration at both ends, so that the plant's
//! right-hand side can be evaluated anywhere in the interval without
//! re-summing an irregular sea (error ~ h^6 z^(6) / 46080: negligible at 1 ms).

use super::HeaveSample;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeaveSegment {
    t0: f64,
    h: f64,
    /// Coefficients of z(t0 + s h) in s, lowest first.
    c: [f64; 6],
}

impl HeaveSegment {
    /// Constant zero motion.
    pub fn still() -> Self {
        HeaveSegment { t0: 0.0, h: 1.0, c: [0.0; 6] }
    }

    pub fn new(t0: f64, h: f64, a: HeaveSample, b: HeaveSample) -> Self {
        // In s = (t - t0)/h: p(0) = z0, p'(0) = h v0, p''(0) = h^2 a0, same at s = 1.
        let (z0, v0, a0) = (a.z, a.rate * h, a.accel * h * h);
        let (z1, v1, a1) = (b.z, b.rate * h, b.accel * h * h);
        let c3 = 10.0 * (z1 - z0) - 6.0 * v0 - 4.0 * v1 - 1.5 * a0 + 0.5 * a1;
        let c4 = -15.0 * (z1 - z0) + 8.0 * v0 + 7.0 * v1 + 1.5 * a0 - a1;
        let c5 = 6.0 * (z1 - z0) - 3.0 * (v0 + v1) - 0.5 * a0 + 0.5 * a1;
        HeaveSegment { t0, h, c: [z0, v0, 0.5 * a0, c3, c4, c5] }
    }

    /// Position, rate and acceleration at time t.
    pub fn at(&self, t: f64) -> HeaveSample {
        let s = (t - self.t0) / self.h;
        let c = &self.c;
        let z = c[0] + s * (c[1] + s * (c[2] + s * (c[3] + s * (c[4] + s * c[5]))));
        let dz = c[1] + s * (2.0 * c[2] + s * (3.0 * c[3] + s * (4.0 * c[4] + s * 5.0 * c[5])));
        let ddz = 2.0 * c[2] + s * (6.0 * c[3] + s * (12.0 * c[4] + s * 20.0 * c[5]));
        let h = self.h;
        HeaveSample { z, rate: dz / h, accel: ddz / (h * h) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::heave::RampedSine;

    #[test]
    fn matches_the_ends_and_interpolates_a_sine() {
        let mut w = RampedSine::new(1.0, 0.2, 0.0);
        let (t0, h) = (3.0, 1e-3);
        let seg = HeaveSegment::new(t0, h, w.sample(t0), w.sample(t0 + h));
        for frac in [0.0, 0.3, 0.436, 1.0] {
            let t = t0 + frac * h;
            let s = seg.at(t);
            let e = w.sample(t);
            assert!(
                (s.z - e.z).abs() < 1e-14 && (s.rate - e.rate).abs() < 1e-11 && (s.accel - e.accel).abs() < 1e-8,
                "at {frac}"
            );
        }
    }
}
