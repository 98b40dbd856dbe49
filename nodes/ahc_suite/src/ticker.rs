//! A fixed-rate loop on its own thread, for the nodes whose work is periodic
//! (the plant's 1 kHz integration, the MRU's output): sleeping to absolute
//! deadlines so that the rate does not drift, and skipping ahead (and
//! saying how many ticks were missed) after a stall.

use std::time::{Duration, Instant};

pub struct Ticker {
    period: Duration,
    next: Instant,
}

impl Ticker {
    /// `rate` in Hz.
    pub fn new(rate: f64) -> Self {
        let period = Duration::from_secs_f64(1.0 / rate);
        Ticker { period, next: Instant::now() + period }
    }

    pub fn period(&self) -> Duration {
        self.period
    }

    /// Sleeps until the next deadline; returns the number of periods that
    /// passed since the last call (1 when on time).
    pub fn wait(&mut self) -> u32 {
        let now = Instant::now();
        if let Some(d) = self.next.checked_duration_since(now) {
            std::thread::sleep(d);
        }
        let mut ticks = 1;
        self.next += self.period;
        // More than a tick behind: skip the missed deadlines instead of racing.
        while self.next <= Instant::now() {
            self.next += self.period;
            ticks += 1;
        }
        ticks
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_its_rate_on_average() {
        let mut t = Ticker::new(500.0);
        let start = Instant::now();
        let mut ticks = 0;
        while ticks < 100 {
            ticks += t.wait();
        }
        let elapsed = start.elapsed().as_secs_f64();
        assert!((0.19..0.3).contains(&elapsed), "100 ticks at 500 Hz took {elapsed} s");
    }
}
