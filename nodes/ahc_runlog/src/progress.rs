//! The progress line of a long run: elapsed wall time and simulated time.

use std::time::Duration;

/// `elapsed 12.3 s, simulated 345.6 s of 600.0 s (58 %)`, with `extra` appended.
pub fn line(elapsed: Duration, simulated: f64, total: Option<f64>, extra: &str) -> String {
    let mut s = format!("elapsed {:.1} s, simulated {simulated:.1} s", elapsed.as_secs_f64());
    if let Some(total) = total.filter(|t| *t > 0.0) {
        s += &format!(" of {total:.1} s ({:.0} %)", (simulated / total * 100.0).clamp(0.0, 100.0));
    }
    if !extra.is_empty() {
        s += ", ";
        s += extra;
    }
    s
}

/// When to print the next progress line.
#[derive(Debug, Clone)]
pub struct Every {
    period: Duration,
    next: Duration,
}

impl Every {
    pub fn new(period: Duration) -> Every {
        Every { period, next: period }
    }

    /// True once per period of `elapsed`.
    pub fn due(&mut self, elapsed: Duration) -> bool {
        if elapsed < self.next {
            return false;
        }
        while self.next <= elapsed {
            self.next += self.period;
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_say_elapsed_and_simulated_time() {
        let l = line(Duration::from_millis(12_340), 345.6, Some(600.0), "");
        assert_eq!(l, "elapsed 12.3 s, simulated 345.6 s of 600.0 s (58 %)");
        assert_eq!(
            line(Duration::from_secs(1), 2.0, None, "10 messages"),
            "elapsed 1.0 s, simulated 2.0 s, 10 messages"
        );
        let mut e = Every::new(Duration::from_secs(1));
        assert!(!e.due(Duration::from_millis(900)));
        assert!(e.due(Duration::from_millis(1100)));
        assert!(!e.due(Duration::from_millis(1500)));
        assert!(e.due(Duration::from_millis(3500)));
        assert!(!e.due(Duration::from_millis(3900)));
    }
}
