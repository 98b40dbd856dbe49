//! The figures a run is judged by, over its last two heave periods: RMS and
//! peak deviation, peak motor speed, mean motor pressure drop hoisting and
//! lowering, peak spool; plus the peak hose Reynolds number (eq 4.56).

use crate::config::Config;
use crate::plant::hose::{Hose, RE_CRITICAL};
use crate::sim::Record;
use crate::solver::StepStats;
use crate::units::{bar, rpm};

/// Motor speeds below this count as neither hoisting nor lowering, rad/s.
const MOVING: f64 = 1.0;

#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Start and end of the evaluation window, s.
    pub window: (f64, f64),
    pub rms_deviation: f64,
    pub peak_deviation: f64,
    /// rad/s.
    pub peak_motor_speed: f64,
    /// Mean p_A - p_B at the motor while hoisting / lowering, Pa.
    pub mean_dp_hoisting: f64,
    pub mean_dp_lowering: f64,
    pub peak_spool: f64,
    pub peak_reynolds: f64,
    pub solver: StepStats,
    pub simulated: f64,
}

impl Summary {
    /// Human-readable lines; `wall` is the run's wall time in s.
    pub fn lines(&self, wall: Option<f64>) -> Vec<String> {
        let mut v = vec![
            format!("evaluation window        {:.1} .. {:.1} s (last two heave periods)", self.window.0, self.window.1),
            format!("RMS deviation            {:.3} mm", self.rms_deviation * 1e3),
            format!("peak deviation           {:.3} mm", self.peak_deviation * 1e3),
            format!("peak motor speed         {:.1} rpm", rpm(self.peak_motor_speed)),
            format!("mean motor dp hoisting   {:.1} bar", bar(self.mean_dp_hoisting)),
            format!("mean motor dp lowering   {:.1} bar", bar(self.mean_dp_lowering)),
            format!("peak spool               {:.3}", self.peak_spool),
            format!(
                "peak hose Reynolds       {:.0} ({})",
                self.peak_reynolds,
                if self.peak_reynolds > RE_CRITICAL {
                    "past the laminar limit of 2300, eq 4.57 underestimates the drop"
                } else {
                    "laminar"
                }
            ),
            format!("solver steps             {} accepted, {} rejected", self.solver.accepted, self.solver.rejected),
        ];
        if let Some(w) = wall {
            v.push(format!(
                "real-time factor         {:.0} x ({:.3} s simulated in {:.3} s)",
                self.simulated / w,
                self.simulated,
                w
            ));
        }
        v
    }
}

#[derive(Debug, Clone)]
pub struct SummaryBuilder {
    window_start: f64,
    window_end: f64,
    hose: Option<Hose>,
    sum_sq: f64,
    n: u64,
    peak_dev: f64,
    peak_speed: f64,
    hoist: (f64, u64),
    lower: (f64, u64),
    peak_spool: f64,
    peak_re: f64,
    last_t: f64,
}

impl SummaryBuilder {
    pub fn new(cfg: &Config) -> Self {
        let end = cfg.sim.duration;
        SummaryBuilder {
            window_start: (end - 2.0 * cfg.heave.period()).max(0.0),
            window_end: end,
            hose: Hose::new(&cfg.hose, &cfg.fluid).ok(),
            sum_sq: 0.0,
            n: 0,
            peak_dev: 0.0,
            peak_speed: 0.0,
            hoist: (0.0, 0),
            lower: (0.0, 0),
            peak_spool: 0.0,
            peak_re: 0.0,
            last_t: 0.0,
        }
    }

    pub fn add(&mut self, r: &Record) {
        self.last_t = r.t;
        if let Some(h) = &self.hose {
            self.peak_re = self.peak_re.max(h.reynolds(r.truth.outputs.motor_flow));
        }
        if r.t < self.window_start || r.t > self.window_end {
            return;
        }
        self.sum_sq += r.deviation * r.deviation;
        self.n += 1;
        self.peak_dev = self.peak_dev.max(r.deviation.abs());
        let w = r.truth.motor_speed;
        self.peak_speed = self.peak_speed.max(w.abs());
        let dp = r.truth.outputs.p_motor_a - r.truth.outputs.p_motor_b;
        if w > MOVING {
            self.hoist = (self.hoist.0 + dp, self.hoist.1 + 1);
        } else if w < -MOVING {
            self.lower = (self.lower.0 + dp, self.lower.1 + 1);
        }
        self.peak_spool = self.peak_spool.max(r.truth.spool.abs());
    }

    pub fn finish(&self, solver: StepStats) -> Summary {
        let mean = |(s, n): (f64, u64)| if n > 0 { s / n as f64 } else { f64::NAN };
        Summary {
            window: (self.window_start, self.window_end.min(self.last_t)),
            rms_deviation: if self.n > 0 { (self.sum_sq / self.n as f64).sqrt() } else { f64::NAN },
            peak_deviation: self.peak_dev,
            peak_motor_speed: self.peak_speed,
            mean_dp_hoisting: mean(self.hoist),
            mean_dp_lowering: mean(self.lower),
            peak_spool: self.peak_spool,
            peak_reynolds: self.peak_re,
            solver,
            simulated: self.last_t,
        }
    }
}
