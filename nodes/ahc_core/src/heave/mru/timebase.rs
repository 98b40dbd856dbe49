//! Sample times for a stream without time stamps (TSS1, PSXN over serial or
//! UDP). Receive times jitter: a loaded machine or a serial read hands over
//! several sentences at once, and their equal receive times would make an
//! estimator see a jump in rate. An MRU sends at a steady rate, so the time
//! of sample k is the previous one plus the period (or the `#KMB` time
//! stamps' spacing), kept within [receive - `max_lag`, receive]: a sample
//! cannot be from after it arrived, nor older than `max_lag`. A wrong
//! period degrades to receive times; a gap restarts on the receive time.

/// Longest lag a sample's time may be given behind its receive time, s.
pub const MAX_LAG: f64 = 0.1;

#[derive(Debug, Clone, PartialEq)]
pub struct SampleClock {
    period: f64,
    max_lag: f64,
    gap: f64,
    last: Option<(f64, Option<f64>)>,
}

impl SampleClock {
    /// `period`: the MRU's output period, s; `gap`: after this long without
    /// samples, s, the next one starts afresh on its receive time.
    pub fn new(period: f64, gap: f64) -> Self {
        SampleClock { period, max_lag: MAX_LAG.min(0.5 * gap), gap, last: None }
    }

    /// The time of a sample received at `received`, with the MRU's own stamp if it has one.
    pub fn stamp(&mut self, received: f64, device: Option<f64>) -> f64 {
        let t = match self.last {
            Some((last, _)) if received - last <= self.gap => {
                let step = match (self.last.and_then(|l| l.1), device) {
                    (Some(a), Some(b)) if b - a > 0.0 && b - a <= 1.0 => b - a,
                    _ => self.period,
                };
                (last + step).clamp(received - self.max_lag, received)
            }
            _ => received,
        };
        self.last = Some((t, device));
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_burst_gets_the_stream_s_spacing() {
        let mut c = SampleClock::new(0.01, 0.2);
        assert_eq!(c.stamp(1.0, None), 1.0);
        assert!((c.stamp(1.01, None) - 1.01).abs() < 1e-12);
        // Three sentences in one read 35 ms later.
        let burst: Vec<f64> = (0..3).map(|_| c.stamp(1.045, None)).collect();
        assert!(burst.iter().zip([1.02, 1.03, 1.04]).all(|(a, b)| (a - b).abs() < 1e-12), "{burst:?}");
        // Never after receipt, never more than MAX_LAG behind, fresh after a gap.
        assert_eq!(c.stamp(1.041, None), 1.041);
        assert!((c.stamp(1.5, None) - 1.5).abs() < 1e-12);
        let mut slow = SampleClock::new(0.001, 0.2);
        let mut t = 0.0;
        for k in 0..1000 {
            t = slow.stamp(k as f64 * 0.01, None);
        }
        assert!(9.99 - t <= MAX_LAG + 1e-12);
    }
}
