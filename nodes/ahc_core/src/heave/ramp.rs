//! The ramp-in of Appendix A "Heave Motion": R(t) rises smoothly from 0 to 1
//! over t_ramp with zero slope at both ends, so that the motion starts at rest.

use std::f64::consts::PI;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ramp {
    /// s; 0 disables the ramp.
    pub duration: f64,
}

impl Ramp {
    /// (R, dR/dt, d2R/dt2) at time t:
    /// R = (t - T/(2 pi) sin(2 pi t / T)) / T for t < T, else 1.
    pub fn at(&self, t: f64) -> (f64, f64, f64) {
        let d = self.duration;
        if d <= 0.0 || t >= d {
            return (1.0, 0.0, 0.0);
        }
        let t = t.max(0.0);
        let (sin, cos) = (2.0 * PI * t / d).sin_cos();
        ((t - d / (2.0 * PI) * sin) / d, (1.0 - cos) / d, 2.0 * PI / (d * d) * sin)
    }

    /// Applies the ramp to a motion s(t) with rates: z = R s and its derivatives
    /// by the product rule. (The Appendix's acceleration drops the factor 2 on
    /// the R' s' term; this is the exact derivative, thesis-decisions.)
    pub fn apply(&self, t: f64, s: f64, s_rate: f64, s_accel: f64) -> super::HeaveSample {
        Self::apply_at(self.at(t), s, s_rate, s_accel)
    }

    /// [`Ramp::apply`] with the ramp's (R, dR/dt, d2R/dt2) already evaluated.
    pub fn apply_at((r, dr, ddr): (f64, f64, f64), s: f64, s_rate: f64, s_accel: f64) -> super::HeaveSample {
        super::HeaveSample { z: r * s, rate: dr * s + r * s_rate, accel: ddr * s + 2.0 * dr * s_rate + r * s_accel }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramp_is_smooth_and_reaches_one() {
        let r = Ramp { duration: 10.0 };
        assert_eq!(r.at(0.0), (0.0, 0.0, 0.0));
        let (v, dv, _) = r.at(10.0 - 1e-9);
        assert!((v - 1.0).abs() < 1e-9 && dv.abs() < 1e-9);
        assert_eq!(r.at(12.0), (1.0, 0.0, 0.0));
        let h = 1e-5;
        for t in [0.7, 3.3, 8.1] {
            let num = (r.at(t + h).0 - r.at(t - h).0) / (2.0 * h);
            let num2 = (r.at(t + h).1 - r.at(t - h).1) / (2.0 * h);
            assert!((num - r.at(t).1).abs() < 1e-8 && (num2 - r.at(t).2).abs() < 1e-7);
        }
    }
}
