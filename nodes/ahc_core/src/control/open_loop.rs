//! Open-loop valve command profiles: constant, a step, or a table of
//! (time, command) read from a CSV, as the thesis fed logged control signals
//! into 20-sim (section 8.2). Commands are spool demands in -1..1.

use crate::params::ParamError;

#[derive(Debug, Clone, PartialEq)]
pub enum OpenLoopProfile {
    Constant(f64),
    Step {
        time: f64,
        before: f64,
        after: f64,
    },
    /// Linearly interpolated, held at the ends; times strictly increasing.
    Table(Vec<(f64, f64)>),
}

impl OpenLoopProfile {
    pub fn command(&self, t: f64) -> f64 {
        match self {
            OpenLoopProfile::Constant(c) => *c,
            OpenLoopProfile::Step { time, before, after } => {
                if t < *time {
                    *before
                } else {
                    *after
                }
            }
            OpenLoopProfile::Table(points) => {
                let i = points.partition_point(|(pt, _)| *pt <= t);
                match (i.checked_sub(1).map(|k| points[k]), points.get(i)) {
                    (Some((t0, c0)), Some(&(t1, c1))) => c0 + (c1 - c0) * (t - t0) / (t1 - t0),
                    (Some((_, c)), None) => c,
                    (None, Some(&(_, c))) => c,
                    (None, None) => 0.0,
                }
            }
        }
    }

    /// Parses `t,command` lines (SI: s, -1..1); `#` starts a comment line and
    /// one non-numeric line before the data is a header. `source` names the
    /// file in errors.
    pub fn parse_csv(text: &str, source: &str) -> Result<Self, ParamError> {
        let bad =
            |line: usize, why: &str| ParamError::File { origin: source.into(), reason: format!("line {line}: {why}") };
        let mut points: Vec<(f64, f64)> = Vec::new();
        let mut header_seen = false;
        for (n, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            let parsed = (fields.len() >= 2).then(|| (fields[0].parse::<f64>(), fields[1].parse::<f64>()));
            match parsed {
                Some((Ok(t), Ok(c))) => {
                    if !t.is_finite() || !c.is_finite() || c.abs() > 1.0 {
                        return Err(bad(n + 1, "time must be finite and the command within -1..1"));
                    }
                    if points.last().is_some_and(|(pt, _)| t <= *pt) {
                        return Err(bad(n + 1, "times must increase"));
                    }
                    points.push((t, c));
                }
                _ if points.is_empty() && !header_seen => header_seen = true,
                _ => return Err(bad(n + 1, "expected `time,command`")),
            }
        }
        if points.is_empty() {
            return Err(bad(0, "no samples"));
        }
        Ok(OpenLoopProfile::Table(points))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_profiles_interpolate_and_hold() {
        let p = OpenLoopProfile::parse_csv("# logged\nt,command\n0,0\n1,0.5\n2,-0.5\n", "c.csv").unwrap();
        assert_eq!(p.command(-1.0), 0.0);
        assert_eq!(p.command(0.5), 0.25);
        assert_eq!(p.command(1.5), 0.0);
        assert_eq!(p.command(9.0), -0.5);
    }

    #[test]
    fn bad_csv_lines_are_named() {
        let e = OpenLoopProfile::parse_csv("0,0\n1,x\n", "c.csv").unwrap_err().to_string();
        assert!(e.contains("c.csv") && e.contains("line 2"), "{e}");
        assert!(OpenLoopProfile::parse_csv("0,0\n0,1\n", "c.csv").is_err(), "times must increase");
        assert!(OpenLoopProfile::parse_csv("0,1.5\n", "c.csv").is_err(), "command out of range");
    }

    #[test]
    fn step() {
        let p = OpenLoopProfile::Step { time: 1.0, before: 0.0, after: 0.3 };
        assert_eq!((p.command(0.99), p.command(1.0)), (0.0, 0.3));
    }
}
