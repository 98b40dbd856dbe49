//! The D3FP flow characteristic (Table 6.3, Fig 6.10): flow as a fraction of
//! the nominal flow against spool position, tabulated at equal steps from 0
//! to 1 and linearly interpolated (eq 6.15). The calibrated model adds the
//! constants c1..c5 of Appendix A to the points at 0.1..0.5 (section 8.4.3).

use crate::params::ParamError;

/// A monotone, piecewise-linear characteristic on equally spaced points over [0, 1].
#[derive(Debug, Clone, PartialEq)]
pub struct FlowTable {
    points: Vec<f64>,
}

impl FlowTable {
    /// `points[k]` is the flow fraction at spool k/(n-1); `tuning[j]` is added to
    /// `points[j + 1]`. Checks that the result starts at 0 and never falls.
    pub fn new(name: &str, points: &[f64], tuning: &[f64]) -> Result<Self, ParamError> {
        if points.len() < 2 {
            return Err(ParamError::invalid(name, format!("{points:?}"), "needs at least two points"));
        }
        if tuning.len() >= points.len() {
            return Err(ParamError::invalid(name, format!("{tuning:?}"), "more tuning constants than table points"));
        }
        let mut points = points.to_vec();
        for (p, c) in points.iter_mut().skip(1).zip(tuning) {
            *p += c;
        }
        if points[0] != 0.0 || points.windows(2).any(|w| w[1] < w[0]) || points.iter().any(|p| !p.is_finite()) {
            return Err(ParamError::invalid(name, format!("{points:?}"), "must start at 0 and never fall"));
        }
        Ok(FlowTable { points })
    }

    fn step(&self) -> f64 {
        1.0 / self.segments() as f64
    }

    fn segments(&self) -> usize {
        self.points.len() - 1
    }

    /// Flow fraction and its slope at spool position `s` (clamped to 0..1:
    /// the Appendix table is undefined past 1).
    pub fn eval(&self, s: f64) -> (f64, f64) {
        let n = self.points.len() - 1;
        if s >= 1.0 {
            return (self.points[n], 0.0);
        }
        let s = s.max(0.0);
        let x = s * self.segments() as f64;
        let k = (x as usize).min(n - 1);
        let slope = (self.points[k + 1] - self.points[k]) * self.segments() as f64;
        (self.points[k] + (x - k as f64) * (self.points[k + 1] - self.points[k]), slope)
    }

    /// The smallest spool position that gives flow fraction `q` (clamped to
    /// the table's range): the PLC's polygon generator (FB52).
    pub fn inverse(&self, q: f64) -> f64 {
        let n = self.points.len() - 1;
        if q >= self.points[n] {
            return 1.0;
        }
        if q <= 0.0 {
            return 0.0;
        }
        let k = self.points.windows(2).position(|w| q <= w[1]).unwrap_or(n - 1);
        let (lo, hi) = (self.points[k], self.points[k + 1]);
        let frac = if hi > lo { (q - lo) / (hi - lo) } else { 0.0 };
        (k as f64 + frac) * self.step()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Appendix A `QpTab`.
    const CATALOGUE: [f64; 11] = [0.0, 0.08974, 0.1795, 0.2692, 0.3718, 0.4872, 0.6282, 0.7564, 0.8718, 0.9487, 1.0];

    #[test]
    fn interpolates_table_6_3() {
        let t = FlowTable::new("t", &CATALOGUE, &[]).unwrap();
        assert_eq!(t.eval(0.5).0, 0.4872);
        assert!((t.eval(0.45).0 - (0.3718 + 0.4872) / 2.0).abs() < 1e-12);
        assert_eq!(t.eval(1.3), (1.0, 0.0), "clamped past full stroke");
        assert!((t.eval(0.05).1 - 0.8974).abs() < 1e-12);
    }

    #[test]
    fn tuning_adds_c1_to_c5_as_the_appendix_does() {
        let t = FlowTable::new("t", &CATALOGUE, &[0.048, 0.048, 0.049, 0.049, 0.049]).unwrap();
        // Appendix A: segment [0.4, 0.5] runs from 0.3718 + c4 to 0.4872 + c5.
        assert!((t.eval(0.45).0 - (0.3718 + 0.049 + 0.4872 + 0.049) / 2.0).abs() < 1e-12);
        assert!((t.eval(0.6).0 - 0.6282).abs() < 1e-12, "untouched from 0.6 on");
    }

    #[test]
    fn inverse_round_trips() {
        let t = FlowTable::new("t", &CATALOGUE, &[]).unwrap();
        for s in [0.0, 0.03, 0.25, 0.5, 0.77, 0.99] {
            assert!((t.inverse(t.eval(s).0) - s).abs() < 1e-12, "s = {s}");
        }
        assert_eq!(t.inverse(2.0), 1.0);
    }

    #[test]
    fn rejects_tables_that_fall() {
        assert!(FlowTable::new("valve.t", &[0.0, 0.5, 0.4, 1.0], &[]).is_err());
        assert!(FlowTable::new("valve.t", &[0.1, 1.0], &[]).is_err());
    }
}
